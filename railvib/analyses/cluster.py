"""The Dask machinery that the analyses on many processes share (``railvib sweep``,
``railvib uncertainty``, ``railvib fit-soil``): the engine's arguments checked, a client of a new
local cluster or of an existing scheduler, the tasks' results collected within a bound, and the
progress bar of the tasks done.

A local cluster is one of worker *processes* (one thread each), so every worker keeps
railvib's caches across its tasks. ``dask.distributed`` is an optional dependency (the ``sweep``
and ``uncertainty`` extras); it is imported only when a cluster is started
(:func:`import_distributed`).

No run waits for ever (:func:`gather`): a task that fails, or whose worker died (Dask retries it
on another worker, ``distributed.scheduler.allowed-failures`` times, then gives ``KilledWorker``),
is reported with Dask's error text at once; and the run is given up, what is done kept, when
for :func:`stall_timeout` seconds (60 by default, the Dask configuration key
``railvib.stall-timeout``, e.g. ``DASK_RAILVIB__STALL_TIMEOUT=120``) the scheduler is
unreachable, or no worker is running (all gone, e.g. closed after a task that could not be
deserialised, or paused), or no task finishes while none is processing on a worker (they wait
on the scheduler, none given out). The message
names the cause and, where a worker logged an error before it went (a plugin forwards the
errors of its ``distributed`` loggers to the scheduler's event log), that worker's own text.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import os
import sys
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import CancelledError

from ..base.validate import check_int

__all__ = [
    "ClusterError",
    "by_value",
    "check_engine",
    "client",
    "gather",
    "import_distributed",
    "progress_reporter",
    "release_processes",
    "results",
    "stall_timeout",
]

#: Dask's setting of the glibc trim threshold its nannies give their worker processes.
_TRIM_SETTING = "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"
#: Dask's statistical profiler of the worker threads (for the dashboard's profile page).
_PROFILER_SETTING = "distributed.worker.profile.enabled"
#: The scheduler's own bound on tasks that no worker can take (a local cluster's).
_NO_WORKERS_SETTING = "distributed.scheduler.no-workers-timeout"
#: railvib's key in Dask's configuration: the bound of :func:`gather`, seconds.
STALL_SETTING = "railvib.stall-timeout"
STALL_DEFAULT = 60.0
#: The topic of the scheduler's event log under which workers leave their errors.
LAST_WORDS_TOPIC = "railvib-worker-error"
_LAST_WORDS_PLUGIN = "railvib-last-words"
#: The errors of one worker that are sent at most (each may hold its event loop for 2 s).
_LAST_WORDS_LIMIT = 20


class ClusterError(RuntimeError):
    """A Dask run that could not be completed: the message names what was not done and why."""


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


def import_distributed(command: str = "railvib sweep", extra: str = "sweep"):
    """The ``distributed`` module; a ValueError saying how to install it if it is missing."""
    try:
        import distributed  # deferred: the sweep extra (dask)
    except ImportError:
        raise ValueError(
            f"{command} needs distributed, which is not installed: pip install 'railvib[{extra}]'"
        ) from None
    return distributed


def stall_timeout() -> float:
    """The bound of :func:`gather`, s: Dask's configuration key ``railvib.stall-timeout``
    (seconds or a Dask duration such as ``"2 minutes"``; default 60), in (0, 1e6]."""
    import dask  # deferred: the sweep extra
    from dask.utils import parse_timedelta

    value = dask.config.get(STALL_SETTING, STALL_DEFAULT)
    try:
        seconds = parse_timedelta(value, default="s")
    except (TypeError, ValueError, KeyError):
        seconds = None
    if seconds is None or not 0.0 < seconds <= 1e6:
        raise ValueError(
            f"the Dask configuration {STALL_SETTING} must be a duration in (0, 1e6] s, "
            f"got {value!r}"
        )
    return float(seconds)


class client:
    """Context manager: a Client of a new local cluster, or of the given scheduler.

    A local cluster's scheduler fails the tasks no worker can take after twice
    :func:`stall_timeout` (``distributed.scheduler.no-workers-timeout``; :func:`gather` gives up
    after once). Every worker gets the plugin that forwards its errors to the scheduler's event
    log (:func:`gather` quotes them).
    """

    def __init__(self, distributed, workers: int | None, scheduler: str | None):
        self._distributed = distributed
        self._workers = workers
        self._scheduler = scheduler
        self._cluster = None
        self._client = None

    def __enter__(self):
        distributed = self._distributed
        bound = stall_timeout()
        if self._scheduler is None:
            import dask  # deferred: the sweep extra

            count = self._workers or os.cpu_count() or 1
            # Dask starts its workers with MALLOC_TRIM_THRESHOLD_=65536, which also fixes glibc's
            # mmap threshold at 128 kB: every large numpy temporary is then mapped and faulted in
            # anew, and a cold prediction takes 1.7x as long (4.2 s against 2.4 s for site W).
            # railvib's workers keep glibc's adaptive default (a value the user set stays).
            # Dask's profiler takes the GIL every 10 ms to sample the task's stack: without
            # it a sample takes 5 % less (site W, 1 worker, 6 samples: 21.3 s against 20.3 s).
            settings = {
                _TRIM_SETTING: None,
                _PROFILER_SETTING: False,
                _NO_WORKERS_SETTING: f"{2.0 * bound}s",
            }
            with dask.config.set(settings):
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
                self._client = distributed.Client(self._scheduler, timeout=min(bound, 10.0))
            except (OSError, TimeoutError, ValueError) as error:
                raise ValueError(
                    f"cannot connect to the Dask scheduler {self._scheduler!r}: {error}"
                ) from None
        self._client.register_plugin(_last_words_plugin(), name=_LAST_WORDS_PLUGIN)
        return self._client

    def __exit__(self, *exc) -> None:
        bound = stall_timeout()
        try:
            if self._client is not None:
                self._client.close(timeout=bound)
        finally:
            if self._cluster is not None:
                self._cluster.close(timeout=bound)


def worker_count(dask_client) -> int:
    """The workers the client's scheduler has now (at least 1)."""
    return max(1, len(dask_client.scheduler_info(n_workers=-1).get("workers", {})))


class by_value:
    """``function`` as a Dask task that a worker unpickles without importing its module.

    Dask pickles a task's function by reference (module and name), whatever cloudpickle's
    ``register_pickle_by_value`` says, so a worker imports the module to unpickle the task.
    This wrapper travels as cloudpickle's copy of the function, its code included (its module is
    registered with cloudpickle to be pickled by value): the worker's event loop then imports
    nothing of railvib, e.g. while an FMU build's own railvib is being loaded beside it.
    """

    def __init__(self, function: Callable):
        import cloudpickle  # deferred: comes with the sweep extra (dask)

        module = sys.modules[function.__module__]
        if module.__name__ not in cloudpickle.list_registry_pickle_by_value():
            cloudpickle.register_pickle_by_value(module)
        self.function = function
        functools.update_wrapper(self, function)

    def __call__(self, *args, **kwargs):
        return self.function(*args, **kwargs)

    def __reduce__(self):
        import cloudpickle  # deferred: comes with the sweep extra (dask)

        return (cloudpickle.loads, (cloudpickle.dumps(self.function),))


# --------------------------------------------------------------------------- collecting
def gather(dask_client, futures: Sequence, *, each: Callable | None = None):
    """Wait for ``futures`` within the bound; (outcomes, cause).

    ``outcomes[i]`` is ``(value, None)`` for a task that returned, ``(None, message)`` for one
    that failed (its exception, or ``KilledWorker``: its workers died), ``None`` for one that
    had not ended when the run was given up; ``each(i, outcome)`` is called as each ends.
    ``cause`` is None when every task ended, else why the run was given up (see the module's
    docstring), with the last errors the workers logged; the tasks not ended are cancelled.
    """
    import distributed  # deferred: the sweep extra

    bound = stall_timeout()
    started = time.time()
    position = {future: i for i, future in enumerate(futures)}
    outcomes: list = [None] * len(futures)
    pending, lost = set(futures), set()  # lost: cancelled while the scheduler was unreachable
    watch = _Watch(dask_client, bound)
    words = functools.cache(lambda: _last_words(dask_client, started))

    def finish(future, outcome) -> None:
        outcomes[position[future]] = outcome
        if each is not None:
            each(position[future], outcome)

    while pending or lost:
        done = _wait(distributed, pending, min(1.0, bound / 5.0))
        for future in done:
            if future.cancelled() and dask_client.status != "running":
                lost.add(future)
            else:
                finish(future, _outcome(future, bound, words))
        if lost and dask_client.status == "running":  # connected again: cancelled for good
            for future in lost:
                finish(future, (None, "cancelled while the Dask scheduler was unreachable"))
            lost = set()
        if not (pending or lost):
            break
        cause = watch.stalled(bool(done - lost), len(pending) + len(lost))
        if cause is not None:
            if dask_client.status == "running":
                cause += _last_words(dask_client, started)
                with contextlib.suppress(OSError):  # the connection broke meanwhile
                    dask_client.cancel(list(pending))
            return outcomes, cause
    return outcomes, None


def _wait(distributed, pending: set, seconds: float) -> set:
    """The futures of ``pending`` that end within ``seconds`` (removed from it)."""
    if not pending:
        time.sleep(seconds)
        return set()
    try:
        done = distributed.wait(list(pending), timeout=seconds, return_when="FIRST_COMPLETED").done
    except TimeoutError:
        return set()
    except CancelledError:  # Dask's wait refuses cancelled futures: they are done
        done = {future for future in pending if future.done()}
    pending.difference_update(done)
    return set(done)


def results(dask_client, futures: Sequence, what: tuple[str, str]) -> list:
    """The values of ``futures``, in order; ClusterError naming the tasks that failed or were
    not completed, and why (``what``: a task and tasks in words, for the message)."""
    outcomes, cause = gather(dask_client, futures)
    failed = [(i, o[1]) for i, o in enumerate(outcomes) if o is not None and o[1] is not None]
    missing = [i for i, o in enumerate(outcomes) if o is None]
    if not failed and not missing:
        return [value for value, _ in outcomes]
    count = len(futures)
    parts = [f"{what[0]} {i + 1} of {count} failed ({message})" for i, message in failed[:3]]
    if missing:
        parts.append(f"{len(missing)} of {count} {what[1]} were not completed ({cause})")
    raise ClusterError("; ".join(parts))


def _outcome(future, bound: float, last_words: Callable[[], str]) -> tuple:
    """(value, None) or (None, message) of a future that ended; ``last_words()`` the clause of
    the workers' last errors, for a task whose workers died."""
    from distributed import KilledWorker
    from distributed.scheduler import NoValidWorkerError

    try:
        return future.result(timeout=bound), None
    except TimeoutError:
        return None, f"its result could not be fetched within {bound:g} s"
    except KilledWorker as error:
        count = error.allowed_failures + 1
        return None, (
            f"the Dask worker{'s' if count > 1 else ''} that ran it died ({count} attempt"
            f"{'s' if count > 1 else ''}, the last on {error.last_worker.address}: Dask's "
            f"KilledWorker){last_words()}"
        )
    except NoValidWorkerError as error:
        return None, f"no Dask worker took it within {error.timeout:g} s{last_words()}"
    except Exception as error:  # the task's own exception, or a cancelled future
        return None, f"{type(error).__name__}: {error}"


class _Watch:
    """Whether a run has stalled: how long the scheduler has been unreachable, no worker been
    running, or no task finished while none was processing on a worker (given to it: being
    deserialised, waiting in its queue or computing; a task that computes for ever on a live
    worker is waited for)."""

    def __init__(self, dask_client, bound: float):
        self.client = dask_client
        self.bound = bound
        self.since: dict[str, float] = {}

    def _over(self, condition: str, holds: bool) -> bool:
        """Whether ``condition`` has held for ``bound`` seconds (it holds now: ``holds``)."""
        if not holds:
            self.since.pop(condition, None)
            return False
        now = time.monotonic()
        return now - self.since.setdefault(condition, now) >= self.bound

    def stalled(self, progress: bool, waiting: int) -> str | None:
        """The cause of a stall that has lasted the bound, else None."""
        bound = f"{self.bound:g} s"
        workers, processing = self._state()
        if self._over("scheduler", workers is None):
            address = getattr(self.client.scheduler, "address", None) or "?"
            return f"the Dask scheduler {address} has been unreachable for {bound}"
        if workers is None:
            return None
        running = [w for w in workers if w.get("status") == "running"]
        if self._over("workers", not running):
            states = ", ".join(sorted({str(w.get("status")) for w in workers})) or "none left"
            return f"no Dask worker has been running for {bound} (workers: {states})"
        if self._over("progress", not (progress or processing)):
            return (
                f"no task has finished or been given to a worker for {bound} while {waiting} waited"
            )
        return None

    def _state(self) -> tuple[list | None, bool]:
        """The scheduler's workers (None if it cannot be reached) and whether any task is
        processing on one."""
        if self.client.status != "running":
            return None, False
        try:
            workers = self.client.scheduler_info(n_workers=-1).get("workers", {})
            return list(workers.values()), any(self.client.processing().values())
        except OSError:  # the connection broke meanwhile (Dask's CommClosedError)
            return None, False


def _last_words(dask_client, started: float) -> str:
    """The errors the workers logged since ``started`` (the last two), as a clause."""
    try:
        events = dask_client.get_events(LAST_WORDS_TOPIC)
    except Exception:  # the scheduler has gone meanwhile: nothing to quote
        return ""
    texts = []
    for stamp, message in events:
        text = f"{message.get('worker')}: {message.get('text')}"
        if stamp >= started and text not in texts:
            texts.append(text)
    return f"; the workers' last errors: {' | '.join(texts[-2:])}" if texts else ""


def _last_words_plugin():
    """A worker plugin that sends the errors a worker's ``distributed`` loggers log (its first
    :data:`_LAST_WORDS_LIMIT`) to the scheduler's event log, topic :data:`LAST_WORDS_TOPIC`.

    Each is sent on a connection of its own, from a thread of its own that the logging call
    waits for (2 s at most), so that it arrives before the worker goes on: also when the
    worker closes because of it (a task it could not deserialise). The classes are made here,
    so that they travel by value: a worker needs no railvib to take the plugin.
    """
    from distributed.diagnostics.plugin import WorkerPlugin

    topic, limit = LAST_WORDS_TOPIC, _LAST_WORDS_LIMIT

    class Forward(logging.Handler):
        def __init__(self, worker):
            super().__init__(logging.ERROR)
            self.worker = worker
            self.sent = 0
            self.failed = False  # a send failed: the scheduler is gone, the worker closing

        def emit(self, record) -> None:
            try:
                status = getattr(self.worker.status, "name", "")
                if self.sent >= limit or self.failed or status not in ("running", "paused"):
                    return
                self.sent += 1
                text = record.getMessage()
                error = record.exc_info[1] if record.exc_info else None
                if error is not None:
                    text += f": {type(error).__name__}: {error}"
                message = {"worker": self.worker.address, "text": text[:2000]}
                sender = threading.Thread(target=self.send, args=(message,))
                sender.start()
                sender.join(timeout=2.0)
                self.failed = self.failed or sender.is_alive()
            except Exception:  # a logging handler must never raise
                self.failed = True

        def send(self, message: dict) -> None:
            import asyncio  # deferred: a process that starts no cluster needs no event loop

            from distributed.core import rpc

            async def send() -> None:
                address, arguments = self.worker.scheduler.address, self.worker.connection_args
                async with rpc(address, connection_args=arguments, timeout=2) as scheduler:
                    await scheduler.log_event(topic=topic, msg=message)

            try:
                asyncio.run(send())
            except Exception:
                self.failed = True

    class LastWords(WorkerPlugin):
        def setup(self, worker=None) -> None:
            self.handler = Forward(worker)
            logging.getLogger("distributed").addHandler(self.handler)

        def teardown(self, worker=None) -> None:
            logging.getLogger("distributed").removeHandler(self.handler)

    return LastWords()


def release_processes() -> None:
    """Stop and reap the child process a local cluster leaves in this process once it is
    closed: Python's ``multiprocessing`` resource tracker (started with the first spawned
    worker, it would end only after this process, a zombie until its new parent reaps it).

    For a command line about to exit. Nothing is done while a ``multiprocessing`` child of this
    process lives (it holds the tracker's pipe: the tracker would not end); a process that goes
    on using ``multiprocessing`` gets a new tracker when it needs one.
    """
    import multiprocessing
    from multiprocessing import resource_tracker

    tracker = getattr(resource_tracker, "_resource_tracker", None)
    stop = getattr(tracker, "_stop", None)  # CPython's own (its tests stop the tracker so)
    if stop is None or getattr(tracker, "_pid", None) is None:
        return
    if multiprocessing.active_children():
        return
    with contextlib.suppress(OSError):
        stop()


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
