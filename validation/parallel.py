"""Running independent jobs on local processes or on a Dask distributed cluster.

Dataset generation and the Monte Carlo evaluation both map a function over jobs whose
results do not depend on where they run (each job carries its own seed). :func:`map_jobs`
yields ``(index, result)`` as jobs finish — in order on one process, in completion order
elsewhere — so callers sort by index and get the same output everywhere.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import TypeVar

from common.checks import check_in_range

__all__ = ["map_jobs"]

J = TypeVar("J")
R = TypeVar("R")


def map_jobs(
    function: Callable[[J], R],
    jobs: Sequence[J],
    *,
    workers: int = 1,
    scheduler: str | None = None,
) -> Iterator[tuple[int, R]]:
    """Run ``function`` on every job; yield ``(index, result)`` as each finishes.

    Args:
        function: A picklable (module-level) function of one job.
        jobs: The jobs.
        workers: Local processes, in [1, 64] (1: in this process, in order).
        scheduler: A Dask scheduler's address (``tcp://host:port``); when given, the jobs
            run on that cluster and ``workers`` is ignored.
    """
    check_in_range("workers", workers, 1, 64)
    if scheduler is not None:
        from distributed import Client
        from distributed import as_completed as dask_completed

        with Client(scheduler) as client:
            futures = client.map(function, list(jobs), pure=False)
            index_of = {future.key: i for i, future in enumerate(futures)}
            for future, result in dask_completed(futures, with_results=True):
                yield index_of[future.key], result
    elif workers == 1 or len(jobs) <= 1:
        for i, job in enumerate(jobs):
            yield i, function(job)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            pending = {pool.submit(function, job): i for i, job in enumerate(jobs)}
            for future in as_completed(pending):
                yield pending[future], future.result()
