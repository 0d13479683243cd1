# MAVE against the baselines as their authors published them (docs/REPRODUCTION.md 18): make figure2-ref.
# MAVE keeps the paper's settings under both readings of k; the baselines take their authors'.
# brac has no -ref: its authors (Wu et al. 2019) published an off-line method, and this on-line
# variant is the paper's own (docs/REPRODUCTION.md 14), run with BRAC-v's penalties as published.
algos: [mave-lin, mave, sac-ref, td3-ref, brac, mbpo-ref]
tasks: [Ant-v5, HalfCheetah-v5, Hopper-v5, Walker2d-v5, Humanoid-v5]
seeds: 0-9
