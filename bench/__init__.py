"""`make bench`: training throughput against Stable-Baselines3, and the cost of evaluation."""
