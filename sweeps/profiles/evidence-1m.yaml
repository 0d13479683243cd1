# The evidence profile at a third of the paper's budget (docs/CLAIMS.md, claim 1 at 1M): HalfCheetah-v5,
# 1M steps, T1 = T/3 (k = t/T1 reaches 1 at 333,333, the 300k pair's proportion). Everything else as the
# `evidence` profile, so the three budgets (100k, 300k, 1M) differ in their length alone.
total_steps: 1000000
# T1 in the paper's proportion: T/3, Hopper T/6
t1: 333333
env_overrides:
  Hopper-v5: {t1: 166667}
# every 1,000 steps as the 100k and 300k profiles, so the final return (the mean of the last 10% of
# evaluations) is read the same way at every budget; evaluation costs about as much as training (sac)
eval_interval: 1000
eval_episodes: 10
qbias_every: 50  # q_bias and the model errors every 50k steps: 20 points a run, as at 100k
buffer_size: 1000000
checkpoint_every: 10000
# what holds the std (and the means) at each checkpoint: std_forces.csv, committed with the run
record_std_forces: true
compile: default
