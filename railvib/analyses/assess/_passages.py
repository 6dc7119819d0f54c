"""Assessment of seeded passages: one :func:`railvib.passage_signal` per seed, then the verdicts.

Every seed is another passage on another random support, so the seeds give the statistics that a
measurement campaign of many passages would: the per-seed KB_Fmax (= SBR-B's V_eff,max in mm/s),
VdB_max, v_w,max and VDV, their medians, NS 8176's v_w,95, and with the traffic counts
(:mod:`._traffic`) DIN 4150-2's KB_FTr, SBR-B's V_per and BS 6472-1's VDV of each period; then the
verdicts against the guide values of ``models/criteria`` (:mod:`._verdicts`).

Single-event quantities are judged by their maximum over the simulated passages (DIN 4150-2's
KB_Fmax is the maximum during the evaluation time; for FTA this is conservative); the medians are
reported beside them. A period's rating of n passages (KB_FTr, V_per, VDV) takes the simulated
passages as a random sample of the n: n times their mean square cycle sum, n times their mean
fourth power of VDV.
"""

from __future__ import annotations

import inspect
import sys
from dataclasses import dataclass, field, replace

import numpy as np

from ...base.finite import check_fields
from ...base.validate import check_int
from ...engine.building import resolve_building
from ...engine.case import signal_case
from ...engine.resources import check_passages
from ...engine.signal import passage_samples, passage_signal
from ._criteria import CRITERIA, load_criteria
from ._evaluation import kb_fti, ratings, statistical_maximum
from ._filters import kb_f, kb_fmax, v_w_max, vdb_max
from ._traffic import period_trains
from ._traffic import traffic as checked_traffic
from ._vdv import a_w, evdv, vdv, vdv_period
from ._verdicts import Verdict, verdict_rows

__all__ = ["PassageAssessment", "Verdict", "floor_ground_kb", "passage_assessment"]

#: Largest number of seeds (passages) of one assessment.
MAX_SEEDS = 10_000
_SIGNAL_ARGUMENTS = tuple(p for p in inspect.signature(passage_signal).parameters if p != "seed")


@dataclass(frozen=True, kw_only=True)
class PassageAssessment:
    """Result of :func:`passage_assessment`.

    Attributes
    ----------
    seeds : ndarray of int
        The seeds, one passage each.
    kb_fmax, vdb_max, v_w_max, vdv : ndarray
        Per seed: KB_Fmax (1; SBR-B's V_eff,max in mm/s), VdB_max (dB re 1 µin/s), v_w,max (m/s),
        the BS 6472-1 VDV of the passage (m/s^1.75).
    kb_fti : ndarray, shape (n_seeds, n_cycles)
        Per seed: the 30 s cycle maxima of KB_F (cycle 1 starts with the passage window).
    statistics : dict
        ``KB_Fmax`` (maximum over the seeds), ``KB_Fmax_median``, ``KB_FTr_day``,
        ``KB_FTr_night``, ``VdB_max`` (maximum), ``VdB_max_median``, ``v_w_max_median`` (m/s),
        ``v_w95`` (m/s, NS 8176 statistical maximum), ``passages`` (number of seeds),
        ``V_eff_max_mm_per_s``, ``V_per_mm_per_s`` (day, evening, night), ``VDV_max``,
        ``VDV_median`` (per passage), ``VDV`` and ``eVDV`` (day, night; m/s^1.75),
        ``a_w_rms`` (m/s², over the passages' durations), ``passage_duration_s`` and ``trains``
        (the counts of every standard's periods). A rating whose count was not given is None.
        With a building: ``LpA_max``, ``LpA_max_median`` (the room's L_pA,Fmax, dB(A)) and
        ``free_field`` (``KB_Fmax``, ``KB_Fmax_median``, ``VdB_max``, ``v_w95``, ``VDV_max`` of
        the ground beside the building: the numbers above are then the floor's).
    verdicts : tuple of Verdict
        DIN 4150-2 (day and night), FTA, NS 8176, SBR-B (day, evening, night), BS 6472-1 rows;
        with a building also FTA 2018's ground-borne noise (L_pA,max).
    median_seed : int
        The seed whose KB_Fmax is the median (the lower middle one for an even count).
    time, kb_f_median : ndarray
        Sample times (s) and KB_F(t) of the median passage.
    settings : dict
        Criteria chosen, the traffic, sampling rate, signal arguments, ``judged_on``.
    judged_on : str
        "free field", or "floor of storey K of BUILDING" when ``building`` is among the signal
        arguments (every verdict is then judged on that floor's velocity).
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
    vdv: np.ndarray = field(default_factory=lambda: np.zeros(0))
    settings: dict = field(default_factory=dict)
    judged_on: str = "free field"


#: What a passage is judged on without a building.
FREE_FIELD = "free field"


def passage_assessment(
    *,
    seeds: object = range(20),
    area: str = "residential",
    din_table: str = "rail",
    passages_day: float | None = None,
    passages_night: float | None = None,
    timetable: object = None,
    fta_category: int = 2,
    ns_class: str = "C",
    sbr_function: str = "dwelling",
    sbr_situation: str = "new",
    bs6472_building: str = "residential",
    workers: int = 1,
    progress: bool = False,
    **signal_arguments: object,
) -> PassageAssessment:
    """Assess one passage per seed against DIN 4150-2, FTA, NS 8176, SBR-B and BS 6472-1.

    Parameters
    ----------
    seeds : iterable of int
        Seeds of :func:`railvib.passage_signal`, 2 to 10000 distinct integers >= 0.
    area : str
        DIN 4150-2 area class: industrial, commercial, mixed, residential, special.
    din_table : str
        DIN 4150-2 table: "rail" (above-ground railways, 6.5.3.4; default), "rail_opnv",
        "rail_underground" or "general" (Table 1).
    passages_day, passages_night : float, optional
        DIN 4150-2's trains 06–22 h and 22–06 h, >= 0 (their sum: FTA's events per day). Not
        given (None): the verdicts that need them are "not judged".
    timetable : Timetable, str or os.PathLike, optional
        Trains by the hour (:func:`railvib.analyses.assess.read_timetable`'s CSV): the counts of
        every standard's periods; not together with ``passages_day``/``passages_night``.
    fta_category : int
        FTA land-use category 1, 2 (residences, default) or 3.
    ns_class : str
        NS 8176 class to meet, "A" to "D" (default C, the building regulation's).
    sbr_function : str
        SBR-B building function: dwelling (default), care, education, office, assembly.
    sbr_situation : str
        SBR-B situation: "new" (default) or "existing".
    bs6472_building : str
        BS 6472-1 building: residential (default), office, workshop.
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
    criteria = {name: load_criteria(name) for name in CRITERIA}
    choices = _choices(
        criteria,
        area=area,
        din_table=din_table,
        fta_category=fta_category,
        ns_class=ns_class,
        sbr_function=sbr_function,
        sbr_situation=sbr_situation,
        bs6472_building=bs6472_building,
    )
    flow = checked_traffic(passages_day, passages_night, timetable)
    trains = period_trains(flow, criteria)

    first_case = signal_case({**signal_arguments, "seed": seed_list[0]})
    check_passages(len(seed_list), passage_samples(first_case))  # the records, kept together
    first = passage_signal(seed=seed_list[0], **signal_arguments)
    fs = first.sampling_rate
    records = _records(first, seed_list, signal_arguments, workers, progress)
    inside = first.floor_velocity is not None  # judged on the building's floor
    per_seed, kb = _per_seed(records[:, 2:4] if inside else records[:, 0:2], fs, criteria)
    duration, a_rms = _exposure(first, records[:, 3 if inside else 1])
    order = np.argsort(per_seed["kb"], kind="stable")
    median_index = int(order[(len(order) - 1) // 2])
    statistics = _statistics(per_seed, criteria, trains)
    statistics.update(_bs_statistics(per_seed["vdv"], a_rms, duration, criteria, trains))
    statistics.update(_building_statistics(records, fs, criteria) if inside else {})
    verdicts = verdict_rows(statistics, criteria, choices, flow)
    din = criteria["din4150_2"]
    settings = {
        **choices,
        "passages_day": passages_day,
        "passages_night": passages_night,
        "traffic": flow.source,
        "timetable": None if flow.timetable is None else list(flow.timetable.trains),
        "sampling_rate": fs,
        "signal": {k: v for k, v in signal_arguments.items() if _plain(v)},
        "guide_values": {p: vars(din.guide(din_table, area, p)) for p in ("day", "night")},
        "judged_on": _judged_on(signal_arguments) if inside else FREE_FIELD,
    }
    return _checked(
        PassageAssessment(
            seeds=np.array(seed_list),
            kb_fmax=per_seed["kb"],
            vdb_max=per_seed["vdb"],
            v_w_max=per_seed["vw"],
            vdv=per_seed["vdv"],
            kb_fti=per_seed["cycles"],
            statistics=statistics,
            verdicts=verdicts,
            median_seed=seed_list[median_index],
            time=np.asarray(first.time),
            kb_f_median=kb[median_index],
            settings=settings,
            judged_on=settings["judged_on"],
        ),
        seed_list,
    )


def _checked(assessment: PassageAssessment, seeds: list) -> PassageAssessment:
    """``assessment``, unless a number in it is NaN or inf (the signals were checked when
    made): then :class:`railvib.NonFiniteResult` naming the field, the seeds and the passage."""
    what = f"the assessment of seeds {seeds} of the passage {assessment.settings['signal']}"
    check_fields("PassageAssessment", replace(assessment, settings=None), case=what)
    return assessment


def _per_seed(records: np.ndarray, fs: float, criteria: dict) -> tuple[dict, np.ndarray]:
    """The per-seed numbers of the judged velocity and acceleration records (n_seeds, 2, n)
    and KB_F(t) of every seed."""
    velocities, accelerations = records[:, 0], records[:, 1]
    kb = kb_f(velocities, fs)
    per_seed = {
        "kb": kb.max(axis=-1),
        "vdb": np.atleast_1d(vdb_max(velocities, fs)),
        "vw": np.atleast_1d(v_w_max(velocities, fs)),
        "vdv": np.atleast_1d(vdv(accelerations, fs)),
        "cycles": kb_fti(kb, fs, criteria["din4150_2"].cycle),
        "v_top": kb_fti(kb, fs, criteria["sbr_b"].cycle),  # V_eff = KB_F mm/s
    }
    return per_seed, kb


def _building_statistics(records: np.ndarray, fs: float, criteria: dict) -> dict:
    """With a building: the room's L_pA,Fmax (maximum and median over the passages) and the
    free field's numbers beside the floor's (``free_field``)."""
    ground, _ = _per_seed(records[:, 0:2], fs, criteria)
    level = records[:, 4].max(axis=-1)
    return {
        "LpA_max": float(level.max()),
        "LpA_max_median": float(np.median(level)),
        "free_field": {
            "KB_Fmax": float(ground["kb"].max()),
            "KB_Fmax_median": float(np.median(ground["kb"])),
            "VdB_max": float(ground["vdb"].max()),
            "v_w95": statistical_maximum(ground["vw"], criteria["ns8176"].factor),
            "VDV_max": float(ground["vdv"].max()),
        },
    }


def _judged_on(signal_arguments: dict) -> str:
    """ "floor of storey K of BUILDING" for the building of ``signal_arguments``."""
    building, storey = resolve_building(
        signal_arguments.get("building"), signal_arguments.get("storey", 1)
    )
    return f"floor of storey {storey} of {building.label}"


def _choices(criteria: dict, **choices) -> dict:
    """Check every criteria choice before any passage (the criteria name the allowed values)."""
    din, fta, ns = criteria["din4150_2"], criteria["fta_2018"], criteria["ns8176"]
    din.guide(choices["din_table"], choices["area"], "day")
    fta.criterion(choices["fta_category"], 0.0)
    ns.limit(choices["ns_class"])
    criteria["sbr_b"].limits(choices["sbr_function"], choices["sbr_situation"], "day")
    criteria["bs6472_1"].building_ranges(choices["bs6472_building"], "day")
    return choices


def _exposure(first, accelerations: np.ndarray) -> tuple[float, np.ndarray]:
    """The passage's duration t (first to last axle; the window if one axle) and per seed the
    rms of a_w over it, m/s²."""
    time = np.asarray(first.time)
    duration = float(first.last_axle - first.first_axle)
    inside = (time >= first.first_axle) & (time <= first.last_axle)
    if duration <= 0.0 or np.count_nonzero(inside) < 2:
        duration, inside = float(first.duration), np.ones(time.shape, dtype=bool)
    weighted = a_w(accelerations, first.sampling_rate)[:, inside]
    return duration, np.sqrt(np.mean(weighted**2, axis=-1))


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


def _statistics(per_seed: dict, criteria: dict, trains: dict) -> dict:
    """The assessment's numbers over the passages (see :class:`PassageAssessment`)."""
    din, sbr, ns = criteria["din4150_2"], criteria["sbr_b"], criteria["ns8176"]
    kb = per_seed["kb"]
    statistics = {
        "KB_Fmax": float(kb.max()),
        "KB_Fmax_median": float(np.median(kb)),
    }
    for period, rated in ratings(per_seed["cycles"], trains["DIN 4150-2"], din).items():
        statistics[f"KB_FTr_{period}"] = rated
    statistics.update(
        {
            "VdB_max": float(per_seed["vdb"].max()),
            "VdB_max_median": float(np.median(per_seed["vdb"])),
            "v_w_max_median": float(np.median(per_seed["vw"])),
            "v_w95": statistical_maximum(per_seed["vw"], ns.factor),
            "passages": int(kb.size),
            "V_eff_max_mm_per_s": float(kb.max()),  # KB_F is V_eff / (1 mm/s)
            "V_per_mm_per_s": ratings(per_seed["v_top"], trains["SBR-B"], sbr),  # = v_per
            "trains": trains,
        }
    )
    return statistics


def _bs_statistics(per_passage, a_rms, duration: float, criteria: dict, trains: dict) -> dict:
    """BS 6472-1: VDV per passage and per period, eVDV per period (None: count not given)."""
    factor = criteria["bs6472_1"].evdv_factor
    a_rms_all = float(np.sqrt(np.mean(np.square(a_rms))))
    counts = trains["BS 6472-1"]
    return {
        "VDV_max": float(per_passage.max()),
        "VDV_median": float(np.median(per_passage)),
        "VDV": {p: None if n is None else vdv_period(per_passage, n) for p, n in counts.items()},
        "eVDV": {p: _evdv_period(a_rms_all, n, duration, factor) for p, n in counts.items()},
        "a_w_rms": a_rms_all,
        "passage_duration_s": duration,
    }


def _evdv_period(a_rms: float, passages: float | None, duration: float, factor: float):
    """eVDV of ``passages`` passages of ``duration`` each (None: not given; 0 without trains)."""
    if passages is None:
        return None
    return 0.0 if passages == 0 else evdv(a_rms, passages * duration, factor=factor)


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


def _rows(signal) -> np.ndarray:
    """A passage's records: ground velocity and acceleration, and with a building the floor's
    velocity and acceleration and the room's L_pA,F(t)."""
    rows = [signal.velocity, signal.acceleration]
    if signal.floor_velocity is not None:
        rows += [signal.floor_velocity, signal.floor_acceleration, signal.room_level_A]
    return np.vstack(rows)


def _one_record(arguments: tuple) -> np.ndarray:
    seed, signal_arguments = arguments
    return _rows(passage_signal(seed=seed, **signal_arguments))


def _records(first, seeds, signal_arguments, workers, progress) -> np.ndarray:
    """The records of all seeds (:func:`_rows`), stacked (n_seeds, n_rows, n_samples)."""
    # deferred: multiprocessing's import is no part of a start that assesses nothing
    from concurrent.futures import ProcessPoolExecutor

    records = [_rows(first)]
    _report(1, len(seeds), progress)
    rest = [(s, signal_arguments) for s in seeds[1:]]
    if workers == 1:
        for i, item in enumerate(rest, start=2):
            records.append(_one_record(item))
            _report(i, len(seeds), progress)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for i, record in enumerate(pool.map(_one_record, rest), start=2):
                records.append(record)
                _report(i, len(seeds), progress)
    return np.stack(records)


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
