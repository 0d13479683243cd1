# make validate: 30k steps, where SAC's return is far from the random policy's on both tasks
# (the grid's learning thresholds), 3 seeds. About 2 hours of both cores (README). Algorithms keep
# their own presets: no key here changes a policy or a loss.
total_steps: 30000
t1: 10000  # T/3, Hopper T/6 (docs/DESIGN.md "Profiles"); only the MAVE family uses it
warmup_steps: 1000
env_overrides:
  Hopper-v5: {t1: 5000}
eval_interval: 1000
eval_episodes: 5
qbias_every: 2
checkpoint_every: 5000
