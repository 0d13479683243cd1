"""SAC with fixed temperature on the shared core: Eq. (13) with k = 0."""
from __future__ import annotations

import torch

from mave import losses
from mave.agent import ActorCritic
from mave.buffer import Batch


class SAC(ActorCritic):
    def critic_terms(self, batch: Batch, k: float) -> tuple[torch.Tensor, torch.Tensor]:
        """Q(s, a) against r + gamma [min Q'(s', a') - alpha log pi(a'|s')]; k is unused."""
        with torch.no_grad():
            a_next, logp_next = self.next_action(batch.s_next)
            min_q_next = self.critic_target(batch.s_next, a_next).min(0).values
            target = losses.soft_td_target(batch.r, min_q_next, logp_next, batch.not_done,
                                           self.cfg.gamma, self.alpha)
        return self.critic(batch.s, batch.a), target
