"""What each `mave` verb does (sweeps/cli.py parses the command line and dispatches here)."""
from __future__ import annotations

import sys
from pathlib import Path


def fail(message: str, code: int = 2):
    print(f"error: {message}", file=sys.stderr)
    sys.exit(code)


def parse_jobs(value: str) -> int:
    """JOBS as a whole number of at least 1, or one error line naming JOBS."""
    try:
        jobs = int(value)
        if jobs < 1:
            raise ValueError
    except ValueError:
        fail(f"JOBS takes a whole number of at least 1, got {value!r}")
    return jobs


def train(grid: str, args) -> int:
    """Train what the grid is missing; the sweep's exit status (1 where a run failed)."""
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
    return runner.report(outcomes)


def sweep(args) -> None:
    """`mave figure2|ablations|figure2-ref|sweep GRID`: train what is missing, then draw the figures."""
    grid = args.grid if args.verb == "sweep" else args.verb
    status = train(grid, args)
    from analysis.report import main as render
    render(["--results", args.results, "--profile", args.profile] + (["--figures", args.figures] if args.figures else []))
    sys.exit(status)


def train_readings(name: str, args) -> int:
    """Sweep one grid under each reading of a readings file, each into RESULTS/<name>/<reading>/;
    the exit status. Every reading is planned (and so validated) before the first one trains."""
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
    return status


def readings(args) -> None:
    """`mave readings NAME`."""
    sys.exit(train_readings(args.name, args))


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
