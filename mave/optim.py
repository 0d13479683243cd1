"""The optimiser every net here uses."""
from __future__ import annotations

import torch


def adam(params, lr: float) -> torch.optim.Adam:
    """Adam with the fused kernel: one call per step rather than a dozen ops per tensor.

    Fused and unfused Adam agree to float rounding (tests/test_speed.py).
    """
    return torch.optim.Adam(params, lr=lr, fused=True)
