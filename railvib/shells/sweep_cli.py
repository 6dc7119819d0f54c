"""``railvib sweep``: the command line of :func:`railvib.sweep`.

``railvib sweep --scenario site_w --speed-kmh 100 125 160 200 --distance 10 20 30 --scatter
0.2 0.5 --output sweep.csv`` runs the 24 cases on a local Dask cluster and writes the tidy CSV
(one row per case × band, unit-named columns as ``railvib predict --format csv``).
``--netcdf FILE.nc`` also writes the results through xarray, ``--plot FILE.png`` a band quantity
over the swept parameters (matplotlib). Exit codes: 0 every case done, 1 some cases failed or
were not completed (the message names each with its cause: the run is given up when the scheduler
is unreachable, no worker runs, or nothing finishes or runs for ``railvib.stall-timeout``, 60 s
by default; the other cases are written), 2 bad arguments (nothing computed or written).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ..analyses.cluster import release_processes
from ..analyses.sweep import sweep
from ..engine.case import check_speed
from ..engine.options import OPTION
from ..io.models import load_scenario
from .arguments import (
    add_cluster,
    add_option,
    add_soil,
    add_speed,
    check_plot_path,
    check_writable,
    finite,
    integer,
    require_packages,
    with_soil,
    write_atomically,
    write_dataset,
)
from .plotting import new_figure, save_figure

#: --plot-quantity choices → sweep columns.
PLOT_QUANTITIES = {
    "v_total": "v_total_m_per_s",
    "v_static": "v_static_m_per_s",
    "v_dynamic": "v_dynamic_m_per_s",
    "v_quasi_static": "v_quasi_static_m_per_s",
    "v_scattered": "v_scattered_m_per_s",
    "F_dynamic": "F_dynamic_N",
}


def add_parser(commands) -> None:
    """Register ``sweep`` on the subparsers of the railvib command line."""
    sweep = commands.add_parser(
        "sweep",
        help="run the Cartesian product of predictions on Dask",
        description="Predictions for every combination of speed, distance and scatter on a "
        "Dask cluster (local worker processes by default); tidy CSV, optional NetCDF and plot.",
    )
    sweep.add_argument("--scenario", default="standard", help="model set in models/scenarios")
    add_soil(sweep)
    add_speed(sweep, nargs="+")
    add_option(sweep, "distance", nargs="+", default=None, help="distances from the track, m, in "
               f"{OPTION['distance'].allowed} (default: the scenario's)")  # fmt: skip
    add_option(sweep, "stiffness_scatter", nargs="+", default=[0.5])
    for name in ("method", "realisations", "seed"):
        add_option(sweep, name)
    sweep.add_argument(
        "--points-per-band", type=integer, default=16, help="in [1, 4096] (default 16)"
    )
    add_cluster(sweep, workers="the CPU count")
    sweep.add_argument("--fmu", type=Path, help="run the cases through this FMU (fmpy)")
    sweep.add_argument("--output", type=Path, help="CSV file (default: stdout)")
    sweep.add_argument("--netcdf", type=Path, help="also write a NetCDF file (needs xarray)")
    sweep.add_argument("--plot", type=Path, help="plot a band quantity (PNG, PDF, SVG)")
    sweep.add_argument(
        "--plot-quantity", choices=tuple(PLOT_QUANTITIES), default="v_total",
        help="quantity of --plot (default v_total)",
    )  # fmt: skip
    sweep.add_argument(
        "--plot-band", type=finite,
        help="nominal band centre of --plot, Hz (default: the rms over all bands)",
    )  # fmt: skip
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def run(args: argparse.Namespace) -> int:
    """Check the arguments, run the sweep, write the outputs; the exit code."""

    for option, path in (("--output", args.output), ("--netcdf", args.netcdf)):
        if path is not None:
            check_writable(option, path)
    _require(args)
    if args.plot is not None:
        check_plot_path(args.plot)
        if args.fmu is not None and args.plot_quantity in ("v_quasi_static", "v_scattered"):
            raise ValueError(f"--plot-quantity {args.plot_quantity} is not an FMU output")
    scenario = with_soil(load_scenario(args.scenario), args.soil)
    speeds = _speeds(args, scenario)
    distances = args.distance if args.distance else list(scenario.distances)
    try:
        result = _sweep(args, speeds, distances)
    finally:
        release_processes()
    if args.plot is not None and args.plot_band is not None:
        _band_index(result, args.plot_band)  # refuse an unknown band before writing anything
    text = result.csv()
    if args.output is not None:
        write_atomically(args.output, text)
    else:
        sys.stdout.write(text)
    if args.netcdf is not None:
        _write_netcdf(result, args.netcdf)
    if args.plot is not None:
        plot(result, args.plot, PLOT_QUANTITIES[args.plot_quantity], args.plot_band)
    for message in result.failures.values():
        print(f"railvib: {message}", file=sys.stderr)
    if result.failures:
        done = len(result.cases) - len(result.failures)
        print(
            f"railvib: {len(result.failures)} of {len(result.cases)} cases failed or were not "
            f"completed; the results of the other {done} are written",
            file=sys.stderr,
        )
        return 1
    return 0


def _require(args: argparse.Namespace) -> None:
    """Every optional package the command and its options need, named at once if missing."""
    options = {"--netcdf": "xarray", "--plot": "matplotlib", "--fmu": "fmpy"}
    packages: dict[str, str | None] = {"distributed": None}
    packages.update({package: option for option, package in options.items()
                     if getattr(args, option[2:]) is not None})  # fmt: skip
    require_packages("railvib sweep", "sweep", packages)


def _sweep(args: argparse.Namespace, speeds: list[float], distances: list[float]):
    return sweep(
        scenario=args.scenario,
        speed=speeds,
        distance=distances,
        stiffness_scatter=args.scatter,
        method=args.method,
        realisations=args.realisations,
        seed=args.seed,
        points_per_band=args.points_per_band,
        workers=args.workers,
        scheduler=args.scheduler,
        fmu=args.fmu,
        progress=not args.no_progress,
        soil=args.soil,
    )


def _speeds(args: argparse.Namespace, scenario) -> list[float]:
    """Speeds in m/s, each checked by the case layer (positive and subsonic for the scenario's
    soil, :func:`railvib.engine.case.check_speed`) in the user's unit before any case runs."""

    if args.speed is not None:
        return [check_speed(v, scenario.soil) for v in args.speed]
    if args.speed_kmh is not None:
        checked = [
            check_speed(v, scenario.soil, name="speed_kmh", unit="km/h") for v in args.speed_kmh
        ]
        return [v / 3.6 for v in checked]
    return list(scenario.speeds) if scenario.speeds else [160 / 3.6]


def _band_index(result, band: float) -> int:
    matches = np.flatnonzero(np.isclose(result.band_centres, band, rtol=1e-6))
    if matches.size == 0:
        listed = ", ".join(f"{c:g}" for c in result.band_centres)
        raise ValueError(f"--plot-band must be a nominal band centre ({listed}) Hz, got {band:g}")
    return int(matches[0])


def _write_netcdf(result, path: Path) -> None:
    write_dataset(result.dataset(), path)


def plot(result, path: Path, column: str, band: float | None) -> None:
    """``column`` in one band (or its rms over the bands) over the swept parameters: the first
    parameter with several values on the x axis, one line per combination of the others."""
    import matplotlib  # deferred: the plot extra, only for --plot

    values = result.values[column]
    if band is None:
        data, label = np.sqrt(np.sum(values**2, axis=-1)), "rms over the bands"
    else:
        data, label = values[..., _band_index(result, band)], f"{band:g} Hz band"
    axes_values = [
        ("speed", "train speed / (km/h)", np.array(result.speeds) * 3.6),
        ("distance", "distance / m", np.array(result.distances)),
        ("scatter", "stiffness scatter q", np.array(result.scatters)),
    ]
    x_axis = next((i for i, (_, _, v) in enumerate(axes_values) if v.size > 1), 0)
    others = [i for i in range(3) if i != x_axis]
    moved = np.moveaxis(data, x_axis, -1)
    unit = "N" if column.endswith("_N") else "m/s"
    with matplotlib.rc_context({"legend.fontsize": 7, "axes.titlesize": 9}):
        figure, axes = new_figure()
        for combination in np.ndindex(*moved.shape[:-1]):
            parts = [
                f"{axes_values[o][0]} {axes_values[o][2][k]:g}"
                for o, k in zip(others, combination, strict=True)
            ]
            axes.plot(
                axes_values[x_axis][2], moved[combination], marker="o", label=", ".join(parts)
            )
        axes.set_xlabel(axes_values[x_axis][1])
        name = next(k for k, v in PLOT_QUANTITIES.items() if v == column)
        axes.set_ylabel(f"{name} / {unit}")
        axes.set_yscale("log")
        axes.set_title(f"{result.scenario}: {column}, {label} ({result.source})")
        axes.legend()
        save_figure(figure, path, dpi=110)
