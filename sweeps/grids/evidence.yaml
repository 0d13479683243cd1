# The evidence grid (issue 21): the paper's claims at 100k steps, PROFILE=evidence. Seed-first
# order (runner.plan), so a sweep stopped part-way holds comparable runs of every arm; within a
# seed, the order below (mbpo, the costliest at about 18 steps/s here, last).
algos:
  # tier 1, seeds 0-4: the paper's policy (exact entropy gradient) and standard SAC's squashed one
  - sac
  - mave-lin
  - sac-squashed
  - mave-lin-squashed
  # tier 2, seeds 0-2 (seeds_of below)
  - mave-lin-slow          # T1 = T: k < 1 for most of the run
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
tasks: [Hopper-v5]
seeds: 0-4
seeds_of:
  mave-lin-slow: 0-2
  mave-lin-abar-noise: 0-2
  mave-lin-r: 0-2
  mave-lin-p: 0-2
  mave-lin-q: 0-2
  mave-offline-mid: 0-2
  sac-offline-mid: 0-2
  mave: 0-2
  td3: 0-2
  brac: 0-2
  sac-ref: 0-2
  mbpo: 0-2
# Tier 3, once tiers 1 and 2 are in: make evidence TASKS=HalfCheetah-v5 SEEDS=0-2 ALGOS=sac,mave-lin,sac-squashed,mave-lin-squashed
