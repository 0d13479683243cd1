"""Networks of Appendix F, built on one batched primitive.

`BatchedMLP` holds E independent MLPs as stacked weights, so the twin critics, the policy's
separate mean and std nets, and an ensemble of dynamics models are each one module and one
batched matmul per layer.
"""
from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from . import products
from .numpy_policy import numpy_member


def batched_affine(x: torch.Tensor, w: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """x @ w + b for E members: w (E, in, out), b (E, 1, out); a 2-D x is shared by all E."""
    if x.dim() == 2:
        # a stride-0 view, not matmul's broadcast, which returns a non-contiguous result
        x = x.expand(w.shape[0], *x.shape)
    return products.baddbmm(b, x, w)


class BatchedLinear(nn.Module):
    """E independent linear layers: (E, B, in) -> (E, B, out); a 2-D input is shared by all E."""

    def __init__(self, members: int, fan_in: int, fan_out: int):
        super().__init__()
        bound = 1.0 / math.sqrt(fan_in)  # nn.Linear's default initialisation, per member
        self.weight = nn.Parameter(torch.empty(members, fan_in, fan_out).uniform_(-bound, bound))
        self.bias = nn.Parameter(torch.empty(members, 1, fan_out).uniform_(-bound, bound))

    def forward(self, x: torch.Tensor, frozen: bool = False, member: int | None = None) -> torch.Tensor:
        w, b = (self.weight.detach(), self.bias.detach()) if frozen else (self.weight, self.bias)
        if member is not None:  # one member alone: (1, B, out)
            w, b = w[member: member + 1], b[member: member + 1]
        return batched_affine(x, w, b)


class BatchedMLP(nn.Module):
    """E MLPs evaluated together: `depth` hidden layers (two, ReLU, unless told otherwise)."""

    ACTIVATIONS = {"relu": lambda x: F.relu(x, inplace=True), "swish": F.silu}

    def __init__(self, members: int, fan_in: int, fan_out: int, hidden: int, depth: int = 2,
                 activation: str = "relu"):
        super().__init__()
        self.members = members
        self.activation = activation
        sizes = [fan_in] + [hidden] * depth + [fan_out]
        self.layers = nn.ModuleList([BatchedLinear(members, i, o) for i, o in zip(sizes, sizes[1:])])

    def forward(self, x: torch.Tensor, frozen: bool = False, member: int | None = None) -> torch.Tensor:
        return self.from_first(self.layers[0](x, frozen, member), frozen, member)

    def after_first(self, h: torch.Tensor, frozen: bool = False, member: int | None = None) -> torch.Tensor:
        """The MLP from a first layer's output h on, h left as it was."""
        return self.from_first(h.clone() if self.activation == "relu" else h, frozen, member)

    def from_first(self, h: torch.Tensor, frozen: bool, member: int | None) -> torch.Tensor:
        """The MLP from its own first layer's output h on, which the first ReLU overwrites."""
        act = self.ACTIVATIONS[self.activation]  # ReLU in place: baddbmm's backward needs its inputs only
        for layer in self.layers[1:]:
            h = layer(act(h), frozen, member)
        return h


class FirstLayerAtAction(torch.autograd.Function):
    """A frozen first layer at the input (s, a), `batched_affine` as BatchedLinear, whose backward gives
    the gradient at a alone: the actor's losses differentiate Q(s, a) in a only, and the full input
    gradient would compute the state's columns too (348 of 365 on Humanoid-v5) to throw them away.
    A state that asks for a gradient is refused, not handed a silent zero."""

    @staticmethod
    def forward(s, a, weight, bias):
        return batched_affine(torch.cat([s, a], dim=-1), weight, bias)

    @staticmethod
    def setup_context(ctx, inputs, output):
        s, _, weight, _ = inputs
        ctx.save_for_backward(weight)
        ctx.obs_dim = s.shape[-1]

    @staticmethod
    def backward(ctx, grad):
        if ctx.needs_input_grad[0]:
            raise RuntimeError("FirstLayerAtAction gives the gradient at the action only; the state asked for "
                               "one (use the critic unfrozen for a state gradient)")
        (weight,) = ctx.saved_tensors
        # the action's columns of grad @ weight^T, summed over the members the input was shared by
        return None, products.bmm(grad, weight[:, ctx.obs_dim:].transpose(1, 2)).sum(0), None, None


class TwinCritic(nn.Module):
    """Q_w1, Q_w2 (Section 4.3) as one module: (s, a) -> (2, B).

    `frozen`: the critic as a fixed function for the actor's losses, its weights detached and its
    gradient taken at the action only (the state is data there)."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int, members: int = 2):
        super().__init__()
        self.net = BatchedMLP(members, obs_dim + act_dim, 1, hidden)

    def forward(self, s: torch.Tensor, a: torch.Tensor, frozen: bool = False) -> torch.Tensor:
        if not frozen:
            return self.net(torch.cat([s, a], dim=-1)).squeeze(-1)
        first = self.net.layers[0]
        h = FirstLayerAtAction.apply(s, a, first.weight.detach(), first.bias.detach())
        # h is this call's own, so from_first may overwrite it: no copy on the hot path
        return self.net.from_first(h, frozen=True, member=None).squeeze(-1)


class TanhModeActor(nn.Module):
    """An actor whose deterministic action is tanh of its first net's output (`self.net`), or of
    that output's first `mean_width` columns where one net holds the mean and log-std heads."""

    net: "BatchedMLP"
    mean_width: int | None = None  # None: the whole output of member 0 is the mean

    def mode(self, s: torch.Tensor) -> torch.Tensor:
        """The deterministic action used for evaluation; a separate std net is not run."""
        return torch.tanh(self.net(s, member=0)[0, ..., :self.mean_width])

    def numpy_mode(self, live: bool = False):
        """`mode` as a NumPy function of a (B, obs) or (obs,) array (see `numpy_member`)."""
        mean = numpy_member(self.net, 0, live)
        return lambda s: np.tanh(mean(s)[..., :self.mean_width])

    def numpy_sampler(self, rng: np.random.Generator, live: bool = False, log_prob: bool = True):
        """`sample` as a NumPy function: a deterministic actor's action, with log-prob 0."""
        mode = self.numpy_mode(live)

        def draw(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            a = mode(s)
            return a, np.zeros(a.shape[:-1], dtype=np.float32)
        return draw


class TransitionModel(nn.Module):
    """p_lambda(s, a) of Section 4.2: the state difference, so s'_p = s + p_lambda(s, a).

    Appendix F's Gaussian net: a mean net and, when sampling is on, a softplus std net.
    """

    def __init__(self, obs_dim: int, act_dim: int, hidden: int, with_std: bool = False,
                 min_std: float = 1e-4):
        super().__init__()
        self.net = BatchedMLP(2 if with_std else 1, obs_dim + act_dim, obs_dim, hidden)
        self.with_std = with_std
        self.min_std = min_std

    def forward(self, s: torch.Tensor, a: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
        out = self.net(torch.cat([s, a], dim=-1))
        std = F.softplus(out[1]) + self.min_std if self.with_std else None
        return out[0], std


class RewardModel(nn.Module):
    """r_mu(s, a, s') of Section 4.2, shaped like the critic."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int):
        super().__init__()
        self.net = BatchedMLP(1, 2 * obs_dim + act_dim, 1, hidden)

    def forward(self, s: torch.Tensor, a: torch.Tensor, s_next: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat([s, a, s_next], dim=-1))[0].squeeze(-1)


class Temperature(nn.Module):
    """SAC's learned entropy weight, alpha = exp(log_alpha) (the `-ref` presets' alpha_tuning=auto)."""

    def __init__(self, alpha_init: float):
        super().__init__()
        self.log_alpha = nn.Parameter(torch.tensor(math.log(alpha_init)))

    def forward(self) -> torch.Tensor:
        return self.log_alpha.exp()
