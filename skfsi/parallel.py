"""Process pools that a Ctrl-C stops cleanly: the workers ignore the interrupt, the pool's
owner cancels what has not started and ends the workers, so that one line, not a traceback
from every process, says what happened (what finished is in the cache)."""

from __future__ import annotations

import signal
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass

__all__ = ["Pool", "process_pool"]


@dataclass(frozen=True)
class Pool:
    """Where the points of a table are solved and kept.

    Attributes
    ----------
    workers
        Processes of a local pool (``None``: the cores; 1: this process).
    dask
        A ``distributed.Client`` or a scheduler's address to run on instead (``None``:
        the local pool).
    cache
        The folder the finished points are kept in (``None``: the cache's ``points``).
    """

    workers: int | None = None
    dask: object = None
    cache: object = None


def _ignore_interrupt() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextmanager
def process_pool(workers: int, max_tasks_per_child: int | None = None):
    """A :class:`~concurrent.futures.ProcessPoolExecutor` of ``workers`` processes whose
    workers ignore ``SIGINT``; if the block raises (a ``KeyboardInterrupt``), the tasks not
    started are cancelled and the workers ended before the exception goes on.

    Parameters
    ----------
    workers
        The processes.
    max_tasks_per_child
        Tasks a process runs before it is replaced (``None``: no limit).
    """
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_ignore_interrupt,
                               max_tasks_per_child=max_tasks_per_child)
    try:
        yield pool
    except BaseException:
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        raise
    pool.shutdown(wait=True)
