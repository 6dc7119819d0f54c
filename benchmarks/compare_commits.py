"""Compare the results of two commits: a set of predictions and passage signals, run on both.

    python benchmarks/compare_commits.py                 # HEAD's work tree against d380f9e
    python benchmarks/compare_commits.py --base REV      # against another commit
    python benchmarks/compare_commits.py --quick         # fewer cases
    python benchmarks/compare_commits.py --timing 3      # also time both, interleaved, 3 rounds

A refactoring must not change any result. This script exports the base commit's source tree
(``git archive``) into a temporary folder, runs the same cases through the public API of both
trees, each in a fresh process (cold caches), and prints the largest relative difference per
case and over all. Band spectra are compared element by element (|a − b| / |b|, zero where both
are zero); signals, which pass through zero, relative to their largest magnitude
(max |a − b| / max |b|). It exits with 1 if the overall difference exceeds ``--tolerance``
(1e-12). Nothing here is a test: the numbers are the code's own, compared with themselves.

``--timing N`` times a few calls on both trees in N interleaved rounds of fresh processes (base,
new, base, new, ...), so that the load of a shared machine falls on both alike, and prints the
medians: a cold site-W prediction, the same prediction warm (soil and track tables cached, the
whole result not) and a cold passage signal.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_BASE = "d380f9e"

#: Predictions: (label, keyword arguments of railvib.predict besides grid and support objects).
PREDICTIONS = (
    ("std-expect-track", dict(scenario="standard", speed=160 / 3.6, distance=[3.0, 10.0, 30.0])),
    ("std-expect-paper", dict(scenario="standard", speed=30.0, distance=8.0, pulse_filter="paper")),
    (
        "std-winkler-q0",
        dict(
            scenario="standard", speed=25.0, stiffness_scatter=0.0, distance=5.0, support="winkler"
        ),
    ),
    (
        "std-mc-seed3",
        dict(
            scenario="standard",
            speed=40.0,
            distance=[5.0, 20.0],
            method="monte-carlo",
            realisations=30,
            seed=3,
        ),
    ),
    (
        "std-mc-paper-seed9",
        dict(
            scenario="standard",
            speed=35.0,
            distance=12.0,
            method="monte-carlo",
            realisations=7,
            seed=9,
            pulse_filter="paper",
            stiffness_scatter=0.3,
        ),
    ),
    (
        "std-overrides",
        dict(
            scenario="standard",
            speed=44.0,
            distance=10.0,
            wheelset_mass=1500.0,
            axle_load=180e3,
            reference_time=1.5,
        ),
    ),
    ("site_w-expect", dict(scenario="site_w", speed=160 / 3.6, distance=[3.0, 10.0, 30.0])),
    (
        "site_w-winkler-mc",
        dict(
            scenario="site_w",
            speed=100 / 3.6,
            distance=[5.0, 20.0],
            support="winkler",
            method="monte-carlo",
            realisations=12,
            seed=5,
        ),
    ),
    (
        "site_w-explicit-support",
        dict(scenario="site_w", speed=80 / 3.6, distance=10.0, support="explicit"),
    ),
    ("site_w-grid16", dict(scenario="site_w", speed=125 / 3.6, distance=20.0, points_per_band=16)),
)

#: Passage signals: (label, keyword arguments of railvib.passage_signal).
SIGNALS = (
    ("sig-std", dict(scenario="standard", speed=160 / 3.6, distance=10.0, seed=1)),
    (
        "sig-std-paper-seed4",
        dict(
            scenario="standard",
            speed=30.0,
            distance=20.0,
            seed=4,
            pulse_filter="paper",
            stiffness_scatter=0.2,
            sampling_rate=2048.0,
        ),
    ),
    (
        "sig-site_w-winkler",
        dict(
            scenario="site_w",
            speed=100 / 3.6,
            distance=5.0,
            seed=7,
            support="winkler",
            duration=20.0,
        ),
    ),
    (
        "sig-std-q0-overrides",
        dict(
            scenario="standard",
            speed=38.0,
            distance=8.0,
            seed=2,
            stiffness_scatter=0.0,
            wheelset_mass=1200.0,
            axle_load=160e3,
        ),
    ),
)

#: Predictions with another excitation input (issue 15), on trees whose predict takes it.
EXCITATIONS = (
    ("std-iso3095", dict(scenario="standard", speed=40.0, distance=10.0, unevenness="iso3095")),
    (
        "std-axle-box",
        dict(scenario="standard", speed=40.0, distance=[5.0, 10.0], axle_box_acceleration=0.5),
    ),
)

QUICK = {"std-expect-track", "std-mc-seed3", "site_w-expect", "sig-std", "sig-site_w-winkler"}

PREDICTION_FIELDS = ("total", "static", "dynamic", "quasi_static", "scattered", "dynamic_load")
SIGNAL_FIELDS = ("time", "velocity", "acceleration", "static", "dynamic")


def _dump(tree: Path, output: Path, quick: bool) -> None:
    """Run every case with the railvib of ``tree`` and save the arrays to ``output``."""
    import inspect

    sys.path.insert(0, str(tree))
    import railvib

    assert Path(railvib.__file__).resolve().is_relative_to(tree.resolve()), railvib.__file__
    arrays = {}
    for label, arguments in PREDICTIONS:
        if quick and label not in QUICK:
            continue
        arguments = dict(arguments)
        points = arguments.pop("points_per_band", 4)
        if arguments.get("support") == "explicit":
            arguments["support"] = railvib.WinklerSupport(stiffness=80e6, damping=1e5)
        prediction = railvib.predict(grid=railvib.BandGrid(points_per_band=points), **arguments)
        for name in PREDICTION_FIELDS:
            arrays[f"{label}/{name}"] = np.asarray(getattr(prediction, name))
        for name, value in prediction.dynamic_load_components.items():
            arrays[f"{label}/load:{name}"] = np.asarray(value)
    if "unevenness" in inspect.signature(railvib.predict).parameters:
        for label, arguments in EXCITATIONS:
            arguments = dict(arguments)
            if "axle_box_acceleration" in arguments:
                n_bands = railvib.BandGrid().centres.size
                arguments["axle_box_acceleration"] = np.full(n_bands, 0.5)
            prediction = railvib.predict(grid=railvib.BandGrid(points_per_band=4), **arguments)
            for name in PREDICTION_FIELDS:
                arrays[f"{label}/{name}"] = np.asarray(getattr(prediction, name))
    for label, arguments in SIGNALS:
        if quick and label not in QUICK:
            continue
        signal = railvib.passage_signal(grid=railvib.BandGrid(points_per_band=4), **arguments)
        for name in SIGNAL_FIELDS:
            arrays[f"{label}/{name}"] = np.asarray(getattr(signal, name))
        arrays[f"{label}/gains"] = np.asarray(signal.settings["dynamic_band_gains"])
        arrays[f"{label}/window"] = np.array([signal.start, signal.end, signal.last_axle])
    np.savez(output, **arrays)


def _time_calls(tree: Path) -> None:
    """Print the wall times (s) of the timed calls with the railvib of ``tree``, as JSON."""
    import json
    import time

    sys.path.insert(0, str(tree))
    import railvib
    import railvib.base.memo as memo

    forget = getattr(memo, "forget_results", lambda: None)  # the base has no result cache
    scenario = railvib.load_scenario("site_w")
    arguments = dict(scenario=scenario, speed=160 / 3.6, distance=list(scenario.distances))
    times = {}
    started = time.perf_counter()
    railvib.predict(**arguments)
    times["predict site W cold"] = time.perf_counter() - started
    warm = []
    for _ in range(5):
        forget()
        started = time.perf_counter()
        railvib.predict(**arguments)
        warm.append(time.perf_counter() - started)
    times["predict site W warm"] = sorted(warm)[2]
    started = time.perf_counter()
    railvib.passage_signal(scenario=railvib.load_scenario("standard"), speed=40.0, distance=10.0)
    times["passage_signal standard cold"] = time.perf_counter() - started
    print(json.dumps(times))


def _timing(base: Path, new: Path, rounds: int) -> None:
    import json
    import statistics

    results: dict[str, dict[str, list[float]]] = {"base": {}, "new": {}}
    for _ in range(rounds):
        for side, tree in (("base", base), ("new", new)):
            command = [sys.executable, str(Path(__file__).resolve()), "--time", "--tree", str(tree)]
            output = subprocess.run(command, check=True, cwd=tree, capture_output=True, text=True)
            for name, value in json.loads(output.stdout.splitlines()[-1]).items():
                results[side].setdefault(name, []).append(value)
    for name in results["base"]:
        old = statistics.median(results["base"][name])
        now = statistics.median(results["new"][name])
        print(f"{name:<30} median base {old:8.3f} s, new {now:8.3f} s ({now / old - 1:+.0%})")


def export_tree(revision: str, target: Path) -> Path:
    """The source tree of ``revision`` (``git archive``) unpacked into the new folder ``target``."""
    target.mkdir()
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", revision], check=True, capture_output=True
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(target)], input=archive, check=True)
    return target


def relative_difference(label: str, new: np.ndarray, old: np.ndarray) -> float:
    if new.shape != old.shape:
        return float("inf")
    if label.split("/")[0].startswith("sig") and not label.endswith(("gains", "window")):
        scale = np.max(np.abs(old))
        return float(np.max(np.abs(new - old)) / scale) if scale > 0 else float(np.any(new != 0))
    scale = np.abs(old)
    diff = np.abs(new - old)
    relative = np.where(scale > 0, diff / np.where(scale > 0, scale, 1.0), np.where(diff, 1.0, 0.0))
    return float(np.max(relative))


def _run(tree: Path, output: Path, quick: bool) -> None:
    command = [sys.executable, str(Path(__file__).resolve()), "--dump", str(output)]
    command += ["--tree", str(tree)] + (["--quick"] if quick else [])
    subprocess.run(command, check=True, cwd=tree)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default=DEFAULT_BASE, help="commit to compare with")
    parser.add_argument("--tree", type=Path, default=ROOT, help="source tree of the new side")
    parser.add_argument("--tolerance", type=float, default=1e-12)
    parser.add_argument("--quick", action="store_true", help="a few cases only")
    parser.add_argument("--timing", type=int, default=0, help="interleaved timing rounds")
    parser.add_argument("--dump", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--time", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.dump is not None:
        _dump(args.tree, args.dump, args.quick)
        return 0
    if args.time:
        _time_calls(args.tree)
        return 0
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        base = export_tree(args.base, folder / "base")
        _run(base, folder / "base.npz", args.quick)
        _run(args.tree, folder / "new.npz", args.quick)
        if args.timing > 0:
            _timing(base, args.tree, args.timing)
        with np.load(folder / "base.npz") as old, np.load(folder / "new.npz") as new:
            if set(old.files) - set(new.files):
                print(f"outputs missing on the new side: {sorted(set(old.files) - set(new.files))}")
                return 1
            extra = sorted({name.split("/")[0] for name in set(new.files) - set(old.files)})
            if extra:
                print(f"cases the base cannot run (not compared): {', '.join(extra)}")
            worst: dict[str, float] = {}
            for name in old.files:
                case = name.split("/")[0]
                difference = relative_difference(name, new[name], old[name])
                worst[case] = max(worst.get(case, 0.0), difference)
    for case, value in worst.items():
        print(f"{case:<28} max relative difference {value:.3e}")
    overall = max(worst.values())
    verdict = "within" if overall <= args.tolerance else "OUTSIDE"
    print(f"{'all cases':<28} max relative difference {overall:.3e} ({verdict} {args.tolerance:g})")
    return 0 if overall <= args.tolerance else 1


if __name__ == "__main__":
    sys.exit(main())
