"""Agent classes by the `agent` config key; sweeps/algorithms.yaml maps algorithm names onto them."""
from __future__ import annotations

from mave.agent import MAVE

from .sac import SAC

AGENTS = {"mave": MAVE, "sac": SAC}
