# A 2-core laptop in under 30 minutes: short runs with smaller nets, learning visible on Hopper.
total_steps: 15000
t1: 10000
warmup_steps: 1000
hidden: 128
eval_interval: 1000
eval_episodes: 5
qbias_every: 2
checkpoint_every: 5000
