"""``railvib mitigation``: the insertion loss of measures at the track against a reference.

``railvib mitigation --scenario site_w --reference ballast --track ballast_usp_20 --track
floating_slab_12hz --speed-kmh 160 --distance 10 30`` computes, for every measure, the whole
chain on the reference and on the measure (:func:`railvib.insertion_loss`) and prints per
distance the insertion loss per one-third-octave band of the total, dynamic and static parts,
KB_Fmax and VdB_max on both tracks, the measure's tuned frequency and its largest amplification;
``--format json|csv`` for machines, ``--plot il.png`` for the IL per band (one panel per
distance). ``--building NAME --storey K`` adds the floor's IL and the room's L_pA,max. Every
argument is checked before the computation; bad input exits with 2 and a message naming the
value and its range, and nothing is written.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from pathlib import Path

import numpy as np

from ..analyses.mitigation import insertion_loss, resolve_track
from ..engine.case import check_distances, check_sampling_rate, check_scatter, check_seed
from ..io.models import load_scenario
from .arguments import (
    add_option,
    add_soil,
    add_speed,
    check_plot_path,
    check_writable,
    train_speed,
    with_soil,
    write_atomically,
)
from .plotting import FREQUENCY_LIMITS, FREQUENCY_TICKS, new_figure, save_figure

__all__ = ["add_parser", "run"]


def add_parser(commands) -> None:
    """Register ``mitigation`` on the sub-command parsers of ``railvib``."""
    p = commands.add_parser(
        "mitigation",
        help="insertion loss of measures at the track against a reference track",
        description="The insertion loss IL = 20 lg(v_reference / v_measure) per one-third-"
        "octave band (total, dynamic, static) of each measure at the track, its effect on "
        "KB_Fmax and VdB_max, its tuned frequency and largest amplification: the whole chain "
        "computed for each track (railvib.insertion_loss).",
    )
    p.add_argument("--scenario", default="standard", help="model set in models/scenarios")
    p.add_argument(
        "--reference",
        metavar="TRACK",
        help="the reference track: a name in models/tracks or a track file (default: the "
        "scenario's track)",
    )
    p.add_argument(
        "--track",
        metavar="TRACK",
        action="append",
        required=True,
        help="a measure: a name in models/tracks or a track file; repeat for several",
    )
    add_soil(p)
    add_speed(p, default="the scenario's highest")
    add_option(
        p,
        "distance",
        nargs="+",
        default=None,
        help="distances from the track, m, > 0 (default: the scenario's)",
    )
    add_option(p, "stiffness_scatter")
    add_option(
        p,
        "seed",
        help="seed of the passages behind KB_Fmax and VdB_max (the same for every track), "
        "in [0, 2^63 - 1]; default 1",
    )
    add_option(p, "building")
    add_option(p, "storey")
    add_option(
        p,
        "sampling_rate",
        help="samples per second of the passages, Hz, in (563.7, 100000]; default 1024",
    )
    p.add_argument(
        "--format",
        choices=("table", "json", "csv"),
        default="table",
        help="output: the insertion-loss table (default), JSON or CSV",
    )
    p.add_argument("--output", type=Path, help="write to this file instead of stdout")
    p.add_argument("--plot", type=Path, help="plot the IL per band (PNG, PDF, SVG)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def _check(args: argparse.Namespace) -> None:
    """What can be checked before any work: numbers, output paths, the tracks' files."""
    if args.scatter is not None:
        check_scatter(args.scatter)
    if args.distance is not None:
        check_distances(args.distance)
    check_seed(args.seed)
    check_sampling_rate(args.sampling_rate)
    if args.output is not None:
        check_writable("--output", args.output)
    if args.plot is not None:
        check_plot_path(args.plot)
    if args.reference is not None:
        resolve_track(args.reference, name="reference")
    for track in args.track:
        resolve_track(track)


def run(args: argparse.Namespace) -> int:
    """Run ``railvib mitigation`` (exceptions are turned into exit codes by
    ``railvib.shells.cli.main``)."""
    _check(args)
    scenario = with_soil(load_scenario(args.scenario), args.soil)
    speed = train_speed(args, scenario)
    reference = scenario.track if args.reference is None else args.reference
    progress = not args.no_progress and sys.stderr.isatty()
    results = []
    for track in args.track:
        result = insertion_loss(
            reference,
            track,
            scenario=scenario,
            speed=speed,
            distance=args.distance,
            stiffness_scatter=args.scatter,
            seed=args.seed,
            building=args.building,
            storey=args.storey,
            sampling_rate=args.sampling_rate,
            progress=progress,
        )
        results.append((track, result))
    header = {
        "scenario": args.scenario,
        "reference": args.reference or f"{scenario.track.name} (the scenario's)",
        "speed_m_per_s": speed,
        "speed_km_per_h": speed * 3.6,
    }
    text = render(results, args.format, header)
    if args.plot is not None:
        plot(results, args.plot, header)
    if args.output is not None:
        write_atomically(args.output, text)
    else:
        sys.stdout.write(text)
    return 0


def render(results: list, kind: str, header: dict) -> str:
    """The table, JSON or CSV of ``results`` ((measure, InsertionLoss) pairs)."""
    if kind == "json":
        return json.dumps(_payload(results, header), indent=2) + "\n"
    if kind == "csv":
        rows = _rows(results)
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        return buffer.getvalue()
    return _table(results, header)


def _number(value) -> float | None:
    return None if value is None else float(value)


def _summary(result, i: int) -> dict:
    """The single numbers of ``result`` at distance ``i``."""
    summary = {
        "KB_Fmax_reference": float(result.kb_fmax_reference[i]),
        "KB_Fmax": float(result.kb_fmax[i]),
        "KB_Fmax_change_dB": float(result.kb_fmax_change[i]),
        "VdB_max_reference": float(result.vdb_max_reference[i]),
        "VdB_max": float(result.vdb_max[i]),
        "VdB_max_change_dB": float(result.vdb_max_change[i]),
        "max_amplification_dB": float(result.max_amplification[i]),
        "amplification_band_Hz": float(result.amplification_band[i]),
    }
    if result.floor is not None:
        summary.update(
            KB_Fmax_floor_reference=float(result.kb_fmax_floor_reference[i]),
            KB_Fmax_floor=float(result.kb_fmax_floor[i]),
            LpA_max_reference_dBA=float(result.lpa_max_reference[i]),
            LpA_max_dBA=float(result.lpa_max[i]),
            LpA_max_change_dB=float(result.lpa_max_change[i]),
        )
    return summary


def _bands(result, i: int) -> list[dict]:
    bands = []
    for j, fc in enumerate(result.nominal_centres):
        band = {
            "band_centre_Hz": float(fc),
            "IL_total_dB": float(result.total[i, j]),
            "IL_dynamic_dB": float(result.dynamic[i, j]),
            "IL_static_dB": float(result.static[i, j]),
        }
        if result.floor is not None:
            band["IL_floor_dB"] = float(result.floor[i, j])
        bands.append(band)
    return bands


def _payload(results: list, header: dict) -> dict:
    measures = []
    for name, result in results:
        measures.append(
            {
                "measure": name,
                "track": result.measure,
                "reference_track": result.reference,
                "tuned_frequency_Hz": _number(result.tuned_frequency),
                "settings": result.settings,
                "distances": [
                    {"distance_m": float(x), **_summary(result, i), "bands": _bands(result, i)}
                    for i, x in enumerate(result.distance)
                ],
            }
        )
    units = {
        "IL": "dB, 20 lg(v_reference / v_measure) per one-third-octave band (positive: a "
        "reduction)",
        "KB_Fmax": "1 (DIN 4150-2, one passage per track, the same seed)",
        "VdB_max": "dB re 1 micro-inch/s (FTA)",
        "tuned_frequency": "Hz (None: the measure has no isolator)",
    }
    return {**header, "units": units, "measures": measures}


def _rows(results: list) -> list[dict]:
    rows = []
    for name, result in results:
        f0 = result.tuned_frequency
        for i, x in enumerate(result.distance):
            summary = _summary(result, i)
            for band in _bands(result, i):
                rows.append(
                    {
                        "measure": name,
                        "distance_m": float(x),
                        **band,
                        "tuned_frequency_Hz": "" if f0 is None else float(f0),
                        **summary,
                    }
                )
    return rows


def _table(results: list, header: dict) -> str:
    lines = [
        f"railvib mitigation: scenario {header['scenario']}, {header['speed_km_per_h']:g} km/h, "
        f"reference {header['reference']}",
        "insertion loss IL = 20 lg(v_reference / v_measure) per one-third-octave band, dB "
        "(positive: a reduction); KB_Fmax and VdB_max of one passage per track (same seed)",
    ]
    floor = results[0][1].floor is not None
    for name, result in results:
        f0 = result.tuned_frequency
        tuned = "no isolator" if f0 is None else f"tuned frequency f0 = {f0:.3g} Hz"
        lines += ["", f"measure {name}: {result.measure}; {tuned}"]
        lines.append(f"reference: {result.reference}")
        for i, x in enumerate(result.distance):
            s = _summary(result, i)
            lines += [
                "",
                f"distance {x:g} m: KB_Fmax {s['KB_Fmax_reference']:.3g} -> {s['KB_Fmax']:.3g} "
                f"({s['KB_Fmax_change_dB']:.1f} dB), VdB_max {s['VdB_max_reference']:.1f} -> "
                f"{s['VdB_max']:.1f} ({s['VdB_max_change_dB']:.1f} dB); largest amplification "
                f"{s['max_amplification_dB']:.1f} dB ({s['amplification_band_Hz']:g} Hz band)",
            ]
            if floor:
                lines.append(
                    f"{'':13}floor: KB_Fmax {s['KB_Fmax_floor_reference']:.3g} -> "
                    f"{s['KB_Fmax_floor']:.3g}, L_pA,max {s['LpA_max_reference_dBA']:.1f} -> "
                    f"{s['LpA_max_dBA']:.1f} dB(A) ({s['LpA_max_change_dB']:.1f} dB)"
                )
            headings = ["IL_total", "IL_dynamic", "IL_static"] + (["IL_floor"] if floor else [])
            lines.append(f"{'f/Hz':>7} " + " ".join(f"{h:>11}" for h in headings))
            for band in _bands(result, i):
                values = [value for key, value in band.items() if key != "band_centre_Hz"]
                lines.append(
                    f"{band['band_centre_Hz']:7g} " + " ".join(f"{v:11.1f}" for v in values)
                )
    return "\n".join(lines) + "\n"


def plot(results: list, path: Path, header: dict) -> None:
    """The IL of the total per band for every measure, one panel per distance."""
    import matplotlib  # deferred: the plot extra, only for --plot
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    distances = results[0][1].distance
    with matplotlib.rc_context({"legend.fontsize": 7, "axes.titlesize": 9}):
        figure, axes = new_figure(1, distances.size, width=4.6 * distances.size, height=4.4)
        for i, ax in enumerate(np.atleast_1d(axes)):
            for name, result in results:
                ax.semilogx(result.band_centres, result.total[i], marker="o", ms=3, label=name)
            ax.axhline(0.0, color="black", lw=0.7)
            lowest = min(float(np.min(result.total[i])) for _, result in results)
            highest = max(float(np.max(result.total[i])) for _, result in results)
            ax.set_ylim(min(-10.0, lowest - 3.0), min(max(30.0, highest + 5.0), 90.0))
            ax.set_xlim(*FREQUENCY_LIMITS)
            ax.xaxis.set_major_locator(FixedLocator(FREQUENCY_TICKS))
            ax.xaxis.set_major_formatter(FuncFormatter(lambda value, _pos: f"{value:g}"))
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.set_xlabel("Frequency (Hz)")
            ax.set_ylabel("Insertion loss IL (dB)")
            ax.grid(True, alpha=0.4)
            ax.set_title(
                f"{header['scenario']}, {header['speed_km_per_h']:g} km/h, "
                f"{distances[i]:g} m: against {header['reference']}"
            )
            ax.legend(loc="upper left")
        save_figure(figure, path, dpi=110)
