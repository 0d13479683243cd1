"""Loading the paper grid's CSVs: Figure 2's 8 algorithms x 5 tasks x 10 seeds, 3M steps evaluated
every 500 (6,000 rows a run, 2.4M rows), written synthetically, then timed through load_runs."""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

ALGOS = ["mave-lin", "mave", "mave-lin-offline", "mave-offline", "sac", "td3", "brac", "mbpo"]
TASKS = ["Ant-v5", "HalfCheetah-v5", "Hopper-v5", "Walker2d-v5", "Humanoid-v5"]


def write_paper_grid(root: Path, seeds: int = 10, evaluations: int = 6000, algos=ALGOS, tasks=TASKS) -> int:
    """eval.csv, config.json and DONE for every run, with plausible values in every column."""
    from analysis.load import COLUMNS
    rng = np.random.default_rng(0)
    steps = np.arange(1, evaluations + 1) * 500
    n = 0
    for algo in algos:
        for env in tasks:
            for seed in range(seeds):
                folder = root / "paper" / algo / env / f"seed_{seed}"
                folder.mkdir(parents=True)
                ret = np.cumsum(rng.normal(1.0, 5.0, evaluations))
                cols = {c: np.full(evaluations, "", dtype=object) for c in COLUMNS}
                cols.update(algo=algo, env=env, seed=str(seed), phase="online")
                for c in ("return_mean", "return_std", "return_min", "return_max", "length_mean", "critic_loss",
                          "actor_loss", "wall_time_s", "sps", "policy_std", "q_bias"):
                    cols[c] = np.char.mod("%.6g", ret if c.startswith("return") else rng.random(evaluations))
                cols["step"] = steps.astype(str)
                table = np.column_stack([np.broadcast_to(np.asarray(cols[c], dtype=object), evaluations)
                                         for c in COLUMNS])
                body = "\n".join(",".join(row) for row in table)
                (folder / "eval.csv").write_text(",".join(COLUMNS) + "\n" + body + "\n")
                (folder / "config.json").write_text('{"config": {"t1": 1000000, "total_steps": 3000000}}\n')
                (folder / "DONE").write_text("{}\n")
                n += 1
    return n


def measure_loading(seeds: int = 10) -> dict:
    from analysis.load import load_runs
    with tempfile.TemporaryDirectory(prefix="mave-load-") as tmp:
        runs = write_paper_grid(Path(tmp), seeds)
        start = time.perf_counter()
        df = load_runs(Path(tmp), "paper", strict=True)
        seconds = time.perf_counter() - start
    return {"runs": runs, "rows": len(df), "seconds": seconds}


if __name__ == "__main__":
    print(measure_loading())
