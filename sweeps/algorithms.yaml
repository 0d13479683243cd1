# Algorithm names (docs/DESIGN.md "Names") -> the agent that runs them and the config keys they set.
mave:                # the literal reading of k: 1 - eta^t with Table 1's eta (docs/REPRODUCTION.md 1)
  agent: mave
mave-offline:        # Figure 2's "MAVE-P": environment interaction stops at T1
  agent: mave
  offline_after_t1: true
mave-r:              # Appendix I: buffer reward r in place of r_mu
  agent: mave
  ablation: reward
mave-p:              # Appendix I: buffer s' in place of s'_p
  agent: mave
  ablation: next_state
mave-q:              # Appendix I: buffer action a in place of a_bar in the current Q
  agent: mave
  ablation: action
# The second reading of k (docs/REPRODUCTION.md 1): k = t/T1, reaching 1 where Algorithm 1 sets it.
mave-lin:
  agent: mave
  k_schedule: linear
mave-lin-offline:
  agent: mave
  k_schedule: linear
  offline_after_t1: true
mave-lin-r:
  agent: mave
  k_schedule: linear
  ablation: reward
mave-lin-p:
  agent: mave
  k_schedule: linear
  ablation: next_state
mave-lin-q:
  agent: mave
  k_schedule: linear
  ablation: action
sac:
  agent: sac
# The evidence grid's arms (sweeps/grids/evidence.yaml, docs/CLAIMS.md): one reading or probe each.
sac-squashed:        # SAC with standard SAC's tanh-squashed policy (Table 1 otherwise, alpha fixed)
  agent: sac
  policy: squashed
mave-lin-squashed:   # mave-lin under the same policy: MAVE's effect free of the clipped Normal
  agent: mave
  k_schedule: linear
  policy: squashed
sac-noise-var:       # sac with Table 1's "var 0.2" read as the noise's variance: std sqrt(0.2)
  agent: sac
  explore_noise: 0.4472
mave-lin-noise-var:  # mave-lin under the same reading
  agent: mave
  k_schedule: linear
  explore_noise: 0.4472
sac-squashed-noise-var:       # sac-squashed with the noise read as a variance (std sqrt(0.2))
  agent: sac
  policy: squashed
  explore_noise: 0.4472
mave-lin-squashed-noise-var:  # mave-lin-squashed under the same reading
  agent: mave
  k_schedule: linear
  policy: squashed
  explore_noise: 0.4472
mave-lin-slow:       # mave-lin with T1 = T: k reaches 1 only at the end, as in the paper's first 0.5M steps
  agent: mave
  k_schedule: linear
  t1_fraction: 1.0
mave-lin-abar-noise: # mave-lin, a_bar = clip(a_bar + N(0, 0.2^2)) in the model half (the stall hypothesis)
  agent: mave
  k_schedule: linear
  abar_noise: 0.2
mave-offline-mid:    # mave-offline (literal k) whose off-line phase starts at T/2, from a policy that learned
  agent: mave
  offline_after_t1: true
  t1_fraction: 0.5
sac-offline-mid:     # its control: SAC whose interaction stops at T/2, updates going on over the buffer
  agent: sac
  offline_after_t1: true
  t1_fraction: 0.5
td3:
  agent: td3
brac:
  agent: brac
mbpo:
  agent: mbpo
# Baselines as their authors published them (docs/REPRODUCTION.md 18); every setting and its source is in
# docs/REPRODUCTION.md "Reference baselines". Keys not named here keep Table 1's value.
sac-ref: &sac-ref     # Haarnoja et al. 2018b as softlearning and SB3 run it, with rl-zoo's MuJoCo settings
  agent: sac
  policy: squashed
  actor_trunk: shared   # SB3's latent_pi trunk with mu and log_std heads
  warmup_scale: 2       # rl-zoo hyperparams/sac.yml: learning_starts 10000, 2x the profile's 5k warm-up
  alpha_tuning: auto
  alpha_init: 1.0
  target_entropy: auto  # -|A|
  explore_noise: 0.0    # SAC explores by its own samples only
td3-ref: &td3-ref     # sfujim/TD3 main.py and TD3.py
  agent: td3
  warmup_scale: 5       # main.py start_timesteps=25e3 uniform random steps: 5x the profile's warm-up
  tau_actor: 0.005
  explore_noise: 0.1
mbpo-ref:            # jannerm/mbpo: examples/config/<task>/0.py, mbpo/models/constructor.py, bnn.py
  agent: mbpo
  policy: squashed      # softlearning's tanh-Gaussian policy
  actor_trunk: shared   # softlearning gaussian_policy.py: one net with 2|A| outputs
  alpha_tuning: auto
  alpha_init: 1.0
  explore_noise: 0.0
  updates_per_step: 20  # n_train_repeat; HalfCheetah 40
  lr_dynamics: 0.001
  mbpo_hidden: 200      # Humanoid 400
  mbpo_layers: 4
  mbpo_activation: swish
  mbpo_init: mbpo       # truncated normal, std 1/(2 sqrt(fan_in)), zero biases (mbpo/models/fc.py)
  mbpo_weight_decay: "0.000025,0.00005,0.000075,0.000075,0.0001"
  mbpo_bootstrap: true
  mbpo_best_snapshot: true
  mbpo_patience: 6      # bnn.py breaks once more than 5 epochs passed without improvement
  mbpo_max_updates: 0   # max_grad_updates=None
  mbpo_model_buffer: current
  mbpo_max_model_buffer: 0
  env_overrides:
    Hopper-v5: {target_entropy: "-1"}
    HalfCheetah-v5: {target_entropy: "-3", updates_per_step: 40}
    Walker2d-v5: {target_entropy: "-3"}
    # the authors' truncated tasks (mbpo/env/ant.py, humanoid.py): qpos[2:] and qvel only, for the
    # policy, the critic and the model alike; gymnasium v5 builds that observation itself
    Ant-v5: {target_entropy: "-4", env_kwargs: {include_cfrc_ext_in_observation: false}}
    Humanoid-v5: {target_entropy: "-2", mbpo_hidden: 400, mbpo_train_every: 1000,
                  mbpo_retain_epochs: 5, mbpo_rollouts_per_step: 100, mbpo_schedule: "20,300,1,25",
                  env_kwargs: {include_cinert_in_observation: false, include_cvel_in_observation: false,
                               include_qfrc_actuator_in_observation: false, include_cfrc_ext_in_observation: false}}
# Stable-Baselines3's own implementations: the -ref preset they check, with another agent (YAML
# merge keys), so a pair cannot drift apart (tests/test_sweeps.py holds them to it on every task)
sb3-sac:
  <<: *sac-ref
  agent: sb3-sac
sb3-td3:
  <<: *td3-ref
  agent: sb3-td3
