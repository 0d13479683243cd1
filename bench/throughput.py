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


def bench_config(algo: str, env: str, warmup: int, steps: int, sets: dict | None = None):
    """The config a benchmark trains: the paper profile for warmup + 2 steps steps, an evaluation
    every `steps`, and exactly `warmup` random steps for every algorithm, a preset's warmup_scale
    (sac-ref's 2, td3-ref's 5, and the SB3 rows that inherit them) set back to 1: both sides of a
    row then time the same phase of the run."""
    from sweeps.spec import build_config

    total = warmup + 2 * steps
    overrides = {"warmup_steps": warmup, "warmup_scale": 1.0, "eval_interval": steps, "checkpoint_every": 10 * total,
                 "eval_episodes": 1, "qbias_episodes": 0, **(sets or {})}
    return build_config(algo, env, seed=0, profile="paper", steps=total, overrides=overrides)


def measure(algo: str, env: str, warmup: int, steps: int, sets: dict | None = None) -> dict:
    """Train `algo` on `env` for warmup + 2 steps steps on one thread; its steps/s over the last steps."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from baselines.registry import make_run

    cfg = bench_config(algo, env, warmup, steps, sets)
    with tempfile.TemporaryDirectory(prefix="mave-bench-") as tmp:
        make_run(cfg, Path(tmp)).run()
        with open(Path(tmp) / "eval.csv", newline="") as f:
            last = list(csv.DictReader(f))[-1]
    return {"algo": algo, "env": env, "steps": steps, "sps": float(last["sps"])}
