"""Agent classes by the `agent` config key; sweeps/algorithms.yaml maps algorithm names onto them."""
from __future__ import annotations

from mave.agent import MAVE

from .brac import BRAC
from .mbpo import MBPO
from .sac import SAC
from .td3 import TD3

AGENTS = {"mave": MAVE, "sac": SAC, "td3": TD3, "brac": BRAC, "mbpo": MBPO}
