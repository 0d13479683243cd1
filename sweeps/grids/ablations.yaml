# Figure 4 (Appendix I): the three ablations against MAVE.
algos: [mave, mave-r, mave-p, mave-q]
tasks: [Ant-v5, HalfCheetah-v5, Hopper-v5, Walker2d-v5, Humanoid-v5]
seeds: 0-9
