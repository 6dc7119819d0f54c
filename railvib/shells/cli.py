"""The ``railvib`` command line: predictions, the model library, the paper's figures.

``railvib predict --scenario site_w --speed-kmh 160 --scatter 0.5 --distance 30`` prints the
one-third-octave band table; ``--format json|csv`` and ``--plot FILE.png`` give the same data for
machines and eyes. ``railvib models`` lists ``models/``; ``railvib figures --out DIR`` reproduces
the paper's figures (PNG and CSV per panel). Bad arguments print a message naming the value and
its allowed range and exit with 2; nothing half-written is left behind (files are written to a
temporary name, then renamed, and output paths are checked before the computation starts).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from pathlib import Path

import numpy as np

from ..base.finite import NonFiniteResult
from ..base.validate import ArgumentError
from ..engine.case import check_seed, prediction_case
from ..engine.options import MAX_DISTANCES, OPTION
from ..engine.predict import predict_case
from ..io.measured import read_axle_box_csv
from ..io.models import list_models, load_scenario, models_directory
from ..physics.bands import BandGrid, nominal_centres
from .arguments import (
    OPTIONAL_PACKAGES,
    Parser,
    add_option,
    add_soil,
    add_speed,
    case_options,
    check_plot_path,
    check_writable,
    integer,
    missing_extra,
    require,
    train_speed,
    with_soil,
    write_atomically,
)
from .assess_cli import add_parser as _add_assess_parser
from .assess_cli import run as _assess
from .figures import figure_names, reproduce
from .fit_cli import add_parser as _add_fit_parser
from .fit_cli import run as _fit
from .mitigation_cli import add_parser as _add_mitigation_parser
from .mitigation_cli import run as _mitigation
from .plotting import new_figure, plot_band_spectrum, save_figure, third_octave_axes
from .sweep_cli import add_parser as add_sweep
from .sweep_cli import run as run_sweep
from .uncertainty_cli import add_parser as add_uncertainty
from .uncertainty_cli import run as run_uncertainty

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    parser = Parser(prog="railvib", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    _add_predict_parser(commands)
    commands.add_parser(
        "models",
        help="list the parameter sets in models/",
        description="List every set in models/ with its one-line description: tracks, soils, "
        "vehicles, scenarios, buildings, the standards' criteria and the roughness spectra.",
    )
    _add_figures_parser(commands)

    _add_assess_parser(commands)

    add_sweep(commands)
    _add_fit_parser(commands)
    add_uncertainty(commands)
    _add_mitigation_parser(commands)
    return parser


def _add_predict_parser(commands) -> None:
    """``railvib predict``: the options of one prediction and of its output."""
    predict = commands.add_parser(
        "predict",
        help="predict the band spectra of a passage",
        description="One-third-octave band spectra of the ground vibration of a train passage "
        "(velocities in m/s, dynamic axle load in N).",
    )
    predict.add_argument("--scenario", default="standard", help="model set in models/scenarios")
    add_soil(predict)
    add_speed(predict, default="the scenario's highest")
    add_option(predict, "stiffness_scatter")
    add_option(
        predict,
        "distance",
        nargs="+",
        default=None,
        help=f"distances from the track, m, one or more in {OPTION['distance'].allowed}, at "
        f"most {MAX_DISTANCES} (default: the scenario's)",
    )
    for name in ("method", "realisations", "seed", "support", "pulse_filter"):
        add_option(predict, name)
    predict.add_argument(
        "--points-per-band",
        type=integer,
        default=None,
        help="frequency points per band, in [1, 4096] (default 16 x the refinement; fewer is "
        "faster, coarser)",
    )
    add_option(predict, "refinement")
    add_option(predict, "unevenness")
    add_option(predict, "building")
    add_option(predict, "storey")
    predict.add_argument(
        "--axle-box-acceleration",
        nargs="+",
        metavar="A",
        help="measured axle-box acceleration: 25 band rms values in m/s^2 (1-250 Hz), or a CSV "
        "file of band centre in Hz, acceleration in m/s^2; dynamic loads are then m_W*a",
    )
    predict.add_argument(
        "--format",
        choices=("table", "json", "csv"),
        default="table",
        help="output: the band table (default), JSON or CSV, every column with its unit",
    )
    predict.add_argument("--output", type=Path, help="write to this file instead of stdout")
    predict.add_argument("--plot", type=Path, help="also write a band plot (PNG, PDF, SVG)")


def _add_figures_parser(commands) -> None:
    """``railvib figures``: the paper's figures."""
    figures = commands.add_parser(
        "figures",
        help="reproduce the paper's figures",
        description="Reproduce the calculated figures of Auersch (2022) as PNG, with one CSV "
        "per panel.",
    )
    figures.add_argument("--out", type=Path, required=True, help="output directory")
    add_option(figures, "realisations")
    figures.add_argument("--only", nargs="+", help="figure names, e.g. fig6 fig10 figA2")
    figures.add_argument(
        "--quick",
        action="store_true",
        help="smoke-test setting: coarse grids and a Winkler track support (seconds, not minutes)",
    )
    figures.add_argument(
        "--method",
        choices=("monte-carlo", "expectation"),
        default="monte-carlo",
        help="scattered axle pulses: the paper's stochastic simulation (default) or the "
        "closed-form expectation",
    )
    figures.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def main(argv: list[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit code: 0 ok, 2 bad arguments or input (message on stderr), 130 interrupted.
    """
    args = _parser().parse_args(argv)
    try:
        if args.command == "predict":
            return _predict(args)
        if args.command == "models":
            return _models()
        if args.command == "assess":
            return _assess(args)
        if args.command == "sweep":
            return run_sweep(args)
        if args.command == "fit-soil":
            return _fit(args)
        if args.command == "uncertainty":
            return run_uncertainty(args)
        if args.command == "mitigation":
            return _mitigation(args)
        return _figures(args)
    except ArgumentError as error:
        print(f"railvib: error: {_option_message(error, args)}", file=sys.stderr)
        return 2
    except NonFiniteResult as error:  # a numerical failure, not the user's input
        print(f"railvib: error: {error}", file=sys.stderr)
        return 1
    except ValueError as error:
        print(f"railvib: error: {error}", file=sys.stderr)
        return 2
    except ModuleNotFoundError as error:  # an optional package the command needs
        extra = OPTIONAL_PACKAGES.get((error.name or "").partition(".")[0])
        if extra is None:
            raise
        print(f"railvib: error: {missing_extra(error.name, extra)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\nrailvib: interrupted", file=sys.stderr)
        return 130


def _option_message(error: ArgumentError, args: argparse.Namespace) -> str:
    """The case layer's message with the argument named by its command-line option."""
    declared = OPTION.get(error.argument)
    option = declared.option if declared is not None and declared.option else None
    option = option or "--" + error.argument.replace("_", "-")
    message = str(error)
    if option.lstrip("-").replace("-", "_") in vars(args) and message.startswith(error.argument):
        return option + message[len(error.argument) :]
    return message


# --------------------------------------------------------------------------- predict


def _check_arguments(args: argparse.Namespace) -> None:
    """What comes before the model: the seed (the case layer's range) and the output paths
    (before any computation). The model's values are checked by the case layer."""
    check_seed(args.seed)
    if args.output is not None:
        check_writable("--output", args.output)
    if args.plot is not None:
        check_plot_path(args.plot)


def _predict(args: argparse.Namespace) -> int:

    _check_arguments(args)
    scenario = with_soil(load_scenario(args.scenario, tables=False), args.soil)
    speed = train_speed(args, scenario)
    distances = args.distance if args.distance else list(scenario.distances)
    case = prediction_case(
        {
            "scenario": scenario,
            "speed": speed,
            "distance": np.array(distances, dtype=float),
            "grid": None
            if args.points_per_band is None
            else BandGrid(points_per_band=args.points_per_band),
            **case_options(args, ("stiffness_scatter", "method", "realisations", "seed")),
            **case_options(args, ("refinement",)),
            **case_options(args, ("support", "pulse_filter", "building", "storey")),
            **_excitation_options(args),
        }
    )
    load_scenario(args.scenario)  # its precomputed tables, once the arguments are accepted
    prediction = predict_case(case, progress=sys.stderr.isatty())
    text = _render(prediction, args.format, args.scenario)
    if args.plot is not None:
        _plot(prediction, args.plot, args.scenario)
    if args.output is not None:
        write_atomically(args.output, text)
    else:
        sys.stdout.write(text)
    return 0


def _excitation_options(args: argparse.Namespace) -> dict:
    """predict's unevenness / axle_box_acceleration from --unevenness, --axle-box-acceleration."""

    options = {"unevenness": args.unevenness}
    values = args.axle_box_acceleration
    if values is None:
        return options
    if len(values) == 1 and _float_or_none(values[0]) is None:
        options["axle_box_acceleration"] = read_axle_box_csv(values[0], nominal_centres())
        return options
    numbers = [_float_or_none(text) for text in values]
    if None in numbers:
        bad = values[numbers.index(None)]
        raise ValueError(f"--axle-box-acceleration: not a number: {bad!r}")
    if len(numbers) != nominal_centres().size:
        raise ValueError(
            f"--axle-box-acceleration needs {nominal_centres().size} band values in m/s^2 "
            f"(1-250 Hz) or one CSV file, got {len(numbers)} values"
        )
    options["axle_box_acceleration"] = np.array(numbers)
    return options


def _float_or_none(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


#: Band-table columns: (CSV/JSON name, table heading, Prediction attribute).
_COLUMNS = (
    ("v_total_m_per_s", "v_total/(m/s)", "total"),
    ("v_static_m_per_s", "v_static/(m/s)", "static"),
    ("v_quasi_static_m_per_s", "v_quasi/(m/s)", "quasi_static"),
    ("v_scattered_m_per_s", "v_scatt/(m/s)", "scattered"),
    ("v_dynamic_m_per_s", "v_dyn/(m/s)", "dynamic"),
)
#: With a building: its columns (the total through the building; the room's band level).
_BUILDING_COLUMNS = (
    ("v_foundation_m_per_s", "v_fnd/(m/s)", "foundation"),
    ("v_floor_m_per_s", "v_floor/(m/s)", "floor"),
    ("L_p_dB", "L_p/dB", "noise"),
)


def _columns(prediction) -> tuple:
    return _COLUMNS + (_BUILDING_COLUMNS if prediction.floor is not None else ())


def _table(prediction, scenario: str) -> str:
    """The band table: one block per distance, every component, units in the headings."""
    settings = prediction.settings
    lines = [
        f"railvib prediction: scenario {scenario}, train speed {prediction.speed * 3.6:g} km/h "
        f"({prediction.speed:.4g} m/s), support stiffness scatter q = "
        f"{settings['stiffness_scatter']:g}, method {settings['method']}",
        "one-third-octave band rms velocities over T_ref = "
        f"{settings['reference_time']:g} s; static = quasi-static + scattered axle pulses, "
        "total = static + dynamic (energy sums)",
    ]
    if "excitation" in settings:  # issue 15: a non-default input of the dynamic loads
        source = settings.get("unevenness", "measured axle-box accelerations (m_W a)")
        lines.append(f"dynamic loads from: {settings['excitation']}, {source}")
    if prediction.floor is not None:
        lines.append(
            f"building {settings['building']}, storey {settings['storey']}: foundation and "
            "floor centre (total), the room's ground-borne noise L_p in dB re 20 uPa"
        )
    columns = _columns(prediction)
    headings = [heading for _, heading, _ in columns] + ["F_dyn/N"]
    for i, x in enumerate(np.atleast_1d(prediction.distance)):
        lines.append("")
        lines.append(f"distance {x:g} m")
        lines.append(f"{'f/Hz':>7} " + " ".join(f"{h:>14}" for h in headings))
        for j, fc in enumerate(prediction.nominal_centres):
            values = [np.atleast_2d(getattr(prediction, a))[i, j] for _, _, a in columns]
            values.append(prediction.dynamic_load[j])
            lines.append(f"{fc:7g} " + " ".join(f"{v:14.4e}" for v in values))
        rms = np.sqrt(np.sum(np.atleast_2d(prediction.total)[i] ** 2))
        lines.append(f"{'rms':>7} {rms:14.4e}")
        if prediction.floor is not None:
            level = np.atleast_1d(prediction.noise_A)[i]
            lines.append(
                f"{'L_pA':>7} {level:14.1f} dB(A) in the room of storey {settings['storey']}"
            )
    return "\n".join(lines) + "\n"


def _render(prediction, kind: str, scenario: str) -> str:
    if kind == "table":
        return _table(prediction, scenario)
    rows = _rows(prediction)
    if kind == "json":
        payload = {
            "scenario": scenario,
            "speed_m_per_s": prediction.speed,
            "speed_km_per_h": prediction.speed * 3.6,
            "distances_m": [float(x) for x in np.atleast_1d(prediction.distance)],
            "settings": prediction.settings,
            "units": {
                "band_centre": "Hz",
                "velocity": "m/s (band rms over the reference time)",
                "force": "N",
                "distance": "m",
                **({} if prediction.floor is None else {"L_p": "dB re 20 uPa", "L_pA": "dB(A)"}),
            },
            "bands": rows,
        }
        if prediction.floor is not None:
            payload["L_pA_dBA"] = [float(v) for v in np.atleast_1d(prediction.noise_A)]
        return json.dumps(payload, indent=2) + "\n"
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def _rows(prediction) -> list[dict]:
    rows = []
    distances = np.atleast_1d(prediction.distance)
    for i, x in enumerate(distances):
        for j, fc in enumerate(prediction.nominal_centres):
            row = {"distance_m": float(x), "band_centre_Hz": float(fc)}
            for name, _, attribute in _columns(prediction):
                row[name] = float(np.atleast_2d(getattr(prediction, attribute))[i, j])
            row["F_dynamic_N"] = float(prediction.dynamic_load[j])
            rows.append(row)
    return rows


def _plot(prediction, path: Path, scenario: str) -> None:
    import matplotlib  # deferred: the plot extra, only for --plot

    with matplotlib.rc_context({"legend.fontsize": 8, "axes.titlesize": 9}):
        figure, axes = new_figure()
        totals = np.atleast_2d(prediction.total) * 1e3
        for i, x in enumerate(np.atleast_1d(prediction.distance)):
            plot_band_spectrum(axes, prediction.band_centres, totals[i], label=f"x = {x:g} m")
        third_octave_axes(axes, quantity="Velocity", unit="mm/s")
        peak = float(np.max(totals)) if np.any(totals > 0) else 1.0
        top = 10.0 ** np.ceil(np.log10(peak) + 0.05)
        axes.set_ylim(top * 1e-4, top)
        axes.set_title(
            f"{scenario}, {prediction.speed * 3.6:g} km/h, "
            f"q = {prediction.settings['stiffness_scatter']:g} (total, band rms)"
        )
        axes.legend()
        save_figure(figure, path, dpi=110)


# --------------------------------------------------------------------------- models, figures
def _models() -> int:

    print(f"models in {models_directory()}")
    for kind, entries in list_models().items():
        print(f"\n{kind}:")
        for name, description in entries.items():
            print(f"  {name:<22} {description}")
    return 0


def _figures(args: argparse.Namespace) -> int:

    figure_names(args.only)  # unknown names: exit 2 before any work
    require("matplotlib", "railvib figures")
    if args.out.exists() and not args.out.is_dir():
        raise ValueError(f"--out must be a folder, got the file {str(args.out)!r}")
    written = reproduce(
        args.out,
        realisations=args.realisations,
        only=args.only,
        progress=not args.no_progress,
        quick=args.quick,
        method=args.method,
    )
    print(f"wrote {len(written)} files to {args.out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
