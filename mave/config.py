"""One typed configuration; its defaults are the paper's Table 1 and the readings of docs/REPRODUCTION.md."""
from __future__ import annotations

import dataclasses
import os
import shutil
from dataclasses import dataclass, field, fields
from typing import Any

from .ablations import ABLATIONS
from .errors import ConfigError

CHOICES = {
    "k_schedule": ("paper", "linear", "exponential"),
    "policy": ("gaussian", "squashed"),
    "actor_trunk": ("separate", "shared"),
    "ablation": ABLATIONS,  # read when a config is checked, so an ablation added at run time counts
    "device": ("cpu", "cuda"),
    "compile": ("off", "default", "reduce-overhead", "max-autotune"),
    "matmul": ("auto", "mkl", "onednn"),
    "brac_variant": ("policy", "value"),
    "std_bound": ("clip_logprob", "sigmoid", "clamp"),
    "softplus_forms": ("std", "variance"),
    "model_terminal": ("rule", "buffer"),
    "critic_loss_form": ("paper", "blend"),
    "next_action_at": ("real", "predicted"),
    "alpha_tuning": ("fixed", "auto"),
    "mbpo_activation": ("relu", "swish"),
    "mbpo_init": ("torch", "mbpo"),
    "mbpo_model_buffer": ("longest", "current"),
}


@dataclass(frozen=True)
class Config:
    # what runs
    algo: str = "mave"
    agent: str = "mave"
    env: str = "Hopper-v5"
    env_kwargs: dict = field(default_factory=dict)  # gym.make's keyword arguments (mbpo-ref's truncated Ant, Humanoid)
    seed: int = 0
    profile: str = "paper"
    device: str = "cpu"
    compile: str = "off"  # torch.compile mode for the whole update (eager is the reference); reduce-overhead: CUDA graphs
    matmul: str = "auto"  # the products' backend on a CPU (mave/products.py): auto times mkl and onednn at the start
    # Table 1
    lr_actor: float = 3e-4
    lr_critic: float = 3e-4
    lr_dynamics: float = 3e-4
    tau_actor: float = 1.0
    tau_critic: float = 0.005
    gamma: float = 0.99
    explore_noise: float = 0.2  # Table 1 "var", read as the noise std (docs/REPRODUCTION.md 7)
    alpha: float = 0.1
    # the `-ref` presets' SAC (docs/REPRODUCTION.md 18): alpha learned toward a target entropy, Haarnoja et al. 2018b
    alpha_tuning: str = "fixed"
    alpha_init: float = 1.0  # the first alpha when tuned (softlearning's and SB3's)
    target_entropy: str = "auto"  # "auto": -|A|; else a number (MBPO's per-task ones)
    beta: float = 0.1  # appears in no equation; kept so config.json records it
    alpha_d: float = 0.1
    eta: float = 0.9999999995
    batch_size: int = 256
    hidden: int = 256
    buffer_size: int = 1_000_000
    eval_interval: int = 500
    eval_episodes: int = 10
    # run length (Section 6.1, Appendix H)
    total_steps: int = 3_000_000
    t1: int = 1_000_000
    t1_fraction: float = 0.0  # when > 0 it decides T1 as this share of total_steps (a preset's "T1 = T/2")
    offline_after_t1: bool = False
    warmup_steps: int = 5_000
    # a preset's multiple of the profile's warm-up (td3-ref: 5, the authors' 25k against the paper's
    # 5k, and the same proportion in shorter profiles); resolve() applies it to warmup_steps
    warmup_scale: float = 1.0
    updates_per_step: int = 1
    # readings of the paper (docs/REPRODUCTION.md)
    k_schedule: str = "paper"
    k_half_life: float = 250_000.0
    policy: str = "gaussian"
    # Appendix F's two nets (mean, std), or one trunk with a mean and a log-std head as SB3 builds it
    actor_trunk: str = "separate"
    clip_policy_actions: bool = True
    # how the std stays trainable once samples are clipped (docs/REPRODUCTION.md 8):
    # clip_logprob: softplus std, log-prob of the clipped action (tail mass at the bounds);
    # sigmoid: std = min_std + (max_std - min_std) sigmoid(x); clamp: the old hard cap, frozen above it
    std_bound: str = "clip_logprob"
    min_std: float = 1e-4
    softplus_forms: str = "std"  # Appendix F's softplus read as the std (ours) or as the variance (its word)
    max_std: float = 1.0  # the half-width of the [-1, 1] action range; sigmoid and clamp only
    transition_sample: bool = False
    ablation: str = "none"
    # std of Gaussian noise added to a_bar before the model half uses it, a_bar = clip(a_bar + N(0, s^2)):
    # the harness's probe of the stall at k = 1 (docs/REPRODUCTION.md); 0 is the paper's a_bar
    abar_noise: float = 0.0
    model_terminal: str = "rule"  # mask of the model half: the task's rule on s'_p, or the buffer's flag
    critic_loss_form: str = "paper"  # Eq. (12) as written, or blend: k L_model + (1-k) L_real
    next_action_at: str = "real"  # a' of the model half drawn at s' (Section 4.1), or at s'_p
    # baselines (docs/REPRODUCTION.md 14-6.16)
    policy_delay: int = 2
    target_noise: float = 0.2
    target_noise_clip: float = 0.5
    brac_variant: str = "policy"
    brac_old_tau: float = 0.005
    mbpo_ensemble: int = 7
    mbpo_elites: int = 5
    # the ensemble's nets; mbpo-ref takes MBPO's (sweeps/algorithms.yaml, docs/REPRODUCTION.md 12)
    mbpo_hidden: int = 0  # 0: Table 1's `hidden`
    mbpo_layers: int = 2
    mbpo_activation: str = "relu"
    mbpo_init: str = "torch"  # torch: nn.Linear's default; mbpo: the authors' truncated normal, zero biases (fc.py)
    mbpo_weight_decay: str = ""  # one L2 weight per layer, comma-separated; empty: none
    mbpo_model_obs_dims: int = 0  # the observation's first dims the model predicts; 0: all
    mbpo_bootstrap: bool = False  # each member trains on its own resample of the data
    mbpo_best_snapshot: bool = False  # each member ends at its best holdout epoch's weights
    mbpo_train_every: int = 250
    mbpo_rollouts_per_step: int = 400
    mbpo_epoch_length: int = 1000
    mbpo_retain_epochs: int = 1
    # longest: sized once for the schedule's longest rollout; current: MBPO's, by the current length
    mbpo_model_buffer: str = "longest"
    mbpo_max_model_buffer: int = 2_000_000  # 0: no cap; MBPO's own sizing needs ~22 GB on Humanoid
    mbpo_schedule: str = ""  # "min_epoch,max_epoch,min_len,max_len"; empty: MBPO's per-task one
    mbpo_real_ratio: float = 0.05
    mbpo_holdout_frac: float = 0.2
    mbpo_holdout_max: int = 5000
    mbpo_patience: int = 5
    mbpo_max_updates: int = 5000  # gradient steps per model fit; 0: no cap
    # measurements (docs/USAGE.md "What a run writes")
    qbias_every: int = 1
    qbias_episodes: int = 2
    qbias_tail_tol: float = 0.01
    checkpoint_every: int = 50_000
    # at each checkpoint and at the end, mave.std_forces into std_forces.csv, for a run whose policy is
    # the paper's clipped Normal (no other has that std; like the model columns, nothing is written)
    record_std_forces: bool = False
    # per-task overrides, applied by resolve(): {env_id: {key: value}}
    env_overrides: dict = field(default_factory=dict)

    def replace(self, **changes: Any) -> "Config":
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


FIELD_TYPES = {f.name: f.type for f in fields(Config)}
KIND_WORDS = {"int": "a whole number", "float": "a number", "bool": "true or false",
              "str": "a string", "dict": "a mapping"}


def coerce(key: str, value: Any) -> Any:
    """Turn a string or YAML value into the field's type, or raise ConfigError."""
    if key not in FIELD_TYPES:
        raise ConfigError(f"unknown config key '{key}'; known keys: {', '.join(sorted(FIELD_TYPES))}")
    kind = FIELD_TYPES[key]
    try:
        if kind == "bool":
            if isinstance(value, bool):
                out = value
            elif str(value).lower() in ("1", "true", "yes", "on"):
                out = True
            elif str(value).lower() in ("0", "false", "no", "off"):
                out = False
            else:
                raise ValueError
        elif kind == "int":
            as_float = float(value)
            if as_float != int(as_float):
                raise ValueError
            out = int(as_float)
        elif kind == "float":
            out = float(value)
        elif kind == "dict":
            if not isinstance(value, dict):
                raise ValueError
            out = value
        else:
            out = str(value)
    except (TypeError, ValueError):
        raise ConfigError(f"config key '{key}' takes {KIND_WORDS[kind]}, got {value!r}") from None
    if key in CHOICES and out not in CHOICES[key]:
        raise ConfigError(f"config key '{key}' takes one of {', '.join(CHOICES[key])}, got {out!r}")
    return out


def parse_set(items: list[str]) -> dict:
    """Parse --set key=value strings into typed overrides."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ConfigError(f"--set takes key=value, got {item!r}")
        out[key.strip()] = coerce(key.strip(), value.strip())
    return out


def merge_env_overrides(earlier: dict, later: dict) -> dict:
    """{env: keys} of both layers; where both name a task and a key, the later layer's value."""
    out = {env: dict(keys or {}) for env, keys in earlier.items()}
    for env, keys in later.items():
        out[env] = {**out.get(env, {}), **(keys or {})}
    return out


def resolve(*layers: dict, last: dict | None = None) -> Config:
    """Apply override layers in order onto Table 1, then the chosen env's per-task overrides,
    then `last` (the user's --set), so an explicit setting is never undone by a profile's task entry."""
    merged: dict = {}
    for layer in layers:
        for key, value in layer.items():
            value = coerce(key, value)
            if key == "env_overrides":  # per task, a later layer adds to an earlier one's entries
                value = merge_env_overrides(merged.get(key, {}), value)
            merged[key] = value
    cfg = Config(**merged)
    task = cfg.env_overrides.get(cfg.env, {})
    cfg = cfg.replace(**{k: coerce(k, v) for k, v in task.items()})
    cfg = cfg.replace(**{k: coerce(k, v) for k, v in (last or {}).items()})
    if cfg.t1_fraction > 0:
        cfg = cfg.replace(t1=max(1, int(round(cfg.t1_fraction * cfg.total_steps))))
    if cfg.warmup_scale != 1.0:  # never more than half the run, so a short profile still learns
        cfg = cfg.replace(warmup_steps=min(int(round(cfg.warmup_steps * cfg.warmup_scale)), cfg.total_steps // 2))
    check(cfg)
    return cfg


def check(cfg: Config) -> None:
    """Reject values that would make a run meaningless, before anything is written."""
    positive = ("batch_size", "hidden", "buffer_size", "eval_interval", "eval_episodes",
                "total_steps", "updates_per_step", "checkpoint_every", "qbias_every")
    for key in positive:
        if getattr(cfg, key) <= 0:
            raise ConfigError(f"config key '{key}' must be positive, got {getattr(cfg, key)}")
    if not 0.0 < cfg.gamma < 1.0:
        raise ConfigError(f"gamma must lie in (0, 1), got {cfg.gamma}")
    if not 0.0 < cfg.eta < 1.0:
        raise ConfigError(f"eta must lie in (0, 1), got {cfg.eta}")
    if cfg.target_entropy != "auto":
        try:
            float(cfg.target_entropy)
        except ValueError:
            raise ConfigError(f"target_entropy takes 'auto' or a number, got {cfg.target_entropy!r}") from None
    if cfg.mbpo_weight_decay:
        try:
            decays = [float(x) for x in cfg.mbpo_weight_decay.split(",")]
        except ValueError:
            raise ConfigError(f"mbpo_weight_decay takes comma-separated numbers, got {cfg.mbpo_weight_decay!r}") from None
        if len(decays) != cfg.mbpo_layers + 1:
            raise ConfigError(f"mbpo_weight_decay needs one value per layer ({cfg.mbpo_layers + 1} for "
                              f"mbpo_layers={cfg.mbpo_layers}), got {len(decays)}")
    if cfg.abar_noise < 0 or cfg.t1_fraction < 0:
        raise ConfigError("abar_noise and t1_fraction must be >= 0")
    if cfg.alpha_init <= 0:
        raise ConfigError(f"alpha_init must be positive, got {cfg.alpha_init}")
    if cfg.warmup_steps < 0 or cfg.t1 <= 0:
        raise ConfigError("warmup_steps must be >= 0 and t1 > 0")


def cxx_compiler() -> str | None:
    """The C++ compiler torch.compile's CPU backend would use, if there is one."""
    names = [os.environ["CXX"]] if os.environ.get("CXX") else ["g++", "clang++", "c++"]
    return next((path for path in map(shutil.which, names) if path), None)


def target_entropy(cfg: Config, act_dim: int) -> float:
    """The entropy the tuned alpha steers toward: -|A| for "auto" (Haarnoja et al. 2018b)."""
    return -float(act_dim) if cfg.target_entropy == "auto" else float(cfg.target_entropy)
