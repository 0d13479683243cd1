"""The two Gaussian policies: Appendix F's clipped Normal and standard SAC's tanh-squashed
Gaussian (docs/REPRODUCTION.md 8). Each takes its trunk layout as a parameter: Appendix F's two
whole nets, one for the mean and one for the std (`separate`), or SB3's, SBX's and softlearning's
one trunk whose last layer holds the mean head (its first |A| columns) and the std head (`shared`).
Their NumPy behaviour path is in mave/numpy_policy.py.
"""
from __future__ import annotations

import math

import numpy as np
import torch
from torch.nn import functional as F

from . import numpy_policy
from .clipped_normal import LOG_SQRT_2PI, clipped_normal_expected_log_prob, clipped_normal_log_prob
from .nets import BatchedMLP, TanhModeActor


class GaussianActor(TanhModeActor):
    """What both policies share: the trunk layout, the heads, and sampling by the reparameterisation."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int, trunk: str = "separate"):
        super().__init__()
        self.shared = trunk == "shared"
        self.net = BatchedMLP(1, obs_dim, 2 * act_dim, hidden) if self.shared else BatchedMLP(2, obs_dim, act_dim, hidden)
        self.mean_width = act_dim if self.shared else None

    def heads(self, out):
        """The mean head's and the std head's outputs from the members' outputs: the net's (E, B, out)
        tensor, or a list of one NumPy array a member."""
        if self.shared:
            return out[0][..., :self.mean_width], out[0][..., self.mean_width:]
        return out[0], out[1]

    def sample(self, s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Reparameterised a ~ pi(.|s) and log pi(a|s) of that action, summed over action dims
        (the critic target's entropy term, which carries no gradient)."""
        mean, std = self.distribution(s)
        noise = torch.randn_like(mean)
        return self.action_and_log_prob(mean, std, noise)

    def objective_sample(self, s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Reparameterised a ~ pi(.|s) and the log-prob term that Eq. (16) and J(alpha) differentiate:
        the sampled log pi(a|s), a smooth function of the noise, whose pathwise gradient is unbiased."""
        return self.sample(s)


class ClippedNormalPolicy(GaussianActor):
    """Appendix F's policy: a mean (tanh) and a std (softplus) head, an unsquashed Normal.

    With `clip=True` a sample is clipped to the action bounds [-1, 1] before it is used (as the
    environment clips it); without, a critic is queried far outside the actions it was trained
    on (docs/REPRODUCTION.md 8). Once samples are clipped, the Normal's own entropy
    grows without bound, so `std_bound` says how the std stays finite and trainable:
    - `clip_logprob`: the log-prob is that of the clipped action (`clipped_normal_log_prob`),
      whose entropy is bounded; the std head is Appendix F's softplus, with no cap; the actor's
      objectives take its expectation in closed form (`objective_sample`);
    - `sigmoid`: std = min_std + (max_std - min_std) sigmoid(x), the Normal's log-prob;
    - `clamp`: softplus clamped at max_std, the Normal's log-prob; no gradient above the cap.
    With `clip=False` the log-prob is the Normal's whatever `std_bound` says.
    `softplus_forms="variance"` reads Appendix F's softplus as the variance (std = its square
    root); the default reads it as the std (docs/REPRODUCTION.md 8).
    """

    def __init__(self, obs_dim: int, act_dim: int, hidden: int, clip: bool = True,
                 std_bound: str = "clip_logprob", min_std: float = 1e-4, max_std: float = 1.0,
                 softplus_forms: str = "std", trunk: str = "separate"):
        super().__init__(obs_dim, act_dim, hidden, trunk)
        self.clip = clip
        self.std_bound = std_bound
        self.min_std, self.max_std = min_std, max_std
        self.softplus_variance = softplus_forms == "variance"
        self.clipped_log_prob = clip and std_bound == "clip_logprob"

    def std_of(self, out_std: torch.Tensor) -> torch.Tensor:
        """The std from the std head's output; the floor keeps log-prob finite when softplus underflows."""
        if self.std_bound == "sigmoid":
            return self.min_std + (self.max_std - self.min_std) * torch.sigmoid(out_std)
        std = (F.softplus(out_std) + self.min_std ** 2).sqrt() if self.softplus_variance \
            else F.softplus(out_std) + self.min_std
        return std.clamp(max=self.max_std) if self.std_bound == "clamp" else std

    def distribution(self, s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Mean and std of the Normal, before clipping."""
        out_mean, out_std = self.heads(self.net(s))
        return torch.tanh(out_mean), self.std_of(out_std)

    def objective_sample(self, s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """As GaussianActor's, except that for the clipped Normal the log-prob term is E[log pi(.|s)]
        in closed form: the pathwise gradient of the sampled log-prob misses the moving jump at the
        bounds (docs/REPRODUCTION.md 8)."""
        if not self.clipped_log_prob:
            return self.sample(s)
        mean, std = self.distribution(s)
        noise = torch.randn_like(mean)  # the sampled log-prob is not needed: only its expectation
        return (mean + std * noise).clamp(-1.0, 1.0), clipped_normal_expected_log_prob(mean, std)

    def action_and_log_prob(self, mean: torch.Tensor, std: torch.Tensor,
                            noise: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The action for this noise and its log-prob, summed over action dims."""
        u = mean + std * noise
        if self.clipped_log_prob:
            return u.clamp(-1.0, 1.0), clipped_normal_log_prob(u, noise, mean, std)
        logp = (-0.5 * noise.pow(2) - std.log() - LOG_SQRT_2PI).sum(-1)
        return (u.clamp(-1.0, 1.0) if self.clip else u), logp

    def numpy_sampler(self, rng: np.random.Generator, live: bool = False, log_prob: bool = True):
        return numpy_policy.clipped_normal_sampler(self, rng, live, log_prob)


class SquashedGaussianPolicy(GaussianActor):
    """Standard SAC's policy: a mean and a log-std head (log-std clamped to [-20, 2]); samples pass
    through tanh and the log-prob takes tanh's exact log-determinant."""

    clipped_log_prob = False

    def distribution(self, s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Mean and std of the Normal before tanh."""
        out_mean, out_std = self.heads(self.net(s))
        return out_mean, out_std.clamp(-20.0, 2.0).exp()

    def action_and_log_prob(self, mean: torch.Tensor, std: torch.Tensor,
                            noise: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """tanh(mean + std noise) and its log-prob, summed over action dims."""
        u = mean + std * noise
        logp = (-0.5 * noise.pow(2) - std.log() - LOG_SQRT_2PI).sum(-1)
        # log(1 - tanh(u)^2) in a numerically stable form
        return torch.tanh(u), logp - (2.0 * (math.log(2.0) - u - F.softplus(-2.0 * u))).sum(-1)

    def numpy_sampler(self, rng: np.random.Generator, live: bool = False, log_prob: bool = True):
        return numpy_policy.squashed_sampler(self, rng, live, log_prob)


def gaussian_policy(obs_dim: int, act_dim: int, hidden: int, cfg) -> GaussianActor:
    """The run's policy from its config: `policy`, `actor_trunk`, and the clipped Normal's keys."""
    if cfg.policy == "squashed":
        return SquashedGaussianPolicy(obs_dim, act_dim, hidden, cfg.actor_trunk)
    return ClippedNormalPolicy(obs_dim, act_dim, hidden, clip=cfg.clip_policy_actions, std_bound=cfg.std_bound,
                               min_std=cfg.min_std, max_std=cfg.max_std, softplus_forms=cfg.softplus_forms,
                               trunk=cfg.actor_trunk)
