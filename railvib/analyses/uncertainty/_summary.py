"""What an uncertainty run reports: percentiles, exceedance with bootstrap intervals, sensitivity.

* Percentiles: ``numpy.percentile`` (linear interpolation) over the samples that succeeded.
* Exceedance, per distance and verdict key (as ``railvib assess`` prints them): the fraction of
  samples whose one passage gets the failing verdict (DIN 4150-2 through KB_Fmax and the
  KB_FTr rule, FTA "impact", NS 8176 "class X not met" judged on v_w,max, SBR-B "not met"
  through V_eff,max and the V_per rule, BS 6472-1 above the range of low probability of adverse
  comment and above that of possible adverse comment); for DIN 4150-2 also the fractions above
  A_u and above A_o, for SBR-B above A1 and above A2 (these need no traffic counts). A verdict
  that needs trains the spec does not give is left out and named in ``not_judged`` with the
  key to give; a period without trains has no failing sample. The 90 % interval is the
  percentile bootstrap (2000 resamples of the samples, seeded by the run's seed): the 5th and
  95th percentiles of the resampled fractions. A fraction of 0 or 1 has the interval [0, 0] or
  [1, 1] (no resample can differ); read it with the sample count.
* Sensitivity: SALib's RBD-FAST first-order index S1 (Tarantola et al. 2006, Plischke 2010,
  bias-corrected after Tissot & Prieur 2012) from the same given samples, with its 95 %
  bootstrap half-width; M = min(10, (N - 1) // 4) harmonics for N samples. An output that is
  the same in every sample has S1 = 0 for every input.
"""

from __future__ import annotations

import numpy as np

from ..assess._criteria import CRITERIA, load_criteria
from ..assess._evaluation import din_verdict
from ..assess._sbr import sbr_verdict
from ..assess._traffic import Timetable, period_trains, traffic

__all__ = [
    "PERCENTILES",
    "exceedance",
    "flags",
    "guides",
    "limits_payload",
    "percentiles",
    "sensitivity",
    "trains",
]

PERCENTILES = (5, 50, 95)
BOOTSTRAP = 2000
#: Fewest samples for a sensitivity estimate.
MIN_SENSITIVITY_SAMPLES = 8


def percentiles(values: np.ndarray) -> dict:
    """mean and p5, p50, p95 over the first axis (the samples), as nested lists."""
    summary = {"mean": np.mean(values, axis=0).tolist()}
    for p in PERCENTILES:
        summary[f"p{p}"] = np.percentile(values, p, axis=0).tolist()
    return summary


def trains(assessment: dict) -> dict:
    """The trains of every standard's periods for the spec's assessment (None: not given)."""
    table = assessment["timetable"]
    flow = traffic(
        assessment["passages_day"],
        assessment["passages_night"],
        None if table is None else Timetable(trains=tuple(table)),
    )
    return period_trains(flow, {name: load_criteria(name) for name in CRITERIA})


def guides(assessment: dict) -> dict:
    """The limits of the spec's assessment: DIN guide values by period, FTA (None without the
    trains per day), NS 8176, SBR-B limits and BS 6472-1 ranges by period, and the trains."""
    c = {name: load_criteria(name) for name in CRITERIA}
    counts = trains(assessment)
    per_day = counts["per_day"]
    sbr, bs = c["sbr_b"], c["bs6472_1"]
    return {
        "din": {
            p: c["din4150_2"].guide(assessment["din_table"], assessment["area"], p)
            for p in ("day", "night")
        },
        "fta": None
        if per_day is None
        else c["fta_2018"].criterion(assessment["fta_category"], per_day),
        "fta_noise": None
        if per_day is None
        else c["fta_2018"].noise_criterion(assessment["fta_category"], per_day),
        "ns": (assessment["ns_class"], c["ns8176"].limit(assessment["ns_class"])),
        "sbr": {
            p: sbr.limits(assessment["sbr_function"], assessment["sbr_situation"], p)
            for p in sbr.periods
        },
        "bs": {p: bs.building_ranges(assessment["bs6472_building"], p) for p in bs.periods},
        "trains": counts,
    }


def limits_payload(limits: dict) -> dict:
    """The limits as the summary's JSON shows them."""
    return {
        "DIN 4150-2": {p: vars(g) for p, g in limits["din"].items()},
        "FTA 2018 VdB_max": None if limits["fta"] is None else limits["fta"][1],
        "FTA 2018 L_pA,max (dB(A))": None
        if limits["fta_noise"] is None
        else limits["fta_noise"][1],
        "NS 8176 v_w_max_m_per_s": limits["ns"][1],
        "SBR-B (mm/s)": {p: vars(g) for p, g in limits["sbr"].items()},
        "BS 6472-1 (m/s^1.75)": {
            p: None if r is None else [list(pair) for pair in r] for p, r in limits["bs"].items()
        },
    }


def flags(numbers: dict, limits: dict) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """Per verdict key a boolean array (samples × distances): the failing verdict; and the
    verdicts not judged, each with the spec key that would give its trains.

    ``numbers`` holds the per-sample arrays (samples × distances) ``kb_fmax``, ``vdb_max``,
    ``v_w_max_m_per_s`` and the ratings of the periods whose trains are given (``kb_ftr_day``,
    ``v_per_mm_per_s_day``, ``vdv_day``, ...); with a building (its floor's numbers) also
    ``lpa_max_dBA``, judged by FTA's ground-borne noise criterion.
    """
    counts = limits["trains"]
    result, not_judged = _din_flags(numbers, limits["din"], counts["DIN 4150-2"])
    key = "FTA 2018 VdB_max"
    if limits["fta"] is None:
        not_judged[key] = "needs the trains per day: passages_day and passages_night, or timetable"
    else:
        result[key] = (numbers["vdb_max"] > limits["fta"][1]) & (counts["per_day"] > 0)
    if "lpa_max_dBA" in numbers:  # in a building: the room's ground-borne noise
        key = "FTA 2018 L_pA,max"
        if limits["fta_noise"] is None or limits["fta_noise"][1] is None:
            not_judged[key] = (
                "needs the trains per day: passages_day and passages_night, or timetable"
                if limits["fta_noise"] is None
                else "the FTA category has no ground-borne noise criterion"
            )
        else:
            level = numbers["lpa_max_dBA"]
            result[key] = (level > limits["fta_noise"][1]) & (counts["per_day"] > 0)
    result["NS 8176 v_w_max"] = numbers["v_w_max_m_per_s"] > limits["ns"][1]
    sbr, sbr_missing = _sbr_flags(numbers, limits["sbr"], counts["SBR-B"])
    bs, bs_missing = _bs_flags(numbers, limits["bs"], counts["BS 6472-1"])
    return {**result, **sbr, **bs}, {**not_judged, **sbr_missing, **bs_missing}


def _din_flags(numbers: dict, guides: dict, counts: dict) -> tuple[dict, dict]:
    kb = numbers["kb_fmax"]
    result, not_judged = {}, {}
    for period, guide in guides.items():
        key = f"DIN 4150-2 KB_Fmax ({period})"
        if counts[period] is None:
            not_judged[key] = not_judged[f"DIN 4150-2 KB_FTr ({period})"] = (
                f"needs the trains by {period}: passages_{period} or timetable"
            )
        else:
            rated = numbers[f"kb_ftr_{period}"]
            failing = np.vectorize(lambda k, r, g=guide: din_verdict(k, r, g).satisfied is False)(
                kb, rated
            ).astype(bool) & (counts[period] > 0)
            result[key] = result[f"DIN 4150-2 KB_FTr ({period})"] = failing
        result[f"{key} > A_u"] = kb > guide.A_u
        result[f"{key} > A_o"] = kb > guide.A_o
    return result, not_judged


def _sbr_flags(numbers: dict, limits: dict, counts: dict) -> tuple[dict, dict]:
    v_max = numbers["kb_fmax"]  # V_eff,max in mm/s
    result, not_judged = {}, {}
    for period, g in limits.items():
        key = f"SBR-B V_eff,max ({period})"
        if counts[period] is None:
            not_judged[key] = f"needs the trains of the {period}: timetable"
        else:
            rated = numbers[f"v_per_mm_per_s_{period}"]
            failing = np.vectorize(
                lambda v, r, g=g: sbr_verdict(v, r, g.A1, g.A2, g.A3).met is False
            )(v_max, rated).astype(bool) & (counts[period] > 0)
            result[key] = failing
        result[f"{key} > A1"] = v_max > g.A1
        result[f"{key} > A2"] = v_max > g.A2
    return result, not_judged


def _bs_flags(numbers: dict, ranges: dict, counts: dict) -> tuple[dict, dict]:
    result, not_judged = {}, {}
    for period, edges in ranges.items():
        key = f"BS 6472-1 VDV ({period})"
        if edges is None:
            not_judged[key] = f"BS 6472-1 gives no {period} ranges for this building"
        elif counts[period] is None:
            not_judged[key] = f"needs the trains by {period}: timetable"
        else:
            value = numbers[f"vdv_{period}"]
            result[f"{key} > low probability"] = value > edges[0][1]
            result[f"{key} > possible"] = value > edges[1][1]
    return result, not_judged


def exceedance(failing: dict[str, np.ndarray], seed: int) -> tuple[dict, dict]:
    """The fractions per key and distance, and their bootstrap 90 % intervals."""
    count = next(iter(failing.values())).shape[0]  # NS 8176's key is always there
    rng = np.random.default_rng(np.random.SeedSequence([seed, 2_000_000_022]))
    resamples = rng.integers(0, count, size=(BOOTSTRAP, count))
    fractions, intervals = {}, {}
    for key, flag in failing.items():
        fractions[key] = flag.mean(axis=0).tolist()
        resampled = flag[resamples].mean(axis=1)  # (BOOTSTRAP, distances)
        low, high = np.percentile(resampled, [5, 95], axis=0)
        intervals[key] = [[float(a), float(b)] for a, b in zip(low, high, strict=True)]
    return fractions, intervals


def sensitivity(names: tuple[str, ...], matrix: np.ndarray, outputs: dict, seed: int) -> dict:
    """RBD-FAST S1 of each output (samples × distances) to each varied input, per distance.

    Returns ``{input: {output: {"S1": [...], "S1_conf": [...]}}}``; empty without varied inputs
    or with fewer than 8 samples. An output without spread has S1 = S1_conf = 0. S1_conf is
    None where SALib's bootstrap cannot give it (with few samples a resample can lack all
    variance, and its half-width is NaN): not known, rather than 0, which would read as certain.
    """
    count = matrix.shape[0]
    if not names or count < MIN_SENSITIVITY_SAMPLES:
        return {}
    from SALib.analyze import rbd_fast  # deferred: the uncertainty extra

    harmonics = min(10, (count - 1) // 4)
    low, high = matrix.min(axis=0), matrix.max(axis=0)
    problem = {
        "num_vars": len(names),
        "names": list(names),
        "bounds": [
            [float(a), float(b) if b > a else float(a) + 1.0]
            for a, b in zip(low, high, strict=True)
        ],
    }
    result = {name: {} for name in names}
    for output, values in outputs.items():
        per_input = {name: {"S1": [], "S1_conf": []} for name in names}
        for j in range(values.shape[1]):
            y = np.asarray(values[:, j], dtype=float)
            if np.ptp(y) == 0.0:
                s1, conf = np.zeros(len(names)), np.zeros(len(names))
            else:
                # a resample without variance divides 0 by 0: its NaN is taken up below
                with np.errstate(divide="ignore", invalid="ignore"):
                    indices = rbd_fast.analyze(problem, matrix, y, M=harmonics, seed=seed)
                s1 = np.asarray(indices["S1"], dtype=float)
                conf = np.asarray(indices["S1_conf"], dtype=float)
            for k, name in enumerate(names):
                per_input[name]["S1"].append(float(s1[k]) if np.isfinite(s1[k]) else 0.0)
                per_input[name]["S1_conf"].append(float(conf[k]) if np.isfinite(conf[k]) else None)
        for name in names:
            result[name][output] = per_input[name]
    return result


def ranking(sensitivity_indices: dict, output: str, distance_index: int) -> list[str]:
    """The varied inputs by their S1 of ``output`` at one distance, largest first."""
    return sorted(
        sensitivity_indices,
        key=lambda name: -sensitivity_indices[name][output]["S1"][distance_index],
    )
