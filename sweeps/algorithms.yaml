# Algorithm names (DESIGN 3) -> the agent that runs them and the config keys they set.
mave:                # the literal reading of k: 1 - eta^t with Table 1's eta (DESIGN 6.1)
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
# The second reading of k (DESIGN 6.1): k = t/T1, reaching 1 where Algorithm 1 sets it.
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
td3:
  agent: td3
brac:
  agent: brac
mbpo:
  agent: mbpo
# Baselines as their authors published them (DESIGN 6.18); every setting and its source is in
# docs/REPRODUCTION.md "Reference baselines". Keys not named here keep Table 1's value.
sac-ref:             # Haarnoja et al. 2018b as softlearning and SB3 run it
  agent: sac
  policy: squashed
  alpha_tuning: auto
  alpha_init: 1.0
  target_entropy: auto  # -|A|
  explore_noise: 0.0    # SAC explores by its own samples only
td3-ref:             # sfujim/TD3 main.py and TD3.py
  agent: td3
  tau_actor: 0.005
  explore_noise: 0.1
# Stable-Baselines3's own implementations, with the settings of the -ref preset they check
sb3-sac:
  agent: sb3-sac
  policy: squashed
  alpha_tuning: auto
  alpha_init: 1.0
  target_entropy: auto
  explore_noise: 0.0
sb3-td3:
  agent: sb3-td3
  tau_actor: 0.005
  explore_noise: 0.1
