r"""DIN 4150-2 evaluation (KB_FTi, KB_FTm, KB_FTr, the decision rule) and NS 8176 statistics.

DIN 4150-2:1999 (sources in ``models/criteria/din4150_2.toml``)
---------------------------------------------------------------
* KB_FTi, the cycle maximum ("Taktmaximalwert"): the record is divided into clock cycles of
  T = 30 s; KB_FTi is the maximum of KB_F(t) in cycle i. For railways each passage may be placed
  at the start of a cycle (Aymans & Breuer 2006), which is what a record from
  :func:`railvib.passage_signal` is here (cycle 1 starts at its first sample).
* KB_FTm, the cycle-maximum rms ("Taktmaximal-Effektivwert") over N cycles,

      KB_FTm = sqrt( (1/N) sum_i KB_FTi^2 ),   KB_FTi <= 0.1 counted as 0.

* KB_FTr, the rating value ("Beurteilungs-Schwingstärke") over the evaluation time T_r, day
  or night (akustikbuero.de glossary; the times day 06–22 h, T_r = 16 h, and night 22–06 h,
  T_r = 8 h, are the issue's, not found in a searched summary), with the exposure time
  T_e = N T:

      KB_FTr = KB_FTm sqrt(T_e / T_r) = sqrt( (T / T_r) sum_i KB_FTi^2 ).

  For n passages in T_r whose cycles are a random sample of the simulated ones (one passage per
  seed), the sum is n times the seed mean of the per-passage sum: KB_FTr^2 = n (T/T_r)
  mean_s( sum_i KB_FTi,s^2 ). The rest-period weighting of 6.4.2 (Ruhezeiten, which the
  glossary mentions as a weighting factor) is not applied. The formula KB_FTr = KB_FTm
  sqrt(T_e/T_r) follows the structure the summaries describe ("Taktmaximal-Effektivwert" over the
  evaluation time); its exact form in the standard was not found in a public summary.
* The decision (6.3 as stated in the project's issue 14): KB_Fmax <= A_u: satisfied;
  KB_Fmax > A_o: not satisfied; otherwise satisfied if KB_FTr <= A_r.

NS 8176 statistical maximum
---------------------------
v_w,95 = mean(v_w,max) + 1.8 sigma(v_w,max) over the passages, sigma the sample standard deviation
(n - 1); the standard asks for at least 15 passages (values of ``models/criteria/ns8176.toml``,
whose sources say what was and was not verified).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...base.validate import as_real_array, check_non_negative, check_positive
from ._criteria import GuideValues

__all__ = [
    "DinVerdict",
    "cycle_energy",
    "din_verdict",
    "kb_ftm",
    "kb_ftr",
    "kb_fti",
    "rated_value",
    "ratings",
    "statistical_maximum",
]


def kb_fti(kb_f: object, sampling_rate: float, cycle: float = 30.0) -> np.ndarray:
    """KB_FTi: the maximum of KB_F(t) in each clock cycle of ``cycle`` seconds.

    Parameters
    ----------
    kb_f : array_like
        KB_F(t) (:func:`railvib.analyses.assess.kb_f`), last axis time, cycle 1 starting at sample
        0.
    sampling_rate : float
        Hz, > 0.
    cycle : float
        Cycle length T, s, > 0 (30 s in DIN 4150-2).

    Returns
    -------
    ndarray
        Shape ``kb_f.shape[:-1] + (n_cycles,)``; the last cycle may be partly filled.
    """
    k = as_real_array("kb_f", kb_f, low=0.0)
    fs = check_positive("sampling_rate", sampling_rate, unit="Hz")
    cycle = check_positive("cycle", cycle, unit="s")
    n = max(1, int(round(cycle * fs)))
    cycles = -(-k.shape[-1] // n)
    padded = np.zeros(k.shape[:-1] + (cycles * n,))
    padded[..., : k.shape[-1]] = k
    return padded.reshape(k.shape[:-1] + (cycles, n)).max(axis=-1)


def _counted(kb_fti: np.ndarray, zero_threshold: float) -> np.ndarray:
    return np.where(kb_fti <= zero_threshold, 0.0, kb_fti)


def kb_ftm(kb_fti: object, zero_threshold: float = 0.1) -> np.ndarray | float:
    """KB_FTm = sqrt(mean KB_FTi^2) over the last axis, values <= ``zero_threshold`` as 0."""
    k = as_real_array("kb_fti", kb_fti, low=0.0)
    z = check_non_negative("zero_threshold", zero_threshold)
    value = np.sqrt(np.mean(_counted(k, z) ** 2, axis=-1))
    return float(value) if np.ndim(value) == 0 else value


def kb_ftr(
    kb_fti: object,
    passages: float,
    hours: float,
    *,
    cycle: float = 30.0,
    zero_threshold: float = 0.1,
) -> float:
    """KB_FTr of ``passages`` passages in an evaluation time of ``hours``.

    Parameters
    ----------
    kb_fti : array_like, shape (n_cycles,) or (n_seeds, n_cycles)
        Cycle maxima of one passage, or of several simulated passages (rows), each starting at a
        cycle start.
    passages : float
        Passages in the evaluation time, >= 0; their cycles must fit into it.
    hours : float
        Evaluation time T_r, h (16 by day, 8 by night).
    cycle : float
        Cycle length T, s.
    zero_threshold : float
        KB_FTi at or below this counts as 0.

    Returns
    -------
    float
        KB_FTr = sqrt( passages (T/T_r) mean over rows of sum_i KB_FTi^2 ).
    """
    k = np.atleast_2d(as_real_array("kb_fti", kb_fti, low=0.0))
    n = check_non_negative("passages", passages)
    t_r = 3600.0 * check_positive("hours", hours, unit="h")
    cycle = check_positive("cycle", cycle, unit="s")
    capacity = t_r / (cycle * k.shape[-1])
    if n > capacity * (1.0 + 1e-12):
        raise ValueError(
            f"passages must lie in [0, {math.floor(capacity + 1e-9)}] for an evaluation time of "
            f"{hours:g} h with {k.shape[-1]} cycle(s) of {cycle:g} s per passage, got {n:g}"
        )
    return rated_value(cycle_energy(k, zero_threshold), n, hours, cycle=cycle)


def ratings(kb_fti: object, counts: dict, criteria) -> dict:
    """The rating of each period's passages: KB_FTr (or SBR-B's V_per, the same formula).

    ``counts`` maps a period to its passages (None: not given, and so is its rating);
    ``criteria`` gives ``hours(period)``, ``cycle`` and ``zero_threshold`` (DIN 4150-2's or
    SBR-B's criteria set).
    """
    return {
        p: None
        if n is None
        else kb_ftr(
            kb_fti,
            n,
            criteria.hours(p),
            cycle=criteria.cycle,
            zero_threshold=criteria.zero_threshold,
        )
        for p, n in counts.items()
    }


def cycle_energy(kb_fti: object, zero_threshold: float = 0.1) -> float:
    """The mean over rows (passages) of sum_i KB_FTi^2, values <= ``zero_threshold`` as 0."""
    k = np.atleast_2d(as_real_array("kb_fti", kb_fti, low=0.0))
    z = check_non_negative("zero_threshold", zero_threshold)
    return float(np.mean(np.sum(_counted(k, z) ** 2, axis=-1)))


def rated_value(energy: float, passages: float, hours: float, *, cycle: float = 30.0) -> float:
    """sqrt(passages (T/T_r) energy): KB_FTr (or SBR-B's V_per) from :func:`cycle_energy`."""
    energy = check_non_negative("energy", energy)
    n = check_non_negative("passages", passages)
    t_r = 3600.0 * check_positive("hours", hours, unit="h")
    cycle = check_positive("cycle", cycle, unit="s")
    return float(np.sqrt(n * cycle / t_r * energy))


@dataclass(frozen=True, kw_only=True)
class DinVerdict:
    """The DIN 4150-2 decision for one period: ``satisfied`` (None: not judged) and the step
    that decided it."""

    satisfied: bool | None
    reason: str


def din_verdict(kb_fmax: float, kb_ftr: float | None, guide: GuideValues) -> DinVerdict:
    """The DIN 4150-2 decision rule.

    KB_Fmax <= A_u: satisfied; KB_Fmax > A_o: not satisfied; else satisfied iff KB_FTr <= A_r.
    ``kb_ftr`` None (the period's traffic unknown): not judged (None) where KB_FTr decides.
    """
    kb_fmax = check_non_negative("kb_fmax", kb_fmax)
    if kb_fmax <= guide.A_u:
        return DinVerdict(satisfied=True, reason=f"KB_Fmax <= A_u = {guide.A_u:g}")
    if kb_fmax > guide.A_o:
        return DinVerdict(satisfied=False, reason=f"KB_Fmax > A_o = {guide.A_o:g}")
    if kb_ftr is None:
        return DinVerdict(
            satisfied=None, reason=f"A_u < KB_Fmax <= A_o: KB_FTr decides (A_r = {guide.A_r:g})"
        )
    if check_non_negative("kb_ftr", kb_ftr) <= guide.A_r:
        return DinVerdict(
            satisfied=True, reason=f"A_u < KB_Fmax <= A_o and KB_FTr <= A_r = {guide.A_r:g}"
        )
    return DinVerdict(
        satisfied=False, reason=f"A_u < KB_Fmax <= A_o and KB_FTr > A_r = {guide.A_r:g}"
    )


def statistical_maximum(values: object, factor: float = 1.8) -> float:
    """mean + factor * sample standard deviation (n - 1) of ``values`` (NS 8176 v_w,95).

    Raises
    ------
    ValueError
        With fewer than 2 values (no standard deviation).
    """
    x = np.ravel(as_real_array("values", values))
    factor = check_non_negative("factor", factor)
    if x.size < 2:
        raise ValueError(f"values must hold at least 2 passages, got {x.size}")
    return float(np.mean(x) + factor * np.std(x, ddof=1))
