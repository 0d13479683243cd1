"""Evaluation (docs/REPRODUCTION.md 11) and the measurements of docs/USAGE.md "What a run writes": returns, q_bias, model errors.

Episodes run side by side with one batched policy call per step. Only unfinished episodes are
stepped: a gymnasium vector env steps (and auto-resets) finished ones too, which on tasks whose
episodes end early (Hopper, Walker2d) would multiply the environment steps an evaluation costs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .envs import make_env


@dataclass
class Episode:
    obs: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_obs: np.ndarray
    logps: np.ndarray | None
    terminated: bool

    def __len__(self) -> int:
        return len(self.rewards)


class EpisodeRunner:
    """A fixed set of environments that plays one episode in each, the policy batched."""

    def __init__(self, env_id: str, n: int, **env_kwargs):
        self.envs = [make_env(env_id, **env_kwargs) for _ in range(n)]

    def rollout(self, policy: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray | None]],
                seeds: list[int]) -> list[Episode]:
        envs = self.envs[: len(seeds)]
        obs = np.stack([env.reset(seed=int(sd))[0] for env, sd in zip(envs, seeds)]).astype(np.float32)
        first = obs.copy()
        acts, rews, nexts, logp_rows = ([[] for _ in envs] for _ in range(4))
        live = list(range(len(envs)))
        terminated = [False] * len(envs)
        while live:
            actions, logps = policy(obs[live])
            actions = np.clip(actions, -1.0, 1.0)
            still = []
            for j, i in enumerate(live):
                nxt, r, term, trunc, _ = envs[i].step(actions[j])
                nxt = np.array(nxt, dtype=np.float32)  # a copy: an env may reuse its buffer
                obs[i] = nxt
                nexts[i].append(nxt)
                acts[i].append(actions[j])
                rews[i].append(r)
                if logps is not None:
                    logp_rows[i].append(logps[j])
                if term or trunc:
                    terminated[i] = bool(term)
                else:
                    still.append(i)
            live = still
        episodes = []
        for i in range(len(envs)):
            next_obs = np.array(nexts[i])
            # s_t is s'_{t-1}: only the first state needs its own record
            episodes.append(Episode(np.concatenate([first[i: i + 1], next_obs[:-1]]),
                                    np.array(acts[i], dtype=np.float32), np.array(rews[i], dtype=np.float64),
                                    next_obs, np.array(logp_rows[i]) if logp_rows[i] else None, terminated[i]))
        return episodes

    def close(self) -> None:
        for env in self.envs:
            env.close()


def episode_seeds(run_seed: int, eval_index: int, stream: int, n: int) -> list[int]:
    """Evaluation seeds: their own stream, fixed by (run seed, evaluation index), so resumes match."""
    return [int(x) for x in np.random.SeedSequence([run_seed, eval_index, stream]).generate_state(n)]


def soft_returns(rewards: np.ndarray, logps: np.ndarray | None, gamma: float, alpha: float) -> np.ndarray:
    """G_t = r_t + gamma (G_{t+1} - alpha log pi(a_{t+1}|s_{t+1})): what a soft Q(s_t, a_t) estimates."""
    bonus = np.zeros(len(rewards)) if logps is None else alpha * np.asarray(logps, dtype=np.float64)
    g = np.empty(len(rewards))
    running = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        running = rewards[t] + (gamma * (running - bonus[t + 1]) if t + 1 < len(rewards) else 0.0)
        g[t] = running
    return g


def q_bias(agent, episodes: list[Episode], gamma: float, alpha: float, tail_tol: float) -> float | None:
    """Mean of min(Q1, Q2)(s, a) minus the discounted Monte-Carlo return (REDQ's measure).

    A truncated episode's states count only while gamma^(steps left) <= tail_tol, so the
    missing tail is negligible; a terminated episode's states all count.
    """
    horizon = math.ceil(math.log(tail_tol) / math.log(gamma))
    gaps = []
    for ep in episodes:
        keep = len(ep) if ep.terminated else max(0, len(ep) - horizon)
        if keep == 0:
            continue
        g = soft_returns(ep.rewards, ep.logps, gamma, alpha)[:keep]
        q = agent.min_q(ep.obs[:keep], ep.actions[:keep])
        gaps.append(q - g)
    return float(np.concatenate(gaps).mean()) if gaps else None


def evaluate(agent, runner: EpisodeRunner, cfg, eval_index: int) -> dict:
    """One evaluation: deterministic returns and the policy's std; every `qbias_every`
    evaluations, stochastic-policy episodes for q_bias and the model errors (docs/USAGE.md "What a run writes")."""
    act = agent.evaluation_policy()
    det = runner.rollout(lambda o: (act(o), None), episode_seeds(cfg.seed, eval_index, 1, cfg.eval_episodes))
    returns = np.array([ep.rewards.sum() for ep in det])
    row = {"return_mean": returns.mean(), "return_std": returns.std(), "return_min": returns.min(),
           "return_max": returns.max(), "length_mean": float(np.mean([len(ep) for ep in det])),
           "policy_std": agent.policy_std(np.concatenate([ep.obs for ep in det]))}
    if eval_index % cfg.qbias_every == 0 and cfg.qbias_episodes > 0:
        # the policy's noise has its own stream too, fixed by (run seed, evaluation index)
        sampler = agent.evaluation_sampler(np.random.default_rng(episode_seeds(cfg.seed, eval_index, 3, 1)))
        stoch = runner.rollout(sampler, episode_seeds(cfg.seed, eval_index, 2, cfg.qbias_episodes))
        row["q_bias"] = q_bias(agent, stoch, cfg.gamma, agent.entropy_weight(), cfg.qbias_tail_tol)
        # the model where the target queries it: at actions sampled from the policy, as a_bar is
        errors = agent.model_errors(*(np.concatenate([getattr(ep, f) for ep in stoch])
                                      for f in ("obs", "actions", "rewards", "next_obs")))
        if errors is not None:
            row["model_state_mse"], row["model_reward_mse"] = errors
    return row
