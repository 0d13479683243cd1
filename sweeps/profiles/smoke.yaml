# Seconds: for tests and CI. Nothing learns; every column and code path is exercised.
total_steps: 600
t1: 400
warmup_steps: 200
batch_size: 64
hidden: 64
eval_interval: 200
eval_episodes: 2
qbias_episodes: 2
checkpoint_every: 200
