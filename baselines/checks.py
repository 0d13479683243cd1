"""What each agent supports, checked when a run's config is built (sweeps/spec.py), before torch
loads: each agent's own rules live here, by the `agent` config key, so the core names no agent."""
from __future__ import annotations

from mave.config import Config, cxx_compiler
from mave.errors import ConfigError

# agents whose update torch.compile takes whole (mave/agent.py); SB3's run their own loop, eager
COMPILED_UPDATE = ("mave", "sac", "td3", "brac", "mbpo")


def compiler_present(cfg: Config) -> None:
    """Inductor builds the compiled update on CPU with a C++ compiler: say so before a run starts."""
    if cfg.compile != "off" and cfg.device == "cpu" and not cxx_compiler():
        raise ConfigError(f"compile={cfg.compile} on CPU needs a C++ compiler (g++ or clang++, or $CXX) and "
                          "none was found; install one or --set compile=off")


def one_tau(cfg: Config) -> None:
    """SB3's TD3 has one tau for the actor's and the critics' targets."""
    if cfg.tau_actor != cfg.tau_critic:
        raise ConfigError(f"sb3-td3 has one tau for actor and critic targets; got tau_actor={cfg.tau_actor}, "
                          f"tau_critic={cfg.tau_critic}")


def one_lr(cfg: Config) -> None:
    """SB3's SAC and TD3 take one learning rate for the actor and the critics."""
    if cfg.lr_actor != cfg.lr_critic:
        raise ConfigError(f"{cfg.agent} has one learning rate for actor and critics; got lr_actor={cfg.lr_actor}, "
                          f"lr_critic={cfg.lr_critic}")


def sb3_actor(cfg: Config) -> None:
    """SB3's SAC builds its actor one way: a squashed Gaussian on one shared trunk."""
    if cfg.policy != "squashed" or cfg.actor_trunk != "shared":
        raise ConfigError(f"sb3-sac's actor is a squashed Gaussian on a shared trunk; got policy={cfg.policy}, "
                          f"actor_trunk={cfg.actor_trunk}")


RULES = {**{agent: (compiler_present,) for agent in COMPILED_UPDATE}, "sb3-td3": (one_tau, one_lr),
         "sb3-sac": (sb3_actor, one_lr)}


def check(cfg: Config) -> None:
    """Every rule of cfg's agent; ConfigError names the first one broken."""
    for rule in RULES.get(cfg.agent, ()):
        rule(cfg)
