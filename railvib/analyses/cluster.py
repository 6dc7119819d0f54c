"""The Dask machinery that the analyses on many processes share (``railvib sweep``,
``railvib uncertainty``): the engine's arguments checked, a client of a new local cluster or of
an existing scheduler, and the progress bar of the tasks done.

A local cluster is one of worker *processes* (one thread each), so every worker keeps
railvib's caches across its tasks. ``dask.distributed`` is an optional dependency (the ``sweep``
extra); it is imported only when a cluster is started (:func:`import_distributed`).
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Callable

from ..base.validate import check_int

__all__ = ["check_engine", "client", "import_distributed", "progress_reporter"]

#: Dask's setting of the glibc trim threshold its nannies give their worker processes.
_TRIM_SETTING = "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"
#: Dask's statistical profiler of the worker threads (for the dashboard's profile page).
_PROFILER_SETTING = "distributed.worker.profile.enabled"


def check_engine(workers: object, scheduler: object) -> tuple[int | None, str | None]:
    """``workers`` (a local cluster's processes, 1 to 1024) or ``scheduler`` (an address), not
    both; ValueError naming the refused one."""
    if workers is not None and scheduler is not None:
        raise ValueError("give either workers (a local cluster) or scheduler, not both")
    if workers is not None:
        workers = check_int("workers", workers, 1, 1024)
    if scheduler is not None and not (isinstance(scheduler, str) and scheduler):
        raise ValueError(f"scheduler must be an address string, got {scheduler!r}")
    return workers, scheduler


def import_distributed(command: str = "railvib sweep"):
    """The ``distributed`` module; a ValueError saying how to install it if it is missing."""
    try:
        import distributed  # deferred: the sweep extra (dask)
    except ImportError:
        raise ValueError(
            f"{command} needs distributed, which is not installed: pip install 'railvib[sweep]'"
        ) from None
    return distributed


class client:
    """Context manager: a Client of a new local cluster, or of the given scheduler."""

    def __init__(self, distributed, workers: int | None, scheduler: str | None):
        self._distributed = distributed
        self._workers = workers
        self._scheduler = scheduler
        self._cluster = None
        self._client = None

    def __enter__(self):
        distributed = self._distributed
        if self._scheduler is None:
            import dask  # deferred: the sweep extra

            count = self._workers or os.cpu_count() or 1
            # Dask starts its workers with MALLOC_TRIM_THRESHOLD_=65536, which also fixes glibc's
            # mmap threshold at 128 kB: every large numpy temporary is then mapped and faulted in
            # anew, and a cold prediction takes 1.7x as long (4.2 s against 2.4 s for site W).
            # railvib's workers keep glibc's adaptive default (a value the user set stays).
            # Dask's profiler takes the GIL every 10 ms to sample the task's stack: without
            # it a sample takes 5 % less (site W, 1 worker, 6 samples: 21.3 s against 20.3 s).
            with dask.config.set({_TRIM_SETTING: None, _PROFILER_SETTING: False}):
                self._cluster = distributed.LocalCluster(
                    n_workers=count,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=":0",  # a free port: no clash with other clusters
                    silence_logs=logging.ERROR,
                )
            self._client = distributed.Client(self._cluster)
        else:
            try:
                self._client = distributed.Client(self._scheduler, timeout=10)
            except (OSError, TimeoutError, ValueError) as error:
                raise ValueError(
                    f"cannot connect to the Dask scheduler {self._scheduler!r}: {error}"
                ) from None
        return self._client

    def __exit__(self, *exc) -> None:
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def worker_count(dask_client) -> int:
    """The workers the client's scheduler has now (at least 1)."""
    return max(1, len(dask_client.scheduler_info().get("workers", {})))


# --------------------------------------------------------------------------- progress
def progress_reporter(
    progress: bool | Callable[[int, int], None], label: str = "sweep", unit: str = "cases"
) -> Callable[[int, int], None]:
    """``progress`` as a function of (tasks done, tasks in all): a callable is itself, True the
    bar on stderr (``label [####----] done/total unit``), anything else silence."""
    if callable(progress):
        return progress
    if progress:
        return _ProgressBar(label=label, unit=unit)
    return lambda done, total: None


class _ProgressBar:
    """Tasks done on stderr: one redrawn line on a terminal, else a line per 10 %."""

    def __init__(self, width: int = 30, label: str = "sweep", unit: str = "cases"):
        self.width = width
        self.label = label
        self.unit = unit
        self.terminal = sys.stderr.isatty()
        self.shown = -1

    def __call__(self, done: int, total: int) -> None:
        fraction = done / total if total else 1.0
        if not self.terminal:
            tenth = int(10 * fraction)
            if tenth == self.shown and done < total:
                return
            self.shown = tenth
        filled = int(round(self.width * fraction))
        bar = "#" * filled + "-" * (self.width - filled)
        end = "\n" if (done >= total or not self.terminal) else ""
        sys.stderr.write(f"\r{self.label} [{bar}] {done}/{total} {self.unit}{end}")
        sys.stderr.flush()
