# The budget at which the paper's claims are first judged where agents learn (docs/DESIGN.md "Profiles"):
# 100k steps on Hopper-v5 (then HalfCheetah-v5), the budget of sample-efficiency papers (MBPO,
# REDQ) and one at which SAC learns. Table 1 and the `paper` profile otherwise: 256 units, batch
# 256, 5k uniform warm-up, buffer 1M, the compiled update. Finished runs are committed under
# docs/evidence/ and feed docs/CLAIMS.md (`make claims`).
total_steps: 100000
# T1 in the paper's proportion (docs/DESIGN.md "Profiles"): T/3, Hopper T/6, so mave-lin's k reaches 1 at 16.7k on Hopper
t1: 33333
env_overrides:
  Hopper-v5: {t1: 16667}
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
