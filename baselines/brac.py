"""BRAC, on-line, as the paper describes it (Section 6, DESIGN 6.14): SAC plus
alpha_d * KL(pi_theta || pi_old) in the actor loss, pi_old a lagged copy of the actor.

`brac_variant=value` puts the penalty into the critic target instead (BRAC's value penalty).
"""
from __future__ import annotations

import copy

import torch

from mave import losses
from mave.buffer import Batch

from .sac import SAC


def gaussian_kl(mean_p, std_p, mean_q, std_q) -> torch.Tensor:
    """KL(N(mean_p, std_p^2) || N(mean_q, std_q^2)) in closed form, summed over action dims.

    Exact for the squashed policy too: tanh is a bijection, and KL is invariant under one.
    """
    var_p, var_q = std_p.pow(2), std_q.pow(2)
    return (torch.log(std_q / std_p) + (var_p + (mean_p - mean_q).pow(2)) / (2 * var_q) - 0.5).sum(-1)


class BRAC(SAC):
    def __init__(self, cfg, obs_dim: int, act_dim: int):
        super().__init__(cfg, obs_dim, act_dim)
        self.actor_old = copy.deepcopy(self.actor).requires_grad_(False)

    def kl_to_old(self, s: torch.Tensor) -> torch.Tensor:
        mean, std = self.actor.distribution(s)
        with torch.no_grad():
            mean_old, std_old = self.actor_old.distribution(s)
        return gaussian_kl(mean, std, mean_old, std_old)

    def policy_loss(self, batch: Batch) -> torch.Tensor:
        loss = super().policy_loss(batch)
        if self.cfg.brac_variant == "policy":
            loss = loss + self.cfg.alpha_d * self.kl_to_old(batch.s).mean()
        return loss

    def critic_terms(self, batch: Batch, k: float) -> tuple[torch.Tensor, torch.Tensor]:
        prediction, target = super().critic_terms(batch, k)
        if self.cfg.brac_variant == "value":
            with torch.no_grad():
                target = target - self.cfg.gamma * batch.not_done * self.cfg.alpha_d * self.kl_to_old(batch.s_next)
        return prediction, target

    def update_targets(self) -> None:
        super().update_targets()
        losses.soft_update(self.actor_old, self.actor, self.cfg.brac_old_tau)

    def modules(self) -> dict[str, object]:
        return {**super().modules(), "actor_old": self.actor_old}
