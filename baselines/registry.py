"""Agent classes by the `agent` config key; sweeps/algorithms.yaml maps algorithm names onto them."""
from __future__ import annotations

from pathlib import Path

from mave.agent import MAVE
from mave.config import Config
from mave.loop import Trainer

from .brac import BRAC
from .mbpo import MBPO
from .sac import SAC
from .td3 import TD3

AGENTS = {"mave": MAVE, "sac": SAC, "td3": TD3, "brac": BRAC, "mbpo": MBPO}
EXTERNAL = ("sb3-sac", "sb3-td3")  # Stable-Baselines3's own implementations, in their own loop


def make_run(cfg: Config, run_dir: Path):
    """The object whose run() trains cfg into run_dir."""
    if cfg.agent in EXTERNAL:
        from .sb3 import SB3Run  # imports stable-baselines3 only when asked for
        return SB3Run(cfg, run_dir)
    return Trainer(cfg, run_dir, AGENTS[cfg.agent])
