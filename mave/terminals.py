"""The five paper tasks' termination rules as functions of the next observation (docs/REPRODUCTION.md 6).

They are gymnasium v5's `is_healthy` checks (the rules MBPO's static functions encode), read off
the default observation, which drops the x (and y) position: obs[0] is the torso height z, and on
Hopper and Walker2d obs[1] is the torso angle. MAVE applies them to the imagined s'_p, whose
terminal flag the buffer cannot know; MBPO to its model rollouts.
"""
from __future__ import annotations

from typing import Callable

import torch

Rule = Callable[[torch.Tensor], torch.Tensor]


def hopper_alive(s: torch.Tensor) -> torch.Tensor:
    # Hopper checks |state_vector()[2:]| < 100; the observation's velocities are clipped to
    # +-10, so only the positions in obs[1:] can trip it
    z, angle = s[:, 0], s[:, 1]
    return (s[:, 1:].abs() < 100.0).all(-1) & (z > 0.7) & (angle > -0.2) & (angle < 0.2)


def walker2d_alive(s: torch.Tensor) -> torch.Tensor:
    z, angle = s[:, 0], s[:, 1]
    return (z > 0.8) & (z < 2.0) & (angle > -1.0) & (angle < 1.0)


def ant_alive(s: torch.Tensor) -> torch.Tensor:
    z = s[:, 0]
    return torch.isfinite(s).all(-1) & (z >= 0.2) & (z <= 1.0)


def humanoid_alive(s: torch.Tensor) -> torch.Tensor:
    z = s[:, 0]
    return (z > 1.0) & (z < 2.0)


def halfcheetah_alive(s: torch.Tensor) -> torch.Tensor:
    return torch.ones(s.shape[0], dtype=torch.bool, device=s.device)  # it never terminates


RULES: dict[str, Rule] = {"Hopper": hopper_alive, "Walker2d": walker2d_alive, "Ant": ant_alive,
                          "Humanoid": humanoid_alive, "HalfCheetah": halfcheetah_alive}


def alive_rule(env_id: str) -> Rule | None:
    """The task's rule (True where s' is not terminal), or None for a task without one here."""
    return RULES.get(env_id.split("-")[0])
