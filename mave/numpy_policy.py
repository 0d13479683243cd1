"""The behaviour path in NumPy: a net's member as a NumPy function, and each Gaussian policy's
sampler, for acting and evaluation, where a batch of one state would cost more in torch's per-op
overhead than in arithmetic. tests/test_nets.py holds each equal to its torch `sample`."""
from __future__ import annotations

import math

import numpy as np
import torch

from .clipped_normal import LOG_SQRT_2PI, clipped_normal_log_prob


def numpy_member(mlp, member: int, live: bool = False):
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


def clipped_normal_sampler(policy, rng: np.random.Generator, live: bool = False, log_prob: bool = True):
    """`ClippedNormalPolicy.sample` as a NumPy function of a (B, obs) or (obs,) array, the noise
    drawn from rng; without `log_prob` (acting) the log-prob comes back as None."""
    members = [numpy_member(policy.net, m, live) for m in range(policy.net.members)]

    @np.errstate(invalid="ignore", over="ignore")  # a diverged actor: the loop's check stops it
    def draw(s: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        out_mean, out_std = policy.heads([net(s) for net in members])
        noise = rng.standard_normal(out_mean.shape, dtype=np.float32)
        mean, std = np.tanh(out_mean), numpy_std_of(policy, out_std)
        u = mean + std * noise
        a = np.clip(u, -1.0, 1.0) if policy.clip else u
        if not log_prob:
            return a, None
        if policy.clipped_log_prob:
            t = (torch.from_numpy(np.asarray(x, dtype=np.float32)) for x in (u, noise, mean, std))
            return a, clipped_normal_log_prob(*t).numpy()
        return a, (-0.5 * noise ** 2 - np.log(std) - LOG_SQRT_2PI).sum(-1)
    return draw


def numpy_std_of(policy, out_std: np.ndarray) -> np.ndarray:
    """`ClippedNormalPolicy.std_of` in NumPy."""
    if policy.std_bound == "sigmoid":
        return policy.min_std + (policy.max_std - policy.min_std) / (1.0 + np.exp(-out_std))
    std = np.sqrt(np.logaddexp(0.0, out_std) + policy.min_std ** 2) if policy.softplus_variance \
        else np.logaddexp(0.0, out_std) + policy.min_std
    return np.minimum(std, policy.max_std) if policy.std_bound == "clamp" else std


def squashed_sampler(policy, rng: np.random.Generator, live: bool = False, log_prob: bool = True):
    """`SquashedGaussianPolicy.sample` as a NumPy function (see `clipped_normal_sampler`)."""
    members = [numpy_member(policy.net, m, live) for m in range(policy.net.members)]

    @np.errstate(invalid="ignore", over="ignore")
    def draw(s: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        out_mean, out_std = policy.heads([net(s) for net in members])
        noise = rng.standard_normal(out_mean.shape, dtype=np.float32)
        mean, std = out_mean, np.exp(np.clip(out_std, -20.0, 2.0))
        u = mean + std * noise
        a = np.tanh(u)
        if not log_prob:
            return a, None
        logp = (-0.5 * noise ** 2 - np.log(std) - LOG_SQRT_2PI).sum(-1)
        return a, logp - (2.0 * (math.log(2.0) - u - np.logaddexp(0.0, -2.0 * u))).sum(-1)
    return draw
