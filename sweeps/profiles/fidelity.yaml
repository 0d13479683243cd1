# docs/REPRODUCTION.md's fidelity measurements, about 10 core-hours: Table 1's
# nets at a budget where SAC's return leaves the random policy's behind on Hopper-v5.
# T1 in the paper's proportion (docs/DESIGN.md "Profiles"): T/3, Hopper T/6, so mave-lin's k reaches 1 at 5k.
total_steps: 30000
t1: 10000
warmup_steps: 1000
eval_interval: 1000
eval_episodes: 5
qbias_every: 2
checkpoint_every: 5000
env_overrides:
  Hopper-v5: {t1: 5000}
sweep:
  tasks: [Hopper-v5]
  seeds: "0-2"
