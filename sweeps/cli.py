"""The `mave` console script: the same verbs as the Makefile."""
from __future__ import annotations

import argparse
import os
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one thread per job (docs/DESIGN.md "Speed"), before torch loads

from .run import run_one  # noqa: E402  (re-exported: tests and notebooks call sweeps.cli.run_one)
from .verbs import fail  # noqa: E402


def add_sweep_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--profile", default="paper")
    p.add_argument("--seeds", default=None, help="0-9, 0,3,5 or 2 (default: the profile's, else the grid's)")
    p.add_argument("--tasks", default=None, help="comma-separated env ids")
    p.add_argument("--algos", default=None, help="comma-separated algorithm names")
    p.add_argument("--jobs", default="2", help="parallel runs on the local backend")
    p.add_argument("--backend", default="loky", choices=["loky", "dask"])
    p.add_argument("--scheduler", default=None, help="dask scheduler address, e.g. tcp://host:8786")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--results", default="results")
    p.add_argument("--figures", default=None, help="default: <results>/<profile>/figures")
    p.add_argument("--cluster", default=None, choices=["slurm"],
                   help="start Dask workers as batch jobs (needs pip install -e '.[cluster]')")
    p.add_argument("--cluster-jobs", type=int, default=1, help="batch jobs to start")
    p.add_argument("--cluster-cores", type=int, default=16, help="cores (one-thread workers) per job")
    p.add_argument("--cluster-memory", default="64GB", help="memory per job")
    p.add_argument("--cluster-walltime", default="48:00:00", help="wall time per job")
    p.add_argument("--cluster-queue", default=None, help="partition")
    p.add_argument("--cluster-account", default=None)


def run(args) -> None:
    """`mave run`: train one (algorithm, env, seed)."""
    from mave.errors import ConfigError, DivergedError, EnvError, RunFolderError

    try:
        seed = int(args.seed)
        steps = int(args.steps) if args.steps not in (None, "") else None
    except ValueError:
        fail(f"SEED and STEPS take whole numbers, got SEED={args.seed!r} STEPS={args.steps!r}")
    try:
        folder = run_one(args.algo, args.env, seed, args.profile, steps, args.sets, Path(args.results))
    except (ConfigError, EnvError, RunFolderError) as err:
        fail(str(err))
    except DivergedError as err:
        fail(f"run diverged: {err}", code=1)
    except KeyboardInterrupt:
        fail("interrupted; the same command resumes from the last checkpoint", code=130)
    print(f"wrote {folder / 'eval.csv'}")


def run_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--algo", default="mave")
    p.add_argument("--env", default="Hopper-v5")
    p.add_argument("--seed", default="0")
    p.add_argument("--profile", default="paper")
    p.add_argument("--steps", default=None, help="override total_steps")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config key (repeatable)")
    p.add_argument("--results", default="results")


def grid_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("grid")
    add_sweep_args(p)


def readings_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("name")
    p.add_argument("--jobs", default="2")
    p.add_argument("--results", default="results")


def status_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--profile", default="paper")
    p.add_argument("--results", default="results")
    p.add_argument("--grid", default=None, help="count the missing runs of this grid")
    for name in ("--seeds", "--tasks", "--algos"):
        p.add_argument(name, default=None)


def plan_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--grid", default="figure2")
    p.add_argument("--costs", default=None, metavar="CSV",
                   help="also write one run's core-hours per (algorithm, task) there (the figures' not-run notes)")
    add_sweep_args(p)


def runs_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("runs", nargs="+", metavar="RUN_DIR")


def figures_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--results", default="results")
    p.add_argument("--figures", default=None, help="default: <results>/<profile>/figures")
    p.add_argument("--profile", default=None)
    p.add_argument("--smooth", default=None, help="moving-average window over evaluations")


def record_args(profile: str):
    """A record verb's arguments: a sweep's, at `profile` by default, and where the record goes."""
    def add(p: argparse.ArgumentParser) -> None:
        add_sweep_args(p)
        p.set_defaults(profile=profile)
        p.add_argument("--record", default="docs/evidence", help="the committed record the pages are drawn from")
        p.add_argument("--record-figures", default="paper_figures", help="where the record's figures go")
    return add


def claims_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--record", default="docs/evidence")


def bench_args(p: argparse.ArgumentParser) -> None:
    # no defaults of its own: what is not given, python -m bench's defaults decide
    p.add_argument("--tasks", help="tasks for throughput (default Hopper-v5,Humanoid-v5)")
    p.add_argument("--algos", help="only the rows whose 'ours' is one of these")
    p.add_argument("--repeats", help="runs of each algorithm per pair, alternating who goes first (default 2)")


def fidelity_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--jobs", default="2")
    p.add_argument("--results", default="results")
    p.add_argument("--record-figures", default="paper_figures", help="where the report's figures go")


def no_args(p: argparse.ArgumentParser) -> None:
    pass


def verbs() -> dict:
    """verb -> (help, how its arguments are added, what it does): make's targets, one each."""
    from . import record
    from . import verbs as v
    return {
        "run": ("train one (algorithm, env, seed)", run_args, run),
        "figure2": ("Figure 2's grid: train what is missing, then draw", add_sweep_args, v.sweep),
        "ablations": ("Figure 4's grid: train what is missing, then draw", add_sweep_args, v.sweep),
        "figure2-ref": ("MAVE against the baselines as published: train, then draw", add_sweep_args, v.sweep),
        "sweep": ("any grid of sweeps/grids/", grid_args, v.sweep),
        "readings": ("one grid under several readings (sweeps/readings/)", readings_args, v.readings),
        "status": ("complete, partial, failed and missing runs; trains nothing", status_args, v.status),
        "plan": ("what a sweep will cost, from make bench's record", plan_args, v.plan_cost),
        "figures": ("draw every figure from the CSVs there are; trains nothing", figures_args, record.figures),
        "evidence": ("the evidence grid into the record, then its figures and docs/CLAIMS.md",
                     record_args("evidence"), record.evidence),
        "claims": ("docs/CLAIMS.md from the committed record; trains nothing", claims_args, record.claims),
        "validate": ("our implementations against SB3's at 30k steps, into docs/VALIDATION.md",
                     record_args("validate"), record.validate),
        "validate-100k": ("the baselines at 100k steps against SB3 and MBPO's published curve",
                          record_args("validate-100k"), record.validate),
        "fidelity": ("docs/REPRODUCTION.md's fidelity measurements, then their report",
                     fidelity_args, record.fidelity),
        "bench": ("steps/s against SB3 and SBX, into docs/BENCHMARKS.md", bench_args, record.bench),
        "bench-plan": ("the rates make plan needs beyond the bench's pairs", no_args, record.bench_plan),
        "terminals": ("how often the rule calls the model's s'_p alive on the buffer's falls, at a MAVE run's "
                      "last checkpoint (writes model_terminals.csv)", runs_args, lambda a: v.terminals(a.runs)),
        "std-forces": ("which term of Eq. (16), the critic's or the entropy's, widens the clipped Normal at a "
                       "run's last checkpoint (writes std_forces.csv)", runs_args, lambda a: v.std_forces(a.runs)),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="mave", description="MAVE reproduction harness")
    sub = parser.add_subparsers(dest="verb", required=True)
    table = verbs()
    for verb, (words, add, _) in table.items():
        add(sub.add_parser(verb, help=words))
    args = parser.parse_args(argv)
    table[args.verb][2](args)


if __name__ == "__main__":
    main()
