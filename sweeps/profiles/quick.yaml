# A workstation in hours: 300k steps, T1 at a third, sparser evaluation.
total_steps: 300000
t1: 100000
eval_interval: 5000
eval_episodes: 5
checkpoint_every: 25000
compile: default  # the whole update compiled, as in the paper profile
env_overrides:
  Hopper-v5: {t1: 50000}
sweep:
  seeds: "0-2"
