# The baselines held against their authors' and SB3's at 100k steps (make validate-100k,
# sweeps/grids/validate-100k.yaml, docs/VALIDATION.md): the evidence profile's budget and evaluation.
# Checkpoints every 5k steps: mbpo-ref takes 20 updates a step, so a stop costs at most 5k of them.
total_steps: 100000
# T1 in the paper's proportion: T/3, Hopper T/6 (only the MAVE family uses it)
t1: 33333
env_overrides:
  Hopper-v5: {t1: 16667}
eval_interval: 1000
eval_episodes: 10
qbias_every: 5
buffer_size: 1000000
checkpoint_every: 5000
compile: default
