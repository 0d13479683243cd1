# make validate: our SAC and TD3 against Stable-Baselines3's, same hyperparameters.
algos: [sac, sb3-sac, td3, sb3-td3]
tasks: [Hopper-v5, HalfCheetah-v5]
seeds: 0-2
