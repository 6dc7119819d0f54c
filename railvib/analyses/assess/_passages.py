"""Assessment of seeded passages: one :func:`railvib.passage_signal` per seed, then the verdicts.

Every seed is another passage on another random support, so the seeds give the statistics that a
measurement campaign of many passages would: the per-seed KB_Fmax, VdB_max and v_w,max, their
medians, NS 8176's v_w,95, DIN 4150-2's KB_FTr for given passages per day and night, and the
verdicts against the guide values of ``models/criteria``.

Single-event quantities are judged by their maximum over the simulated passages (DIN 4150-2's
KB_Fmax is the maximum during the evaluation time; for FTA this is conservative); the medians are
reported beside them.
"""

from __future__ import annotations

import inspect
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from ...base.validate import check_int, check_non_negative
from ...engine.case import signal_case
from ...engine.resources import check_passages
from ...engine.signal import passage_samples, passage_signal
from ._criteria import load_criteria
from ._evaluation import din_verdict, kb_fti, kb_ftr, statistical_maximum
from ._filters import kb_f, kb_fmax, v_w_max, vdb_max

__all__ = ["PassageAssessment", "Verdict", "floor_ground_kb", "passage_assessment"]

#: Largest number of seeds (passages) of one assessment.
MAX_SEEDS = 10_000
_SIGNAL_ARGUMENTS = tuple(p for p in inspect.signature(passage_signal).parameters if p != "seed")


@dataclass(frozen=True, kw_only=True)
class Verdict:
    """One row of the verdict table: a quantity, its value, the guide value and the verdict."""

    standard: str
    quantity: str
    value: float
    unit: str
    guide: str
    verdict: str
    note: str = ""


@dataclass(frozen=True, kw_only=True)
class PassageAssessment:
    """Result of :func:`passage_assessment`.

    Attributes
    ----------
    seeds : ndarray of int
        The seeds, one passage each.
    kb_fmax, vdb_max, v_w_max : ndarray
        Per seed: KB_Fmax (1), VdB_max (dB re 1 µin/s), v_w,max (m/s).
    kb_fti : ndarray, shape (n_seeds, n_cycles)
        Per seed: the 30 s cycle maxima of KB_F (cycle 1 starts with the passage window).
    statistics : dict
        ``KB_Fmax`` (maximum over the seeds), ``KB_Fmax_median``, ``KB_FTr_day``,
        ``KB_FTr_night``, ``VdB_max`` (maximum), ``VdB_max_median``, ``v_w_max_median`` (m/s),
        ``v_w95`` (m/s, NS 8176 statistical maximum), ``passages`` (number of seeds).
    verdicts : tuple of Verdict
        DIN 4150-2 (day and night), FTA and NS 8176 rows.
    median_seed : int
        The seed whose KB_Fmax is the median (the lower middle one for an even count).
    time, kb_f_median : ndarray
        Sample times (s) and KB_F(t) of the median passage.
    settings : dict
        Criteria chosen, passages per day/night, sampling rate, signal arguments.
    """

    seeds: np.ndarray
    kb_fmax: np.ndarray
    vdb_max: np.ndarray
    v_w_max: np.ndarray
    kb_fti: np.ndarray
    statistics: dict
    verdicts: tuple
    median_seed: int
    time: np.ndarray
    kb_f_median: np.ndarray
    settings: dict = field(default_factory=dict)


def passage_assessment(
    *,
    seeds: object = range(20),
    area: str = "residential",
    din_table: str = "rail",
    passages_day: float = 0.0,
    passages_night: float = 0.0,
    fta_category: int = 2,
    ns_class: str = "C",
    workers: int = 1,
    progress: bool = False,
    **signal_arguments: object,
) -> PassageAssessment:
    """Assess one passage per seed against DIN 4150-2, FTA and NS 8176.

    Parameters
    ----------
    seeds : iterable of int
        Seeds of :func:`railvib.passage_signal`, 2 to 10000 distinct integers >= 0.
    area : str
        DIN 4150-2 area class: industrial, commercial, mixed, residential, special.
    din_table : str
        DIN 4150-2 table: "rail" (above-ground railways, 6.5.3.4; default), "rail_opnv",
        "rail_underground" or "general" (Table 1).
    passages_day, passages_night : float
        Passages (trains) 06–22 h and 22–06 h, >= 0: KB_FTr and the FTA event frequency (their sum).
    fta_category : int
        FTA land-use category 1, 2 (residences, default) or 3.
    ns_class : str
        NS 8176 class to meet, "A" to "D" (default C, the building regulation's).
    workers : int
        Processes for the seeds, 1 to 64; 1 (default) runs them here, reusing the model caches
        (after the first seed a passage costs 0.1–0.3 s), more start a process pool (each process
        pays the cold model computation once).
    progress : bool
        A progress bar on stderr.
    **signal_arguments
        The arguments of :func:`railvib.passage_signal` except ``seed`` (``speed`` is required;
        ``scenario``, ``distance``, ``stiffness_scatter``, ``sampling_rate`` (default 1024 Hz),
        ...).

    Returns
    -------
    PassageAssessment
    """
    seed_list = _seeds(seeds)
    _check_signal_arguments(signal_arguments)
    workers = check_int("workers", workers, 1, 64)
    din, fta, ns = load_criteria("din4150_2"), load_criteria("fta_2018"), load_criteria("ns8176")
    guides = {p: din.guide(din_table, area, p) for p in ("day", "night")}
    events = check_non_negative("passages_day", passages_day) + check_non_negative(
        "passages_night", passages_night
    )
    frequency, criterion = fta.criterion(fta_category, events)
    class_limit = ns.limit(ns_class)

    first_case = signal_case({**signal_arguments, "seed": seed_list[0]})
    check_passages(len(seed_list), passage_samples(first_case))  # the records, kept together
    first = passage_signal(seed=seed_list[0], **signal_arguments)
    fs = first.sampling_rate
    velocities = _velocities(first, seed_list, signal_arguments, workers, progress)
    kb = kb_f(velocities, fs)
    per_seed_kb = kb.max(axis=-1)
    per_seed_vdb = np.atleast_1d(vdb_max(velocities, fs))
    per_seed_vw = np.atleast_1d(v_w_max(velocities, fs))
    cycles = kb_fti(kb, fs, din.cycle)
    ftr = _rated_strengths(cycles, din, passages_day, passages_night)
    order = np.argsort(per_seed_kb, kind="stable")
    median_index = int(order[(len(order) - 1) // 2])
    statistics = _statistics(per_seed_kb, per_seed_vdb, per_seed_vw, ftr, ns.factor)
    verdicts = _verdicts(
        statistics, guides, (frequency, criterion, fta_category), (ns, ns_class, class_limit)
    )
    settings = {
        "area": area,
        "din_table": din_table,
        "passages_day": float(passages_day),
        "passages_night": float(passages_night),
        "fta_category": fta_category,
        "fta_event_frequency": frequency,
        "ns_class": ns_class,
        "sampling_rate": fs,
        "signal": {k: v for k, v in signal_arguments.items() if _plain(v)},
        "guide_values": {p: vars(g) for p, g in guides.items()},
    }
    return PassageAssessment(
        seeds=np.array(seed_list),
        kb_fmax=per_seed_kb,
        vdb_max=per_seed_vdb,
        v_w_max=per_seed_vw,
        kb_fti=cycles,
        statistics=statistics,
        verdicts=verdicts,
        median_seed=seed_list[median_index],
        time=np.asarray(first.time),
        kb_f_median=kb[median_index],
        settings=settings,
    )


def _check_signal_arguments(signal_arguments: dict) -> None:
    """Refuse arguments passage_signal does not take, and a missing speed."""
    unknown = sorted(set(signal_arguments) - set(_SIGNAL_ARGUMENTS))
    if unknown:
        raise ValueError(
            f"unknown argument(s) {', '.join(unknown)}; passage_signal takes "
            f"{', '.join(_SIGNAL_ARGUMENTS)} (and passage_assessment the seeds)"
        )
    if "speed" not in signal_arguments:
        raise ValueError("speed (m/s) is required, as for passage_signal")


def _rated_strengths(cycles, din, passages_day: float, passages_night: float) -> dict:
    """DIN 4150-2 KB_FTr by day and by night from the KB_FTi of the passages."""
    return {
        p: kb_ftr(
            cycles,
            passages_day if p == "day" else passages_night,
            din.hours(p),
            cycle=din.cycle,
            zero_threshold=din.zero_threshold,
        )
        for p in ("day", "night")
    }


def _statistics(per_seed_kb, per_seed_vdb, per_seed_vw, ftr: dict, ns_factor) -> dict:
    """The assessment's numbers over the passages (see :class:`PassageAssessment`)."""
    return {
        "KB_Fmax": float(per_seed_kb.max()),
        "KB_Fmax_median": float(np.median(per_seed_kb)),
        "KB_FTr_day": ftr["day"],
        "KB_FTr_night": ftr["night"],
        "VdB_max": float(per_seed_vdb.max()),
        "VdB_max_median": float(np.median(per_seed_vdb)),
        "v_w_max_median": float(np.median(per_seed_vw)),
        "v_w95": statistical_maximum(per_seed_vw, ns_factor),
        "passages": int(per_seed_kb.size),
    }


def _plain(value: object) -> bool:
    return isinstance(value, str | int | float | bool) or value is None


def _seeds(seeds: object) -> list[int]:
    try:
        values = list(seeds)  # type: ignore[call-overload]
    except TypeError:
        raise ValueError(f"seeds must be an iterable of integers, got {seeds!r}") from None
    if not 2 <= len(values) <= MAX_SEEDS:
        raise ValueError(f"seeds must hold between 2 and {MAX_SEEDS} seeds, got {len(values)}")
    checked = [check_int("seed", s, 0, 2**63 - 1) for s in values]
    if len(set(checked)) != len(checked):
        raise ValueError("seeds must be distinct (one passage per seed)")
    return checked


def _report(done: int, total: int, enabled: bool) -> None:
    if enabled:
        fraction = done / total
        print(
            f"\r[{'#' * int(30 * fraction):<30}] {100 * fraction:5.1f} % passage {done}/{total}",
            end="\n" if done >= total else "",
            file=sys.stderr,
            flush=True,
        )


def _one_velocity(arguments: tuple) -> np.ndarray:
    seed, signal_arguments = arguments
    return np.asarray(passage_signal(seed=seed, **signal_arguments).velocity)


def _velocities(first, seeds, signal_arguments, workers, progress) -> np.ndarray:
    """The velocity records of all seeds, stacked (n_seeds, n_samples)."""
    records = [np.asarray(first.velocity)]
    _report(1, len(seeds), progress)
    rest = [(s, signal_arguments) for s in seeds[1:]]
    if workers == 1:
        for i, item in enumerate(rest, start=2):
            records.append(_one_velocity(item))
            _report(i, len(seeds), progress)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for i, record in enumerate(pool.map(_one_velocity, rest), start=2):
                records.append(record)
                _report(i, len(seeds), progress)
    return np.vstack(records)


def _verdicts(statistics, guides, fta, ns) -> tuple:
    rows = []
    for period in ("day", "night"):
        guide = guides[period]
        decision = din_verdict(statistics["KB_Fmax"], statistics[f"KB_FTr_{period}"], guide)
        word = "satisfied" if decision.satisfied else "not satisfied"
        rows.append(
            Verdict(
                standard="DIN 4150-2",
                quantity=f"KB_Fmax ({period})",
                value=statistics["KB_Fmax"],
                unit="1",
                guide=f"A_u = {guide.A_u:g}, A_o = {guide.A_o:g}",
                verdict=word,
                note=decision.reason,
            )
        )
        rows.append(
            Verdict(
                standard="DIN 4150-2",
                quantity=f"KB_FTr ({period})",
                value=statistics[f"KB_FTr_{period}"],
                unit="1",
                guide=f"A_r = {guide.A_r:g}",
                verdict=word,
                note="decides only if A_u < KB_Fmax <= A_o",
            )
        )
    frequency, criterion, category = fta
    vdb = statistics["VdB_max"]
    rows.append(
        Verdict(
            standard="FTA 2018",
            quantity="VdB_max",
            value=vdb,
            unit="VdB",
            guide=f"{criterion:g} VdB (category {category}, {frequency} events)",
            verdict="no impact" if vdb <= criterion else "impact",
        )
    )
    criteria, name, limit = ns
    v95 = statistics["v_w95"]
    count = statistics["passages"]
    note = f"class {criteria.classify(v95)}"
    if count < criteria.min_passages:
        note += f"; only {count} passages (NS 8176 asks for >= {criteria.min_passages})"
    rows.append(
        Verdict(
            standard="NS 8176",
            quantity="v_w95",
            value=v95,
            unit="m/s",
            guide=f"class {name}: {limit * 1e3:g} mm/s",
            verdict=f"class {name} met" if v95 <= limit else f"class {name} not met",
            note=note,
        )
    )
    return tuple(rows)


def floor_ground_kb(ground: object, floor: object, sampling_rate: float) -> dict:
    """KB_Fmax of a floor record against the ground's (for the coupled building example).

    Parameters
    ----------
    ground, floor : array_like, 1-D
        Ground and floor velocity on the same time axis, m/s.
    sampling_rate : float
        Hz, in [500, 100000] (the communication rate of the co-simulation, e.g. 1000 Hz).

    Returns
    -------
    dict
        ``KB_Fmax_ground``, ``KB_Fmax_floor`` (1) and ``ratio`` (floor / ground; 0 if the ground
        is at rest).
    """
    g = kb_fmax(ground, sampling_rate)
    f = kb_fmax(floor, sampling_rate)
    if np.ndim(g) != 0 or np.ndim(f) != 0:
        raise ValueError("ground and floor must each be one record (1-D)")
    return {"KB_Fmax_ground": g, "KB_Fmax_floor": f, "ratio": f / g if g > 0.0 else 0.0}
