"""The `mave` console script: the same verbs as the Makefile."""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one thread per job (docs/DESIGN.md "Speed"), before torch loads

from .run import run_one  # noqa: E402  (re-exported: tests and notebooks call sweeps.cli.run_one)


def fail(message: str, code: int = 2):
    print(f"error: {message}", file=sys.stderr)
    sys.exit(code)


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


def parse_jobs(value: str) -> int:
    """JOBS as a whole number of at least 1, or one error line naming JOBS."""
    try:
        jobs = int(value)
        if jobs < 1:
            raise ValueError
    except ValueError:
        fail(f"JOBS takes a whole number of at least 1, got {value!r}")
    return jobs


def sweep(grid: str, args) -> None:
    """Train what the grid is missing, then render the figures from the CSVs."""
    from mave.errors import ConfigError, EnvError

    from . import runner

    jobs = parse_jobs(args.jobs)
    if args.backend == "dask" and not args.scheduler and not args.cluster:
        fail("BACKEND=dask needs SCHEDULER=tcp://host:port, the address of a running dask scheduler, "
             "or CLUSTER=slurm")
    results = Path(args.results)
    try:
        plan = runner.plan(grid, args.profile, args.seeds, args.tasks, args.algos, args.sets, results)
    except (ConfigError, EnvError) as err:
        fail(str(err))
    backend, scheduler, cluster = args.backend, args.scheduler, None
    if args.cluster == "slurm":
        from .cluster import slurm_cluster
        try:
            cluster = slurm_cluster(args.cluster_cores, args.cluster_memory, args.cluster_walltime,
                                    args.cluster_jobs, args.cluster_queue, args.cluster_account)
        except ConfigError as err:
            fail(str(err))
        backend, scheduler = "dask", cluster
    try:
        outcomes = runner.run_sweep(plan, results, args.sets, jobs, backend, scheduler)
    except KeyboardInterrupt:
        sys.exit(130)
    finally:
        if cluster is not None:
            cluster.close()
    status = runner.report(outcomes)
    from analysis.report import main as render
    render(["--results", str(results), "--profile", args.profile] + (["--figures", args.figures] if args.figures else []))
    sys.exit(status)


def readings(name: str, args) -> None:
    """Sweep one grid under each reading of a readings file, each into RESULTS/<name>/<reading>/.

    Every reading is planned (and so validated) before the first one trains.
    """
    from mave.errors import ConfigError, EnvError

    from . import runner

    try:
        plans = runner.plan_readings(name, Path(args.results))
    except (ConfigError, EnvError) as err:
        fail(str(err))
    status = 0
    for reading, results, sets, plan in plans:
        print(f"== {reading}: {' '.join(sets) or 'defaults'}", flush=True)
        try:
            outcomes = runner.run_sweep(plan, results, sets, int(args.jobs))
        except KeyboardInterrupt:
            sys.exit(130)
        status = max(status, runner.report(outcomes))
    sys.exit(status)


def status(args) -> None:
    """`mave status`: the run folders of one profile, with the grid's missing runs if one is named;
    with SEEDS, TASKS or ALGOS too, the selection's runs alone."""
    from mave.errors import ConfigError, EnvError

    from . import cost, runner, spec
    from .status import scan, table, with_missing

    try:
        spec.load_profile(args.profile)  # a mistyped PROFILE is named as such, not as "no runs"
    except ConfigError as err:
        fail(str(err))
    runs = scan(Path(args.results), args.profile)
    configs = None
    if args.grid:
        try:
            p = runner.plan(args.grid, args.profile, args.seeds, args.tasks, args.algos, [], Path(args.results))
        except (ConfigError, EnvError) as err:
            fail(str(err))
        configs = {(j.algo, j.env, j.seed): c for j, c in p.configs.items()}
        if args.seeds or args.tasks or args.algos:  # the totals then price the selection, not every folder
            runs = [r for r in runs if (r.algo, r.env, r.seed) in configs]
        runs = with_missing(runs, [(a, e, s, c.total_steps) for (a, e, s), c in configs.items()])
    elif not runs:
        fail(f"no runs of profile '{args.profile}' under {args.results}; check PROFILE and RESULTS")
    print(table(runs, cost.recorded_rates(), configs))


def plan_cost(args) -> None:
    """`mave plan`: core-hours and wall time of a grid at a profile, from make bench's record."""
    from mave.errors import ConfigError, EnvError

    from . import cost, runner

    from .cluster import walltime_hours

    jobs = parse_jobs(args.jobs)
    walltime = args.cluster_walltime if args.cluster == "slurm" else None
    try:
        p = runner.plan(args.grid, args.profile, args.seeds, args.tasks, args.algos, args.sets, Path(args.results))
        if walltime:
            walltime_hours(walltime)
    except (ConfigError, EnvError) as err:
        fail(str(err))
    rates = cost.recorded_rates()
    if not rates:
        fail(f"no bench record at {cost.BENCH}; run `make bench` on this machine first")
    print(f"{args.grid} at profile {args.profile}: {len(p.jobs)} runs; steps/s from {cost.BENCH.name}")
    print(cost.plan_text(list(p.configs.values()), jobs, rates, walltime))
    if args.costs:  # a run's cost per (algorithm, task), for the figures' "not run" notes
        cost.write_costs(Path(args.costs), cost.run_costs(list(p.configs.values()), rates))
        print(f"wrote {args.costs}")
    if any(c.agent == "mbpo" for c in p.configs.values()):
        print(cost.model_fit_note())


def each_run(runs: list[str], measure, show) -> None:
    """`measure(folder)` for each run folder and `show(folder, result)`; a folder it cannot read
    gets one error line, the rest still run, and the exit status is 2 if any failed."""
    failed = False
    for run in runs:
        try:
            result = measure(Path(run))
        except (ValueError, OSError) as err:
            print(f"error: {err}", file=sys.stderr)
            failed = True
            continue
        show(run, result)
    if failed:
        sys.exit(2)


def terminals(runs: list[str]) -> None:
    """`mave.diagnostics.measure_run` for each run folder; one line each."""
    from mave.diagnostics import measure_run

    def share(x):
        return "-" if x is None else f"{100 * x:.1f}%"

    def show(run, row):
        print(f"{run}: {row['terminal_transitions']} falls in the buffer at step {row['step']}; the rule calls "
              f"s'_p alive on {share(row['alive_at_buffer_action'])} of them at the buffer's action, "
              f"{share(row['alive_at_a_bar'])} at a_bar; it calls {share(row['terminal_at_buffer_action'])} "
              f"of the live transitions terminal at the buffer's action, {share(row['terminal_at_a_bar'])} at a_bar")
    each_run(runs, measure_run, show)


def std_forces(runs: list[str]) -> None:
    """`mave.diagnostics.measure_std_forces` for each run folder; a line per action."""
    from baselines.registry import AGENTS
    from mave import runlog
    from mave.diagnostics import measure_std_forces

    def measure(folder: Path):
        agent = (runlog.read_config(folder) or {}).get("agent")
        if agent not in AGENTS:
            raise ValueError(f"{folder}: no run of ours with a config.json (agent {agent!r})")
        return measure_std_forces(folder, AGENTS[agent])

    def show(run, rows):
        print(f"{run} at step {rows[0]['step']}, {rows[0]['states']} states; d/dlog(std) of E[min Q] and of "
              "alpha E[-log pi] (positive widens):")
        for row in rows:
            print(f"  action {row['dim']}: mean at a bound at {100 * row['mean_saturated']:.0f}% of states; "
                  f"std mean {row['std_mean']:.2f}, median {row['std_median']:.2f}, "
                  f"{100 * row['clipped_share']:.0f}% of draws clipped; critic {row['q_push']:+.3g} "
                  f"(widens at {100 * row['q_push_up_share']:.0f}% of states), entropy {row['entropy_push']:+.3g}")
    each_run(runs, measure, show)


def main(argv: list[str] | None = None) -> None:
    from mave.errors import ConfigError, DivergedError, EnvError, RunFolderError

    parser = argparse.ArgumentParser(prog="mave", description="MAVE reproduction harness")
    sub = parser.add_subparsers(dest="verb", required=True)
    p_run = sub.add_parser("run", help="train one (algorithm, env, seed)")
    p_run.add_argument("--algo", default="mave")
    p_run.add_argument("--env", default="Hopper-v5")
    p_run.add_argument("--seed", default="0")
    p_run.add_argument("--profile", default="paper")
    p_run.add_argument("--steps", default=None, help="override total_steps")
    p_run.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                       help="override a config key (repeatable)")
    p_run.add_argument("--results", default="results")
    add_sweep_args(sub.add_parser("figure2", help="Figure 2's grid: train what is missing, then draw"))
    add_sweep_args(sub.add_parser("ablations", help="Figure 4's grid: train what is missing, then draw"))
    add_sweep_args(sub.add_parser("figure2-ref", help="MAVE against the baselines as published: train, then draw"))
    p_grid = sub.add_parser("sweep", help="any grid of sweeps/grids/")
    p_grid.add_argument("grid")
    add_sweep_args(p_grid)
    p_read = sub.add_parser("readings", help="one grid under several readings (sweeps/readings/)")
    p_read.add_argument("name")
    p_read.add_argument("--jobs", default="2")
    p_read.add_argument("--results", default="results")
    p_status = sub.add_parser("status", help="complete, partial, failed and missing runs; trains nothing")
    p_status.add_argument("--profile", default="paper")
    p_status.add_argument("--results", default="results")
    p_status.add_argument("--grid", default=None, help="count the missing runs of this grid")
    for name in ("--seeds", "--tasks", "--algos"):
        p_status.add_argument(name, default=None)
    p_plan = sub.add_parser("plan", help="what a sweep will cost, from make bench's record")
    p_plan.add_argument("--grid", default="figure2")
    p_plan.add_argument("--costs", default=None, metavar="CSV",
                        help="also write one run's core-hours per (algorithm, task) there (the figures' not-run notes)")
    add_sweep_args(p_plan)
    p_term = sub.add_parser("terminals", help="how often the rule calls the model's s'_p alive on the "
                            "buffer's falls, at a MAVE run's last checkpoint (writes model_terminals.csv)")
    p_term.add_argument("runs", nargs="+", metavar="RUN_DIR")
    p_std = sub.add_parser("std-forces", help="which term of Eq. (16), the critic's or the entropy's, widens "
                           "the clipped Normal at a run's last checkpoint (writes std_forces.csv)")
    p_std.add_argument("runs", nargs="+", metavar="RUN_DIR")
    p_fig = sub.add_parser("figures", help="draw every figure from the CSVs there are; trains nothing")
    p_fig.add_argument("--results", default="results")
    p_fig.add_argument("--figures", default=None, help="default: <results>/<profile>/figures")
    p_fig.add_argument("--profile", default=None)
    args = parser.parse_args(argv)

    if args.verb in ("figure2", "ablations", "figure2-ref", "sweep"):
        sweep(args.grid if args.verb == "sweep" else args.verb, args)
    if args.verb == "readings":
        readings(args.name, args)
    if args.verb == "status":
        return status(args)
    if args.verb == "plan":
        return plan_cost(args)
    if args.verb == "terminals":
        return terminals(args.runs)
    if args.verb == "std-forces":
        return std_forces(args.runs)
    if args.verb == "figures":
        from analysis.report import main as render
        render(["--results", args.results] + (["--figures", args.figures] if args.figures else [])
               + (["--profile", args.profile] if args.profile else []))
        return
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


if __name__ == "__main__":
    main()
