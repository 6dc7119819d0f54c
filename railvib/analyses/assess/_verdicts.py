"""The verdict table of an assessment: one :class:`Verdict` row per standard, quantity and period.

A verdict that needs a traffic count not given (a rating over a period: DIN 4150-2's KB_FTr,
SBR-B's V_per, BS 6472-1's VDV of the period; FTA's events per day) is "not judged", and its
note names the option to give; where the single-event maximum decides alone (DIN 4150-2:
KB_Fmax <= A_u or > A_o; SBR-B: V_eff,max <= A1 or > A2) the verdict is given without counts.
A period with no trains passes (its maximum is that of no passage). Rows carry a value of None
where the quantity needs a count that is not given.
"""

from __future__ import annotations

from dataclasses import dataclass

from ._evaluation import din_verdict
from ._sbr import sbr_verdict

__all__ = ["NOT_JUDGED", "Verdict", "verdict_rows"]

NOT_JUDGED = "not judged"
NO_TRAINS = "no trains in this period"


@dataclass(frozen=True, kw_only=True)
class Verdict:
    """One row of the verdict table: a quantity, its value, the guide value and the verdict.

    ``value`` is None where the quantity needs a traffic count that was not given (the verdict
    is then "not judged" and the note names the option to give).
    """

    standard: str
    quantity: str
    value: float | None
    unit: str
    guide: str
    verdict: str
    note: str = ""


def hours_label(span: tuple[int, int]) -> str:
    """A period [start, end) as "06-22 h"."""
    return f"{span[0]:02d}-{span[1]:02d} h"


def verdict_rows(statistics: dict, criteria: dict, choices: dict, traffic) -> tuple:
    """Every row: DIN 4150-2 (day, night), FTA, NS 8176, SBR-B (day, evening, night), BS 6472-1.

    Parameters
    ----------
    statistics : dict
        :attr:`PassageAssessment.statistics`.
    criteria : dict
        The loaded criteria sets by file name (``din4150_2``, ``fta_2018``, ``ns8176``,
        ``sbr_b``, ``bs6472_1``).
    choices : dict
        ``area``, ``din_table``, ``fta_category``, ``ns_class``, ``sbr_function``,
        ``sbr_situation``, ``bs6472_building``.
    traffic : Traffic
        The counts (:mod:`._traffic`), for the notes naming a missing one.
    """
    counts = statistics["trains"]
    rows = _din_rows(statistics, criteria["din4150_2"], choices, counts["DIN 4150-2"], traffic)
    rows.append(_fta_row(statistics, criteria["fta_2018"], choices, counts["per_day"], traffic))
    if statistics.get("LpA_max") is not None:  # in a building: the room's ground-borne noise
        rows.append(
            _fta_noise_row(statistics, criteria["fta_2018"], choices, counts["per_day"], traffic)
        )
    rows.append(_ns_row(statistics, criteria["ns8176"], choices))
    rows += _sbr_rows(statistics, criteria["sbr_b"], choices, counts["SBR-B"], traffic)
    rows += _bs_rows(statistics, criteria["bs6472_1"], choices, counts["BS 6472-1"], traffic)
    return tuple(rows)


def _pair(standard: str, unit: str, word: str, maximum: tuple, rated: tuple) -> list:
    """The rows of a maximum and of its period's rating, which share one verdict; ``maximum``
    and ``rated`` are each (quantity, value, guide, note)."""
    return [
        Verdict(standard=standard, quantity=q, value=v, unit=unit, guide=g, verdict=word, note=n)
        for q, v, g, n in (maximum, rated)
    ]


def _din_rows(statistics, din, choices, counts, traffic) -> list:
    rows = []
    for period in ("day", "night"):
        guide = din.guide(choices["din_table"], choices["area"], period)
        rated = statistics[f"KB_FTr_{period}"]
        missing = "; " + traffic.missing(True, period, hours_label(din.periods[period]))
        if counts[period] == 0:
            word, reason = "satisfied", NO_TRAINS
        else:
            decision = din_verdict(statistics["KB_Fmax"], rated, guide)
            word = {True: "satisfied", False: "not satisfied", None: NOT_JUDGED}[decision.satisfied]
            reason = decision.reason + (missing if decision.satisfied is None else "")
        rows += _pair(
            "DIN 4150-2",
            "1",
            word,
            (
                f"KB_Fmax ({period})",
                statistics["KB_Fmax"],
                f"A_u = {guide.A_u:g}, A_o = {guide.A_o:g}",
                reason,
            ),
            (
                f"KB_FTr ({period})",
                rated,
                f"A_r = {guide.A_r:g}",
                "decides only if A_u < KB_Fmax <= A_o" + (missing if rated is None else ""),
            ),
        )
    return rows


def _fta_row(statistics, fta, choices, per_day, traffic) -> Verdict:
    vdb = statistics["VdB_max"]
    category = choices["fta_category"]
    if per_day is None:
        return Verdict(
            standard="FTA 2018",
            quantity="VdB_max",
            value=vdb,
            unit="VdB",
            guide=f"category {category}: by events per day",
            verdict=NOT_JUDGED,
            note=traffic.missing_per_day(),
        )
    frequency, criterion = fta.criterion(category, per_day)
    return Verdict(
        standard="FTA 2018",
        quantity="VdB_max",
        value=vdb,
        unit="VdB",
        guide=f"{criterion:g} VdB (category {category}, {frequency} events)",
        verdict="no impact" if vdb <= criterion or per_day == 0 else "impact",
        note="no trains in the day" if per_day == 0 else "",
    )


def _fta_noise_row(statistics, fta, choices, per_day, traffic) -> Verdict:
    """FTA 2018's ground-borne noise criterion on the room's L_pA,max (dB(A))."""
    level = statistics["LpA_max"]
    category = choices["fta_category"]
    row = {"standard": "FTA 2018", "quantity": "L_pA,max", "value": level, "unit": "dB(A)"}
    if per_day is None:
        guide = f"category {category}: by events per day"
        return Verdict(**row, guide=guide, verdict=NOT_JUDGED, note=traffic.missing_per_day())
    frequency, criterion = fta.noise_criterion(category, per_day)
    if criterion is None:
        note = f"category {category} has no ground-borne noise criterion"
        return Verdict(**row, guide="none", verdict=NOT_JUDGED, note=note)
    return Verdict(
        **row,
        guide=f"{criterion:g} dB(A) (category {category}, {frequency} events)",
        verdict="no impact" if level <= criterion or per_day == 0 else "impact",
        note="no trains in the day" if per_day == 0 else "",
    )


def _ns_row(statistics, ns, choices) -> Verdict:
    name = choices["ns_class"]
    limit = ns.limit(name)
    v95 = statistics["v_w95"]
    count = statistics["passages"]
    note = f"class {ns.classify(v95)}"
    if count < ns.min_passages:
        note += f"; only {count} passages (NS 8176 asks for >= {ns.min_passages})"
    return Verdict(
        standard="NS 8176",
        quantity="v_w95",
        value=v95,
        unit="m/s",
        guide=f"class {name}: {limit * 1e3:g} mm/s",
        verdict=f"class {name} met" if v95 <= limit else f"class {name} not met",
        note=note,
    )


def _sbr_rows(statistics, sbr, choices, counts, traffic) -> list:
    rows = []
    v_max = statistics["V_eff_max_mm_per_s"]
    situation = f"{choices['sbr_function']}, {choices['sbr_situation']}"
    for period in sbr.periods:
        limits = sbr.limits(choices["sbr_function"], choices["sbr_situation"], period)
        rated = statistics["V_per_mm_per_s"][period]
        missing = "; " + traffic.missing(False, period, hours_label(sbr.periods[period]))
        if counts[period] == 0:
            word, reason = "met", NO_TRAINS
        else:
            decision = sbr_verdict(v_max, rated, limits.A1, limits.A2, limits.A3)
            word = {True: "met", False: "not met", None: NOT_JUDGED}[decision.met]
            reason = decision.reason + (missing if decision.met is None else "")
        rows += _pair(
            "SBR-B",
            "mm/s",
            word,
            (
                f"V_eff,max ({period})",
                v_max,
                f"A1 = {limits.A1:g}, A2 = {limits.A2:g} mm/s ({situation})",
                reason,
            ),
            (
                f"V_per ({period})",
                rated,
                f"A3 = {limits.A3:g} mm/s",
                "decides only if A1 < V_eff,max <= A2" + (missing if rated is None else ""),
            ),
        )
    return rows


def _bs_rows(statistics, bs, choices, counts, traffic) -> list:
    rows = []
    building = choices["bs6472_building"]
    for period in bs.periods:
        value = statistics["VDV"][period]
        ranges = bs.building_ranges(building, period)
        guide = (
            " / ".join(f"{a:g}-{b:g}" for a, b in ranges) + f" m/s^1.75 ({building})"
            if ranges is not None
            else f"none for {building} buildings by {period}"
        )
        if ranges is None:
            verdict, note = NOT_JUDGED, f"BS 6472-1 gives no {period} ranges for {building}"
        elif value is None:
            verdict = NOT_JUDGED
            note = traffic.missing(False, period, hours_label(bs.periods[period]))
        else:
            verdict = bs.category(value, ranges)
            note = f"{counts[period]:g} trains; eVDV = {statistics['eVDV'][period]:.3g} m/s^1.75"
        rows.append(
            Verdict(
                standard="BS 6472-1",
                quantity=f"VDV ({period})",
                value=value,
                unit="m/s^1.75",
                guide=guide,
                verdict=verdict,
                note=note,
            )
        )
    return rows
