"""`make bench-plan`'s second part: seconds per model update of `mbpo`'s fit, per task, for `make plan`.

`make bench` times mbpo's steps right after warm-up, where a fit on a few thousand rows takes a few
hundred updates; later every fit runs its cap (`mbpo_max_updates`, 5,000 at the paper profile)
every `mbpo_train_every` steps, and that dominates: on Hopper-v5 the evidence grid's mbpo ran
25 steps/s at 15k steps and 3.5-5 from 70k, where the bench gave 18.5. Here one fit of `updates`
updates (its holdout checks included) runs on `rows` uniform-random transitions of the task, in a
fresh process on one thread, once to warm up and once timed. `make plan` then prices an mbpo step
as the bench's plus the fits at their cap (sweeps/cost.py), an upper bound early in a run.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

from mave.runlog import atomic_write

from .report import machine, write

ROOT = Path(__file__).resolve().parent.parent
TASKS = ("Ant-v5", "HalfCheetah-v5", "Hopper-v5", "Walker2d-v5", "Humanoid-v5")
START, END = "<!-- bench-fit:start -->", "<!-- bench-fit:end -->"


def measure(env: str, updates: int, rows: int) -> dict:
    """Seconds per update of one mbpo model fit on `env` (paper profile) over `rows` random transitions."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from baselines.registry import make_run
    from sweeps.spec import build_config

    cfg = build_config("mbpo", env, seed=0, profile="paper", steps=rows,
                       overrides={"warmup_steps": rows, "mbpo_max_updates": updates, "mbpo_patience": 10**9})
    with tempfile.TemporaryDirectory(prefix="mave-bench-fit-") as tmp:
        trainer = make_run(cfg, Path(tmp))  # its one thread and flushed denormals, as a run has
        for trainer.t in range(rows):  # the run's own warm-up: uniform-random actions into its buffer
            trainer.collect()
        trainer.agent.train_model(trainer.buffer, trainer.sampler)  # warm: first allocations
        start = time.perf_counter()
        trainer.agent.train_model(trainer.buffer, trainer.sampler)
        seconds = time.perf_counter() - start
    return {"env": env, "updates": updates, "rows": rows, "update_s": seconds / updates,
            "date": str(datetime.date.today())}


def merged(record: dict, fits: list[dict]) -> dict:
    """The record with `fits` under "mbpo_fit", replacing earlier ones of the same task."""
    new = {f["env"] for f in fits}
    return {**record, "mbpo_fit": [f for f in record.get("mbpo_fit", []) if f["env"] not in new] + fits}


def section(fits: list[dict]) -> str:
    lines = [START, "", f"mbpo's model fit, measured by `make bench-plan` (bench/model_fit.py) on: {machine()}. "
             "One fit a task, timed after a first one, on uniform-random transitions, one thread; `make plan` "
             "adds the fits at their cap to the bench's mbpo rate (a single run here varies 20-30%).", "",
             "| task | rows | updates | ms per update | date |", "|---|---:|---:|---:|---|"]
    lines += [f"| {f['env']} | {f['rows']:,} | {f['updates']:,} | {1e3 * f['update_s']:.2f} | {f['date']} |"
              for f in sorted(fits, key=lambda f: f["env"])]
    return "\n".join(lines + ["", END])


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m bench.model_fit", description=__doc__.splitlines()[0])
    p.add_argument("--tasks", default=",".join(TASKS))
    p.add_argument("--updates", type=int, default=300, help="updates of the timed fit")
    p.add_argument("--rows", type=int, default=20_000, help="random transitions it fits")
    p.add_argument("--record", default=str(ROOT / "docs" / "BENCHMARKS.json"))
    args = p.parse_args(argv)
    if args.updates < 1 or args.rows < 1000:
        raise SystemExit("error: --updates must be positive and --rows at least 1000")
    record_path = Path(args.record)
    record = json.loads(record_path.read_text()) if record_path.exists() else {}
    os.environ["OMP_NUM_THREADS"] = "1"
    with ProcessPoolExecutor(max_workers=1, mp_context=get_context("spawn"), max_tasks_per_child=1) as pool:
        for env in [t for t in args.tasks.split(",") if t]:
            print(f"{env}: mbpo model fit ...", flush=True)
            fit = pool.submit(measure, env, args.updates, args.rows).result()
            print(f"  {1e3 * fit['update_s']:.2f} ms per update", flush=True)
            record = merged(record, [fit])  # kept after every task: a stopped run loses one
            atomic_write(record_path, json.dumps(record, indent=1) + "\n")
    write(record_path.with_suffix(".md"), (section(record.get("mbpo_fit", [])), START, END))


if __name__ == "__main__":
    main()
