"""MAVE: model-based value exploration in actor-critic RL, and the shared actor-critic core."""
