"""BRAC, on-line, as the paper describes it (Section 6, docs/REPRODUCTION.md 14): SAC plus
alpha_d * KL(pi_theta || pi_old) in the actor loss, pi_old a lagged copy of the actor.

`brac_variant=value` is BRAC-v as Wu et al. (2019) publish it: the penalty in the critic target
as well as in the actor loss. pi_old stays the lagged actor (tau `brac_old_tau`) in both variants.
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
        return loss + self.cfg.alpha_d * self.kl_to_old(batch.s).mean()  # in both variants

    def critic_terms(self, batch: Batch, k: float) -> tuple[torch.Tensor, torch.Tensor]:
        """SAC's terms; BRAC-v subtracts gamma alpha_d KL(pi || pi_old)(s') from the target."""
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
