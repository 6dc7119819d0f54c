"""``railvib fit-soil``: fit a layered soil to measured transfer functions (paper §5.2).

``railvib fit-soil hammer.csv --layers 1 --output site.toml --plot fit.png`` fits one layer
over a half-space to the measured transfer functions of ``hammer.csv`` (format:
:mod:`railvib.io.transfer_data`), prints the fitted parameters with their 90 % intervals and
the misfit (``--format json``: the same for machines), writes the soil as a ``models/soils``
file (``railvib predict --soil site.toml``), the accepted models (``--ensemble``) and a plot of
measured against fitted transfer functions with the trade-off of the best-resolved pair of
parameters. Exit codes: 0 done, 1 the fit could not be completed on Dask (a failed or lost
evaluation: the message says which and why; nothing written), 2 bad arguments or input (nothing
computed or written).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from ..analyses.cluster import ClusterError, release_processes
from ..analyses.fit import DEFAULT_BOUNDS, fit_soil
from ..io.soil_toml import soil_dict, soil_toml
from ..io.transfer_data import read_dispersion_csv, read_transfer_csv
from .arguments import (
    add_cluster,
    check_plot_path,
    check_writable,
    finite,
    integer,
    require_packages,
    write_atomically,
)
from .plotting import save_figure

_REFERENCES = {"compliance": "dB re 1 m/N", "mobility": "dB re 1 (m/s)/N",
               "accelerance": "dB re 1 (m/s²)/N"}  # fmt: skip
_UNITS = {"thickness": "m", "shear_wave_velocity": "m/s", "damping": "1", "poisson_ratio": "1"}


def add_parser(commands) -> None:
    """Register ``fit-soil`` on the subparsers of the railvib command line."""
    fit = commands.add_parser(
        "fit-soil",
        help="fit a layered soil to measured transfer functions",
        description="Fit 1-3 layers over a half-space to measured hammer-impact transfer "
        "functions (paper section 5.2): fitted values, 90 % intervals, misfit.",
    )
    fit.add_argument("data", type=Path, help="CSV of measured transfer functions")
    fit.add_argument("--dispersion", type=Path, help="CSV of a measured Rayleigh dispersion curve")
    fit.add_argument(
        "--dispersion-weight",
        type=finite,
        default=1.0,
        help="weight of the dispersion rows in chi^2, > 0 (default 1)",
    )
    fit.add_argument("--layers", type=integer, default=1, help="layers over the half-space, 1-3")
    fit.add_argument(
        "--bands", action="store_true", help="the rows are one-third-octave band values"
    )
    fit.add_argument(
        "--noise-dB",
        type=finite,
        default=1.0,
        help="noise of the levels where the file has no std_dB, dB (default 1)",
    )
    fit.add_argument(
        "--density",
        help="densities RHO[,RHO...] per medium from the top, "
        "the half-space last, kg/m^3 (default 2000 each)",
    )
    fit.add_argument(
        "--poisson", type=finite, help="fix the top layer's Poisson's ratio (default: free)"
    )
    fit.add_argument(
        "--halfspace-poisson",
        type=finite,
        default=1.0 / 3.0,
        help="Poisson's ratio of the deeper media (default 1/3)",
    )
    fit.add_argument("--shared-damping", action="store_true", help="one damping for all media")
    fit.add_argument(
        "--increasing", action="store_true", help="velocities must increase with depth"
    )
    fit.add_argument(
        "--bounds",
        nargs="+",
        metavar="KIND=LOW:HIGH",
        help="bounds, e.g. thickness=1:20 shear_wave_velocity=80:2000 (kinds: "
        + ", ".join(DEFAULT_BOUNDS)
        + ")",
    )
    fit.add_argument(
        "--level-offset",
        action="store_true",
        help="fit a free level offset (uncalibrated force transducer)",
    )
    fit.add_argument("--seed", type=integer, default=1, help="seed of the search (default 1)")
    fit.add_argument("--restarts", type=integer, default=3, help="restarts, 1-20 (default 3)")
    fit.add_argument(
        "--generations",
        type=integer,
        default=40,
        help="generations per restart, 5-1000 (default 40)",
    )
    add_cluster(fit, workers="1, in this process")
    fit.add_argument(
        "--format",
        choices=("table", "json"),
        default="table",
        help="output: the fitted values with their intervals as a table (default) or JSON",
    )
    fit.add_argument("--output", type=Path, help="write the fitted soil (TOML, models/soils)")
    fit.add_argument("--ensemble", type=Path, help="write the accepted models (JSON)")
    fit.add_argument("--plot", type=Path, help="measured vs fitted and the trade-off (PNG, ...)")
    fit.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def _bounds(items: list[str] | None) -> dict:
    bounds = {}
    for item in items or ():
        kind, _, pair = item.partition("=")
        low, _, high = pair.partition(":")
        try:
            bounds[kind] = (float(low), float(high))
        except ValueError:
            raise ValueError(f"--bounds: expected KIND=LOW:HIGH, got {item!r}") from None
    return bounds


def _densities(text: str | None) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        return tuple(float(part) for part in text.split(","))
    except ValueError:
        raise ValueError(f"--density: expected RHO[,RHO...] in kg/m^3, got {text!r}") from None


def run(args: argparse.Namespace) -> int:
    """Run ``railvib fit-soil``: check every path and read every file before the fit."""
    for option in ("output", "ensemble"):
        if getattr(args, option) is not None:
            check_writable(f"--{option}", getattr(args, option))
    packages: dict[str, str | None] = {}
    if args.scheduler is not None or (args.workers or 1) > 1:
        packages["distributed"] = "--scheduler" if args.scheduler else "--workers"
    if args.plot is not None:
        packages["matplotlib"] = "--plot"
    require_packages("railvib fit-soil", "sweep", packages)
    if args.plot is not None:
        check_plot_path(args.plot)
    data = read_transfer_csv(args.data, bands=args.bands)
    dispersion = read_dispersion_csv(args.dispersion) if args.dispersion is not None else None
    try:
        result = _fit(args, data, dispersion)
    except ClusterError as error:
        print(f"railvib: fit-soil was not completed: {error}; nothing is written", file=sys.stderr)
        return 1
    finally:
        release_processes()
    if args.plot is not None:
        plot_fit(result, args.plot)
    if args.ensemble is not None:
        write_atomically(args.ensemble, ensemble_json(result))
    if args.output is not None:
        write_atomically(args.output, site_toml(result, args.data.name))
    if args.format == "json":
        sys.stdout.write(json.dumps(fit_json(result), indent=2) + "\n")
        print(f"railvib fit-soil: {result.verdict()}", file=sys.stderr)
    else:
        sys.stdout.write(fit_table(result))
    return 0


def _fit(args: argparse.Namespace, data, dispersion):
    return fit_soil(
        data,
        layers=args.layers,
        seed=args.seed,
        workers=args.workers,
        scheduler=args.scheduler,
        noise_dB=args.noise_dB,
        densities=_densities(args.density),
        poisson_ratio=args.poisson,
        halfspace_poisson=args.halfspace_poisson,
        shared_damping=args.shared_damping,
        increasing=args.increasing,
        bounds=_bounds(args.bounds),
        level_offset=args.level_offset,
        dispersion=dispersion,
        dispersion_weight=args.dispersion_weight,
        restarts=args.restarts,
        generations=args.generations,
        progress=not args.no_progress and sys.stderr.isatty(),
    )


def _entry(result, name: str, value: float) -> dict:
    low, high = result.intervals.get(name, (value, value))
    return {"value": value, "interval": [low, high]}


def _medium(result, prefix: str, material, keys) -> dict:
    entries = {}
    for key in keys:
        name = f"{prefix}{key}"
        if key == "damping" and "damping" in result.intervals:
            name = "damping"  # shared damping
        entries[key] = _entry(result, name, float(getattr(material, key)))
    return entries


def fit_json(result) -> dict:
    """The ``--format json`` document (names as in the soil TOML)."""
    soil = result.soil
    layers = [
        _medium(
            result,
            f"layers[{i}].",
            layer,
            ("thickness", "shear_wave_velocity", "damping", "poisson_ratio"),
        )
        for i, layer in enumerate(soil.layers)
    ]
    halfspace = _medium(result, "halfspace.", soil.halfspace, ("shear_wave_velocity", "damping"))
    return {
        "soil": {"layers": layers, "halfspace": halfspace},
        "misfit_dB": result.misfit_dB,
        "misfit_dB_by_distance": {f"{d:g}": v for d, v in result.misfit_dB_by_distance.items()},
        "noise_dB": result.noise_dB,
        "evaluations": result.evaluations,
        "seconds": result.seconds,
        "method": result.method,
    }


def ensemble_json(result) -> str:
    """The ``--ensemble`` document: the accepted models as soil tables with their misfits."""
    models = [{"soil": soil_dict(soil), "misfit_dB": misfit} for soil, misfit in result.ensemble]
    return json.dumps({"models": models}, indent=1) + "\n"


def site_toml(result, source: str) -> str:
    """The fitted soil as a ``models/soils`` file, intervals and misfit in comments."""
    header = (
        f"Soil fitted by railvib fit-soil to the transfer functions of {source}.\n"
        f"{result.verdict()}.\nMethod: {result.method}."
    )
    notes = {
        name: f", 90 % interval [{lo:.4g}, {hi:.4g}]" for name, (lo, hi) in result.intervals.items()
    }
    notes.update({name: " (fixed)" for name in _fixed(result)})
    description = f"fitted to {source} (railvib fit-soil, misfit {result.misfit_dB:.2f} dB)"
    return soil_toml(result.soil, description, header=header, notes=notes)


def _fixed(result) -> list[str]:
    names = []
    for i in range(len(result.soil.layers)):
        names += [f"layers[{i}].density", f"layers[{i}].poisson_ratio"]
    names += ["halfspace.density", "halfspace.poisson_ratio"]
    return [name for name in names if name not in result.intervals]


def fit_table(result) -> str:
    """The readable table of the fit."""
    lines = [f"{'parameter':<34} {'value':>11} {'90 % interval':>25}  unit"]
    for name, value in result.values.items():
        low, high = result.intervals[name]
        unit = _UNITS[name.rpartition(".")[2]]
        lines.append(f"{name:<34} {value:11.4g} [{low:11.4g}, {high:11.4g}]  {unit}")
    if "level_offset_dB" in result.intervals:
        low, high = result.intervals["level_offset_dB"]
        lines.append(
            f"{'level offset':<34} {result.level_offset_dB:11.4g} [{low:11.4g}, {high:11.4g}]  dB"
        )
    lines.append("")
    lines.append(f"rms misfit {result.misfit_dB:.3f} dB, noise {result.noise_dB:.3f} dB")
    by_distance = ", ".join(f"{d:g} m: {v:.2f}" for d, v in result.misfit_dB_by_distance.items())
    lines.append(f"misfit by distance (dB): {by_distance}")
    lines.append(result.verdict())
    lines.append(f"{result.evaluations} evaluations, {result.seconds:.1f} s")
    lines.append(f"method: {result.method}")
    return "\n".join(lines) + "\n"


def _best_pair(result) -> tuple[str, str]:
    """The two free parameters with the narrowest relative intervals."""
    width = {}
    for name, value in result.values.items():
        low, high = result.intervals[name]
        width[name] = (high - low) / abs(value) if value else np.inf
    first, second = sorted(width, key=width.get)[:2]
    return first, second


def plot_fit(result, path: Path) -> None:
    """Measured and fitted transfer functions per distance; the trade-off of the best-resolved
    pair over the accepted models."""
    import matplotlib  # deferred: the plot extra, only for --plot

    matplotlib.use("Agg")
    from matplotlib import pyplot

    data = result.data
    figure, (left, right) = pyplot.subplots(1, 2, figsize=(11, 4.4), width_ratios=(1.6, 1))
    colours = pyplot.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, distance in enumerate(np.unique(data.distance)):
        rows = np.flatnonzero(data.distance == distance)
        rows = rows[np.argsort(data.frequency[rows])]
        colour = colours[k % len(colours)]
        left.semilogx(data.frequency[rows], data.level[rows], ".", ms=3, color=colour, alpha=0.5)
        left.semilogx(
            data.frequency[rows],
            result.model_level[rows],
            "-",
            color=colour,
            label=f"{distance:g} m",
        )
    left.set_xlabel("Frequency (Hz)")
    left.set_ylabel(f"{data.quantity} level ({_REFERENCES[data.quantity]})")
    left.set_title("measured (dots) and fitted (lines)")
    left.grid(True, which="both", alpha=0.3)
    left.legend(fontsize=8)
    first, second = _best_pair(result)
    values = [(_value(soil, first), _value(soil, second), m) for soil, m in result.ensemble]
    x, y, misfit = (np.array(v) for v in zip(*values, strict=True))
    points = right.scatter(x, y, c=misfit, s=14, cmap="viridis")
    right.plot(result.values[first], result.values[second], "r+", ms=14, mew=2, label="best")
    figure.colorbar(points, ax=right, label="rms misfit (dB)")
    right.set_xlabel(f"{first} ({_UNITS[first.rpartition('.')[2]]})")
    right.set_ylabel(f"{second} ({_UNITS[second.rpartition('.')[2]]})")
    right.set_title(f"accepted models ({len(result.ensemble)}): trade-off")
    right.legend(fontsize=8)
    figure.tight_layout()
    save_figure(figure, path, dpi=110)


def _value(soil, name: str) -> float:
    if name == "damping":
        return float(soil.halfspace.damping)
    medium, _, key = name.rpartition(".")
    material = soil.halfspace if medium == "halfspace" else soil.layers[int(medium[7:-1])]
    return float(getattr(material, key))
