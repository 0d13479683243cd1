"""Which term of Eq. (16) pushes the clipped Normal's std up or down at the buffer's states: the
critic's (E[min Q] under a wider policy) or the entropy's (alpha E[-log pi]), and how many of the
policy's means sit at a bound. Read at a checkpoint (`mave std-forces`) or recorded by a run at each
checkpoint (`record_std_forces`).
"""
from __future__ import annotations

from pathlib import Path

import torch

from . import runlog
from .clipped_normal import clipped_normal_expected_log_prob

SATURATED = 0.99  # |mean| past this: 1 - tanh^2 < 0.02
STATES, SAMPLES = 2000, 64
STD_COLUMNS = ["dim", "states", "mean_saturated", "std_mean", "std_median", "clipped_share", "q_push",
               "q_push_up_share", "entropy_push", "step"]


def applies(actor) -> bool:
    """Whether the actor is the paper's clipped Normal, the one policy whose std this reads."""
    return bool(getattr(actor, "clipped_log_prob", False))


def std_forces(actor, critic, s: torch.Tensor, alpha: float, samples: int = SAMPLES,
               generator: torch.Generator | None = None) -> list[dict]:
    """The two forces on the clipped Normal's std in Eq. (16), at states `s`: with each std of
    each state scaled by its own e^c, the derivatives at c = 0 of
    - q_push: E[min_i Q_i(s, clip(mean + e^c std * z, -1, 1))] over `samples` draws of z
      (pathwise: the clip is continuous, so this is the derivative of the expectation);
    - entropy_push: alpha E[-log pi(a|s)], in closed form (the term the actor differentiates);
    positive widens the policy (the actor ascends both). One row per action dimension (`dim`), each
    a mean over states, with the share of states where the critic's term widens it, the share whose
    mean sits at a bound (|tanh| > 0.99: the mean's gradient is under 2% of its value at 0), the
    mean and median std and the share of draws clipped; then a row `all` for every std scaled at
    once (the pushes summed over dimensions). A mean std hides how the dimensions differ: a narrow one feels a strong
    entropy push, a wide one a weak pull. `critic(s, a)` returns (members, batch); the draws come
    from `generator` (CPU) when given, so a run that records them trains as one that does not."""
    if not applies(actor):
        raise ValueError("std_forces needs the paper's clipped-Normal policy (policy=gaussian, clip, clip_logprob)")
    with torch.no_grad():
        mean, std = actor.distribution(s)
    n, act_dim = mean.shape
    c = torch.zeros(n, act_dim, device=mean.device, requires_grad=True)  # one scale per state and dimension
    wide = std * c.exp()
    z = torch.randn(samples, n, act_dim, generator=generator).to(mean.device)
    u = mean + wide * z
    q = critic(s.expand(samples, n, -1).reshape(samples * n, -1),
               u.clamp(-1.0, 1.0).reshape(samples * n, act_dim)).min(0).values
    (q_push,) = torch.autograd.grad(q.view(samples, n).mean(0).sum(), c)
    (entropy_push,) = torch.autograd.grad(-alpha * clipped_normal_expected_log_prob(mean, std * c.exp()).sum(), c)
    clipped = (u.abs() > 1).float().mean(0)
    saturated = (mean.abs() > SATURATED).float()
    rows = [{"dim": d, "states": n, "mean_saturated": float(saturated[:, d].mean()), "std_mean": float(std[:, d].mean()), "std_median": float(std[:, d].median()),
             "clipped_share": float(clipped[:, d].mean()),
             "q_push": float(q_push[:, d].mean()), "q_push_up_share": float((q_push[:, d] > 0).float().mean()),
             "entropy_push": float(entropy_push[:, d].mean())} for d in range(act_dim)]
    q_all = q_push.sum(1)
    rows.append({"dim": "all", "states": n, "mean_saturated": float(saturated.mean()), "std_mean": float(std.mean()), "std_median": float(std.median()),
                 "clipped_share": float(clipped.mean()),
                 "q_push": float(q_all.mean()), "q_push_up_share": float((q_all > 0).float().mean()),
                 "entropy_push": float(entropy_push.sum(1).mean())})
    return rows


def at_buffer_states(agent, buffer, seed: int, step: int) -> list[dict]:
    """`std_forces` at STATES of the buffer's rows, rows and draws from a generator of their own
    seeded by (seed, step): the same numbers whenever they are read, and no training RNG touched."""
    gen = torch.Generator().manual_seed(seed * 1_000_000_007 + step)
    picked = torch.randperm(buffer.size, generator=gen)[:STATES].to(buffer.s.device)
    rows = std_forces(agent.actor, agent.critic, buffer.s[picked], agent.entropy_weight(), SAMPLES, gen)
    return [{**row, "step": step} for row in rows]


def record(path: Path, rows: list[dict]) -> None:
    """`rows` into std_forces.csv, replacing any rows of the same step (a resumed run redoes one)."""
    runlog.record_by_step(path, STD_COLUMNS, rows)
