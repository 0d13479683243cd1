"""What one evaluation costs against the bare environment stepping it contains.

An evaluation at the paper's settings is 10 deterministic rollouts of up to 1000 steps. Here the
episodes run their full 1000 steps (early termination off where the task has it), the worst case
and the one a trained agent reaches. The same episodes are then replayed action for action from
the same seeds, in the same lockstep order, timing env.step alone: the bare cost. Their ratio is
what policy inference and bookkeeping add.
"""
from __future__ import annotations

import time

import gymnasium as gym
import numpy as np


def full_length_kwargs(env_id: str) -> dict:
    """gym.make kwargs that switch early termination off, where the task has it."""
    try:
        gym.make(env_id, terminate_when_unhealthy=False).close()
        return {"terminate_when_unhealthy": False}
    except TypeError:
        return {}


def replay_seconds(runner, episodes, seeds) -> float:
    """Seconds of env.step alone over the recorded actions, from the same seeds.

    The episodes advance in lockstep, one step of each live episode in turn, as the rollouts
    advanced them: stepping one env to its end before the next keeps its simulation state in
    cache and would be cheaper than any batched evaluation can be.
    """
    for env, seed in zip(runner.envs, seeds):
        env.reset(seed=int(seed))
    envs = runner.envs[: len(episodes)]
    start = time.perf_counter()
    for t in range(max(len(ep) for ep in episodes)):
        for env, ep in zip(envs, episodes):
            if t < len(ep):
                env.step(ep.actions[t])
    return time.perf_counter() - start


def measure_eval(env_id: str, algo: str = "mave", repeats: int = 3) -> dict:
    """Medians over `repeats` of: the 10 rollouts, their bare replay, the whole evaluate()."""
    import torch

    from baselines.registry import AGENTS
    from mave.envs import dims_of
    from mave.evaluate import EpisodeRunner, episode_seeds, evaluate
    from sweeps.spec import build_config

    torch.set_num_threads(1)
    cfg = build_config(algo, env_id, seed=0, profile="paper")
    agent = AGENTS[cfg.agent](cfg, *dims_of(cfg))
    runner = EpisodeRunner(env_id, max(cfg.eval_episodes, cfg.qbias_episodes),
                           **{**cfg.env_kwargs, **full_length_kwargs(env_id)})
    rollout, bare, whole, steps = [], [], [], 0
    for i in range(repeats):
        seeds = episode_seeds(cfg.seed, i, 1, cfg.eval_episodes)
        start = time.perf_counter()
        act = agent.evaluation_policy()  # as evaluate() does it
        episodes = runner.rollout(lambda o: (act(o), None), seeds)
        rollout.append(time.perf_counter() - start)
        steps = sum(len(ep) for ep in episodes)
        bare.append(replay_seconds(runner, episodes, seeds))
        start = time.perf_counter()
        evaluate(agent, runner, cfg, i)
        whole.append(time.perf_counter() - start)
    runner.close()
    rollout_s, bare_s, whole_s = (float(np.median(x)) for x in (rollout, bare, whole))
    # each rollout against its own replay, measured moments apart: the median of those ratios
    ratio = float(np.median(np.array(rollout) / np.array(bare)))
    return {"env": env_id, "algo": algo, "steps": steps, "rollout_s": rollout_s, "bare_s": bare_s,
            "evaluate_s": whole_s, "bare_steps_per_s": steps / bare_s, "ratio": ratio}
