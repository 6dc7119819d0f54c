"""``railvib uncertainty``: the command line of :func:`railvib.uncertainty`.

``railvib uncertainty spec.toml --samples 64 --seed 1 --workers 2 --plot fan.png`` samples the
spec's uncertain inputs on a local Dask cluster (``--scheduler ADDRESS``: an existing one) and
prints the percentiles of v_rms, KB_Fmax and VdB_max per distance, the exceedance of every
verdict with its bootstrap 90 % interval and the most important inputs (``--format json``: the
whole result). ``--output`` writes the band statistics as CSV, ``--samples-output`` one row per
sample and distance, ``--netcdf`` both through xarray, ``--plot`` the fan chart of the band
spectra and the KB_Fmax distribution against the limits. Exit codes: 0 every sample done, 1
some samples failed or were not completed (each named on stderr with its cause: the run is
given up when the scheduler is unreachable, no worker runs, or nothing finishes or runs for
``railvib.stall-timeout``, 60 s by default; the others are written), 2 a bad spec or argument
(nothing computed or written).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from ..analyses.cluster import release_processes
from ..analyses.uncertainty import uncertainty
from ..analyses.uncertainty._summary import ranking
from .arguments import (
    add_cluster,
    check_plot_path,
    check_writable,
    integer,
    require_packages,
    write_atomically,
    write_dataset,
)
from .plotting import new_figure, plot_band_spectrum, save_figure, third_octave_axes

__all__ = ["add_parser", "plot", "run"]


def add_parser(commands) -> None:
    """Register ``uncertainty`` on the subparsers of the railvib command line."""
    p = commands.add_parser(
        "uncertainty",
        help="sample uncertain inputs on Dask: percentiles, exceedance, sensitivity",
        description="Quasi-random samples of a spec's uncertain inputs (soil, scatter, speed, "
        "excitation level), each one prediction and one passage per distance judged like "
        "railvib assess; percentiles, exceedance with bootstrap intervals, RBD-FAST sensitivity.",
    )
    p.add_argument("spec", type=Path, help="the spec TOML file")
    p.add_argument("--samples", type=integer, default=64, help="samples, [2, 100000] (64)")
    p.add_argument("--seed", type=integer, default=1, help="seed of samples and passages (1)")
    add_cluster(p, workers="the CPU count")
    p.add_argument(
        "--soil-ensemble", type=Path, help="the soil from railvib fit-soil --ensemble FILE"
    )
    p.add_argument(
        "--format",
        choices=("table", "json"),
        default="table",
        help="output on stdout: the summary table (default) or JSON",
    )
    p.add_argument("--output", type=Path, help="band statistics as CSV")
    p.add_argument("--samples-output", type=Path, help="one row per sample and distance (CSV)")
    p.add_argument("--netcdf", type=Path, help="samples and statistics as NetCDF (xarray)")
    p.add_argument("--plot", type=Path, help="fan chart and KB_Fmax distribution (PNG, PDF, SVG)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def run(args: argparse.Namespace) -> int:
    """Check the arguments, run the samples, write the outputs; the exit code."""
    for option, path in (
        ("--output", args.output),
        ("--samples-output", args.samples_output),
        ("--netcdf", args.netcdf),
    ):
        if path is not None:
            check_writable(option, path)
    packages: dict[str, str | None] = {"distributed": None, "SALib": None}
    if args.netcdf is not None:
        packages["xarray"] = "--netcdf"
    if args.plot is not None:
        packages["matplotlib"] = "--plot"
    require_packages("railvib uncertainty", "uncertainty", packages)
    if args.plot is not None:
        check_plot_path(args.plot)
    try:
        result = uncertainty(
            args.spec,
            samples=args.samples,
            seed=args.seed,
            workers=args.workers,
            scheduler=args.scheduler,
            soil_ensemble=args.soil_ensemble,
            progress=not args.no_progress,
        )
    finally:
        release_processes()
    if args.format == "json":
        sys.stdout.write(json.dumps(result.payload(), indent=1) + "\n")
    else:
        sys.stdout.write(table(result))
    if result.succeeded.size:
        if args.output is not None:
            write_atomically(args.output, result.summary_csv())
        if args.netcdf is not None:
            write_dataset(result.dataset(), args.netcdf)
        if args.plot is not None:
            plot(result, args.plot)
    if args.samples_output is not None:
        write_atomically(args.samples_output, result.samples_csv())
    for message in result.failures.values():
        print(f"railvib: {message}", file=sys.stderr)
    if result.failures:
        print(
            f"railvib: {len(result.failures)} of {result.samples} samples failed or were not "
            f"completed; the results of the other {result.succeeded.size} are written",
            file=sys.stderr,
        )
        return 1
    return 0


def table(result) -> str:
    """The readable summary: percentiles, exceedance, the inputs by importance."""
    s = result.summary
    lines = [
        f"railvib uncertainty: {s['scenario']}, {result.samples} samples ({s['sampling']}, seed "
        f"{result.seed}), {result.workers} worker(s), {result.seconds:.1f} s",
        f"varied: {', '.join(result.spec.varied) or 'nothing'}",
        f"judged on: {s.get('judged_on', 'free field')} (KB_Fmax, VdB_max and the verdicts)",
    ]
    if "kb_fmax" not in s:
        return "\n".join([*lines, "every sample failed"]) + "\n"
    for j, x in enumerate(s["distance_m"]):
        lines += ["", f"distance {x:g} m          p5          p50          p95"]
        for label, key, scale, unit in (
            ("v_rms", "v_rms_m_per_s", 1e3, "mm/s"),
            ("KB_Fmax", "kb_fmax", 1.0, ""),
            ("VdB_max", "vdb_max", 1.0, "VdB"),
            ("L_pA,Fmax", "lpa_max_dBA", 1.0, "dB(A)"),
        ):
            if key not in s:
                continue
            q = [s[key][f"p{p}"][j] * scale for p in (5, 50, 95)]
            lines.append(f"  {label:<10} {q[0]:12.4g} {q[1]:12.4g} {q[2]:12.4g} {unit}")
        lines.append("  exceedance (fraction of samples, bootstrap 90 % interval):")
        for key, fractions in s["exceedance"].items():
            low, high = s["exceedance_interval"][key][j]
            lines.append(f"    {key:<40} {fractions[j]:6.3f}  [{low:.3f}, {high:.3f}]")
        for key, reason in s.get("not_judged", {}).items():
            lines.append(f"    {key:<40} not judged: {reason}")
        if s.get("sensitivity"):
            for output in ("v_rms_m_per_s", "kb_fmax"):
                order = ranking(s["sensitivity"], output, j)
                parts = [f"{n} {s['sensitivity'][n][output]['S1'][j]:.2f}" for n in order]
                lines.append(f"  RBD-FAST S1 of {output}: {', '.join(parts)}")
    return "\n".join(lines) + "\n"


def plot(result, path: Path) -> None:
    """Fan charts of v_total (5-95 % band, median) per distance, and the distribution of
    KB_Fmax per distance against the DIN 4150-2 guide values of the spec's assessment."""
    import matplotlib  # deferred: the plot extra, only for --plot

    s = result.summary
    distances = s["distance_m"]
    centres = np.array(s["band_centre_Hz"])
    count = len(distances)
    colours = matplotlib.colormaps["viridis"](np.linspace(0.0, 0.85, count))
    with matplotlib.rc_context({"legend.fontsize": 7, "axes.titlesize": 9}):
        figure, axes = new_figure(width=max(8.0, 4.5 * count), height=8.0)
        figure.clear()
        grid = figure.add_gridspec(2, count, height_ratios=(1.3, 1.0))
        top = float(np.max(s["v_total_m_per_s"]["p95"])) * 1e3
        for j, x in enumerate(distances):
            ax = figure.add_subplot(grid[0, j])
            low = np.array(s["v_total_m_per_s"]["p5"][j]) * 1e3
            high = np.array(s["v_total_m_per_s"]["p95"][j]) * 1e3
            ax.fill_between(centres, low, high, color=colours[j], alpha=0.3, label="5-95 %")
            median = np.array(s["v_total_m_per_s"]["p50"][j]) * 1e3
            plot_band_spectrum(ax, centres, median, label="50 %", color=colours[j])
            third_octave_axes(ax, quantity="v_total", unit="mm/s")
            ax.set_ylim(top * 1e-4, top * 2.0)
            ax.set_title(f"{x:g} m: band rms, {result.samples} samples")
            ax.legend(loc="lower center")
        ax = figure.add_subplot(grid[1, :])
        _kb_distribution(ax, result, colours)
        save_figure(figure, path, dpi=110)


def _kb_distribution(ax, result, colours) -> None:
    """Empirical exceedance curves P(KB_Fmax > k) per distance, the guide values as lines."""
    s = result.summary
    ok = result.succeeded
    for j, x in enumerate(s["distance_m"]):
        kb = np.sort(result.values["kb_fmax"][ok, j])
        above = 1.0 - np.arange(1, kb.size + 1) / kb.size
        ax.step(np.r_[kb[0], kb], np.r_[1.0, above], where="post", color=colours[j],
                label=f"{x:g} m")  # fmt: skip
    styles = {"day": "-", "night": "--"}
    lines = {"A_u": "tab:orange", "A_r": "tab:green", "A_o": "tab:red"}
    for period, guide in s["limits"]["DIN 4150-2"].items():
        for name, colour in lines.items():
            ax.axvline(guide[name], color=colour, ls=styles[period], lw=1.0,
                       label=f"{name} {period} = {guide[name]:g}")  # fmt: skip
    ax.set_xscale("log")
    ax.set_ylim(0.0, 1.02)
    ax.set_xlabel("KB_Fmax of one passage (1)")
    ax.set_ylabel("fraction of samples above")
    ax.set_title(f"KB_Fmax against DIN 4150-2 ({s['assessment']['area']}, "
                 f"table {s['assessment']['din_table']})")  # fmt: skip
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
