# The evidence grid: the paper's claims at 100k steps, PROFILE=evidence (docs/CLAIMS.md).
# Seed-first order (runner.plan), so a sweep stopped part-way holds comparable runs of every arm;
# within a seed, the order below (mbpo, the costliest at about 18 steps/s here, last).
# `seeds_of` gives an arm its own seeds, on every task (`0-2`) or on the tasks it names alone.
algos:
  # tier 1: the paper's policy (exact entropy gradient) and standard SAC's squashed one;
  # Hopper-v5 seeds 0-9, HalfCheetah-v5 seeds 0-4 (the primary family below)
  - sac
  - mave-lin
  - sac-squashed
  - mave-lin-squashed
  # the exploration noise read literally: Table 1's "var 0.2" as a variance, std 0.4472
  - sac-noise-var
  - mave-lin-noise-var
  # tier 2, Hopper-v5 seeds 0-2
  - mave-lin-slow          # T1 = T: k < 1 for most of the run (Hopper-v5 seeds 0-9)
  - mave-lin-abar-noise    # a_bar = clip(a_bar + N(0, 0.2^2)): the stall hypothesis
  - mave-lin-r             # Figure 4's ablations
  - mave-lin-p
  - mave-lin-q
  - mave-offline-mid       # the off-line claim: mave-offline with T1 = T/2
  - sac-offline-mid        # and its control
  - mave                   # the literal k
  - td3
  - brac
  - sac-ref
  - mbpo
  # the noise read as a variance under the squashed policy (HalfCheetah-v5 seeds 0-4)
  - sac-squashed-noise-var
  - mave-lin-squashed-noise-var
tasks: [Hopper-v5, HalfCheetah-v5, Walker2d-v5, Ant-v5, Humanoid-v5]
seeds: 0-9
seeds_of:
  sac: {Hopper-v5: 0-9, HalfCheetah-v5: 0-4, Walker2d-v5: 0-4, Ant-v5: 0-4, Humanoid-v5: 0-4}
  mave-lin: {Hopper-v5: 0-9, HalfCheetah-v5: 0-4, Walker2d-v5: 0-4, Ant-v5: 0-4, Humanoid-v5: 0-4}
  sac-squashed: {Hopper-v5: 0-9, HalfCheetah-v5: 0-4, Walker2d-v5: 0-4, Ant-v5: 0-4, Humanoid-v5: 0-4}
  mave-lin-squashed: {Hopper-v5: 0-9, HalfCheetah-v5: 0-4, Walker2d-v5: 0-4, Ant-v5: 0-4, Humanoid-v5: 0-4}
  sac-noise-var: {Hopper-v5: 0-2, HalfCheetah-v5: 0-4}
  mave-lin-noise-var: {Hopper-v5: 0-2, HalfCheetah-v5: 0-4}
  mave-lin-slow: {Hopper-v5: 0-9}
  mave-lin-abar-noise: {Hopper-v5: 0-2}
  mave-lin-r: {Hopper-v5: 0-2, HalfCheetah-v5: 0-2, Walker2d-v5: 0-2, Ant-v5: 0-2, Humanoid-v5: 0-2}
  mave-lin-p: {Hopper-v5: 0-2, HalfCheetah-v5: 0-2, Walker2d-v5: 0-2, Ant-v5: 0-2, Humanoid-v5: 0-2}
  mave-lin-q: {Hopper-v5: 0-2, HalfCheetah-v5: 0-2, Walker2d-v5: 0-2, Ant-v5: 0-2, Humanoid-v5: 0-2}
  mave-offline-mid: {Hopper-v5: 0-2, HalfCheetah-v5: 0-2, Walker2d-v5: 0-2, Ant-v5: 0-2, Humanoid-v5: 0-2}
  sac-offline-mid: {Hopper-v5: 0-2}
  mave: {Hopper-v5: 0-2}
  td3: {Hopper-v5: 0-2, HalfCheetah-v5: 0-2, Walker2d-v5: 0-2, Ant-v5: 0-2, Humanoid-v5: 0-2}
  brac: {Hopper-v5: 0-2, HalfCheetah-v5: 0-2, Walker2d-v5: 0-2, Ant-v5: 0-2, Humanoid-v5: 0-2}
  sac-ref: {Hopper-v5: 0-2}
  mbpo: {Hopper-v5: 0-2}
  sac-squashed-noise-var: {HalfCheetah-v5: 0-4}
  mave-lin-squashed-noise-var: {HalfCheetah-v5: 0-4}
# If the machine runs short, in this order: make evidence TASKS=HalfCheetah-v5 SEEDS=0-4
# ALGOS=sac,mave-lin,sac-squashed,mave-lin-squashed, then TASKS=Hopper-v5 SEEDS=5-9 (same ALGOS), then
# ALGOS=sac-noise-var,mave-lin-noise-var, then ALGOS=mave-lin-slow SEEDS=3-9, then the 300k pair:
# make evidence PROFILE=evidence-300k TASKS=HalfCheetah-v5 SEEDS=0-2 ALGOS=sac,mave-lin.

# The comparisons named before their runs (fixed 2026-12-17, with Hopper-v5 seeds 0-4 and
# HalfCheetah-v5 seeds 0-1 of tier 1 in the record and none of the runs above it): analysis/claims.py
# reads this section. The primary family is claim 1 per task and per policy, Welch's test on the
# final return, Holm-corrected at a family-wise 5%; every other row of docs/CLAIMS.md is secondary
# (its uncorrected 95% interval shown, its verdict labelled exploratory).
primary:
  level: 0.05
  fixed: "in 3305fd4, with Hopper-v5 seeds 0-4 and HalfCheetah-v5 seeds 0-1 of its arms in the record (mave-lin-squashed: seed 0)"
  # its confirmatory part: the seeds of every arm that came in after it was fixed
  confirmatory: {Hopper-v5: 5-9, HalfCheetah-v5: 2-4}
  comparisons:
    - {claim: "1", task: Hopper-v5, arms: [mave-lin, sac]}
    - {claim: "1", task: Hopper-v5, arms: [mave-lin-squashed, sac-squashed]}
    - {claim: "1", task: HalfCheetah-v5, arms: [mave-lin, sac]}
    - {claim: "1", task: HalfCheetah-v5, arms: [mave-lin-squashed, sac-squashed]}
# The second primary family: claim 1 per task and per policy on the three tasks the first leaves out,
# fixed before any of their runs (no Walker2d-v5, Ant-v5 or Humanoid-v5 run in the record when this was
# committed). Welch's test on the final return, Holm-corrected at a family-wise 5% on its own, 5 runs an arm.
# What it can detect: with 80% power at Holm's smallest level (0.05/6, two-sided), a difference of 3.0
# times the arms' common standard deviation (Monte Carlo of Welch's test, normal final returns with equal
# sd in both arms; analysis/stats.py detectable_difference, checked by tests/test_stats.py).
primary_2:
  level: 0.05
  fixed: "in 7de4c55, before any of its runs"
  runs_per_arm: 5
  detectable_sd: 3.0
  comparisons:
    - {claim: "1", task: Walker2d-v5, arms: [mave-lin, sac]}
    - {claim: "1", task: Walker2d-v5, arms: [mave-lin-squashed, sac-squashed]}
    - {claim: "1", task: Ant-v5, arms: [mave-lin, sac]}
    - {claim: "1", task: Ant-v5, arms: [mave-lin-squashed, sac-squashed]}
    - {claim: "1", task: Humanoid-v5, arms: [mave-lin, sac]}
    - {claim: "1", task: Humanoid-v5, arms: [mave-lin-squashed, sac-squashed]}
# Secondary tests fixed before their runs. A lead found by looking is confirmed on runs that did not
# suggest it: mave-lin-slow's seeds 0-2 suggested it (mean 899 against sac's 617), so its test takes
# the new seeds alone.
secondary:
  - {claim: "1", task: Hopper-v5, arms: [mave-lin-slow, sac], seeds: [3-9, 5-9]}
  - {claim: "1", task: HalfCheetah-v5, arms: [mave-lin-noise-var, sac-noise-var]}
  - {claim: "1", task: Hopper-v5, arms: [mave-lin-noise-var, sac-noise-var]}
  # three times the budget, T1 = 100k (profile evidence-300k): is the 100k verdict an artefact of k
  # reaching 1 before SAC has learned?
  - {claim: "1", task: HalfCheetah-v5, arms: [mave-lin, sac], profile: evidence-300k}
  # a third of the paper's budget, T1 = 333,333 (profile evidence-1m): does MAVE close the gap late?
  - {claim: "1", task: HalfCheetah-v5, arms: [mave-lin, sac], profile: evidence-1m}
  # the exploration noise read as a variance under the squashed policy: claim 1 under that reading, and
  # whether the reading moves each arm against its std-0.2 arm
  - {claim: "1", task: HalfCheetah-v5, arms: [mave-lin-squashed-noise-var, sac-squashed-noise-var]}
  - {claim: "N", task: HalfCheetah-v5, arms: [sac-squashed-noise-var, sac-squashed]}
  - {claim: "N", task: HalfCheetah-v5, arms: [mave-lin-squashed-noise-var, mave-lin-squashed]}
# Every other row of docs/CLAIMS.md: exploratory, one comparison a line (its claim's test is the claim's
# own, analysis/claims_registry.py). A comparison without `task` is made on every task where each of its
# arms has a run; `says` is how its claim names the second arm (by default, the arm); `control` is an arm
# shown beside the first, not tested; `target`, a number the paper gives. Rows appear in this order
# within a claim and task, after the families' rows.
exploratory:
  - {claim: "1", arms: [mave, sac]}
  - {claim: "1", arms: [mave-lin, td3]}
  - {claim: "1", arms: [mave, td3]}
  - {claim: "1", arms: [mave-lin, brac]}
  - {claim: "1", arms: [mave, brac]}
  - {claim: "1", arms: [mave-lin, mbpo]}
  - {claim: "1", arms: [mave, mbpo]}
  - {claim: "2", arms: [mave-lin, sac]}
  - {claim: "2", arms: [mave-lin, td3]}
  - {claim: "2", arms: [mave-lin, brac]}
  - {claim: "2", arms: [mave-lin, mbpo]}
  - {claim: "4", arms: [td3, mave-lin]}
  - {claim: "4", arms: [td3, mave]}
  - {claim: "4", arms: [td3, sac]}
  - {claim: "4", arms: [td3, brac]}
  - {claim: "4", arms: [td3, mbpo]}
  - {claim: "5", arms: [mave-offline-mid], control: sac-offline-mid}
  - {claim: "6", arms: [mave-lin-r, mave-lin], says: MAVE-R (mave-lin-r)}
  - {claim: "6", arms: [mave-lin-p, mave-lin], says: MAVE-P (mave-lin-p)}
  - {claim: "6", arms: [mave-lin-q, mave-lin], says: MAVE-Q (mave-lin-q)}
  - {claim: "7", arms: [mave-lin, sac]}
  - {claim: "7", arms: [mave-lin-squashed, sac-squashed]}
  - {claim: "8", arms: [mave-lin]}
  - {claim: "H", arms: [mave-lin-squashed, mave-lin], says: the squashed policy}
  - {claim: "H", arms: [mave-lin-slow, mave-lin], says: a slow k (T1 = T)}
  - {claim: "H", arms: [mave-lin-abar-noise, mave-lin], says: noise 0.2 on a_bar}
  - {claim: "N", arms: [sac-noise-var, sac]}
  - {claim: "N", arms: [mave-lin-noise-var, mave-lin]}
  # the paper's numbers at its budget (Figure 2, Appendix H) and the cost (make bench): a row each, run or not
  - {claim: "3", task: Hopper-v5, arms: [mave-lin], target: 3700}
  - {claim: "3", task: Walker2d-v5, arms: [mave-lin], target: 5000}
  - {claim: "3", task: Humanoid-v5, arms: [mave-lin], target: 6200}
  - {claim: "5b", task: Hopper-v5, arms: [mave-offline-mid], target: 3500}
  - {claim: "9", arms: [mave, sac, mbpo]}
