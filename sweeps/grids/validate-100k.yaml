# make validate-100k: each pair implements one algorithm twice (ours first, then its reference), and
# mbpo-ref is held against MBPO's published Hopper curve (analysis/validation.py, docs/VALIDATION.md).
# The verdict rule was fixed in docs/VALIDATION.md before any of these runs came in (2026-12-17).
algos: [mbpo-ref, sac-ref, sb3-sac, td3-ref, sb3-td3]
tasks: [Hopper-v5, HalfCheetah-v5]
seeds: 0-4
seeds_of:
  mbpo-ref: {Hopper-v5: 0-1}   # 20 updates a step: about 7 core-hours a run alone here, 10 beside another
pairs:
  - [sac-ref, sb3-sac]   # SB3's SAC actor and rl-zoo's settings, both
  - [td3-ref, sb3-td3]   # our TD3 against SB3's, target actor tau 0.005, noise 0.1
# every pair is one algorithm twice: a pair whose runs recorded other settings than the code that
# trains them (config.json, analysis/validation.py NOT_SETTINGS aside) is named and not judged
one_algorithm: true
# an equivalence margin: +-20% of the reference arm's mean final return
margin: 0.2
# MBPO's Hopper curve (Janner et al. 2019, Figure 2; the authors' data as plotted in
# Xingyu-Lin/mbpo_pytorch results/hopper.png, read to about +-50; MuJoCo v2 Hopper):
# mean and +-1 sd band at each step
published:
  mbpo-ref:
    Hopper-v5:
      - {step: 50000, mean: 1800, low: 1200, high: 2300}
      - {step: 75000, mean: 3050, low: 2500, high: 3200}
      - {step: 100000, mean: 3300, low: 3100, high: 3400}
# the run's return at a published step: the mean over its evaluations within +-2.5k steps
published_window: 2500
# exploratory, beside the verdict: MBPO's step counter (softlearning rl_algorithm.py, _total_timestep =
# epoch * epoch_length + timestep) starts after its 5,000 initial exploration steps and ours counts
# them, so the table also shows each run at the published step + 5,000
published_offset: 5000
learning_threshold:
  Hopper-v5: 300
  HalfCheetah-v5: 500
