"""The paper's clipped Normal (docs/REPRODUCTION.md 8): the log-prob of a clipped action and its
expectation in closed form, for the torch update and the NumPy behaviour path alike."""
from __future__ import annotations

import math

import torch

LOG_SQRT_2PI = 0.5 * math.log(2 * math.pi)


def clipped_normal_log_prob(u: torch.Tensor, noise: torch.Tensor, mean: torch.Tensor,
                            std: torch.Tensor) -> torch.Tensor:
    """log pi(a|s) of Eq. (13) for the action actually taken, a = clip(u, -1, 1),
    u = mean + std * noise (docs/REPRODUCTION.md 8, `std_bound=clip_logprob`).

    A Normal clipped at the bounds puts the mass of each tail on the bound (clipped-action
    policy gradients): inside, the Normal's density; at +-1, log P(u >= 1) or log P(u <= -1).
    Its value is an unbiased sample of E[log pi]; its pathwise gradient is not (the jump between
    the two branches moves with mean and std), so objectives use `clipped_normal_expected_log_prob`.
    """
    inside = -0.5 * noise.pow(2) - std.log() - LOG_SQRT_2PI
    upper = torch.special.log_ndtr((mean - 1.0) / std)
    lower = torch.special.log_ndtr((-1.0 - mean) / std)
    return torch.where(u >= 1.0, upper, torch.where(u <= -1.0, lower, inside)).sum(-1)


def clipped_normal_expected_log_prob(mean: torch.Tensor, std: torch.Tensor) -> torch.Tensor:
    """E[log pi(a|s)] of Eq. (16) for a = clip(u, -1, 1), u ~ N(mean, std^2), in closed form,
    summed over action dims (docs/REPRODUCTION.md 8): its autograd gradient is the exact gradient.

    With z = (u - mean)/std, lo = (-1 - mean)/std, hi = (1 - mean)/std and Z = Phi(hi) - Phi(lo):
    the density's part is -(log std + log sqrt(2 pi)) Z - 1/2 [Z - (hi phi(hi) - lo phi(lo))]
    (from the integral of z^2 phi(z) = Phi(z) - z phi(z)), and each bound's atom adds P log P.
    """
    lo, hi = (-1.0 - mean) / std, (1.0 - mean) / std
    log_p_lo, log_p_hi = torch.special.log_ndtr(lo), torch.special.log_ndtr(-hi)
    p_lo, p_hi = log_p_lo.exp(), log_p_hi.exp()
    inside_mass = 1.0 - p_lo - p_hi  # mean lies in (-1, 1), so lo < 0 < hi and this keeps its digits
    edge = hi * torch.exp(-0.5 * hi.pow(2)) - lo * torch.exp(-0.5 * lo.pow(2))  # sqrt(2 pi) [hi phi(hi) - lo phi(lo)]
    inside = -(std.log() + LOG_SQRT_2PI) * inside_mass - 0.5 * (inside_mass - edge / math.sqrt(2 * math.pi))
    return (inside + p_lo * log_p_lo + p_hi * log_p_hi).sum(-1)
