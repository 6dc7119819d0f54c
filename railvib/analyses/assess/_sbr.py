r"""SBR guideline part B ("Hinder voor personen in gebouwen", 2002): V_eff(t), V_eff,max, V_per.

Definitions (sources and what was not confirmed: ``models/criteria/sbr_b.toml``)
-------------------------------------------------------------------------------
* V_eff(t), the effective value of the velocity: the velocity weighted by
  |H(f)| = 1/sqrt(1 + (f_0/f)^2), f_0 = 5.6 Hz, and the exponential running rms with
  tau = 0.125 s, in mm/s — the KB weighting and the running rms of DIN 4150-2 (the project's
  issue 33). So V_eff(t) = KB_F(t) · 1 mm/s, computed by :func:`railvib.analyses.assess.kb_f`
  itself (the same band limits, the same digital filters), and V_eff,max is a passage's KB_Fmax
  in mm/s.
* V_per, the effective value over the assessment period (day 07–19 h, evening 19–23 h, night
  23–07 h): from the maxima v_top,i of V_eff in the 30 s cycles of the period,

      V_per = sqrt( (T_c / T_per) sum_i v_top,i^2 ),

  the structure of DIN 4150-2's KB_FTr (:func:`railvib.analyses.assess.kb_ftr`, reused here);
  for n passages whose cycles are random draws of the simulated ones the sum is n times their
  mean. The cycle length and the treatment of small cycle maxima are marked unverified in the
  criteria file.
* The verdict (the guideline's rule as summarised by trillingen.com): met if V_eff,max <= A1;
  else met if V_eff,max <= A2 and V_per <= A3; else not met.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...base.validate import check_non_negative
from ._evaluation import kb_ftr
from ._filters import KB_REFERENCE, kb_f

__all__ = ["SbrVerdict", "sbr_verdict", "v_eff", "v_eff_max", "v_per"]


def v_eff(velocity: object, sampling_rate: float) -> np.ndarray:
    """V_eff(t) of a velocity record, m/s (the KB weighting and tau = 0.125 s of DIN 4150-2).

    Same arguments as :func:`railvib.analyses.assess.kb_f`; ``kb_f(v, f_s) * 1e-3``.
    """
    return kb_f(velocity, sampling_rate) * KB_REFERENCE


def v_eff_max(velocity: object, sampling_rate: float) -> np.ndarray | float:
    """V_eff,max: the maximum of :func:`v_eff` over the record, m/s (float for one record)."""
    peak = np.max(v_eff(velocity, sampling_rate), axis=-1)
    return float(peak) if np.ndim(peak) == 0 else peak


def v_per(
    v_top: object,
    passages: float,
    hours: float,
    *,
    cycle: float = 30.0,
    zero_threshold: float = 0.0,
) -> float:
    """V_per of ``passages`` passages in an assessment period of ``hours``, in the unit of v_top.

    Parameters
    ----------
    v_top : array_like, shape (n_cycles,) or (n_seeds, n_cycles)
        Cycle maxima of V_eff of one passage, or of several simulated passages (rows).
    passages : float
        Passages in the period, >= 0; their cycles must fit into it.
    hours : float
        T_per, h (12 by day, 4 in the evening, 8 at night).
    cycle : float
        T_c, s.
    zero_threshold : float
        Cycle maxima at or below this count as 0 (in the unit of v_top).
    """
    return kb_ftr(v_top, passages, hours, cycle=cycle, zero_threshold=zero_threshold)


@dataclass(frozen=True, kw_only=True)
class SbrVerdict:
    """The SBR-B decision for one period: ``met`` (None: not judged) and the step that decided."""

    met: bool | None
    reason: str


def sbr_verdict(v_max: float, v_period: float | None, a1: float, a2: float, a3: float):
    """The guideline's rule: met if V_eff,max <= A1; else met iff V_eff,max <= A2, V_per <= A3.

    ``v_period`` None (the traffic of the period unknown): the verdict is None where V_per would
    decide (A1 < V_eff,max <= A2). All values in one unit (mm/s).
    """
    v_max = check_non_negative("v_max", v_max)
    if v_max <= a1:
        return SbrVerdict(met=True, reason=f"V_eff,max <= A1 = {a1:g}")
    if v_max > a2:
        return SbrVerdict(met=False, reason=f"V_eff,max > A2 = {a2:g}")
    if v_period is None:
        return SbrVerdict(met=None, reason=f"A1 < V_eff,max <= A2: V_per decides (A3 = {a3:g})")
    if check_non_negative("v_period", v_period) <= a3:
        return SbrVerdict(met=True, reason=f"A1 < V_eff,max <= A2 and V_per <= A3 = {a3:g}")
    return SbrVerdict(met=False, reason=f"A1 < V_eff,max <= A2 and V_per > A3 = {a3:g}")
