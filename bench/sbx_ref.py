"""SBX (Stable-Baselines3 in JAX) as a measured speed reference, when the `bench` extra is there.

Its SAC runs Table 1's settings, as our `sac` and `sb3-sac` do in `make bench`: 256x256 nets,
batch 256, alpha 0.1 fixed, exploration noise 0.2, one update per step, lr 3e-4, tau 0.005, on one
thread (XLA's CPU client single-threaded). XLA compiles the update at its first call, so the
timed steps are the second `steps` after warm-up: the first block pays the compilation.
"""
from __future__ import annotations

import importlib.util
import os
import time

XLA_ONE_THREAD = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"


def available() -> bool:
    """Whether sbx and jax can be imported (pip install -e '.[bench]')."""
    return all(importlib.util.find_spec(name) is not None for name in ("sbx", "jax"))


def measure_sbx(env_id: str, warmup: int, steps: int) -> dict:
    """SBX SAC's training steps/s over `steps` steps, after warm-up and one block for compiling."""
    os.environ.setdefault("XLA_FLAGS", XLA_ONE_THREAD)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import numpy as np
    from sbx import SAC
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.noise import NormalActionNoise

    from mave.config import Config
    from mave.envs import make_env

    cfg = Config()
    env = make_env(env_id)
    act_dim = env.action_space.shape[0]
    marks: dict[int, float] = {}
    first, last = warmup + steps, warmup + 2 * steps

    class Clock(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps in (first, last):
                marks[self.num_timesteps] = time.perf_counter()
            return True

    model = SAC("MlpPolicy", env, learning_rate=cfg.lr_actor, buffer_size=last, learning_starts=warmup,
                batch_size=cfg.batch_size, tau=cfg.tau_critic, gamma=cfg.gamma, train_freq=1, gradient_steps=1,
                ent_coef=cfg.alpha, action_noise=NormalActionNoise(np.zeros(act_dim), np.full(act_dim, cfg.explore_noise)),
                policy_kwargs={"net_arch": [cfg.hidden, cfg.hidden]}, seed=0, verbose=0)
    model.learn(total_timesteps=last, callback=Clock())
    env.close()
    return {"algo": "sbx-sac", "env": env_id, "steps": steps, "sps": steps / (marks[last] - marks[first])}
