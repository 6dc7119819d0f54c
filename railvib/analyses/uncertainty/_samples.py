"""The samples of an uncertainty run on Dask: one task per sample, its numbers back.

A sample is one :func:`railvib.predict` at every distance of the spec and one
:func:`railvib.passage_signal` at each distance (one passage seed per sample, the same at every
distance: the one train seen by all receivers), evaluated as ``railvib assess`` evaluates a
passage: KB_Fmax, the 30 s cycle maxima and KB_FTr by day and night (DIN 4150-2), VdB_max
(FTA) and v_w,max (NS 8176). The verdicts are made from these numbers on the client
(:mod:`._summary`), so the samples file holds everything they need.

Every sample's arguments and seed are fixed before it is submitted, so its numbers do not depend
on the worker that computes it, nor on what that worker computed before (the caches hand back
what a cold computation of the same case gives).
"""

from __future__ import annotations

import numpy as np

from ...engine.predict import predict
from ...engine.signal import passage_signal
from ..assess._criteria import load_criteria
from ..assess._evaluation import kb_fti, kb_ftr
from ..assess._filters import kb_f, v_w_max, vdb_max
from ..cluster import client, gather, import_distributed, worker_count

__all__ = ["BAND_FIELDS", "DISTANCE_FIELDS", "passage_seed", "run", "run_samples"]

#: Per-sample band arrays (distance × band): name -> Prediction attribute.
BAND_FIELDS = {
    "v_total_m_per_s": "total",
    "v_static_m_per_s": "static",
    "v_dynamic_m_per_s": "dynamic",
}
#: Per-sample numbers per distance.
DISTANCE_FIELDS = (
    "v_rms_m_per_s",
    "kb_fmax",
    "vdb_max",
    "v_w_max_m_per_s",
    "kb_ftr_day",
    "kb_ftr_night",
)


def passage_seed(seed: int, index: int) -> int:
    """The passage seed of sample ``index`` of a run seeded ``seed`` (independent streams of
    numpy's SeedSequence; the same whatever the worker)."""
    state = np.random.SeedSequence([seed, index]).generate_state(2, dtype=np.uint32)
    return int(state[0]) << 31 | int(state[1]) >> 1


def run_samples(items: list[tuple], settings: dict) -> list[tuple[int, dict | None, str | None]]:
    """Worker task: each (index, predict arguments, passage seed) computed; (index, values,
    None) or (index, None, message). An exception of one sample does not stop the others."""
    results = []
    for index, arguments, seed in items:
        try:
            results.append((index, evaluate(arguments, seed, settings), None))
        except Exception as error:
            results.append((index, None, f"{type(error).__name__}: {error}"))
    return results


def evaluate(arguments: dict, seed: int, settings: dict) -> dict:
    """One sample: the prediction at the spec's distances and one passage at each."""
    distances = list(settings["distances"])
    prediction = predict(**arguments, distance=distances)
    values = {
        name: np.atleast_2d(np.asarray(getattr(prediction, attribute)))
        for name, attribute in BAND_FIELDS.items()
    }
    values["v_rms_m_per_s"] = np.sqrt(np.sum(values["v_total_m_per_s"] ** 2, axis=-1))
    din = load_criteria("din4150_2")
    numbers = {name: [] for name in DISTANCE_FIELDS[1:]}
    for x in distances:
        signal = passage_signal(
            **arguments, distance=x, seed=seed, sampling_rate=settings["sampling_rate"]
        )
        fs = signal.sampling_rate
        velocity = np.asarray(signal.velocity)
        kb = kb_f(velocity, fs)
        cycles = kb_fti(kb, fs, din.cycle)
        numbers["kb_fmax"].append(float(np.max(kb)))
        numbers["vdb_max"].append(float(vdb_max(velocity, fs)))
        numbers["v_w_max_m_per_s"].append(float(v_w_max(velocity, fs)))
        for period in ("day", "night"):
            rated = kb_ftr(
                cycles,
                settings[f"passages_{period}"],
                din.hours(period),
                cycle=din.cycle,
                zero_threshold=din.zero_threshold,
            )
            numbers[f"kb_ftr_{period}"].append(rated)
    values.update({name: np.array(v) for name, v in numbers.items()})
    return values


def run(items: list[tuple], settings: dict, workers, scheduler, report) -> dict:
    """The samples on a Dask cluster (a new local one, or ``scheduler``'s): index -> (values,
    message), and the number of workers. A message is ``"failed: ..."`` or, for the samples
    left when the run was given up (:func:`railvib.analyses.cluster.gather`), ``"not completed:
    ..."`` with the cause."""
    distributed = import_distributed("railvib uncertainty", extra="uncertainty")
    outcomes: dict[int, tuple[dict | None, str | None]] = {}
    with client(distributed, workers, scheduler) as dask_client:
        count = worker_count(dask_client)
        futures = [dask_client.submit(run_samples, [item], settings, pure=False) for item in items]

        def each(number: int, outcome: tuple) -> None:
            results, error = outcome
            if results is None:  # the task failed as a whole (its worker died, ...)
                results = [(items[number][0], None, error)]
            for index, values, message in results:
                outcomes[index] = (values, None if message is None else f"failed: {message}")
            report(len(outcomes), len(items))

        report(0, len(items))
        _, cause = gather(dask_client, futures, each=each)
    for index, *_ in items:
        outcomes.setdefault(index, (None, f"not completed: {cause}"))
    return {"outcomes": outcomes, "workers": count}
