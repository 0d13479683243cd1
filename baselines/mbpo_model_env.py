"""MBPO's model environment: the rollout schedule, imagined steps from the ensemble's elites, the
task's termination on them, and branched rollouts into the model buffer (jannerm/mbpo
mbpo/algorithms/mbpo.py, mbpo/static/)."""
from __future__ import annotations

import torch

from mave.buffer import ReplayBuffer
from mave.terminals import alive_rule

# [min epoch, max epoch, min length, max length], epochs of 1000 steps: MBPO's configurations
# (Humanoid: the initial release's; mbpo-ref sets examples/config/humanoid/0.py's 20,300,1,25)
ROLLOUT_SCHEDULES = {"Hopper": (20, 150, 1, 15), "Walker2d": (20, 150, 1, 1),
                     "HalfCheetah": (20, 150, 1, 1), "Ant": (20, 100, 1, 25), "Humanoid": (20, 300, 1, 20)}


def rollout_length(epoch: int, schedule: tuple[int, int, int, int]) -> int:
    """MBPO's linear schedule: min length until min epoch, rising to max length at max epoch
    (jannerm/mbpo mbpo/algorithms/mbpo.py, _set_rollout_length)."""
    lo_epoch, hi_epoch, lo_len, hi_len = schedule
    if epoch <= lo_epoch:
        return lo_len
    frac = min(1.0, (epoch - lo_epoch) / (hi_epoch - lo_epoch))
    return int(lo_len + frac * (hi_len - lo_len))


def task_schedule(env_id: str, override: str) -> tuple[int, int, int, int]:
    if override:
        return tuple(int(x) for x in override.split(","))  # type: ignore[return-value]
    return ROLLOUT_SCHEDULES.get(env_id.split("-")[0], (20, 150, 1, 1))


def not_terminated(env_id: str, s_next: torch.Tensor) -> torch.Tensor:
    """The task's own termination rule (mave.terminals) on predicted next states; a non-finite
    state counts as terminated (`MBPO.rollout` also keeps it out of the model buffer)."""
    rule = alive_rule(env_id)
    finite = torch.isfinite(s_next).all(-1)
    return finite if rule is None else finite & rule(s_next)


@torch.no_grad()
def sample_step(ensemble, model_dims: int, s: torch.Tensor, a: torch.Tensor, generator: torch.Generator) -> tuple:
    """One sampled step of a random elite per row: (s', r). The model sees and predicts the first
    `model_dims` entries of s; the rest of s is carried over unchanged."""
    mean, logvar = ensemble(torch.cat([s[:, :model_dims], a], -1))
    elites = ensemble.elites
    pick = elites[torch.randint(0, len(elites), (len(s),), generator=generator, device=s.device)]
    rows = torch.arange(len(s), device=s.device)
    mean, std = mean[pick, rows], (0.5 * logvar[pick, rows]).exp()
    noise = torch.randn(mean.shape, generator=generator, device=s.device)
    out = mean + std * noise
    d = model_dims
    return torch.cat([s[:, :d] + out[:, :-1], s[:, d:]], -1), out[:, -1]


@torch.no_grad()
def branched_rollouts(policy_sample, step, env_id: str, starts: torch.Tensor, length: int,
                      model_buffer: ReplayBuffer) -> dict:
    """Rollouts of `length` steps of the policy in the model from the real states `starts`, each
    step into `model_buffer`. A step whose predicted state or reward is not finite is dropped and
    ends its rollout: a diverging model cannot put NaN into the SAC targets. Returns how many
    imagined steps were added and how many rollouts the termination rule let run the whole length."""
    s, added = starts, 0
    for _ in range(length):
        a = policy_sample(s)[0]
        s_next, r = step(s, a)
        finite = torch.isfinite(s_next).all(-1) & torch.isfinite(r)
        alive = not_terminated(env_id, s_next) & finite
        model_buffer.add_batch(s[finite], a[finite], r[finite], s_next[finite], ~alive[finite])
        added += int(finite.sum())
        s = s_next[alive]
        if len(s) == 0:
            break
    return {"model_steps": added, "alive_at_end": len(s)}
