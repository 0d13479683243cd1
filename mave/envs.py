"""Environment construction: gymnasium tasks with actions rescaled to [-1, 1]."""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import RescaleAction

from .errors import EnvError


def check_env_id(env_id: str) -> None:
    if env_id not in gym.envs.registry:
        near = sorted(e for e in gym.envs.registry if e.split("-")[0].lower() == env_id.split("-")[0].lower())
        hint = f" (did you mean {', '.join(near)}?)" if near else ""
        raise EnvError(f"unknown environment '{env_id}'{hint}; any gymnasium id with a Box action space runs")


def make_env(env_id: str, **kwargs) -> gym.Env:
    """The task with its Box action space mapped onto [-1, 1], so noise and bounds are uniform."""
    check_env_id(env_id)
    env = gym.make(env_id, **kwargs)
    if not isinstance(env.action_space, gym.spaces.Box):
        env.close()
        raise EnvError(f"environment '{env_id}' has a {type(env.action_space).__name__} action space; "
                       "these algorithms need a Box")
    ones = np.ones(env.action_space.shape, dtype=np.float32)
    return RescaleAction(env, -ones, ones)


def dims(env: gym.Env) -> tuple[int, int]:
    return int(np.prod(env.observation_space.shape)), int(np.prod(env.action_space.shape))


def env_of(cfg) -> gym.Env:
    """The run's task as its config builds it: `make_env` with the config's `env_kwargs`
    (mbpo-ref's truncated Ant and Humanoid observations)."""
    return make_env(cfg.env, **cfg.env_kwargs)


def dims_of(cfg) -> tuple[int, int]:
    """(obs_dim, act_dim) of the run's task, as `env_of` builds it."""
    env = env_of(cfg)
    try:
        return dims(env)
    finally:
        env.close()
