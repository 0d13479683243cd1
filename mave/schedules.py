"""The asymptotic weight k of Eq. (12), rising from 0 to 1 (docs/REPRODUCTION.md 1)."""
from __future__ import annotations

import math

from .config import Config


def k_paper(t: int, eta: float) -> float:
    """k_t = 1 - eta^t with Table 1's rise rate eta; t in environment steps."""
    return -math.expm1(t * math.log(eta))


def k_linear(t: int, t1: int) -> float:
    """k_t = t / T1, reaching 1 at the end of on-line training."""
    return min(1.0, t / t1)


def k_exponential(t: int, half_life: float) -> float:
    """k_t = 1 - 2^(-t / half_life)."""
    return -math.expm1(-t * math.log(2.0) / half_life)


def k_at(cfg: Config, t: int, offline: bool) -> float:
    """k for step t; Algorithm 1 line 19 sets k = 1 for the off-line phase."""
    if offline:
        return 1.0
    if cfg.k_schedule == "paper":
        return k_paper(t, cfg.eta)
    if cfg.k_schedule == "linear":
        return k_linear(t, cfg.t1)
    return k_exponential(t, cfg.k_half_life)
