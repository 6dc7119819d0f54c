"""What an uncertainty run reports: percentiles, exceedance with bootstrap intervals, sensitivity.

* Percentiles: ``numpy.percentile`` (linear interpolation) over the samples that succeeded.
* Exceedance, per distance and verdict key (as ``railvib assess`` prints them): the fraction of
  samples whose one passage gets the failing verdict (DIN 4150-2 through KB_Fmax and the
  KB_FTr rule, FTA "impact", NS 8176 "class X not met" judged on v_w,max); for DIN 4150-2 also
  the fractions above A_u and above A_o. The 90 % interval is the percentile bootstrap
  (2000 resamples of the samples, seeded by the run's seed): the 5th and 95th percentiles of the
  resampled fractions. A fraction of 0 or 1 has the interval [0, 0] or [1, 1] (no resample can
  differ); read it with the sample count.
* Sensitivity: SALib's RBD-FAST first-order index S1 (Tarantola et al. 2006, Plischke 2010,
  bias-corrected after Tissot & Prieur 2012) from the same given samples, with its 95 %
  bootstrap half-width; M = min(10, (N - 1) // 4) harmonics for N samples. An output that is
  the same in every sample has S1 = 0 for every input.
"""

from __future__ import annotations

import numpy as np

from ..assess._criteria import load_criteria
from ..assess._evaluation import din_verdict

__all__ = ["PERCENTILES", "exceedance", "flags", "percentiles", "sensitivity"]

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


def guides(assessment: dict) -> dict:
    """The limits of the spec's assessment: DIN guide values by period, FTA, NS 8176."""
    din, fta, ns = load_criteria("din4150_2"), load_criteria("fta_2018"), load_criteria("ns8176")
    events = assessment["passages_day"] + assessment["passages_night"]
    frequency, criterion = fta.criterion(assessment["fta_category"], events)
    return {
        "din": {
            p: din.guide(assessment["din_table"], assessment["area"], p) for p in ("day", "night")
        },
        "fta": (frequency, criterion),
        "ns": (assessment["ns_class"], ns.limit(assessment["ns_class"])),
    }


def flags(numbers: dict, limits: dict) -> dict[str, np.ndarray]:
    """Per verdict key a boolean array (samples × distances): the failing verdict.

    ``numbers`` holds the per-sample arrays (samples × distances) ``kb_fmax``, ``kb_ftr_day``,
    ``kb_ftr_night``, ``vdb_max``, ``v_w_max_m_per_s``.
    """
    kb = numbers["kb_fmax"]
    result = {}
    for period in ("day", "night"):
        guide = limits["din"][period]
        rated = numbers[f"kb_ftr_{period}"]
        failing = np.vectorize(lambda k, r, g=guide: not din_verdict(k, r, g).satisfied)(kb, rated)
        result[f"DIN 4150-2 KB_Fmax ({period})"] = failing.astype(bool)
        result[f"DIN 4150-2 KB_FTr ({period})"] = failing.astype(bool)
        result[f"DIN 4150-2 KB_Fmax ({period}) > A_u"] = kb > guide.A_u
        result[f"DIN 4150-2 KB_Fmax ({period}) > A_o"] = kb > guide.A_o
    result["FTA 2018 VdB_max"] = numbers["vdb_max"] > limits["fta"][1]
    result["NS 8176 v_w_max"] = numbers["v_w_max_m_per_s"] > limits["ns"][1]
    return result


def exceedance(failing: dict[str, np.ndarray], seed: int) -> tuple[dict, dict]:
    """The fractions per key and distance, and their bootstrap 90 % intervals."""
    count = next(iter(failing.values())).shape[0]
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
