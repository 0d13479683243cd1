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
    not_done: torch.Tensor  # 1 - terminated; time-limit truncation still bootstraps (docs/REPRODUCTION.md 6)


class ReplayBuffer:
    FIELDS = ("s", "a", "r", "s_next", "not_done")

    def __init__(self, obs_dim: int, act_dim: int, capacity: int, device: str = "cpu"):
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.device = torch.device(device)
        self.allocate(capacity)

    def allocate(self, capacity: int) -> None:
        """Empty storage for `capacity` transitions."""
        self.capacity = capacity
        self.s = torch.zeros(capacity, self.obs_dim, device=self.device)
        self.a = torch.zeros(capacity, self.act_dim, device=self.device)
        self.r = torch.zeros(capacity, device=self.device)
        self.s_next = torch.zeros(capacity, self.obs_dim, device=self.device)
        self.not_done = torch.zeros(capacity, device=self.device)
        # on CPU, NumPy views of the same storage: a row written from NumPy costs a microsecond, where
        # torch's indexing costs several (one environment step writes five)
        self.host = [getattr(self, name).numpy() for name in self.FIELDS] if self.device.type == "cpu" else None
        self.ptr = 0
        self.size = 0

    def chronological(self) -> torch.Tensor:
        """Indices of the stored transitions, oldest first."""
        start = self.ptr if self.size == self.capacity else 0
        return (start + torch.arange(self.size, device=self.device)) % self.capacity

    def resize(self, capacity: int) -> None:
        """A new capacity that keeps the newest transitions (all of them when they fit), as MBPO
        reallocates its model pool when the rollout length changes."""
        if capacity == self.capacity:
            return
        kept = self.chronological()[-capacity:]
        old = {name: getattr(self, name)[kept] for name in self.FIELDS}
        self.allocate(capacity)
        for name, values in old.items():
            getattr(self, name)[: len(kept)] = values
        self.size = len(kept)
        self.ptr = self.size % capacity

    def add(self, s: np.ndarray, a: np.ndarray, r: float, s_next: np.ndarray, terminated: bool) -> None:
        i = self.ptr
        row = (s, a, float(r), s_next, 0.0 if terminated else 1.0)
        if self.host is not None:
            for store, value in zip(self.host, row):
                store[i] = value
        else:
            for name, value in zip(self.FIELDS, row):
                getattr(self, name)[i] = torch.as_tensor(value)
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
        # index_select: the same rows as self.s[idx] at half the cost of advanced indexing
        return Batch(*(torch.index_select(getattr(self, name), 0, idx) for name in self.FIELDS))

    def state_dict(self) -> dict:
        n = self.size
        return {"ptr": self.ptr, "size": n, "capacity": self.capacity,
                **{name: getattr(self, name)[:n].clone() for name in self.FIELDS}}

    def load_state_dict(self, state: dict) -> None:
        if state["capacity"] != self.capacity:  # MBPO's model buffer may have been resized
            self.allocate(state["capacity"])
        n = state["size"]
        for name in self.FIELDS:
            getattr(self, name)[:n] = state[name].to(self.device)
        self.ptr, self.size = state["ptr"], n
