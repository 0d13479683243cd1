"""Fan a grid of runs out with joblib: local processes (loky) or a Dask cluster, resumably.

Completion is decided by each run's DONE file alone. A run that fails records its traceback
in its folder and the others go on; the sweep then exits non-zero naming the failures.
"""
from __future__ import annotations

import contextlib
import json
import os
import signal
import sys
import threading
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from mave import runlog
from mave.errors import ConfigError

from . import spec
from .seeds import arm_seeds, parse_seeds, seeds_of


@dataclass(frozen=True)
class Job:
    algo: str
    env: str
    seed: int
    profile: str

    def __str__(self) -> str:
        return f"{self.algo}/{self.env}/seed_{self.seed}"

    def folder(self, results: Path) -> Path:
        return spec.run_folder(results, self.profile, self.algo, self.env, self.seed)


@dataclass
class Plan:
    jobs: list[Job]
    skipped_algos: list[str]  # named by the grid but not implemented yet
    configs: dict = field(default_factory=dict)  # Job -> its resolved Config


def plan(grid: str, profile: str, seeds: str | None = None, tasks: str | None = None,
         algos: str | None = None, sets: list[str] | None = None, results: Path = Path("results")) -> Plan:
    """Expand and validate the whole grid before anything runs or is written."""
    from mave.config import parse_set
    from mave.envs import check_env_id

    table = spec.load_grid(grid)
    scope = spec.profile_sweep_scope(profile)
    known = spec.algorithms()
    if algos:
        chosen = [a.strip() for a in algos.split(",") if a.strip()]
        for algo in chosen:
            spec.check_algo(algo)
        skipped = []
    else:
        chosen = [a for a in table["algos"] if a in known]
        skipped = [a for a in table["algos"] if a not in known]
    task_list = ([t.strip() for t in tasks.split(",") if t.strip()] if tasks
                 else list(scope.get("tasks", table["tasks"])))
    for env in task_list:
        check_env_id(env)
    seed_list = parse_seeds(seeds if seeds else scope.get("seeds", table["seeds"]))
    overrides = parse_set(sets or [])
    spec.check_writable(results)
    narrowed = seeds_of(table)
    # seed outermost: a sweep stopped part-way holds every algorithm and task at its first seeds
    jobs = [Job(a, t, s, profile) for s in seed_list for t in task_list for a in chosen
            if s in arm_seeds(narrowed, a, t, seed_list)]
    # every config resolves, so no run fails on its settings half-way through
    configs = {job: spec.build_config(job.algo, job.env, job.seed, job.profile, None, overrides) for job in jobs}
    if not jobs:
        raise ConfigError("the sweep is empty: no algorithm, task or seed selected")
    return Plan(jobs, skipped, configs)


def plan_readings(name: str, results: Path) -> list[tuple[str, Path, list[str], Plan]]:
    """(reading, its RESULTS folder, its --set keys, its plan) for each reading of a readings file."""
    table = spec.load_readings(name)
    out = []
    try:
        for reading, what in table["readings"].items():
            folder = Path(results) / name / reading
            sets = [str(x) for x in what.get("set", [])]
            out.append((reading, folder, sets, plan(
                table["grid"], table["profile"], str(what.get("seeds", table["seeds"])),
                ",".join(what["tasks"]), ",".join(what["algos"]), sets, folder)))
    except (KeyError, TypeError, AttributeError) as err:
        raise ConfigError(f"readings file '{name}' is malformed ({type(err).__name__}: {err})") from None
    return out


def _exit_with_parent() -> None:
    """End this worker if the sweep that started it dies (SIGKILL leaves no time to tell it)."""
    parent = os.getppid()

    def watch():
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


_WATCHING = False


def execute(job: Job, results: str, sets: list[str], sweep_pid: int | None = None) -> dict:
    """Run one job in a worker; never raises, so one failure cannot stop the sweep. Run in the
    sweep's own process (`sweep_pid`: one job, or a one-thread dask cluster), it keeps no watch on
    its parent: a sweep started with nohup or setsid outlives the shell that started it."""
    global _WATCHING
    if not _WATCHING and os.getpid() != sweep_pid:
        _exit_with_parent()
        _WATCHING = True
    from .run import run_one

    folder = job.folder(Path(results))
    folder.mkdir(parents=True, exist_ok=True)
    start = time.time()
    status, error = "done", None
    with open(folder / "run.log", "a") as log, contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        print(f"--- {time.strftime('%Y-%m-%d %H:%M:%S')} {job} pid {os.getpid()}", flush=True)
        try:
            run_one(job.algo, job.env, job.seed, job.profile, None, sets, Path(results))
        except Exception as err:
            trace = traceback.format_exc()
            print(trace, flush=True)
            runlog.atomic_write(folder / "error.txt", trace)
            status, error = "failed", f"{type(err).__name__}: {err}".splitlines()[0]
    done = folder / "DONE"
    steps = json.loads(done.read_text())["steps"] if done.exists() else 0
    return {"job": job, "status": status, "error": error, "seconds": time.time() - start,
            "steps": steps, "folder": str(folder)}


def is_complete(job: Job, results: Path) -> bool:
    return (job.folder(results) / "DONE").exists()


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def run_sweep(p: Plan, results: Path, sets: list[str], jobs: int = 1, backend: str = "loky",
              scheduler=None) -> list[dict]:
    """Train what is missing; returns the outcome of each job it ran.

    `scheduler` is a dask scheduler's address, or a cluster object (e.g. a SLURMCluster).
    """
    import joblib

    from . import cost
    from .progress import Progress, StepBar

    todo = [j for j in p.jobs if not is_complete(j, results)]
    print(f"{len(p.jobs)} runs: {len(p.jobs) - len(todo)} complete, {len(todo)} to train "
          f"({backend}, {jobs if backend == 'loky' else 'cluster'} jobs)", flush=True)
    if p.skipped_algos:
        print(f"not implemented yet, left out: {', '.join(p.skipped_algos)}", flush=True)
    if not todo:
        return []
    print(cost.summary_line([p.configs[j] for j in todo], jobs if backend == "loky" else None), flush=True)
    signal.signal(signal.SIGTERM, _raise_interrupt)
    client = None
    if backend == "dask":
        from dask.distributed import Client
        client = Client(scheduler)
        # joblib runs jobs in this process when the cluster shows one thread, or none yet
        client.wait_for_workers(1, timeout=300)
        if sum(client.ncores().values()) < 2:
            print("warning: the dask cluster has one thread; joblib then runs the jobs here", file=sys.stderr)
        config = joblib.parallel_config(backend="dask")
    else:
        config = joblib.parallel_config(backend="loky", n_jobs=jobs,
                                        inner_max_num_threads=1)  # one torch thread per job
    outcomes = []
    progress = Progress({j.folder(results): p.configs[j].total_steps for j in todo})
    try:
        with config:
            calls = (joblib.delayed(execute)(j, str(results), sets, os.getpid()) for j in todo)
            stream = joblib.Parallel(n_jobs=jobs if backend == "loky" else -1,
                                     return_as="generator_unordered")(calls)
            with StepBar(progress) as bar:  # environment steps from the runs' heartbeats, with an ETA
                for out in stream:
                    outcomes.append(out)
                    if out["status"] == "failed":
                        progress.failed.add(Path(out["folder"]))
                    bar.refresh()
    except KeyboardInterrupt:
        if backend == "loky":
            from joblib.externals.loky import get_reusable_executor
            get_reusable_executor().shutdown(wait=False, kill_workers=True)
        print("\ninterrupted: finished runs are kept, partial ones resume from their checkpoints "
              "when the same command runs again", file=sys.stderr)
        raise
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        if client is not None:
            client.close()
    return outcomes


def report(outcomes: list[dict]) -> int:
    """One line per failure; the exit status of the sweep."""
    failed = [o for o in outcomes if o["status"] == "failed"]
    done = len(outcomes) - len(failed)
    print(f"trained {done} runs" + (f", {len(failed)} failed:" if failed else ""))
    for o in failed:
        print(f"  FAILED {o['job']}: {o['error']} (see {o['folder']}/error.txt)")
    return 1 if failed else 0
