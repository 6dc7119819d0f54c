"""Repeated-seed check of the passage's dynamic part against predict's bands (no timing).

    python benchmarks/check_signal_seeds.py [--seeds 16] [--factors 1.0 1.1 1.25 1.35]

tests/test_signal.py::test_dynamic_part_has_predicts_bands checks 16 seeds at the model's own
source window (the standard scenario at 10 m, 160 km/h): the dynamic part's band values within
1 % of predict's from 1.6 Hz on and 30 % in the 1 and 1.25 Hz bands, each only one or two
source lines wide. That depends on where those few lines fall, i.e. on the source window's
length. This script repeats the check over ``--seeds`` seeds with the window's travel radius
set to r_max times each factor (instead of r_max snapped up to 2^(k/2) m; 0 = the model's own
window) and prints the worst relative deviation of each band group and its seed. It asserts
nothing; the bounds are the test's.
"""

from __future__ import annotations

import argparse

import numpy as np

import railvib
import railvib.engine.signal as signal
from railvib.base.memo import forget_results
from railvib.physics.bands import band_values_from_signal

SPEED = 160 / 3.6
DISTANCE = 10.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=16)
    parser.add_argument("--factors", type=float, nargs="+", default=[0.0, 1.0, 1.1, 1.2, 1.35])
    args = parser.parse_args()
    scenario = railvib.load_scenario("standard")
    expected = railvib.predict(scenario=scenario, speed=SPEED, distance=DISTANCE)
    low = expected.nominal_centres < 1.6
    own = signal.snapped_radius
    print(f"standard, {DISTANCE:g} m, {SPEED * 3.6:g} km/h, seeds 0-{args.seeds - 1}")
    print("window radius       source window  worst 1-1.25 Hz (seed)  worst >= 1.6 Hz (seed)")
    for factor in args.factors:
        signal.snapped_radius = own if factor == 0 else (lambda r, k=factor: k * r)
        forget_results()  # the passages are memoised by case, not by window
        worst_low, worst_high, window = [], [], 0.0
        for seed in range(args.seeds):
            passage = signal.passage_signal(
                scenario=scenario, speed=SPEED, distance=DISTANCE, seed=seed
            )
            window = passage.settings["source_window"]
            values = band_values_from_signal(
                passage.dynamic, passage.sampling_rate, n_fft=8 * passage.dynamic.size
            )
            deviation = np.abs(values / expected.dynamic - 1.0)
            worst_low.append(deviation[low].max())
            worst_high.append(deviation[~low].max())
        name = "snapped (own)" if factor == 0 else f"r_max x {factor:g}"
        a, b = int(np.argmax(worst_low)), int(np.argmax(worst_high))
        print(
            f"{name:18s}  {window:8.3f} s     {max(worst_low):8.4f} ({a:2d})"
            f"          {max(worst_high):8.5f} ({b:2d})"
        )
    signal.snapped_radius = own


if __name__ == "__main__":
    main()
