"""A Dask task refused before it runs if its estimated memory exceeds what a worker may use.

A sweep's case or an uncertainty sample that needs more memory than its worker's
``memory_limit`` allows would have Dask's nanny kill the worker mid-run. :func:`check_tasks`,
which ``railvib sweep`` and ``railvib uncertainty`` call before they submit anything, refuses
such a task instead: a ValueError that names the task, its estimate and the limit. A task may
use the smallest worker's ``memory_limit`` times Dask's ``distributed.worker.memory.terminate``
fraction (0.95 by default), the point at which the nanny restarts a worker; the estimates are
the case layer's a-priori bounds (:mod:`railvib.engine.resources`) of a fresh process, so a
worker whose cache holds earlier results (at most :attr:`railvib.base.memo.Cache.max_bytes`)
may use more. A cluster whose workers have no limit, or a limit that no single prediction or
passage the case layer admits can exceed (:data:`railvib.engine.resources.MEMORY_LIMIT`), costs
no estimate at all.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from ..engine.case import prediction_case, signal_case
from ..engine.resources import MEMORY_LIMIT, prediction_bytes
from ..engine.signal import passage_memory

__all__ = ["check_tasks", "prediction_need", "sample_need", "worker_budget"]


def worker_budget(client) -> float | None:
    """Bytes a task may use on the smallest worker of ``client``'s cluster (its
    ``memory_limit`` times Dask's terminate fraction), or None where no worker has a limit."""
    import dask  # deferred: the sweep extra

    limits = [
        float(info["memory_limit"])
        for info in client.scheduler_info().get("workers", {}).values()
        if info.get("memory_limit")
    ]
    if not limits:
        return None
    fraction = dask.config.get("distributed.worker.memory.terminate", 0.95)
    return min(limits) * (float(fraction) if fraction else 1.0)


def check_tasks(
    client, tasks: Iterable, need: Callable, describe: Callable, *, always: bool = False
) -> None:
    """Refuse (ValueError), before anything is submitted, the first of ``tasks`` whose
    ``need(task)`` (bytes) exceeds :func:`worker_budget`; ``describe(task)`` names it.

    Where the workers may use at least :data:`MEMORY_LIMIT` (or have no limit), nothing is
    estimated unless ``always``: then ``need`` runs for every task, and the case layer's own
    refusal above the limit (raised by ``need``) comes before submission too.
    """
    budget = worker_budget(client)
    if (budget is None or budget >= MEMORY_LIMIT) and not always:
        return  # the case layer refuses every prediction and passage above MEMORY_LIMIT
    budget = min(budget or MEMORY_LIMIT, MEMORY_LIMIT)
    for task in tasks:
        needed = need(task)
        if needed > budget:
            raise ValueError(
                f"{describe(task)} would need about {needed / 1e9:.3g} GB of memory, more than "
                f"a worker may use ({budget / 1e9:.3g} GB: the smallest worker's memory_limit "
                "times distributed.worker.memory.terminate); refused before anything ran "
                "(docs/resources.md)"
            )


def prediction_need(arguments: dict) -> float:
    """The estimated peak memory of ``railvib.predict(**arguments)``, bytes."""
    return prediction_bytes(prediction_case(arguments))


def sample_need(arguments: dict, distances, sampling_rate: float) -> float:
    """The estimated peak memory of an uncertainty sample: the prediction at ``distances`` and
    one passage at each of them (one after the other), bytes."""
    needs = [prediction_need({**arguments, "distance": list(distances)})]
    for x in distances:
        signal = signal_case({**arguments, "distance": x, "sampling_rate": sampling_rate})
        needs.append(passage_memory(signal))
    return max(needs)
