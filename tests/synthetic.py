"""Synthetic eval.csv files with known values, for the analysis tests."""
from __future__ import annotations

import csv
from pathlib import Path

from analysis.load import COLUMNS


def write_run(results: Path, algo: str, env: str, seed: int, steps, returns, profile: str = "smoke",
              phases=None, done: bool = True, **columns) -> Path:
    """One run's eval.csv, and its DONE unless `done` is False (an unfinished or failed run)."""
    folder = Path(results) / profile / algo / env / f"seed_{seed}"
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "eval.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
        w.writeheader()
        for i, (step, ret) in enumerate(zip(steps, returns)):
            row = {c: "" for c in COLUMNS}
            row.update(algo=algo, env=env, seed=seed, step=step, return_mean=ret,
                       phase=(phases[i] if phases else "online"), return_std=1.0, return_min=ret - 1,
                       return_max=ret + 1, length_mean=100, wall_time_s=i, sps=100)
            for name, values in columns.items():
                row[name] = values[i]
            w.writerow(row)
    if done:
        (folder / "DONE").write_text("{}\n")
    return folder / "eval.csv"
