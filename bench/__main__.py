"""`python -m bench`: throughput pairs on each task, then evaluation cost, into docs/BENCHMARKS.md.

Each measurement runs in a fresh process of its own under this one (SBX's in its own environment,
bench/sbx_ref.py), one at a time and on one thread:
two jobs side by side on this 2-vCPU machine slow each other by up to half, and by how much
depends on the partner. A ratio is taken between the two runs of one pair, measured back to back.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

from mave.envs import check_env_id
from mave.errors import EnvError
from mave.runlog import atomic_write, cpu_kind

from . import sbx_ref
from .evaluation import measure_eval
from .loading import measure_loading
from .products import END as PRODUCTS_END, START as PRODUCTS_START, measure_products
from .products import merged as products_merged, render as render_products
from .report import END, GOALS_END, GOALS_START, PAIRS, START, goals, merged, render, what_runs, write
from .throughput import measure

ROOT = Path(__file__).resolve().parent.parent
CORE = 0  # every measurement runs on this core alone


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m bench", description=__doc__.splitlines()[0])
    p.add_argument("--tasks", default="Hopper-v5,Humanoid-v5", help="tasks for throughput")
    p.add_argument("--eval-tasks", default="Hopper-v5,Humanoid-v5,HalfCheetah-v5,Ant-v5,Walker2d-v5",
                   help="tasks for the evaluation cost")
    p.add_argument("--warmup", type=int, default=5000, help="random steps first (Table 1's warm-up)")
    p.add_argument("--steps", type=int, default=500, help="timed steps after warm-up")
    p.add_argument("--repeats", type=int, default=2, help="runs of each algorithm per pair, "
                   "alternating which goes first (2: ours, theirs, theirs, ours)")
    p.add_argument("--algos", default="", help="only the rows whose 'ours' is one of these (comma-separated; "
                   "default all: " + ",".join(dict.fromkeys(p[0] for p in PAIRS)) + ")")
    p.add_argument("--sbx-python", default=str(ROOT / ".venv-sbx" / "bin" / "python"),
                   help="the interpreter of SBX's own environment (make bench builds .venv-sbx)")
    p.add_argument("--out", default=str(ROOT / "docs" / "BENCHMARKS.md"))
    args = p.parse_args(argv)
    if args.steps <= 0 or args.warmup < 0 or args.warmup % args.steps:
        sys.exit("error: --steps must be positive and divide --warmup (the last evaluation then "
                 "covers only the timed steps)")
    if args.repeats < 1:
        sys.exit("error: --repeats must be at least 1")
    tasks = [t for t in args.tasks.split(",") if t]
    args.algos = [a for a in args.algos.split(",") if a]
    unknown = sorted(set(args.algos) - {p[0] for p in PAIRS})
    if unknown:
        sys.exit(f"error: --algos: no bench row for {', '.join(unknown)}")
    eval_tasks = [t for t in args.eval_tasks.split(",") if t]
    try:
        for env in tasks + eval_tasks:
            check_env_id(env)
    except EnvError as err:
        sys.exit(f"error: {err}")
    os.environ["OMP_NUM_THREADS"] = "1"  # inherited by the workers
    sbx_alone = sbx_ref.available(args.sbx_python)
    sbx_control = sbx_ref.available(sys.executable)  # the same script in the project's environment
    pairs, skipped, controls = [], [], []
    # a fresh process for every measurement, none in one that an earlier run has used, each on one
    # core (the same one), so a reference that starts threads gets no more of the machine than ours
    with ProcessPoolExecutor(max_workers=1, mp_context=get_context("spawn"), max_tasks_per_child=1,
                             initializer=sbx_ref.pin, initargs=(CORE,)) as pool:
        for env in tasks:
            for ours, reference, _, _ in PAIRS:
                if args.algos and ours not in args.algos:
                    continue
                if sbx_ref.is_sbx(reference) and not sbx_alone:
                    skipped.append(f"{env}: {ours} against {reference}")
                    print(f"{env}: SBX skipped (no SBX environment at {args.sbx_python}; make bench builds it)",
                          flush=True)
                    continue
                print(f"{env}: {ours} against {reference} ...", flush=True)
                pair, control = measure_pair(pool, env, ours, reference, args, sbx_control)
                pairs.append(pair)
                controls += [control] if control else []
                print(f"  {pair[0]['runs']} vs {pair[1]['runs']} steps/s"
                      + (f" (SBX in the project's environment: {control['control']})" if control else ""),
                      flush=True)
        found_products = pool.submit(measure_products).result()  # the limit the rows run against
        evals = []
        for env in eval_tasks:
            print(f"{env}: evaluation cost ...", flush=True)
            evals.append(pool.submit(measure_eval, env).result())
    print("loading the paper grid's CSVs ...", flush=True)
    # in a fresh process, as `make figures` loads them; one that has trained holds memory that slows
    # the loader's large allocations (docs/BENCHMARKS.md)
    with ProcessPoolExecutor(max_workers=1, mp_context=get_context("spawn")) as pool:
        loading = pool.submit(measure_loading).result()
    out = Path(args.out)
    # the raw numbers beside the page: this run's rows replace the same rows of the record, and
    # every other row (a run of some rows or tasks) and bench-plan's cells stay
    record_path = out.with_suffix(".json")
    record = merged(json.loads(record_path.read_text()) if record_path.exists() else {},
                    pairs, evals, loading, controls)
    record = products_merged(record, found_products)
    text = render(record["pairs"], record["evaluations"], args, record["loading"], skipped, record["sbx_controls"])
    print(text)
    write(out, (text, START, END), (goals(record["pairs"]), GOALS_START, GOALS_END),
          (render_products(record["products"]), PRODUCTS_START, PRODUCTS_END))
    atomic_write(record_path, json.dumps(record, indent=1) + "\n")  # make plan reads it


def measure_pair(pool, env: str, ours: str, reference: str, args, sbx_control: bool) -> tuple[tuple, dict | None]:
    """One row: `args.repeats` runs of each side, alternating which goes first so drift hits both
    alike; an SBX run is followed at once by the control (the same script in the project's
    environment) when that can run. Returns the pair's two rows and the control, if any."""
    runs, found, cores = {ours: [], reference: [], "control": []}, {}, []
    for r in range(args.repeats):
        for algo in (ours, reference) if r % 2 == 0 else (reference, ours):
            if not sbx_ref.is_sbx(algo):
                name, sets = what_runs(algo)
                runs[algo].append(pool.submit(measure, name, env, args.warmup, args.steps, sets).result()["sps"])
                continue
            pythons = [args.sbx_python] + ([sys.executable] if sbx_control else [])
            for key, python in zip((algo, "control"), pythons):
                out = sbx_ref.run_alone(python, env, args.warmup, args.steps, sbx_settings(ours, env), CORE)
                runs[key].append(out["sps"])
                found.setdefault(key, out["versions"])
                cores += [out["cores"]] if key == algo else []
    pair = tuple({"algo": a, "env": env, "sps": statistics.mean(runs[a]), "runs": runs[a],
                  "date": str(datetime.date.today()), "cpu_kind": cpu_kind(),
                  "versions": found.get(a, reference_versions(a)),
                  **({"cores": cores} if sbx_ref.is_sbx(a) else {})} for a in (ours, reference))
    control = ({"env": env, "algo": reference, "alone": runs[reference], "control": runs["control"],
                "versions": found["control"]} if runs["control"] else None)
    return pair, control


def sbx_settings(ours: str = "sac", env: str = "Hopper-v5") -> dict:
    """The settings of the row's `ours` (its preset at the paper profile) for SBX's SAC: Table 1's
    for `sac`, sac-ref's (alpha tuned from 1.0 toward -|A|, no added noise) for `sac-ref`."""
    from baselines.sb3 import ent_coef
    from sweeps.spec import build_config
    cfg = build_config(ours, env, 0, "paper", overrides={"compile": "off"})
    return {"lr": cfg.lr_actor, "batch_size": cfg.batch_size, "tau": cfg.tau_critic, "gamma": cfg.gamma,
            "alpha": ent_coef(cfg),
            "explore_noise": cfg.explore_noise, "hidden": cfg.hidden}


def reference_versions(algo: str) -> dict[str, str]:
    """The packages an SB3 row ran on (the project's environment); none for ours."""
    return sbx_ref.versions(("stable_baselines3", "torch", "gymnasium", "mujoco") if algo.startswith("sb3-") else ())


if __name__ == "__main__":
    main()
