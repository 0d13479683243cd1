# A 2-core laptop in under 30 minutes: Figure 2's eight algorithms on Hopper, 2 seeds, 15k steps
# with 128-unit nets and a CPU-sized MBPO model budget.
total_steps: 15000
t1: 5000  # T/3, Hopper T/6 (docs/DESIGN.md "Profiles")
warmup_steps: 1000
hidden: 128
eval_interval: 1000
eval_episodes: 5
qbias_every: 2
checkpoint_every: 5000
mbpo_max_updates: 500
mbpo_rollouts_per_step: 100
env_overrides:
  Hopper-v5: {t1: 2500}
sweep:
  tasks: [Hopper-v5]
  seeds: "0-1"
