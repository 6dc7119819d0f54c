"""``railvib assess``: the verdict table of seeded passages against DIN 4150-2, FTA, NS 8176,
SBR guideline B and BS 6472-1.

``railvib assess --scenario site_w --speed-kmh 160 --distance 30 --timetable trains.csv``
synthesises one passage per seed (:func:`railvib.passage_signal`), evaluates KB_Fmax, KB_FTr,
VdB_max, v_w,95, V_eff,max, V_per and VDV and prints each quantity with its value, guide value
and verdict; ``--format json|csv`` for machines, ``--plot kb.png`` for KB_F(t) of the median
passage with the guide values as lines. The traffic comes from ``--timetable`` (trains by the
hour: every standard's periods) or DIN 4150-2's ``--passages-day``/``--passages-night``; a verdict
that needs a count not given is "not judged", its note naming the option. Every argument is
checked before the computation; bad input exits with 2 and a message naming the value and its
range.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from pathlib import Path

import numpy as np

from ..analyses.assess._passages import passage_assessment
from ..analyses.assess._traffic import read_timetable
from ..engine.case import check_distances, check_sampling_rate, check_scatter
from ..io.models import load_scenario
from .arguments import (
    add_option,
    add_soil,
    add_speed,
    check_plot_path,
    check_writable,
    finite,
    integer,
    train_speed,
    with_soil,
    write_atomically,
)
from .plotting import new_figure, save_figure

#: Largest number of passages in the evaluation times (16 h and 8 h of 30 s cycles).
MAX_PASSAGES = {"day": 1920, "night": 960}
AREAS = ("industrial", "commercial", "mixed", "residential", "special")
TABLES = ("rail", "rail_opnv", "rail_underground", "general")
SBR_FUNCTIONS = ("dwelling", "care", "education", "office", "assembly")
SBR_SITUATIONS = ("new", "existing")
BS_BUILDINGS = ("residential", "office", "workshop")


def add_parser(commands) -> None:
    """Register ``assess`` on the sub-command parsers of ``railvib``."""

    p = commands.add_parser(
        "assess",
        help="judge seeded passages by DIN 4150-2, FTA, NS 8176, SBR-B and BS 6472-1 (in the "
        "free field or on a building's floor)",
        description="One passage per seed (railvib.passage_signal), judged by DIN 4150-2 "
        "(KB_Fmax, KB_FTr against A_u, A_o, A_r), the FTA criteria (VdB_max), NS 8176 "
        "(v_w,95 against the vibration classes), the SBR guideline B (V_eff,max, V_per against "
        "A1, A2, A3) and BS 6472-1 (VDV against the ranges of adverse comment). Verdicts that "
        "need traffic counts are 'not judged' without them: give --timetable (every period) or "
        "DIN 4150-2's --passages-day/--passages-night. With --building every verdict is judged "
        "on the floor of --storey, and FTA's ground-borne noise criterion on the room's L_pA,max.",
    )
    p.add_argument("--scenario", default="standard", help="model set in models/scenarios")
    add_soil(p)
    add_speed(p)
    add_option(p, "distance", default=30.0)
    add_option(
        p,
        "stiffness_scatter",
        default=0.5,
        help="support stiffness scatter q of formula 24: k_0 (1 + q rand), rand ~ U(-1, 1), in "
        "[0, 0.95]; default 0.5",
    )
    add_option(p, "building")
    add_option(p, "storey")
    p.add_argument("--seeds", type=integer, default=20, help="passages (seeds 0..N-1), [2, 10000]")
    p.add_argument("--area", default="residential", help=f"DIN 4150-2 area: {', '.join(AREAS)}")
    p.add_argument(
        "--din-table", default="rail", help=f"DIN 4150-2 table: {', '.join(TABLES)} (rail)"
    )
    p.add_argument(
        "--passages-day", type=finite, help="DIN 4150-2 trains 06-22 h, [0, 1920] (not given)"
    )
    p.add_argument(
        "--passages-night", type=finite, help="DIN 4150-2 trains 22-06 h, [0, 960] (not given)"
    )
    p.add_argument(
        "--timetable",
        type=Path,
        help="CSV of trains by the hour (columns hour 0-23, trains): every standard's periods",
    )
    p.add_argument("--fta-category", type=integer, default=2, help="FTA land use 1, 2, 3 (2)")
    p.add_argument("--ns-class", default="C", help="NS 8176 class to meet, A to D (C)")
    p.add_argument(
        "--sbr-function",
        default="dwelling",
        help=f"SBR-B building function: {', '.join(SBR_FUNCTIONS)} (dwelling)",
    )
    p.add_argument("--sbr-situation", default="new", help="SBR-B situation: new or existing (new)")
    p.add_argument(
        "--bs6472-building",
        default="residential",
        help=f"BS 6472-1 building: {', '.join(BS_BUILDINGS)} (residential)",
    )
    add_option(
        p,
        "sampling_rate",
        help="samples per second of the passages, Hz, in (563.7, 100000]; default 1024",
    )
    p.add_argument("--workers", type=integer, default=1, help="processes, [1, 64] (1)")
    p.add_argument(
        "--format",
        choices=("table", "json", "csv"),
        default="table",
        help="output: the verdict table (default), JSON with every value, or CSV of the verdicts",
    )
    p.add_argument("--output", type=Path, help="write to this file instead of stdout")
    p.add_argument("--plot", type=Path, help="plot KB_F(t) of the median passage (PNG, PDF, SVG)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def _check(args: argparse.Namespace) -> None:

    check_scatter(args.scatter)  # the case layer's checks (main names the options)
    check_distances(args.distance)
    if not 2 <= args.seeds <= 10_000:
        raise ValueError(f"--seeds must lie in [2, 10000], got {args.seeds}")
    if args.area not in AREAS:
        raise ValueError(f"--area must be one of {', '.join(AREAS)}, got {args.area!r}")
    if args.din_table not in TABLES:
        raise ValueError(f"--din-table must be one of {', '.join(TABLES)}, got {args.din_table!r}")
    for period, value in (("day", args.passages_day), ("night", args.passages_night)):
        if value is not None and not 0.0 <= value <= MAX_PASSAGES[period]:
            raise ValueError(
                f"--passages-{period} must lie in [0, {MAX_PASSAGES[period]}], got {value:g}"
            )
    if args.timetable is not None:
        args.timetable = read_timetable(args.timetable)  # checked (and read) before any work
        if args.passages_day is not None or args.passages_night is not None:
            raise ValueError(
                "give either --timetable or --passages-day/--passages-night, not both "
                "(the timetable gives every standard's periods)"
            )
    if args.fta_category not in (1, 2, 3):
        raise ValueError(f"--fta-category must be 1, 2 or 3, got {args.fta_category}")
    if args.ns_class not in ("A", "B", "C", "D"):
        raise ValueError(f"--ns-class must be one of A, B, C, D, got {args.ns_class!r}")
    for option, value, choices in (
        ("--sbr-function", args.sbr_function, SBR_FUNCTIONS),
        ("--sbr-situation", args.sbr_situation, SBR_SITUATIONS),
        ("--bs6472-building", args.bs6472_building, BS_BUILDINGS),
    ):
        if value not in choices:
            raise ValueError(f"{option} must be one of {', '.join(choices)}, got {value!r}")
    check_sampling_rate(args.sampling_rate)  # the case layer's range (the standard bands)
    if not 1 <= args.workers <= 64:
        raise ValueError(f"--workers must lie in [1, 64], got {args.workers}")
    if args.output is not None:
        check_writable("--output", args.output)
    if args.plot is not None:
        check_plot_path(args.plot)


def run(args: argparse.Namespace) -> int:
    """Run ``railvib assess`` (exceptions are turned into exit codes by
    ``railvib.shells.cli.main``)."""

    _check(args)
    scenario = with_soil(load_scenario(args.scenario), args.soil)
    speed = train_speed(args, scenario)
    result = passage_assessment(
        scenario=scenario,
        speed=speed,
        distance=args.distance,
        stiffness_scatter=args.scatter,
        sampling_rate=args.sampling_rate,
        building=args.building,
        storey=args.storey,
        seeds=range(args.seeds),
        area=args.area,
        din_table=args.din_table,
        passages_day=args.passages_day,
        passages_night=args.passages_night,
        timetable=args.timetable,
        fta_category=args.fta_category,
        ns_class=args.ns_class,
        sbr_function=args.sbr_function,
        sbr_situation=args.sbr_situation,
        bs6472_building=args.bs6472_building,
        workers=args.workers,
        progress=not args.no_progress and sys.stderr.isatty(),
    )
    header = {
        "scenario": args.scenario,
        "speed_m_per_s": speed,
        "speed_km_per_h": speed * 3.6,
        "distance_m": args.distance,
        "stiffness_scatter": args.scatter,
    }
    text = render(result, args.format, header)
    if args.plot is not None:
        plot(result, args.plot, header)
    if args.output is not None:
        write_atomically(args.output, text)
    else:
        sys.stdout.write(text)
    return 0


def _value(v: float | None, unit: str) -> str:
    if v is None:
        return "n/a"
    if unit == "m/s":
        return f"{v * 1e3:.4g} mm/s"
    if unit == "VdB":
        return f"{v:.1f} VdB"
    if unit == "1":
        return f"{v:.4g}"
    return f"{v:.4g} {unit}"


def render(result, kind: str, header: dict) -> str:
    """The verdict table, JSON or CSV of a :class:`PassageAssessment`."""
    if kind == "json":
        return json.dumps(_payload(result, header), indent=2) + "\n"
    if kind == "csv":
        buffer = io.StringIO()
        names = ["standard", "quantity", "value", "unit", "guide", "verdict", "note"]
        writer = csv.DictWriter(buffer, fieldnames=names, lineterminator="\n")
        writer.writeheader()
        writer.writerows(vars(v) for v in result.verdicts)
        return buffer.getvalue()
    return _table(result, header)


def _payload(result, header: dict) -> dict:
    s = result.statistics
    return {
        **header,
        "KB_Fmax": s["KB_Fmax"],
        "KB_Fmax_median": s["KB_Fmax_median"],
        "KB_FTr": {"day": s["KB_FTr_day"], "night": s["KB_FTr_night"]},
        "V_eff_max_mm_per_s": s["V_eff_max_mm_per_s"],
        "V_per_mm_per_s": s["V_per_mm_per_s"],
        "VDV_max": s["VDV_max"],
        "VDV": s["VDV"],
        "eVDV": s["eVDV"],
        "trains": s["trains"],
        "VdB_max": s["VdB_max"],
        "VdB_max_median": s["VdB_max_median"],
        "v_w95": s["v_w95"],
        "v_w_max_median": s["v_w_max_median"],
        "passages": s["passages"],
        "median_seed": result.median_seed,
        "judged_on": result.judged_on,
        **(
            {}
            if "free_field" not in s
            else {
                "free_field": s["free_field"],
                "LpA_max": s["LpA_max"],
                "LpA_max_median": s["LpA_max_median"],
            }
        ),
        "per_seed": {
            "seed": [int(x) for x in result.seeds],
            "KB_Fmax": [float(x) for x in result.kb_fmax],
            "VdB_max": [float(x) for x in result.vdb_max],
            "v_w_max": [float(x) for x in result.v_w_max],
            "VDV": [float(x) for x in result.vdv],
        },
        "verdicts": [vars(v) for v in result.verdicts],
        "settings": result.settings,
        "units": {
            "KB_Fmax": "1 (KB, weighted velocity / 1 mm/s)",
            "KB_FTr": "1",
            "VdB_max": "dB re 1 micro-inch/s (2.54e-8 m/s)",
            "v_w95": "m/s",
            "v_w_max": "m/s",
            "V_eff_max_mm_per_s": "mm/s (V_eff = KB_F x 1 mm/s)",
            "V_per_mm_per_s": "mm/s",
            "VDV": "m/s^1.75",
            "eVDV": "m/s^1.75",
            "LpA_max": "dB(A) re 20 uPa (the room's L_pA,Fmax, with a building)",
        },
    }


def _table(result, header: dict) -> str:
    s, cfg = result.statistics, result.settings
    seeds = result.seeds
    lines = [
        f"railvib assessment: scenario {header['scenario']}, {header['speed_km_per_h']:g} km/h, "
        f"distance {header['distance_m']:g} m, q = {header['stiffness_scatter']:g}, "
        f"{s['passages']} passages (seeds {seeds.min()}-{seeds.max()}), "
        f"f_s = {cfg['sampling_rate']:g} Hz",
        f"DIN 4150-2 table {cfg['din_table']!r}, area {cfg['area']}; FTA category "
        f"{cfg['fta_category']}; NS 8176 class {cfg['ns_class']}; SBR-B {cfg['sbr_function']}, "
        f"{cfg['sbr_situation']} situation; BS 6472-1 {cfg['bs6472_building']}",
        f"trains: {_trains(s['trains'])} ({cfg['traffic']})",
        f"judged on: {result.judged_on}"
        + (
            ""
            if "free_field" not in s
            else f" (free field: KB_Fmax {s['free_field']['KB_Fmax']:.4g}, VdB_max "
            f"{s['free_field']['VdB_max']:.1f}); room L_pA,Fmax {s['LpA_max']:.1f} dB(A)"
        ),
        "KB_Fmax, V_eff,max and VdB_max: maximum over the passages; KB_FTr and V_per from the "
        "passages' 30 s cycle maxima; v_w95 = mean + 1.8 sigma of v_w,max; VDV of a period "
        "from its trains",
        "",
        f"{'standard':<11} {'quantity':<19} {'value':>16}  {'guide value':<51} verdict",
    ]
    for v in result.verdicts:
        lines.append(
            f"{v.standard:<11} {v.quantity:<19} {_value(v.value, v.unit):>16}  "
            f"{v.guide:<51} {v.verdict}" + (f" ({v.note})" if v.note else "")
        )
    lines += [
        "",
        f"per passage: KB_Fmax {result.kb_fmax.min():.4g}-{result.kb_fmax.max():.4g} "
        f"(median {s['KB_Fmax_median']:.4g}, seed {result.median_seed}), VdB_max "
        f"{result.vdb_max.min():.1f}-{result.vdb_max.max():.1f}, v_w,max "
        f"{result.v_w_max.min() * 1e3:.4g}-{result.v_w_max.max() * 1e3:.4g} mm/s, VDV "
        f"{result.vdv.min():.3g}-{result.vdv.max():.3g} m/s^1.75",
    ]
    return "\n".join(lines) + "\n"


def _trains(trains: dict) -> str:
    """The counts of every standard's periods, "?" where not given."""

    def count(n):
        return "?" if n is None else f"{n:g}"

    parts = [
        f"{standard} " + ", ".join(f"{p} {count(n)}" for p, n in periods.items())
        for standard, periods in trains.items()
        if standard != "per_day"
    ]
    return "; ".join(parts) + f"; per day {count(trains['per_day'])}"


def plot(result, path: Path, header: dict) -> None:
    """KB_F(t) of the median passage with the DIN 4150-2 guide values as horizontal lines."""
    import matplotlib  # deferred: the plot extra, only for --plot

    guides = result.settings["guide_values"]
    peak = float(np.max(result.kb_f_median))
    with matplotlib.rc_context({"legend.fontsize": 8, "axes.titlesize": 9}):
        figure, axes = new_figure(width=7.0, height=5.0)
        axes.plot(result.time, result.kb_f_median, color="k", lw=1.0, label="KB_F(t)")
        top = 1.25 * max(peak, guides["day"]["A_u"])
        styles = {"day": "-", "night": "--"}
        colours = {"A_u": "tab:orange", "A_r": "tab:green", "A_o": "tab:red"}
        for period, values in guides.items():
            for name in ("A_r", "A_u", "A_o"):
                label = f"{name} {period} = {values[name]:g}"
                if values[name] <= top:
                    axes.axhline(
                        values[name], color=colours[name], ls=styles[period], lw=1.0, label=label
                    )
                else:
                    axes.plot([], [], " ", label=f"{label} (off scale)")
        axes.set_ylim(0.0, top)
        axes.set_xlim(result.time[0], result.time[-1])
        axes.set_xlabel("Time t / s (first axle at the receiver at t = 0)")
        axes.set_ylabel("KB_F (1)")
        axes.set_title(
            f"{header['scenario']}, {header['speed_km_per_h']:g} km/h, "
            f"{header['distance_m']:g} m: median of {result.statistics['passages']} passages "
            f"(seed {result.median_seed}, KB_Fmax = {np.max(result.kb_f_median):.3g})"
        )
        axes.grid(True, alpha=0.3)
        axes.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=4)
        save_figure(figure, path, dpi=110)
