"""Benchmark of ``railvib uncertainty`` on the uncertain site W (examples/uncertainty_site_w.toml).

    python benchmarks/bench_uncertainty.py [--samples 64] [--compare 16] [--plot fan.png]

Prints, wall-clock on this machine (no assertion):

- the cost of one sample in this process: a cold prediction on a new layered soil at the
  spec's distances, and the passages (one per distance) that follow it;
- the site-W run on a local cluster of 2 workers (``--samples``, seed 1): P50 and P95 of
  KB_Fmax at 10 and 30 m, the exceedance of the night limits with their bootstrap 90 %
  intervals, the inputs by their RBD-FAST S1, and the run's time;
- the whole command line (``railvib uncertainty``, a fresh process) for ``--compare`` samples on
  1 and on 2 workers, and the speed-up;
- with ``--low-speed`` (``--only-low-speed``: nothing else): one cold passage (site W, 30 m)
  in a fresh process with ``RAILVIB_MODELS`` set to a copy of ``models/`` without
  ``tables/``, at 160 km/h and at 1 m/s, three interleaved rounds: time and peak memory
  (ru_maxrss), their medians and the 1 m/s run against the 160 km/h run; both warm in this
  process (the soil's and the track's tables cached: the passage's own cost); at 1 m/s (seeds 1
  and 2) the signal and its dynamic part against the direct route of a fast train (the
  source lines in one block, the filter on every line, the match 8 times padded, the axle
  sequence line by line); and at 10 m/s the signal with the soil table interpolated from the
  soil's step against the direct table (rms difference, largest band level difference).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import railvib
from railvib.analyses.uncertainty import uncertainty
from railvib.analyses.uncertainty._summary import ranking

SPEC = Path(__file__).resolve().parent.parent / "examples" / "uncertainty_site_w.toml"


def one_sample() -> None:
    scenario = railvib.load_scenario("site_w")
    layer = dataclasses.replace(scenario.soil.layers[0], thickness=10.37, shear_wave_velocity=263.0)
    soil = dataclasses.replace(scenario.soil, layers=(layer,))
    started = time.perf_counter()
    railvib.predict(scenario=scenario, soil=soil, speed=160 / 3.6, distance=[10.0, 30.0])
    predicted = time.perf_counter()
    for x in (10.0, 30.0):
        railvib.passage_signal(scenario=scenario, soil=soil, speed=160 / 3.6, distance=x, seed=3)
    passages = time.perf_counter()
    print(
        f"one sample in this process (new soil): predict at 10 and 30 m "
        f"{predicted - started:.2f} s, 2 passages {passages - predicted:.2f} s, "
        f"sample {passages - started:.2f} s"
    )


def site_w(samples: int, plot: Path | None) -> None:
    result = uncertainty(SPEC, samples=samples, seed=1, workers=2)
    s = result.summary
    print(
        f"\nsite W, {samples} samples on {result.workers} local workers: {result.seconds:.1f} s "
        f"({result.seconds / samples:.2f} s per sample), {len(result.failures)} failed"
    )
    for message in list(result.failures.values())[:3]:
        print(f"  {message}")
    if len(result.failures) == samples:
        return
    for j, x in enumerate(s["distance_m"]):
        print(
            f"  {x:g} m: KB_Fmax P50 {s['kb_fmax']['p50'][j]:.3f}, "
            f"P95 {s['kb_fmax']['p95'][j]:.3f};"
            f" v_rms P50 {s['v_rms_m_per_s']['p50'][j] * 1e3:.3f} mm/s"
        )
        for key, fractions in s["exceedance"].items():
            if "(night)" in key and "KB_FTr" not in key:
                low, high = s["exceedance_interval"][key][j]
                print(f"    {key:<34} {fractions[j]:.3f} [{low:.3f}, {high:.3f}]")
        for output in ("kb_fmax", "v_rms_m_per_s"):
            order = ranking(s["sensitivity"], output, j)
            parts = ", ".join(f"{n} {s['sensitivity'][n][output]['S1'][j]:.2f}" for n in order)
            print(f"    RBD-FAST S1 of {output}: {parts}")
    if plot is not None:
        from railvib.shells.uncertainty_cli import plot as draw

        draw(result, plot)
        print(f"  fan chart: {plot}")


def command_line(samples: int) -> None:
    seconds = {}
    with tempfile.TemporaryDirectory() as folder:
        for workers in (1, 2):
            started = time.perf_counter()
            command = [sys.executable, "-m", "railvib.shells.cli", "uncertainty", str(SPEC),
                       "--samples", str(samples), "--workers", str(workers), "--no-progress",
                       "--format", "json"]  # fmt: skip
            subprocess.run(command, check=True, cwd=folder, stdout=subprocess.DEVNULL)
            seconds[workers] = time.perf_counter() - started
    print(
        f"\ncommand line, {samples} samples: 1 worker {seconds[1]:.1f} s, 2 workers "
        f"{seconds[2]:.1f} s, speed-up {seconds[1] / seconds[2]:.2f}x"
    )


_PASSAGE = """
import json, resource, sys, time
import railvib
started = time.perf_counter()
railvib.passage_signal(scenario="site_w", speed=float(sys.argv[1]), distance=30.0, seed=1)
seconds = time.perf_counter() - started
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"seconds": seconds, "peak_MB": peak}))
"""

#: Fresh processes per speed of the low-speed figures (interleaved; the medians are printed).
LOW_SPEED_ROUNDS = 3


def low_speed() -> None:
    models = Path(__file__).resolve().parent.parent / "models"
    figures: dict[float, list[dict]] = {160 / 3.6: [], 1.0: []}
    with tempfile.TemporaryDirectory() as folder:
        copy = Path(folder) / "models"
        shutil.copytree(models, copy, ignore=shutil.ignore_patterns("tables"))
        environment = {**os.environ, "RAILVIB_MODELS": str(copy)}
        for _ in range(LOW_SPEED_ROUNDS):
            for speed, runs in figures.items():
                completed = subprocess.run(
                    [sys.executable, "-c", _PASSAGE, repr(speed)],
                    check=True, capture_output=True, text=True, env=environment,
                )  # fmt: skip
                runs.append(json.loads(completed.stdout))
    print(
        f"\none cold passage, site W, 30 m, fresh process, models without tables "
        f"(median of {LOW_SPEED_ROUNDS}, each run in brackets):"
    )
    medians = {}
    for speed, runs in figures.items():
        seconds = sorted(run["seconds"] for run in runs)
        peaks = sorted(run["peak_MB"] for run in runs)
        medians[speed] = seconds[len(runs) // 2], peaks[len(runs) // 2]
        each = ", ".join(f"{run['seconds']:.1f} s {run['peak_MB']:.0f} MB" for run in runs)
        print(
            f"  {speed:7.3f} m/s: {medians[speed][0]:.1f} s, peak {medians[speed][1]:.0f} MB "
            f"[{each}]"
        )
    (fast_s, fast_mb), (slow_s, slow_mb) = medians[160 / 3.6], medians[1.0]
    print(
        f"  1 m/s against 160 km/h: {slow_s / fast_s:.2f} times the time, "
        f"{slow_mb - fast_mb:+.0f} MB peak"
    )
    _warm()
    _direct_route(1.0)
    _direct_soil_table(10.0)


def _warm() -> None:
    """The passage's own cost: the soil's and the track's tables cached, the signal not."""
    from railvib.base.memo import forget_results

    times = {}
    for speed in (160 / 3.6, 1.0):
        railvib.clear_caches()
        railvib.passage_signal(scenario="site_w", speed=speed, distance=30.0, seed=1)
        runs = []
        for seed in (2, 3, 4):
            forget_results()
            started = time.perf_counter()
            railvib.passage_signal(scenario="site_w", speed=speed, distance=30.0, seed=seed)
            runs.append(time.perf_counter() - started)
        times[speed] = sorted(runs)[1]
    print(
        "  warm (soil and track tables cached, median of 3 seeds): "
        f"160 km/h {times[160 / 3.6]:.2f} s, 1 m/s {times[1.0]:.2f} s"
    )


def _differences(new, old, fs: float) -> str:
    from railvib.physics.bands import band_values_from_signal

    new, old = np.asarray(new), np.asarray(old)
    rms = np.sqrt(np.mean((new - old) ** 2) / np.mean(old**2))
    bands_new = np.asarray(band_values_from_signal(new, fs))
    bands_old = np.asarray(band_values_from_signal(old, fs))
    live = bands_old > 0
    decibels = np.max(np.abs(20 * np.log10(bands_new[live] / bands_old[live])))
    return f"rms difference {rms:.1e}, largest band level difference {decibels:.4f} dB"


def _direct_route(speed: float) -> None:
    """A slow passage against the direct route of a fast train: the source lines in one block,
    the filter on every line, the match on an 8 times padded analysis, the axle sequence one
    exponential per line and axle."""
    from railvib.base.memo import forget_results
    from railvib.engine import matching, signal, source_lines

    arguments = {"scenario": "site_w", "speed": speed, "distance": 30.0}
    for seed in (1, 2):
        railvib.clear_caches()
        new = railvib.passage_signal(**arguments, seed=seed)
        forget_results()
        saved = source_lines.SOURCE_BLOCK, source_lines.FILTER_LINES_PER_NODE
        padding, sequence = matching.ANALYSIS_LINES_PER_BAND, signal.SEQUENCE_BLOCKED_LINES
        source_lines.SOURCE_BLOCK, source_lines.FILTER_LINES_PER_NODE = 10**9, np.inf
        matching.ANALYSIS_LINES_PER_BAND = signal.SEQUENCE_BLOCKED_LINES = 10**9
        try:
            old = railvib.passage_signal(**arguments, seed=seed)
        finally:
            source_lines.SOURCE_BLOCK, source_lines.FILTER_LINES_PER_NODE = saved
            matching.ANALYSIS_LINES_PER_BAND = padding
            signal.SEQUENCE_BLOCKED_LINES = sequence
            forget_results()
        for part in ("velocity", "dynamic"):
            print(
                f"  {speed:g} m/s, seed {seed}, {part}, blocks against the direct route: "
                + _differences(getattr(new, part), getattr(old, part), new.sampling_rate)
            )


def _direct_soil_table(speed: float) -> None:
    from railvib.engine import source_lines

    arguments = {"scenario": "site_w", "speed": speed, "distance": 30.0, "seed": 1}
    railvib.clear_caches()
    interpolated = np.asarray(railvib.passage_signal(**arguments).velocity)
    railvib.clear_caches()
    step, source_lines.soil_line_step = source_lines.soil_line_step, lambda *args: 0.0
    try:
        direct = np.asarray(railvib.passage_signal(**arguments).velocity)
    finally:
        source_lines.soil_line_step = step
    print(
        f"  {speed:g} m/s, interpolated against direct soil table: "
        + _differences(interpolated, direct, 1024.0)
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=64)
    parser.add_argument("--compare", type=int, default=16)
    parser.add_argument("--plot", type=Path)
    parser.add_argument("--low-speed", action="store_true")
    parser.add_argument("--only-low-speed", action="store_true")
    args = parser.parse_args()
    if args.only_low_speed:
        low_speed()
        return
    np.set_printoptions(precision=4)
    one_sample()
    site_w(args.samples, args.plot)
    if args.compare:
        command_line(args.compare)
    if args.low_speed:
        low_speed()


if __name__ == "__main__":
    main()
