"""The samples of an uncertainty run on Dask: one task per sample, its numbers back.

A sample is one :func:`railvib.predict` at every distance of the spec and one
:func:`railvib.passage_signal` at each distance (one passage seed per sample, the same at every
distance: the one train seen by all receivers), evaluated as ``railvib assess`` evaluates a
passage: KB_Fmax (DIN 4150-2; SBR-B's V_eff,max in mm/s), VdB_max (FTA), v_w,max (NS 8176) and
the passage's VDV (BS 6472-1), and, for each period whose trains the spec gives, the ratings of
that many passages like this one: KB_FTr (DIN 4150-2), V_per (SBR-B) and the period's VDV
(:func:`rated_fields`). The verdicts are made from these numbers on the client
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
from ..assess._evaluation import kb_fti, ratings
from ..assess._filters import kb_f, v_w_max, vdb_max
from ..assess._vdv import vdv, vdv_period
from ..cluster import client, gather, import_distributed, worker_count
from ..worker_memory import check_tasks, sample_need

__all__ = [
    "BAND_FIELDS",
    "BUILDING_FIELD",
    "DISTANCE_FIELDS",
    "passage_seed",
    "rated_fields",
    "run",
    "run_samples",
]

#: Per-sample band arrays (distance × band): name -> Prediction attribute.
BAND_FIELDS = {
    "v_total_m_per_s": "total",
    "v_static_m_per_s": "static",
    "v_dynamic_m_per_s": "dynamic",
}
#: Per-sample numbers per distance, whatever the traffic.
DISTANCE_FIELDS = ("v_rms_m_per_s", "kb_fmax", "vdb_max", "v_w_max_m_per_s", "vdv_m_per_s1_75")
#: With a building: the room's L_pA,Fmax per distance, dB(A).
BUILDING_FIELD = "lpa_max_dBA"
#: The ratings of a period's trains: (standard, field prefix); one field per period.
RATED = (("DIN 4150-2", "kb_ftr"), ("SBR-B", "v_per_mm_per_s"), ("BS 6472-1", "vdv"))


def rated_fields(trains: dict) -> tuple[str, ...]:
    """The rating fields of the periods whose trains are given (``trains``: the counts of
    :func:`railvib.analyses.assess._traffic.period_trains`), e.g. ``kb_ftr_day``,
    ``v_per_mm_per_s_evening``, ``vdv_night``."""
    return tuple(
        f"{prefix}_{period}"
        for standard, prefix in RATED
        for period, n in trains[standard].items()
        if n is not None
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
    trains = settings["trains"]
    numbers = {name: [] for name in (*DISTANCE_FIELDS[1:], *rated_fields(trains))}
    if "building" in arguments:
        numbers[BUILDING_FIELD] = []
    for x in distances:
        signal = passage_signal(
            **arguments, distance=x, seed=seed, sampling_rate=settings["sampling_rate"]
        )
        for name, value in _passage_numbers(signal, trains).items():
            numbers[name].append(value)
    values.update({name: np.array(v) for name, v in numbers.items()})
    return values


def _passage_numbers(signal, trains: dict) -> dict:
    """One passage's numbers and the ratings of the periods' trains of passages like it (on
    the building's floor if the signal has one, and then the room's L_pA,Fmax)."""
    din, sbr = load_criteria("din4150_2"), load_criteria("sbr_b")
    fs = signal.sampling_rate
    inside = signal.floor_velocity is not None
    velocity = np.asarray(signal.floor_velocity if inside else signal.velocity)
    kb = kb_f(velocity, fs)
    acceleration = signal.floor_acceleration if inside else signal.acceleration
    one_vdv = float(vdv(np.asarray(acceleration), fs))
    numbers = {
        "kb_fmax": float(np.max(kb)),
        "vdb_max": float(vdb_max(velocity, fs)),
        "v_w_max_m_per_s": float(v_w_max(velocity, fs)),
        "vdv_m_per_s1_75": one_vdv,
        **({BUILDING_FIELD: float(np.max(signal.room_level_A))} if inside else {}),
    }
    cycles, tops = kb_fti(kb, fs, din.cycle), kb_fti(kb, fs, sbr.cycle)  # V_eff = KB_F mm/s
    for prefix, maxima, counts, criteria in (
        ("kb_ftr", cycles, trains["DIN 4150-2"], din),
        ("v_per_mm_per_s", tops, trains["SBR-B"], sbr),
    ):
        for period, rated in ratings(maxima, counts, criteria).items():
            if rated is not None:
                numbers[f"{prefix}_{period}"] = rated
    for period, n in trains["BS 6472-1"].items():
        if n is not None:
            numbers[f"vdv_{period}"] = vdv_period([one_vdv], n)
    return numbers


def run(items: list[tuple], settings: dict, workers, scheduler, report) -> dict:
    """The samples on a Dask cluster (a new local one, or ``scheduler``'s): index -> (values,
    message), and the number of workers. A message is ``"failed: ..."`` or, for the samples
    left when the run was given up (:func:`railvib.analyses.cluster.gather`), ``"not completed:
    ..."`` with the cause."""
    distributed = import_distributed("railvib uncertainty", extra="uncertainty")
    outcomes: dict[int, tuple[dict | None, str | None]] = {}
    with client(distributed, workers, scheduler) as dask_client:
        count = worker_count(dask_client)
        check_tasks(  # a sample its worker's memory_limit cannot hold: refused before any runs
            dask_client,
            items,
            lambda item: sample_need(item[1], settings["distances"], settings["sampling_rate"]),
            lambda item: f"sample {item[0]}",
        )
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
