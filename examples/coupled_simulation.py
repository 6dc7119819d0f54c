"""A train passes a building: RailVib.fmu drives Building.fmu in a libcosim co-simulation.

    python examples/coupled_simulation.py                       # 160 km/h at 10 m, 12 s
    python examples/coupled_simulation.py --speed-kmh 250 --distance 20 --natural-frequency 8
    python examples/coupled_simulation.py --stop-time 3 --out floor.png --json summary.json

Two FMUs, one master: libcosim (libcosimpy, Open Simulation Platform) steps RailVib.fmu and
Building.fmu with a fixed communication step (default 1 ms; libcosim counts INTEGER
nanoseconds) and connects RailVib's output ``v_ground`` (the vertical ground velocity of one
passage at the receiver) to the building's input ``v_base``. The script records both, plots
ground and floor velocity over time with the floor/ground transmissibility estimated from the
two signals (Welch cross spectra, H1 = S_gf / S_gg) against the oscillator's exact one, writes
the PNG atomically (a temporary file in the same folder, then renamed) and prints where the
transmissibility peaks: at the building's natural frequency.

Building.fmu is a single-degree-of-freedom receiver on a moving base (a damped oscillator), the
simplest second FMU, not a model of a building. RailVib.fmu has a building of its own (its
``building`` and ``storey`` parameters: footing on the soil, walls, floor plates, the room):
the script sets ``--railvib-building`` (default ``house_masonry_2storey``; ``""`` for none) and
shows RailVib's own floor outputs beside the oscillator's: the one-third-octave band spectra of
the ground (RailVib's ``v_total`` bands against those of the ``v_ground`` record), of the
oscillator's floor (from its record) and of RailVib's floor (``v_floor``), and the DIN 4150-2
KB_Fmax of each floor (``KB_Fmax_floor``).

The FMUs are built first when missing (or with ``--rebuild``): ``build_fmu.py`` for RailVib and
``examples/building/build_building_fmu.py`` for the building, both into ``dist/``. Before any of
that, the options are checked as the FMUs check their parameters (exit 2, naming the option and
its range) and the packages it needs are looked for (all missing ones named at once, with the
extras of railvib that install them); should an FMU still refuse a step, the run ends (exit 1)
with that FMU's own message, not libcosim's bare status.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import json
import math
import os
import re
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DIST = ROOT / "dist"
NANOSECONDS = 1_000_000_000
#: The packages the example needs besides numpy and scipy, with the extra of railvib that
#: installs each.
PACKAGES = {"libcosimpy": "cosim", "fmpy": "fmu", "pythonfmu": "fmu", "matplotlib": "plot"}


#: RailVib.fmu's outputs read at the end of the run: the band centres, the ground's and its own
#: building's floor velocity per band, its floor's KB_Fmax.
RAILVIB_OUTPUTS = ("f_centre", "v_total", "v_floor", "KB_Fmax_floor")


class SimulationError(RuntimeError):
    """The co-simulation stopped: libcosim's status with the FMUs' own messages."""


def missing_packages(packages: dict[str, str] = PACKAGES) -> str | None:
    """The message naming every missing package and the extras that install them, or None."""
    missing = [name for name in packages if importlib.util.find_spec(name) is None]
    if not missing:
        return None
    extras = ",".join(dict.fromkeys(packages[name] for name in missing))
    which = "which is" if len(missing) == 1 else "which are"
    return (
        f"{Path(__file__).name} needs {', '.join(missing)}, {which} not installed: "
        f"pip install 'railvib[{extras}]'"
    )


def checked_values(arguments: argparse.Namespace) -> tuple[dict, dict]:
    """The start values of RailVib.fmu and Building.fmu, checked as the FMUs check them (the
    option and the value as given, the range in the option's unit), and the run's own options;
    ValueError for the first refused one."""
    for folder in (ROOT / "fmu_src", HERE / "building"):
        if str(folder) not in sys.path:
            sys.path.insert(0, str(folder))
    from building_fmu import PARAMETERS
    from railvib_fmu_spec import check_start_values

    from railvib.base.validate import check_range

    railvib_values = check_start_values(
        {
            "scenario": ("--scenario", arguments.scenario),
            "train_speed": ("--speed-kmh", arguments.speed_kmh),
            "distance": ("--distance", arguments.distance),
            "seed": ("--seed", arguments.seed),
            "passage_start": ("--passage-start", arguments.passage_start),
            "building": ("--railvib-building", arguments.railvib_building),
            "storey": ("--storey", arguments.storey),
        }
    )
    building_values = {}
    for option, name in (
        ("--natural-frequency", "natural_frequency"),
        ("--damping-ratio", "damping_ratio"),
    ):
        _, low, high, unit, _ = PARAMETERS[name]
        value = getattr(arguments, name)
        building_values[name] = check_range(
            option, value, low, high, unit="" if unit == "1" else unit
        )
    step, stop = arguments.step, arguments.stop_time
    check_range("--step", step, 1e-9, 1.0, unit="s")  # libcosim counts whole nanoseconds
    check_range("--stop-time", stop, step, 3600.0, unit="s")
    if arguments.out.suffix.lower() != ".png":
        raise ValueError(f"--out must end in .png, got {str(arguments.out)!r}")
    return railvib_values, building_values


@contextlib.contextmanager
def fmu_messages():
    """Collect what libcosim and the FMUs write to the process's stdout and stderr (file
    descriptors 1 and 2: libcosim logs the FMUs' messages to stdout) while the block runs;
    yields a list that holds the text afterwards."""
    captured: list[str] = []
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    with tempfile.TemporaryFile(mode="w+b") as sink:
        for fd in saved:
            os.dup2(sink.fileno(), fd)
        try:
            yield captured
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            for fd, original in saved.items():
                os.dup2(original, fd)
                os.close(original)
            sink.seek(0)
            captured.append(sink.read().decode("utf-8", "replace"))


def fmu_errors(text: str) -> list[str]:
    """The FMUs' own error messages in libcosim's log ``text``, in order, each once (and not
    one that a later message repeats, as a refused step repeats the refused value's)."""
    found = re.findall(r"\[FMI status=(?:error|fatal)[^\]]*\]\s*(.*)", text)
    unique = list(dict.fromkeys(message.strip() for message in found))
    return [
        message
        for i, message in enumerate(unique)  # "railvib: ..." in "railvib: step refused: ..."
        if not any(message.partition(": ")[2] in later for later in unique[i + 1 :])
    ]


def _has_variable(fmu: Path, name: str) -> bool:
    from fmpy import read_model_description

    return any(v.name == name for v in read_model_description(str(fmu)).modelVariables)


def build_missing(railvib_fmu: Path, building_fmu: Path, *, rebuild: bool = False) -> None:
    """Build RailVib.fmu and Building.fmu where they are missing (all with ``rebuild``).

    A RailVib.fmu built before it had ``v_ground`` or ``v_floor`` is rebuilt too.
    """
    current = railvib_fmu.exists() and all(
        _has_variable(railvib_fmu, name) for name in ("v_ground", "v_floor[1]")
    )
    if rebuild or not current:
        sys.path.insert(0, str(ROOT))
        from build_fmu import build

        print(f"building {build(railvib_fmu)}", flush=True)
    if rebuild or not building_fmu.exists():
        sys.path.insert(0, str(HERE / "building"))
        from build_building_fmu import build

        print(f"building {build(building_fmu)}", flush=True)


def simulate(
    railvib_fmu: Path,
    building_fmu: Path,
    *,
    stop_time: float,
    step: float = 1e-3,
    railvib_values: dict | None = None,
    building_values: dict | None = None,
) -> dict[str, np.ndarray]:
    """Co-simulate the two FMUs with libcosim; return the recorded time series.

    Parameters
    ----------
    railvib_fmu, building_fmu : Path
        The two FMUs.
    stop_time : float
        End of the simulation, s (from 0).
    step : float
        Communication step, s; libcosim takes it as a whole number of nanoseconds.
    railvib_values, building_values : dict
        Start values by variable name (Real, Integer or String as the FMU declares them).

    Returns
    -------
    dict
        ``time`` (s), ``v_ground`` (m/s), ``v_base`` (m/s, what the building received),
        ``v_floor`` (m/s), ``a_floor`` (m/s²), one sample per communication point from 0;
        and RailVib.fmu's outputs at the end, :data:`RAILVIB_OUTPUTS` prefixed ``railvib_``
        (``railvib_f_centre``, Hz, ``railvib_v_total``, ``railvib_v_floor``, m/s: arrays over
        the bands; ``railvib_KB_Fmax_floor``: one value).
    """
    from libcosimpy import CosimConstants
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    step_ns = int(round(step * NANOSECONDS))
    stop_ns = int(round(stop_time * NANOSECONDS))
    if step_ns <= 0 or stop_ns < step_ns:
        raise ValueError(f"step {step!r} s and stop_time {stop_time!r} s: need 0 < step <= stop")
    execution = CosimExecution.from_step_size(step_ns)
    train = execution.add_local_slave(
        CosimLocalSlave(fmu_path=str(railvib_fmu), instance_name="railvib")
    )
    house = execution.add_local_slave(
        CosimLocalSlave(fmu_path=str(building_fmu), instance_name="building")
    )
    variables = {
        index: {v.name.decode(): v for v in execution.slave_variables(index)}
        for index in (train, house)
    }

    def initial(index: int, values: dict) -> None:
        for name, value in values.items():
            variable = variables[index][name]
            kind = CosimVariableType(variable.type)
            if kind == CosimVariableType.REAL:
                ok = execution.real_initial_value(index, variable.reference, float(value))
            elif kind == CosimVariableType.INTEGER:
                ok = execution.integer_initial_value(index, variable.reference, int(value))
            else:
                ok = execution.string_initial_value(index, variable.reference, str(value))
            if not ok:
                raise RuntimeError(f"libcosim refused the start value {name} = {value!r}")

    initial(train, railvib_values or {})
    initial(house, building_values or {})
    ground = variables[train]["v_ground"].reference
    status = execution.connect_real_variables(
        train, ground, house, variables[house]["v_base"].reference
    )
    if status != CosimConstants.success:  # a C status code, not a bool
        raise RuntimeError("libcosim could not connect railvib.v_ground to building.v_base")
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    house_names = ("v_base", "v_floor", "a_floor")
    house_references = [variables[house][name].reference for name in house_names]

    records, stopped_at = [], None
    steps = stop_ns // step_ns
    with fmu_messages() as log:
        for _ in range(steps):
            if not execution.step():
                stopped_at = execution.status().current_time / NANOSECONDS
                break
            t = execution.status().current_time / NANOSECONDS
            records.append(
                [t, observer.last_real_values(train, [ground])[0]]
                + list(observer.last_real_values(house, house_references))
            )
    if stopped_at is not None:  # the FMUs' own messages instead of libcosim's log
        from libcosimpy._internal import get_last_error_message

        said = "; ".join(fmu_errors(log[0])) or "no FMU said why"
        raise SimulationError(
            f"the co-simulation stopped at t = {stopped_at:g} s "
            f"(libcosim: {get_last_error_message().strip()}): {said}"
        )
    sys.stderr.write(log[0])  # what libcosim and the FMUs said on the way (warnings)
    outputs = {}
    for name in RAILVIB_OUTPUTS:  # banded outputs are name[1] ... name[N]
        names = sorted(
            (n for n in variables[train] if n == name or n.startswith(f"{name}[")),
            key=lambda n: int(n[len(name) + 1 : -1] or 0),
        )
        references = [variables[train][n].reference for n in names]
        outputs[f"railvib_{name}"] = np.array(observer.last_real_values(train, references))
    execution.stop()
    table = np.array([[0.0] * 5] + records)
    names = ("time", "v_ground", *house_names)
    return {name: table[:, i] for i, name in enumerate(names)} | outputs


def transmissibility(result: dict, *, segment: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """|H1| = |S_gf / S_gg| of floor over ground velocity (Welch, Hann segments of ``segment`` s,
    at most half the record).

    The building received ``v_base`` = ``v_ground`` one communication step late (libcosim passes
    the value of the last communication point), so the estimate uses ``v_base``.
    """
    from scipy import signal

    dt = float(np.median(np.diff(result["time"])))
    fs = 1.0 / dt
    n = min(int(round(segment * fs)), result["time"].size // 2)
    f, s_gg = signal.welch(result["v_base"], fs=fs, nperseg=n)
    _, s_gf = signal.csd(result["v_base"], result["v_floor"], fs=fs, nperseg=n)
    ratio = np.abs(s_gf) / np.where(s_gg > 0.0, s_gg, np.inf)
    return f, ratio


def band_spectra(result: dict) -> dict[str, np.ndarray]:
    """One-third-octave band velocities (rms over T_ref = 2 s, m/s) of the records and RailVib's
    own: ``ground`` (the ``v_ground`` record) and ``ground_railvib`` (its ``v_total`` bands),
    ``floor_oscillator`` (Building.fmu's record) and ``floor_railvib`` (RailVib's building,
    ``v_floor``), over the bands ``f_centre`` (Hz) the records' sampling rate resolves."""
    from railvib.physics.bands import band_edges, band_values_from_signal, nominal_centres

    rate = 1.0 / float(np.median(np.diff(result["time"])))
    nominal = nominal_centres()
    resolved = nominal[band_edges()[1] < rate / 2.0]  # upper edges below the Nyquist frequency
    n = resolved.size
    bands = {"f_centre": result["railvib_f_centre"][:n]}
    for name, record in (("ground", "v_ground"), ("floor_oscillator", "v_floor")):
        bands[name] = band_values_from_signal(result[record], rate, f_max=float(resolved[-1]))
    bands["ground_railvib"] = result["railvib_v_total"][:n]
    bands["floor_railvib"] = result["railvib_v_floor"][:n]
    return bands


def exact_transmissibility(f: np.ndarray, natural_frequency: float, damping_ratio: float):
    """|W / V_base| of the damped oscillator on a moving base."""
    eta = np.asarray(f) / natural_frequency
    two_zeta_eta = 2.0 * damping_ratio * eta
    return np.sqrt((1.0 + two_zeta_eta**2) / ((1.0 - eta**2) ** 2 + two_zeta_eta**2))


def _plot_bands(axes, bands: dict, railvib_building: str) -> None:
    """The band spectra of :func:`band_spectra` in dB re 5e-8 m/s (DIN 45669's reference)."""
    f = bands["f_centre"]

    def level(v):
        return 20.0 * np.log10(np.maximum(v, 1e-12) / 5e-8)

    axes.semilogx(
        f, level(bands["ground"]), "o-", ms=3, color="C0", label="ground, v_ground record"
    )
    axes.semilogx(
        f, level(bands["ground_railvib"]), "--", color="C0", label="ground, RailVib v_total"
    )
    axes.semilogx(f, level(bands["floor_oscillator"]), "s-", ms=3, color="C1",
                  label="floor, Building.fmu (oscillator)")  # fmt: skip
    if railvib_building:
        axes.semilogx(f, level(bands["floor_railvib"]), "^-", ms=3, color="C2",
                      label=f"floor, RailVib's own building ({railvib_building})")  # fmt: skip
    axes.set(xlabel="one-third-octave band centre / Hz", ylabel="L_v / dB re 5e-8 m/s")
    axes.legend(loc="upper left", fontsize="small")
    axes.grid(alpha=0.3, which="both")


def plot(
    result: dict,
    path: Path,
    *,
    natural_frequency: float,
    damping_ratio: float,
    title: str,
    railvib_building: str = "",
):
    """Ground and floor velocity over time, and the transmissibility; PNG written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f, ratio = transmissibility(result)
    figure, (ground, floor, bottom, spectra) = plt.subplots(
        4, 1, figsize=(10, 12), constrained_layout=True, height_ratios=(1, 1, 1.3, 1.3)
    )
    ground.plot(result["time"], 1e3 * result["v_ground"], lw=0.5, color="C0")
    ground.set(ylabel="ground v_ground / (mm/s)", title=title)
    floor.plot(result["time"], 1e3 * result["v_floor"], lw=0.6, color="C1")
    floor.set(xlabel="time / s", ylabel="floor v_floor / (mm/s)")
    for axes in (ground, floor):
        axes.grid(alpha=0.3)
        axes.set_xlim(result["time"][0], result["time"][-1])
    live = (f >= 1.0) & (f <= 100.0)
    bottom.loglog(f[live], ratio[live], label="from the co-simulation, |S_gf / S_gg|")
    bottom.loglog(
        f[live],
        exact_transmissibility(f[live], natural_frequency, damping_ratio),
        "--",
        label="damped oscillator, exact",
    )
    bottom.axvline(natural_frequency, color="k", lw=0.8, label=f"f_n = {natural_frequency:g} Hz")
    bottom.set(xlabel="frequency / Hz", ylabel="floor / ground velocity")
    bottom.legend(loc="lower left")
    bottom.grid(alpha=0.3, which="both")
    _plot_bands(spectra, band_spectra(result), railvib_building)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".png", dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as stream:
            figure.savefig(stream, format="png", dpi=110)
        umask = os.umask(0)  # mkstemp makes the file private: give it the usual mode
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    finally:
        plt.close(figure)
    return path


def summary(result: dict, *, natural_frequency: float, passage_start: float) -> dict:
    """Peak values, the transmissibility peak and what the ground did before the passage."""
    from railvib.analyses.assess import floor_ground_kb

    f, ratio = transmissibility(result)
    live = (f >= 1.0) & (f <= 100.0)
    peak = float(f[live][np.argmax(ratio[live])])
    before = result["time"] < passage_start
    rate = 1.0 / float(np.median(np.diff(result["time"])))
    kb = floor_ground_kb(result["v_base"], result["v_floor"], rate)  # DIN 4150-2 KB_Fmax
    return {
        "KB_Fmax_ground": float(kb["KB_Fmax_ground"]),
        "KB_Fmax_floor": float(kb["KB_Fmax_floor"]),
        "samples": int(result["time"].size),
        "stop_time": float(result["time"][-1]),
        "v_ground_peak": float(np.abs(result["v_ground"]).max()),
        "v_floor_peak": float(np.abs(result["v_floor"]).max()),
        "v_ground_max_before_passage": float(np.abs(result["v_ground"][before]).max(initial=0.0)),
        "transmissibility_peak_frequency": peak,
        "transmissibility_peak": float(ratio[live].max()),
        "natural_frequency": natural_frequency,
        "resolution": float(f[1] - f[0]),
        "KB_Fmax_floor_railvib": float(result["railvib_KB_Fmax_floor"][0]),
        "bands": {name: values.tolist() for name, values in band_spectra(result).items()},
    }


def main(argv: list[str] | None = None) -> int:
    from railvib.shells.arguments import Parser  # exit 2; an option given twice is refused

    parser = Parser(description=__doc__.splitlines()[0])
    parser.add_argument("--railvib", type=Path, default=DIST / "RailVib.fmu")
    parser.add_argument("--building", type=Path, default=DIST / "Building.fmu")
    parser.add_argument("--rebuild", action="store_true", help="build both FMUs first")
    parser.add_argument("--scenario", default="standard")
    parser.add_argument("--speed-kmh", type=float, default=160.0, help="train speed, km/h")
    parser.add_argument("--distance", type=float, default=10.0, help="building from track, m")
    parser.add_argument("--seed", type=int, default=1, help="support and phase realisation")
    parser.add_argument("--passage-start", type=float, default=0.5, help="s")
    parser.add_argument(
        "--railvib-building",
        default="house_masonry_2storey",
        help='RailVib.fmu\'s own building (its `building` parameter; "" for none), shown beside '
        "the oscillator",
    )
    parser.add_argument("--storey", type=int, default=1, help="its storey (RailVib's `storey`)")
    parser.add_argument("--natural-frequency", type=float, default=10.0, help="Hz")
    parser.add_argument("--damping-ratio", type=float, default=0.05, help="1")
    parser.add_argument("--stop-time", type=float, default=12.0, help="s")
    parser.add_argument("--step", type=float, default=1e-3, help="communication step, s")
    parser.add_argument("--out", type=Path, default=HERE / "coupled_simulation.png")
    parser.add_argument("--json", type=Path, default=None, help="write the summary here")
    arguments = parser.parse_args(argv)
    name = Path(__file__).name
    problem = missing_packages()
    if problem is not None:
        print(f"{name}: error: {problem}", file=sys.stderr)
        return 2
    try:
        railvib_values, building_values = checked_values(arguments)
    except ValueError as error:
        print(f"{name}: error: {error}", file=sys.stderr)
        return 2

    build_missing(arguments.railvib, arguments.building, rebuild=arguments.rebuild)
    try:
        result = simulate(
            arguments.railvib,
            arguments.building,
            stop_time=arguments.stop_time,
            step=arguments.step,
            railvib_values=railvib_values,
            building_values=building_values,
        )
    except SimulationError as error:
        print(f"{name}: error: {error}", file=sys.stderr)
        return 1
    title = (
        f"{arguments.scenario}: train at {arguments.speed_kmh:g} km/h, building at "
        f"{arguments.distance:g} m (f_n = {arguments.natural_frequency:g} Hz, "
        f"zeta = {arguments.damping_ratio:g}); libcosim, step {arguments.step * 1e3:g} ms"
    )
    path = plot(
        result,
        arguments.out,
        natural_frequency=arguments.natural_frequency,
        damping_ratio=arguments.damping_ratio,
        title=title,
        railvib_building=arguments.railvib_building,
    )
    report = summary(
        result,
        natural_frequency=arguments.natural_frequency,
        passage_start=arguments.passage_start,
    )
    report["png"] = str(path)
    print(
        f"wrote {path}: peak ground velocity {report['v_ground_peak'] * 1e3:.3g} mm/s, "
        f"peak floor velocity {report['v_floor_peak'] * 1e3:.3g} mm/s; floor/ground "
        f"transmissibility peaks at {report['transmissibility_peak_frequency']:.3g} Hz "
        f"({report['transmissibility_peak']:.3g}), f_n = {arguments.natural_frequency:g} Hz; "
        f"KB_Fmax {report['KB_Fmax_floor']:.3g} on the floor against "
        f"{report['KB_Fmax_ground']:.3g} on the ground (DIN 4150-2)"
    )
    if arguments.railvib_building:
        print(
            f"RailVib.fmu's own building {arguments.railvib_building}, storey "
            f"{arguments.storey}: KB_Fmax {report['KB_Fmax_floor_railvib']:.3g} on its floor"
        )
    if arguments.json is not None:
        arguments.json.write_text(json.dumps(report, indent=2))
    return 0 if math.isfinite(report["v_floor_peak"]) else 1


if __name__ == "__main__":
    sys.exit(main())
