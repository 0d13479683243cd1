"""MBPO's probabilistic ensemble (Janner et al., 2019): E Gaussian nets over (s' - s, r), the
authors' initialisation and input scaler (jannerm/mbpo mbpo/models/fc.py, bnn.py, utils.py)."""
from __future__ import annotations

import math

import torch
from torch import nn
from torch.nn import functional as F

from mave.nets import BatchedMLP


def mbpo_init_(net: BatchedMLP) -> None:
    """The authors' initialisation (mbpo/models/fc.py, construct_vars): weights from a normal of std
    1/(2 sqrt(fan_in)) truncated at two stds (tf.truncated_normal_initializer), biases zero."""
    with torch.no_grad():
        for layer in net.layers:
            std = 1.0 / (2.0 * math.sqrt(layer.weight.shape[1]))
            nn.init.trunc_normal_(layer.weight, std=std, a=-2.0 * std, b=2.0 * std)
            layer.bias.zero_()


def input_scale(x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Mean and std of the model's inputs as the authors' scaler fits them (mbpo/models/utils.py,
    TensorStandardScaler.fit): np.std (ddof 0), a std below 1e-12 set to 1."""
    std = x.std(0, correction=0)
    return x.mean(0), torch.where(std < 1e-12, torch.ones_like(std), std)


class GaussianEnsemble(nn.Module):
    """E nets (s, a) -> N(mean, var) over (s' - s, r), with MBPO's soft-bounded log-variance."""

    def __init__(self, members: int, obs_dim: int, act_dim: int, hidden: int, elites: int,
                 depth: int = 2, activation: str = "relu", weight_decay: tuple[float, ...] = (),
                 init: str = "torch"):
        super().__init__()
        self.out_dim = obs_dim + 1
        self.net = BatchedMLP(members, obs_dim + act_dim, 2 * self.out_dim, hidden, depth, activation)
        if init == "mbpo":
            mbpo_init_(self.net)
        self.weight_decay = weight_decay  # per layer, on the weights (not biases), as MBPO's FC layers
        self.max_logvar = nn.Parameter(torch.full((self.out_dim,), 0.5))
        self.min_logvar = nn.Parameter(torch.full((self.out_dim,), -10.0))
        self.register_buffer("in_mean", torch.zeros(obs_dim + act_dim))
        self.register_buffer("in_std", torch.ones(obs_dim + act_dim))
        self.register_buffer("elites", torch.arange(elites))  # the members used for prediction

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        out = self.net((x - self.in_mean) / self.in_std)
        mean, logvar = out[..., : self.out_dim], out[..., self.out_dim:]
        logvar = self.max_logvar - F.softplus(self.max_logvar - logvar)
        logvar = self.min_logvar + F.softplus(logvar - self.min_logvar)
        return mean, logvar

    def nll(self, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        """Gaussian negative log-likelihood per member, plus MBPO's log-variance bound penalty."""
        mean, logvar = self(x)
        per_member = (((mean - y).pow(2) * torch.exp(-logvar)) + logvar).mean((-1, -2))
        return per_member.sum() + 0.01 * (self.max_logvar.sum() - self.min_logvar.sum()) + self.decay_penalty()

    def decay_penalty(self) -> torch.Tensor | float:
        """sum over layers of decay * ||W||^2 / 2 (tf.nn.l2_loss), all members together."""
        return sum(d * 0.5 * layer.weight.pow(2).sum()
                   for d, layer in zip(self.weight_decay, self.net.layers) if d)
