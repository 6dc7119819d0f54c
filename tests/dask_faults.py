"""A Dask cluster with a fault, for the tests of railvib's Dask runs (tests/test_dask_runs.py).

``python tests/dask_faults.py FAULT [--threads N] [--workers N]`` starts a local cluster of
worker processes (with nannies), gives every worker (also one that a nanny restarts) the fault
as a worker plugin, prints the scheduler's address on stdout and runs until it is killed:

- ``none``: no fault;
- ``hide-railvib``: the workers cannot import railvib (``sys.modules["railvib"] = None``), as
  workers of a cluster installed without it: a task pickled by reference to a railvib module
  cannot be deserialised there, and the worker closes;
- ``die-on-task-N``: a worker process ends (``os._exit(3)``) when its N-th task starts, as one
  killed by the kernel; the scheduler gives up a task after its first dying worker
  (``distributed.scheduler.allowed-failures`` 0), and the nanny starts a new worker.

A scheduler that goes away: kill this process (its process group, with the workers).
This file imports nothing of railvib: the workers re-import it as ``__mp_main__``.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import time

import dask
import distributed
from distributed.diagnostics.plugin import WorkerPlugin


class HideRailvib(WorkerPlugin):
    def setup(self, worker=None) -> None:
        if "railvib" not in sys.modules:
            sys.modules["railvib"] = None


class DieOnTask(WorkerPlugin):
    def __init__(self, number: int):
        self.number = number
        self.started = 0

    def transition(self, key, start, finish, **kwargs) -> None:
        if finish == "executing":
            self.started += 1
            if self.started == self.number:
                os._exit(3)


def plugin(fault: str):
    if fault == "none":
        return None
    if fault == "hide-railvib":
        return HideRailvib()
    if fault.startswith("die-on-task-"):
        return DieOnTask(int(fault.rpartition("-")[2]))
    raise SystemExit(f"unknown fault {fault!r}")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("fault")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--workers", type=int, default=1)
    args = parser.parse_args()
    fault = plugin(args.fault)
    settings = {
        "distributed.scheduler.allowed-failures": 0,
        "distributed.worker.profile.enabled": False,
        "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    }
    with dask.config.set(settings):
        cluster = distributed.LocalCluster(
            n_workers=args.workers,
            threads_per_worker=args.threads,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        )
        with distributed.Client(cluster) as client:
            if fault is not None:
                client.register_plugin(fault, name="fault")
        print(cluster.scheduler_address, flush=True)
        while True:
            time.sleep(60)


if __name__ == "__main__":
    main()
