"""A Dask cluster on a batch system, for `--cluster slurm` (the optional extra `.[cluster]`).

Each batch job runs `cores` single-threaded Dask workers (one torch thread per run, docs/DESIGN.md "Speed"),
and the sweep sends its runs to them through joblib's dask backend.
"""
from __future__ import annotations

from mave.errors import ConfigError


def walltime_hours(walltime: str) -> float:
    """Slurm's [D-]HH:MM[:SS] in hours."""
    days, _, clock = walltime.rpartition("-")
    parts = clock.split(":")
    try:
        if not 2 <= len(parts) <= 3:
            raise ValueError
        h, m, s = (int(x) for x in parts + ["0"] * (3 - len(parts)))
        return (int(days) if days else 0) * 24 + h + m / 60 + s / 3600
    except ValueError:
        raise ConfigError(f"--cluster-walltime '{walltime}' is not [D-]HH:MM[:SS]") from None


def slurm_cluster(cores: int, memory: str, walltime: str, jobs: int, queue: str | None = None,
                  account: str | None = None, start: bool = True):
    """A dask_jobqueue.SLURMCluster of `jobs` batch jobs, each with `cores` one-thread workers.

    A run may outlast a job: its workers retire 10 minutes before the wall time (a few minutes
    apart), the runs they held go to other workers and resume from their checkpoints, and the
    cluster, adaptive at `jobs` jobs, submits a job in place of each one that ended (dask-jobqueue's
    advice for wall times; a job that simply ran out would not be replaced).
    With `start=False` no job is submitted (the job script can still be read: `job_script()`).
    """
    try:
        from dask_jobqueue import SLURMCluster
    except ImportError:
        raise ConfigError("--cluster slurm needs dask-jobqueue: pip install -e '.[cluster]'") from None
    if cores < 1 or jobs < 1:
        raise ConfigError("--cluster-cores and --cluster-jobs take whole numbers of at least 1")
    minutes = int(walltime_hours(walltime) * 60)
    lifetime = max(minutes - 10, minutes // 2)
    cluster = SLURMCluster(cores=cores, processes=cores, memory=memory, walltime=walltime, queue=queue,
                           account=account, job_script_prologue=["export OMP_NUM_THREADS=1"],
                           worker_extra_args=["--lifetime", f"{lifetime}m",
                                              "--lifetime-stagger", f"{min(4, lifetime // 4)}m"])
    if start:
        cluster.adapt(minimum_jobs=jobs, maximum_jobs=jobs)
    return cluster
