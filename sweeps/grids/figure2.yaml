# Figure 2: MAVE against the baselines, and MAVE's off-line phase after T1.
algos: [mave, sac, td3, brac, mbpo, mave-offline]
tasks: [Ant-v5, HalfCheetah-v5, Hopper-v5, Walker2d-v5, Humanoid-v5]
seeds: 0-9
