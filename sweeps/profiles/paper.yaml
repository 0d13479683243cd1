# Table 1 exactly (the config's defaults), T = 3M, T1 = 1M (Hopper 0.5M, Appendix H).
total_steps: 3000000
t1: 1000000
eval_interval: 500
eval_episodes: 10
buffer_size: 1000000
checkpoint_every: 50000
env_overrides:
  Hopper-v5: {t1: 500000}
# the whole update compiled (docs/BENCHMARKS.md: 1.3-1.4x faster per update on CPU; the same numbers
# as eager, tests/test_speed.py); --set compile=off runs eager
compile: default
