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


def numpy_member(mlp: BatchedMLP, member: int, live: bool = False):
    """One member of `mlp` as a NumPy function of a (B, in) or (in,) array.

    For acting and evaluation, where the batch is one or a handful of states and torch's per-op
    overhead would cost more than the arithmetic. The weights are a copy taken now, or, with
    `live` (CPU only), views of the parameters, which follow every in-place optimiser step.
    """
    assert mlp.activation == "relu", "numpy_member computes ReLU nets only"

    def array(t: torch.Tensor) -> np.ndarray:
        return t.detach().numpy() if live else t.detach().cpu().numpy().copy()
    layers = [(array(layer.weight[member]), array(layer.bias[member, 0])) for layer in mlp.layers]

    def forward(x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=np.float32)
        for w, b in layers[:-1]:
            x = np.maximum(x @ w + b, 0.0)
        w, b = layers[-1]
        return x @ w + b
    return forward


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


class GaussianPolicy(TanhModeActor):
    """Appendix F policy: separate mean (tanh) and std (softplus) nets, an unsquashed Normal.

    With `clip=True` a sample is clipped to the action bounds [-1, 1] before it is used (as the
    environment clips it); without, a critic is queried far outside the actions it was trained
    on (docs/REPRODUCTION.md 8). Once samples are clipped, the Normal's own entropy
    grows without bound, so `std_bound` says how the std stays finite and trainable:
    - `clip_logprob`: the log-prob is that of the clipped action (`clipped_normal_log_prob`),
      whose entropy is bounded; the std net is Appendix F's softplus, with no cap; the actor's
      objectives take its expectation in closed form (`objective_sample`);
    - `sigmoid`: std = min_std + (max_std - min_std) sigmoid(x), the Normal's log-prob;
    - `clamp`: softplus clamped at max_std, the Normal's log-prob; no gradient above the cap.
    With `clip=False` the log-prob is the Normal's whatever `std_bound` says.
    `softplus_forms="variance"` reads Appendix F's softplus as the variance (std = its square
    root); the default reads it as the std (docs/REPRODUCTION.md 8).
    With `squashed=True` it is standard SAC's policy instead: the second net gives log-std
    (clamped to [-20, 2]), samples pass through tanh and the log-prob takes the tanh correction.
    `trunk="shared"` builds the actor as SB3, SBX and softlearning do: one MLP trunk whose last
    layer holds the mean head (its first |A| columns) and the log-std or std head (the rest),
    where Appendix F's `separate` builds two whole nets.
    """

    def __init__(self, obs_dim: int, act_dim: int, hidden: int, squashed: bool = False,
                 clip: bool = True, std_bound: str = "clip_logprob", min_std: float = 1e-4,
                 max_std: float = 1.0, softplus_forms: str = "std", trunk: str = "separate"):
        super().__init__()
        self.shared = trunk == "shared"
        self.net = BatchedMLP(1, obs_dim, 2 * act_dim, hidden) if self.shared else BatchedMLP(2, obs_dim, act_dim, hidden)
        self.mean_width = act_dim if self.shared else None
        self.squashed = squashed
        self.clip = clip
        self.std_bound = std_bound
        self.min_std, self.max_std = min_std, max_std
        self.softplus_variance = softplus_forms == "variance"
        self.clipped_log_prob = clip and std_bound == "clip_logprob" and not squashed

    def std_of(self, out_std: torch.Tensor) -> torch.Tensor:
        """The std from the std net's output; the floor keeps log-prob finite when softplus underflows."""
        if self.std_bound == "sigmoid":
            return self.min_std + (self.max_std - self.min_std) * torch.sigmoid(out_std)
        std = (F.softplus(out_std) + self.min_std ** 2).sqrt() if self.softplus_variance \
            else F.softplus(out_std) + self.min_std
        return std.clamp(max=self.max_std) if self.std_bound == "clamp" else std

    def numpy_std_of(self, out_std: np.ndarray) -> np.ndarray:
        """`std_of` in NumPy."""
        if self.std_bound == "sigmoid":
            return self.min_std + (self.max_std - self.min_std) / (1.0 + np.exp(-out_std))
        std = np.sqrt(np.logaddexp(0.0, out_std) + self.min_std ** 2) if self.softplus_variance \
            else np.logaddexp(0.0, out_std) + self.min_std
        return np.minimum(std, self.max_std) if self.std_bound == "clamp" else std

    def heads(self, out):
        """The mean head's and the std head's outputs from the members' outputs: the net's (E, B, out)
        tensor, or a list of one NumPy array a member."""
        if self.shared:
            return out[0][..., :self.mean_width], out[0][..., self.mean_width:]
        return out[0], out[1]

    def distribution(self, s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Mean and std of the Normal (before clipping, or before tanh when squashed)."""
        out_mean, out_std = self.heads(self.net(s))
        if self.squashed:
            return out_mean, out_std.clamp(-20.0, 2.0).exp()
        return torch.tanh(out_mean), self.std_of(out_std)

    def numpy_sampler(self, rng: np.random.Generator, live: bool = False, log_prob: bool = True):
        """`sample` as a NumPy function of a (B, obs) or (obs,) array, the noise drawn from rng.

        Without `log_prob` (acting) the log-prob is not computed and comes back as None.
        """
        members = [numpy_member(self.net, m, live) for m in range(self.net.members)]

        @np.errstate(invalid="ignore", over="ignore")  # a diverged actor: the loop's check stops it
        def draw(s: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
            out_mean, out_std = self.heads([net(s) for net in members])
            noise = rng.standard_normal(out_mean.shape, dtype=np.float32)
            if self.squashed:
                mean, std = out_mean, np.exp(np.clip(out_std, -20.0, 2.0))
            else:
                mean = np.tanh(out_mean)
                std = self.numpy_std_of(out_std)
            u = mean + std * noise
            a = np.tanh(u) if self.squashed else (np.clip(u, -1.0, 1.0) if self.clip else u)
            if not log_prob:
                return a, None
            if self.clipped_log_prob:
                t = (torch.from_numpy(np.asarray(x, dtype=np.float32)) for x in (u, noise, mean, std))
                return a, clipped_normal_log_prob(*t).numpy()
            logp = (-0.5 * noise ** 2 - np.log(std) - LOG_SQRT_2PI).sum(-1)
            if self.squashed:
                logp = logp - (2.0 * (math.log(2.0) - u - np.logaddexp(0.0, -2.0 * u))).sum(-1)
            return a, logp
        return draw

    def sample(self, s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Reparameterised a ~ pi(.|s) and log pi(a|s) of that action, summed over action dims
        (the critic target's entropy term, which carries no gradient)."""
        mean, std = self.distribution(s)
        noise = torch.randn_like(mean)
        return self.action_and_log_prob(mean, std, noise)

    def objective_sample(self, s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Reparameterised a ~ pi(.|s) and the log-prob term that Eq. (16) and J(alpha) differentiate:
        for the clipped Normal an expectation, E[log pi(.|s)], not the sampled action's log-prob.

        For the clipped Normal that term is E[log pi(.|s)] in closed form: the pathwise gradient of
        the sampled log-prob misses the moving jump at the bounds (docs/REPRODUCTION.md 8). Elsewhere it is the
        sampled log pi(a|s), a smooth function of the noise, whose pathwise gradient is unbiased.
        """
        mean, std = self.distribution(s)
        noise = torch.randn_like(mean)
        if self.clipped_log_prob:  # the sampled log-prob is not needed: only its expectation
            return (mean + std * noise).clamp(-1.0, 1.0), clipped_normal_expected_log_prob(mean, std)
        return self.action_and_log_prob(mean, std, noise)

    def action_and_log_prob(self, mean: torch.Tensor, std: torch.Tensor,
                            noise: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The action for this noise and its log-prob, summed over action dims."""
        u = mean + std * noise
        if self.clipped_log_prob:
            return u.clamp(-1.0, 1.0), clipped_normal_log_prob(u, noise, mean, std)
        logp = (-0.5 * noise.pow(2) - std.log() - LOG_SQRT_2PI).sum(-1)
        if not self.squashed:
            return (u.clamp(-1.0, 1.0) if self.clip else u), logp
        a = torch.tanh(u)
        # log(1 - tanh(u)^2) in a numerically stable form
        logp = logp - (2.0 * (math.log(2.0) - u - F.softplus(-2.0 * u))).sum(-1)
        return a, logp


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
