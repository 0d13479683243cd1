# Figure 2: MAVE under both readings of k (docs/REPRODUCTION.md 1), their off-line phases after T1, and
# the baselines with Table 1's shared settings.
algos: [mave, mave-offline, mave-lin, mave-lin-offline, sac, td3, brac, mbpo]
tasks: [Ant-v5, HalfCheetah-v5, Hopper-v5, Walker2d-v5, Humanoid-v5]
seeds: 0-9
