"""A preallocated FIFO replay buffer R of (s, a, r, s', not_done) on the agent's device."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch


class Batch(NamedTuple):
    s: torch.Tensor
    a: torch.Tensor
    r: torch.Tensor
    s_next: torch.Tensor
    not_done: torch.Tensor  # 1 - terminated; time-limit truncation still bootstraps (DESIGN 6.6)


class ReplayBuffer:
    def __init__(self, obs_dim: int, act_dim: int, capacity: int, device: str = "cpu"):
        self.capacity = capacity
        self.device = torch.device(device)
        self.s = torch.zeros(capacity, obs_dim, device=self.device)
        self.a = torch.zeros(capacity, act_dim, device=self.device)
        self.r = torch.zeros(capacity, device=self.device)
        self.s_next = torch.zeros(capacity, obs_dim, device=self.device)
        self.not_done = torch.zeros(capacity, device=self.device)
        self.ptr = 0
        self.size = 0

    def add(self, s: np.ndarray, a: np.ndarray, r: float, s_next: np.ndarray, terminated: bool) -> None:
        i = self.ptr
        self.s[i] = torch.as_tensor(s)
        self.a[i] = torch.as_tensor(a)
        self.r[i] = float(r)
        self.s_next[i] = torch.as_tensor(s_next)
        self.not_done[i] = 0.0 if terminated else 1.0
        self.ptr = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def add_batch(self, s: torch.Tensor, a: torch.Tensor, r: torch.Tensor, s_next: torch.Tensor,
                  terminated: torch.Tensor) -> None:
        """Append many transitions at once (model rollouts), overwriting the oldest when full."""
        n = len(s)
        if n > self.capacity:
            s, a, r, s_next, terminated = s[-self.capacity:], a[-self.capacity:], r[-self.capacity:], \
                s_next[-self.capacity:], terminated[-self.capacity:]
            n = self.capacity
        idx = (self.ptr + torch.arange(n, device=self.device)) % self.capacity
        self.s[idx], self.a[idx], self.r[idx], self.s_next[idx] = s, a, r, s_next
        self.not_done[idx] = 1.0 - terminated.float()
        self.ptr = int((self.ptr + n) % self.capacity)
        self.size = min(self.size + n, self.capacity)

    def sample(self, batch_size: int, generator: torch.Generator) -> Batch:
        idx = torch.randint(0, self.size, (batch_size,), generator=generator, device=self.device)
        return Batch(self.s[idx], self.a[idx], self.r[idx], self.s_next[idx], self.not_done[idx])

    def state_dict(self) -> dict:
        n = self.size
        return {"ptr": self.ptr, "size": n, "s": self.s[:n].clone(), "a": self.a[:n].clone(),
                "r": self.r[:n].clone(), "s_next": self.s_next[:n].clone(),
                "not_done": self.not_done[:n].clone()}

    def load_state_dict(self, state: dict) -> None:
        n = state["size"]
        for name in ("s", "a", "r", "s_next", "not_done"):
            getattr(self, name)[:n] = state[name].to(self.device)
        self.ptr, self.size = state["ptr"], n
