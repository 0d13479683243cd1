# The evidence profile at three times its budget (docs/CLAIMS.md, claim 1 at 300k): HalfCheetah-v5,
# 300k steps, T1 = 100k (the paper's T/3), so k reaches 1 only after SAC has learned, as in the
# paper's runs. Everything else as the `evidence` profile.
total_steps: 300000
# T1 in the paper's proportion: T/3, Hopper T/6
t1: 100000
env_overrides:
  Hopper-v5: {t1: 50000}
# every 1,000 steps, not the paper's 500: 10 deterministic episodes of up to 1,000 steps cost about
# as much as 1,000 training steps of sac once the policy stands, so 500 would nearly double a run
eval_interval: 1000
eval_episodes: 10
qbias_every: 5  # q_bias and the model errors every 5k steps: 20 points a run, 2 stochastic episodes each
buffer_size: 1000000
checkpoint_every: 10000
# what holds the std (and the means) at each checkpoint: std_forces.csv, committed with the run
record_std_forces: true
compile: default
