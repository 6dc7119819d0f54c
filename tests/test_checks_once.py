"""Arguments are checked once, at the public boundary; the engine's inner kernels do not re-check.

The count of argument checks (calls of the functions of ``railvib.base.validate`` from outside it)
in one cold prediction is the case boundary's (speed, subsonic limit, scatter, distances,
method, support, pulse filter, realisations, reference time, the excitation input: about ten)
plus the parameter objects built on the way, each validating once at construction (a
``BandGrid`` per frequency grid, the fitted ``WinklerSupport``), plus a few memoized tables
checked the first time: 21 today. A kernel that re-checks its arguments is called once per
soil table, fixed-point step, filter node or matching iteration, and multiplies that: before
the kernels were split off the count was 279 (the Winkler fit's strip stiffnesses alone 180).
The bound below (40) leaves room for a new argument or parameter object, and none for a
re-checking kernel; the count also must not grow with the number of distances or frequencies.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

import railvib
from railvib.base import validate as _validate
from railvib.physics.bands import BandGrid

#: Most argument checks one cold prediction (or passage signal) may make (see the docstring).
CHECK_BOUND = 40


@pytest.fixture
def count_checks(monkeypatch):
    """A function ``count(call)``: how many argument checks ``call()`` makes, caches cleared."""
    originals = {
        name: getattr(_validate, name)
        for name in dir(_validate)
        if name.startswith(("check_", "as_")) and callable(getattr(_validate, name))
    }
    calls = []

    def counted(function):
        def check(*args, **kwargs):
            caller = sys._getframe(1).f_code
            if not caller.co_filename.endswith("validate.py"):
                calls.append(f"{function.__name__} from {caller.co_name}")
            return function(*args, **kwargs)

        return check

    wrapped = {name: counted(function) for name, function in originals.items()}
    for module_name, module in list(sys.modules.items()):
        if module_name.partition(".")[0] != "railvib" or module is None:
            continue
        for name, function in originals.items():
            if getattr(module, name, None) is function:
                monkeypatch.setattr(module, name, wrapped[name])

    def count(call, *, cold: bool = True) -> int:
        if cold:
            railvib.clear_caches()
        calls.clear()
        call()
        return len(calls)

    count.calls = calls  # the last count's checks, "<check> from <caller>"
    return count


@pytest.fixture(scope="module")
def standard():
    return railvib.load_scenario("standard")


def test_one_prediction_checks_its_arguments_once(count_checks, standard):
    def predict(distance, points_per_band=16):
        grid = BandGrid(points_per_band=points_per_band)
        return lambda: railvib.predict(scenario=standard, speed=44.4, distance=distance, grid=grid)

    one = count_checks(predict(10.0))
    assert one <= CHECK_BOUND, "; ".join(count_checks.calls)
    warm = count_checks(predict(10.0), cold=False)  # the whole result from the cache
    assert warm <= 12, "; ".join(count_checks.calls)  # the case boundary only
    assert count_checks(predict([3.0, 5.0, 10.0, 20.0, 30.0])) == one  # not per distance
    assert count_checks(predict(10.0, points_per_band=4)) <= one  # not per frequency


def test_one_passage_signal_checks_its_arguments_once(count_checks, standard):
    def signal(sampling_rate):
        return lambda: railvib.passage_signal(
            scenario=standard, speed=44.4, distance=10.0, sampling_rate=sampling_rate
        )

    one = count_checks(signal(1024.0))
    assert one <= CHECK_BOUND, "; ".join(count_checks.calls)
    assert count_checks(signal(2048.0)) == one  # not per sample or line


def test_a_public_function_still_checks_at_its_boundary(standard):
    """The functions the engine reaches through kernels refuse bad input with the messages
    they always gave (argument, value, range)."""
    from railvib.physics.irregularity import IrregularitySpectra
    from railvib.physics.pulses import filter_statistics, moving_load_transfer

    track, soil, vehicle = standard.track, standard.soil, standard.vehicle
    f = np.array([4.0, 16.0])
    refusals = [
        (
            lambda: railvib.track_compliance(track, soil, [-1.0]),
            "f must lie in [0, inf) Hz, got -1.0",
        ),
        (
            lambda: railvib.support_filter(track, soil, f, 0.0),
            "speed must lie in (0, inf) m/s, got 0.0",
        ),
        (
            lambda: railvib.track_force_transfer(track, soil, np.nan),
            "f must be finite Hz, got non-finite values",
        ),
        (
            lambda: railvib.stiffness_variation_filter(track, soil, f, -3.0),
            "speed must lie in (0, inf) m/s, got -3.0",
        ),
        (
            lambda: railvib.stiffness_transfer(vehicle, track, soil, f, 0.0),
            "speed must lie in (0, inf) m/s, got 0.0",
        ),
        (lambda: soil.strip_compliance(-1.0, 5.0, 3.0), "xi must lie in [0, inf) rad/m, got -1.0"),
        (lambda: soil.strip_stiffness(1.0, 5.0, 0.0), "width must lie in (0, inf) m, got 0.0"),
        (lambda: soil.winkler_fit(3.0, -1.0), "wavenumber must lie in (0, inf) rad/m, got -1.0"),
        (lambda: soil.surface_compliance(1.0, -2.0), "f must lie in [0, inf) Hz, got -2.0"),
        (lambda: soil.point_load_transfer(0.0, 5.0), "r must lie in (0, inf) m, got 0.0"),
        (lambda: moving_load_transfer(soil, [0.0], f, 40.0), "x must lie in (0, inf) m, got 0.0"),
        (
            lambda: filter_statistics(lambda f, s: f + 0j, f, 1.0),
            "stiffness_scatter must lie in [0, 1), got 1.0",
        ),
        (lambda: IrregularitySpectra().bands(f, 0.0), "speed must lie in (0, inf) m/s, got 0.0"),
        (
            lambda: railvib.physics.bands.band_energies(f, [1.0, -1.0]),
            "spectrum_squared must lie in [0, inf), got -1.0",
        ),
        (
            lambda: BandGrid(f_max=2e9).centres,
            "f_max must lie in [1e-06, 1e+09] Hz, got 2000000000.0",
        ),
    ]
    for call, message in refusals:
        with pytest.raises(ValueError) as caught:
            call()
        assert str(caught.value) == message
