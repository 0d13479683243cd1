# `make fidelity`: the measurements of docs/REPRODUCTION.md "Fidelity measurements".
# Each reading is a sweep of the `fidelity` grid at the `fidelity` profile with its own --set
# keys, trained into RESULTS/fidelity/<reading>/ (a folder per reading: the same algorithm name
# under other settings cannot share a run folder). Listed in the order they train.
profile: fidelity
grid: fidelity
seeds: 0-2
readings:
  default:                 # the defaults: the paper's policy with std_bound=clip_logprob, Eq. (12) as written
    algos: [sac, mave-lin]
    tasks: [Hopper-v5]
  squashed:                # standard SAC's tanh-squashed policy, in SAC and in MAVE
    algos: [sac, mave-lin]
    tasks: [Hopper-v5]
    set: [policy=squashed]
  model-terminal-buffer:   # the model half masked by the buffer's flag, not the rule on s'_p (docs/REPRODUCTION.md 6)
    algos: [mave-lin]
    tasks: [Hopper-v5]
    set: [model_terminal=buffer]
  transition-sample:       # s'_p sampled from the transition net's Gaussian, not its mean (docs/REPRODUCTION.md 4)
    algos: [mave-lin]
    tasks: [Hopper-v5]
    set: [transition_sample=true]
  blend:                   # Eq. (12) as the blend of two squared losses
    algos: [mave-lin]
    tasks: [Hopper-v5]
    set: [critic_loss_form=blend]
  a-at-pred:               # the model half's a' drawn at s'_p
    algos: [mave-lin]
    tasks: [Hopper-v5]
    set: [next_action_at=predicted]
  blend-a-at-pred:
    algos: [mave-lin]
    tasks: [Hopper-v5]
    set: [critic_loss_form=blend, next_action_at=predicted]
  sigmoid:                 # the other trainable-std reading: a sigmoid bound into [min_std, max_std]
    algos: [sac]
    tasks: [Hopper-v5]
    set: [std_bound=sigmoid]
  default-halfcheetah:     # the default policy's std over training on a task without terminations
    algos: [sac]
    tasks: [HalfCheetah-v5]
    seeds: "0"
