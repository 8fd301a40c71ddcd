"""Running independent jobs on local processes or on a Dask distributed cluster.

Dataset generation and the Monte Carlo evaluation both map a function over jobs whose
results do not depend on where they run (each job carries its own seed). :func:`map_jobs`
yields ``(index, result)`` as jobs finish — in order on one process, in completion order
elsewhere — so callers sort by index and get the same output everywhere.

Local workers never outlive the process that started them: each asks the kernel for SIGTERM
when its parent dies (Linux ``PR_SET_PDEATHSIG``) and, everywhere, watches its parent's pid
and exits when it changes. A parent killed by SIGKILL, or by SIGTERM, leaves no idle worker
behind; a parent stopped by an exception (Ctrl-C among them) terminates its workers and does
not wait for their jobs.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import TypeVar

from common.checks import check_integer

__all__ = ["check_scheduler", "map_jobs"]

J = TypeVar("J")
R = TypeVar("R")

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
_WATCH_S = 0.5  # how often a worker looks for its parent


def _exit_with_parent(parent_pid: int) -> None:
    """A worker's initializer: end this process when the parent ``parent_pid`` dies.

    The parent's signal handlers are forked with it: here SIGTERM ends the worker again, and
    Ctrl-C (sent to the whole process group) is the parent's to handle, which terminates it.
    """
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(_WATCH_S)
        os._exit(1)  # the parent is gone: nobody wants the results

    if os.getppid() != parent_pid:  # it died before the request above was made
        os._exit(1)
    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def check_scheduler(scheduler: str | None) -> None:
    """Refuse a scheduler that is no address (``tcp://host:port``) before any work.

    Raises:
        ValueError: Naming the value and the form expected.
    """
    if scheduler is None:
        return
    scheme, _, rest = scheduler.partition("://")
    host, _, port = rest.rpartition(":")
    if scheme not in ("tcp", "tls", "inproc", "ws", "wss") or not host or not port.isdigit():
        raise ValueError(
            f"--scheduler must be a Dask scheduler's address like tcp://host:8786, got "
            f"{scheduler!r}"
        )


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
    check_integer("workers", workers, 1, 64)
    check_scheduler(scheduler)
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
        pool = ProcessPoolExecutor(
            max_workers=workers, initializer=_exit_with_parent, initargs=(os.getpid(),)
        )
        try:
            pending = {pool.submit(function, job): i for i, job in enumerate(jobs)}
            for future in as_completed(pending):
                yield pending[future], future.result()
        except BaseException:  # an error, Ctrl-C, SIGTERM, or the caller stopped iterating
            for process in list(getattr(pool, "_processes", {}).values()):
                process.terminate()
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown()
