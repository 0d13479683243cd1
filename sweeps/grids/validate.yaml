# make validate: each pair implements one algorithm twice, or (last two) asks what a
# reading changes; analysis/validation.py gives each a verdict. ours first, then its reference.
algos: [sac-ref, sb3-sac, td3-ref, sb3-td3, sac, mave-lin]
tasks: [Hopper-v5, HalfCheetah-v5]
seeds: 0-2
pairs:
  - [sac-ref, sb3-sac]   # our SAC against SB3's, both auto-tuned alpha, squashed policy, no added noise
  - [td3-ref, sb3-td3]   # our TD3 against SB3's, both with a target actor (tau 0.005), noise 0.1
  - [sac, sac-ref]       # Figure 2's SAC (Appendix F policy, Table 1) against SAC as published
  - [mave-lin, sac]      # MAVE (k = t/T1) against the SAC it is built on
# Final return a run must exceed to count as learning, fixed before the runs (2026-12-15), from
# returns measured on this machine: a uniform-random policy gets about 18 on Hopper-v5 and
# -282 on HalfCheetah-v5 (analysis/reference_scores.csv); agents at 10k steps, which have not
# learned to move, get about 200 on Hopper (standing, ~90-step episodes) and -170 to -15 on
# HalfCheetah. A pair whose runs are all
# below the threshold is "did not learn", never "indistinguishable".
learning_threshold:
  Hopper-v5: 300
  HalfCheetah-v5: 500
