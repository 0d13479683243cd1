"""SBX (Stable-Baselines3 in JAX) as a measured speed reference, run alone.

This file imports nothing of the project, so it runs as a script in any interpreter that has
sbx-rl, jax and gymnasium: `make bench` runs it in SBX's own environment (.venv-sbx, which the
Makefile builds with only SBX and its dependencies) and, as a control, in the project's. It prints
one JSON line: steps/s and the versions of what it ran.

Its SAC runs Table 1's settings, as our `sac` and `sb3-sac` do in `make bench` (the caller passes
them): 256x256 nets, batch 256, alpha fixed, exploration noise, one update per step, on one thread
(XLA's CPU client single-threaded, as our runs have one torch thread). XLA compiles the update at
its first call, so the timed steps are the second `steps` after warm-up.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path

XLA_ONE_THREAD = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
PACKAGES = ("sbx-rl", "jax", "jaxlib", "stable_baselines3", "torch", "gymnasium", "mujoco", "numpy")
SCRIPT = Path(__file__).resolve()


def available(python: str | None = None) -> bool:
    """Whether sbx and jax import in `python` (default: this interpreter)."""
    if python is None:
        return all(importlib.util.find_spec(name) is not None for name in ("sbx", "jax"))
    if not Path(python).exists():
        return False
    probe = "import importlib.util as u, sys; sys.exit(not all(u.find_spec(n) for n in ('sbx', 'jax')))"
    return subprocess.run([python, "-c", probe], capture_output=True).returncode == 0


def versions(packages: tuple[str, ...] = PACKAGES) -> dict[str, str]:
    """The installed version of each of `packages` (default: those SBX's run depends on)."""
    found = {}
    for name in packages:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return found


def measure_sbx(env_id: str, warmup: int, steps: int, settings: dict) -> dict:
    """SBX SAC's training steps/s over `steps` steps, after warm-up and one block for compiling."""
    os.environ.setdefault("XLA_FLAGS", XLA_ONE_THREAD)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import gymnasium as gym
    import numpy as np
    from sbx import SAC
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.noise import NormalActionNoise

    env = gym.make(env_id)  # as a user runs it: SB3 and SBX scale actions to the bounds themselves
    act_dim = env.action_space.shape[0]
    marks: dict[int, tuple[float, float]] = {}  # step -> (wall clock, this process's CPU time)
    first, last = warmup + steps, warmup + 2 * steps

    class Clock(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps in (first, last):
                marks[self.num_timesteps] = (time.perf_counter(), time.process_time())
            return True

    s = settings
    noise = NormalActionNoise(np.zeros(act_dim), np.full(act_dim, s["explore_noise"])) if s["explore_noise"] > 0 else None
    model = SAC("MlpPolicy", env, learning_rate=s["lr"], buffer_size=last, learning_starts=warmup,
                batch_size=s["batch_size"], tau=s["tau"], gamma=s["gamma"], train_freq=1, gradient_steps=1,
                ent_coef=s["alpha"], action_noise=noise, policy_kwargs={"net_arch": [s["hidden"]] * 2},
                seed=0, verbose=0)
    model.learn(total_timesteps=last, callback=Clock())
    env.close()
    wall, cpu = (marks[last][i] - marks[first][i] for i in (0, 1))
    # cores busy over the timed steps: 1.0 is one thread; more means XLA ran threads beside it
    return {"algo": "sbx-sac", "env": env_id, "steps": steps, "sps": steps / wall, "cores": cpu / wall,
            "python": sys.executable, "versions": versions()}


def is_sbx(name: str) -> bool:
    """Whether a bench row's name is SBX's SAC (at Table 1's settings or at sac-ref's)."""
    return name.startswith("sbx-sac")


def pin(core: int | None) -> None:
    """Keep this process, and every thread it starts, on one core (Linux; elsewhere a no-op).

    XLA's flags leave SBX more than one thread: unpinned it kept 1.6 cores busy over the timed
    steps on Hopper-v5 here (2026-12-16), where every run of ours has one."""
    if core is not None and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {core})


def run_alone(python: str, env_id: str, warmup: int, steps: int, settings: dict, core: int | None = None) -> dict:
    """measure_sbx in a fresh `python` process of its own, with nothing of the project on its
    path, on `core` alone when one is given."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "XLA_FLAGS": XLA_ONE_THREAD}
    env.pop("PYTHONPATH", None)
    cmd = [python, "-I", str(SCRIPT), env_id, str(warmup), str(steps), json.dumps(settings)]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, preexec_fn=lambda: pin(core))
    if done.returncode != 0:
        tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"SBX run in {python} failed: {tail}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    p = argparse.ArgumentParser(description="SBX SAC's steps/s as one JSON line")
    p.add_argument("env")
    p.add_argument("warmup", type=int)
    p.add_argument("steps", type=int)
    p.add_argument("settings", help="JSON: lr, batch_size, tau, gamma, alpha, explore_noise, hidden")
    args = p.parse_args()
    print(json.dumps(measure_sbx(args.env, args.warmup, args.steps, json.loads(args.settings))))


if __name__ == "__main__":
    main()
