# Seconds: for tests and CI. Nothing learns; every column and code path is exercised.
# T1 in the paper's proportion (docs/DESIGN.md "Profiles"): T/3, Hopper T/6.
total_steps: 600
t1: 200
warmup_steps: 100
batch_size: 64
hidden: 64
eval_interval: 200
eval_episodes: 2
qbias_episodes: 2
checkpoint_every: 200
env_overrides:
  Hopper-v5: {t1: 100}
