"""`make bench-plan`: one shorter throughput measurement per (algorithm, task) of the paper grid that
`make bench`'s pairs leave out, so `make plan` can cost Figures 2 and 4 on every task.

Each cell is one run of `measure` (bench/throughput.py: the paper profile, warm-up, then twice
`steps` steps timed over the second), alone, one torch thread; a single run varies 20-30% here
from minute to minute, which the record says. The cells go into docs/BENCHMARKS.json under
"plan" (the pairs are left as they are) and a marked section of docs/BENCHMARKS.md.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

from mave.runlog import atomic_write
from sweeps.cost import rates_of

from .report import machine, write
from .throughput import measure

ROOT = Path(__file__).resolve().parent.parent
# every agent of Figures 2 and 4 (the mave-lin and -offline variants run MAVE's update)
PLAN_ALGOS = ("sac", "td3", "brac", "mave", "mbpo")
PLAN_TASKS = ("Ant-v5", "HalfCheetah-v5", "Hopper-v5", "Walker2d-v5", "Humanoid-v5")
START, END = "<!-- bench-plan:start -->", "<!-- bench-plan:end -->"


def missing_cells(record: dict, algos, tasks) -> list[tuple[str, str]]:
    """(algo, env) cells that neither the pairs nor an earlier plan measurement hold."""
    have = rates_of(record)
    return [(a, e) for e in tasks for a in algos if (a, e) not in have]


def merged(record: dict, cells: list[dict]) -> dict:
    """The record with `cells` in its "plan" list, replacing earlier ones of the same (algo, env)."""
    new = {(c["algo"], c["env"]) for c in cells}
    kept = [c for c in record.get("plan", []) if (c["algo"], c["env"]) not in new]
    return {**record, "plan": kept + cells}


def section(cells: list[dict], steps: int, warmup: int) -> str:
    lines = [START, "", f"Plan cells, measured {datetime.date.today()} by `make bench-plan` on: {machine()}. One run "
             f"each ({warmup} warm-up steps, then twice {steps} steps timed over the second), alone, one torch "
             "thread: a single run here varies 20-30%, so read each as +-25%. `make plan` uses a pair's "
             "number where `make bench` measured one, these elsewhere.", "",
             "| task | algorithm | steps/s |", "|---|---|---:|"]
    lines += [f"| {c['env']} | {c['algo']} | {c['sps']:.1f} |" for c in sorted(cells, key=lambda c: (c["env"], c["algo"]))]
    return "\n".join(lines + ["", END])


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m bench.plan_rates", description=__doc__.splitlines()[0])
    p.add_argument("--algos", default=",".join(PLAN_ALGOS))
    p.add_argument("--tasks", default=",".join(PLAN_TASKS))
    p.add_argument("--warmup", type=int, default=5000)
    p.add_argument("--steps", type=int, default=500)
    p.add_argument("--all", action="store_true", help="measure every cell, not only those without a number")
    p.add_argument("--record", default=str(ROOT / "docs" / "BENCHMARKS.json"))
    args = p.parse_args(argv)
    record_path = Path(args.record)
    record = json.loads(record_path.read_text()) if record_path.exists() else {}
    algos, tasks = [a for a in args.algos.split(",") if a], [t for t in args.tasks.split(",") if t]
    unknown = sorted(set(algos) - set(PLAN_ALGOS))
    if unknown:
        sys.exit(f"error: --algos: no plan cell for {', '.join(unknown)}; choose from {', '.join(PLAN_ALGOS)}")
    cells = [(a, e) for e in tasks for a in algos] if args.all else missing_cells(record, algos, tasks)
    os.environ["OMP_NUM_THREADS"] = "1"
    measured = []
    with ProcessPoolExecutor(max_workers=1, mp_context=get_context("spawn")) as pool:
        for algo, env in cells:
            print(f"{env}: {algo} ...", flush=True)
            out = pool.submit(measure, algo, env, args.warmup, args.steps).result()
            measured.append({"algo": algo, "env": env, "sps": out["sps"]})
            print(f"  {out['sps']:.1f} steps/s", flush=True)
            record = merged(record, measured[-1:])  # kept after every cell: a stopped run loses one
            atomic_write(record_path, json.dumps(record, indent=1) + "\n")
    write(record_path.with_suffix(".md"), (section(record.get("plan", []), args.steps, args.warmup), START, END))
    print(f"{len(measured)} cells measured into {record_path}")


if __name__ == "__main__":
    main()
