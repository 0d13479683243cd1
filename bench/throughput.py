"""Steps per second of one algorithm on one task, after warm-up, through the real training loop.

Each measurement is a real run (Trainer or SB3's loop) of `warmup + 2 steps` steps with an
evaluation every `steps` steps; the last eval.csv row's `sps` covers exactly the second block of
`steps` after warm-up, and excludes evaluation time, as every run's `sps` column does. The first
block pays for compiling the update (`compile`), as SBX's does for XLA (sbx_ref.py); every
algorithm is timed the same way.
"""
from __future__ import annotations

import csv
import os
import tempfile
from pathlib import Path


def measure(algo: str, env: str, warmup: int, steps: int, sets: dict | None = None) -> dict:
    """Train `algo` on `env` for warmup + 2 steps steps on one thread; its steps/s over the last steps."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from baselines.registry import make_run
    from sweeps.spec import build_config

    total = warmup + 2 * steps
    overrides = {"warmup_steps": warmup, "eval_interval": steps, "checkpoint_every": 10 * total,
                 "eval_episodes": 1, "qbias_episodes": 0, **(sets or {})}
    cfg = build_config(algo, env, seed=0, profile="paper", steps=total, overrides=overrides)
    with tempfile.TemporaryDirectory(prefix="mave-bench-") as tmp:
        make_run(cfg, Path(tmp)).run()
        with open(Path(tmp) / "eval.csv", newline="") as f:
            last = list(csv.DictReader(f))[-1]
    return {"algo": algo, "env": env, "steps": steps, "sps": float(last["sps"])}
