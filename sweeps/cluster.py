"""A Dask cluster on a batch system, for `--cluster slurm` (the optional extra `.[cluster]`).

Each batch job runs `cores` single-threaded Dask workers (one torch thread per run, docs/DESIGN.md "Speed"),
and the sweep sends its runs to them through joblib's dask backend.
"""
from __future__ import annotations

from mave.errors import ConfigError


def slurm_cluster(cores: int, memory: str, walltime: str, jobs: int, queue: str | None = None,
                  account: str | None = None, start: bool = True):
    """A dask_jobqueue.SLURMCluster of `jobs` batch jobs, each with `cores` one-thread workers.

    With `start=False` no job is submitted (the job script can still be read: `job_script()`).
    """
    try:
        from dask_jobqueue import SLURMCluster
    except ImportError:
        raise ConfigError("--cluster slurm needs dask-jobqueue: pip install -e '.[cluster]'") from None
    if cores < 1 or jobs < 1:
        raise ConfigError("--cluster-cores and --cluster-jobs take whole numbers of at least 1")
    cluster = SLURMCluster(cores=cores, processes=cores, memory=memory, walltime=walltime, queue=queue,
                           account=account, job_script_prologue=["export OMP_NUM_THREADS=1"])
    if start:
        cluster.scale(jobs=jobs)
    return cluster
