"""TD3 (Fujimoto et al., 2018) on the shared core: deterministic actor, clipped double-Q,
target policy smoothing, delayed actor and target updates (docs/REPRODUCTION.md 16)."""
from __future__ import annotations

import torch
from torch import nn

from mave.agent import ActorCritic
from mave.buffer import Batch
from mave.nets import BatchedMLP, TanhModeActor


class DeterministicPolicy(TanhModeActor):
    """Appendix F's deterministic actor: s -> tanh(MLP(s)); exploration noise comes from the loop."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int):
        super().__init__()
        self.net = BatchedMLP(1, obs_dim, act_dim, hidden)

    def sample(self, s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The action itself, with log-prob 0, so code written for stochastic actors still runs."""
        a = self.mode(s)
        return a, torch.zeros(a.shape[:-1], device=a.device)


def smoothed_target_action(a_next: torch.Tensor, noise_std: float, noise_clip: float) -> torch.Tensor:
    """a' = clip(pi'(s') + clip(eps, -c, c), -1, 1), eps ~ N(0, sigma^2): target policy smoothing."""
    eps = (torch.randn_like(a_next) * noise_std).clamp(-noise_clip, noise_clip)
    return (a_next + eps).clamp(-1.0, 1.0)


class TD3(ActorCritic):
    soft = False  # no entropy bonus in its critic

    def make_actor(self) -> nn.Module:
        return DeterministicPolicy(self.obs_dim, self.act_dim, self.cfg.hidden)

    def critic_terms(self, batch: Batch, k: float) -> tuple[torch.Tensor, torch.Tensor]:
        """Q(s, a) against r + gamma min Q'(s', a'), a' the smoothed target action."""
        with torch.no_grad():
            a_next = smoothed_target_action(self.actor_target.mode(batch.s_next),
                                            self.cfg.target_noise, self.cfg.target_noise_clip)
            min_q_next = self.critic_target(batch.s_next, a_next).min(0).values
            target = batch.r + self.cfg.gamma * batch.not_done * min_q_next
        return self.critic(batch.s, batch.a), target

    def delayed_step(self) -> bool:
        return self.updates % self.cfg.policy_delay == 0

    def actor_due(self) -> bool:
        return self.delayed_step()

    def policy_loss(self, batch: Batch) -> torch.Tensor:
        """-Q1(s, pi(s)); it is taken every `policy_delay` critic updates."""
        q1 = self.critic(batch.s, self.actor.mode(batch.s), frozen=True)[0]
        return -q1.mean()

    def targets_due(self) -> bool:
        return self.delayed_step()

    def policy_std(self, obs) -> None:
        return None  # a deterministic actor has no std
