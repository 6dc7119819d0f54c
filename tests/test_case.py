"""The case layer and the one cache: checks once at the boundary, structured errors, clearing."""

from __future__ import annotations

import numpy as np
import pytest

import railvib
from railvib.physics.passage import BandGrid
from railvib.physics.soil import transfer_cache

FAST = dict(grid=BandGrid(points_per_band=2), support="winkler")


@pytest.fixture(scope="module")
def standard():
    return railvib.load_scenario("standard")


def test_a_refused_argument_carries_its_name_value_and_range(standard):
    with pytest.raises(railvib.ArgumentError) as caught:
        railvib.predict(scenario=standard, speed=30.0, stiffness_scatter=1.2)
    error = caught.value
    assert isinstance(error, ValueError)
    assert (error.argument, error.value, error.allowed) == ("stiffness_scatter", 1.2, "[0, 0.95]")
    assert str(error) == "stiffness_scatter must lie in [0, 0.95], got 1.2"


def test_the_subsonic_limit_is_the_soils_slowest_shear_wave(standard):
    from dataclasses import replace

    slow = replace(standard, soil=replace(standard.soil, shear_wave_velocity=100.0))
    limit = 0.85 * 100.0  # inside the FMU's speed range [1, 100] m/s
    with pytest.raises(railvib.ArgumentError, match="shear-wave") as caught:
        railvib.fmu_case(scenario=slow, speed=limit, stiffness_scatter=0.5, distance=10.0)
    assert caught.value.argument == "speed"
    case = railvib.fmu_case(scenario=slow, speed=0.99 * limit, stiffness_scatter=0.5, distance=10.0)
    assert case.speed == 0.99 * limit


def test_the_speed_check_states_the_range_in_the_users_unit(standard):
    from railvib.engine.case import check_speed

    with pytest.raises(railvib.ArgumentError) as caught:
        check_speed(700.0, standard.soil, name="speed_kmh", unit="km/h")
    limit = 0.85 * 200.0 * 3.6  # km/h
    assert caught.value.argument == "speed_kmh" and caught.value.value == 700.0
    assert str(caught.value).startswith(f"speed_kmh must lie in [3.6, {limit:g}) km/h")
    assert check_speed(600.0, standard.soil, unit="km/h") == 600.0


def test_the_speed_floor_is_the_fmus_lowest_train_speed(standard):
    """A passage's cost grows as 1/v: the case layer refuses below the FMU's 1 m/s (issue 22),
    in m/s and in km/h, for predict and passage_signal alike; 1 m/s itself is allowed."""
    from railvib.engine.case import MIN_SPEED, check_speed
    from railvib.engine.options import FMU_LIMITS

    assert MIN_SPEED == FMU_LIMITS["speed"].low == 1.0
    for call in (railvib.predict, railvib.passage_signal):
        with pytest.raises(railvib.ArgumentError) as caught:
            call(scenario=standard, speed=0.999, distance=10.0)
        assert caught.value.argument == "speed" and caught.value.allowed == "[1, 170) m/s"
    with pytest.raises(railvib.ArgumentError, match=r"speed_kmh must lie in \[3.6, 612\) km/h"):
        check_speed(3.5, standard.soil, name="speed_kmh", unit="km/h")
    assert check_speed(1.0, standard.soil) == 1.0
    assert check_speed(3.6, standard.soil, unit="km/h") == 3.6


@pytest.mark.parametrize(
    ("argument", "value", "message"),
    [
        ("speed", 150.0, "speed must lie in [1, 100] m/s, got 150.0"),
        ("speed", float("nan"), "speed must lie in [1, 100] m/s, got nan"),
        ("distance", float("inf"), "distance must lie in [1, 200] m, got inf"),
        ("axle_load", 1e6, "axle_load must lie in [0, 500000] N, got 1000000.0"),
        ("seed", 2**31, "seed must be an integer in [0, 2147483647], got 2147483648"),
        ("realisations", 2.0, "realisations must be an integer in [0, 100000], got 2.0"),
    ],
)
def test_fmu_case_and_an_fmus_setters_share_one_check(argument, value, message):
    """fmu_case refuses what an FMU's setter refuses, with the same message (range and value)."""
    from railvib.engine.case import FMU_LIMITS, check_fmu_argument

    values = dict(scenario="standard", speed=40.0, stiffness_scatter=0.5, distance=10.0)
    values[argument] = value
    with pytest.raises(railvib.ArgumentError) as by_case:
        railvib.fmu_case(**values)
    with pytest.raises(railvib.ArgumentError) as by_setter:
        check_fmu_argument(argument, value)
    assert str(by_case.value) == str(by_setter.value) == message
    assert by_case.value.allowed == FMU_LIMITS[argument].allowed
    with pytest.raises(railvib.ArgumentError, match="^train_speed must lie in"):
        check_fmu_argument("speed", 0.5, name="train_speed")


@pytest.mark.parametrize(
    ("changes", "argument"),
    [
        ({"scenario": "nowhere"}, "scenario"),
        ({"scenario": 3}, "scenario"),
        ({"stiffness_scatter": -0.1}, "stiffness_scatter"),
        ({"distance": 0.0}, "distance"),
        ({"wheelset_mass": -1.0}, "wheelset_mass"),
        ({"axle_load": float("nan")}, "axle_load"),
        ({"realisations": 100_001}, "realisations"),
        ({"seed": -1}, "seed"),
    ],
)
def test_fmu_case_names_the_refused_parameter(changes, argument):
    values = dict(scenario="standard", speed=40.0, stiffness_scatter=0.5, distance=10.0)
    values.update(changes)
    with pytest.raises(railvib.ArgumentError) as caught:
        railvib.fmu_case(**values)
    assert caught.value.argument == argument
    assert str(caught.value).startswith(argument)


def test_fmu_case_zero_means_the_scenarios_value(standard):
    case = railvib.fmu_case(
        scenario="standard", speed=40.0, stiffness_scatter=0.5, distance=10.0, realisations=0
    )
    assert case.vehicle == standard.vehicle and case.method == "expectation"
    other = railvib.fmu_case(
        scenario="standard",
        speed=40.0,
        stiffness_scatter=0.5,
        distance=10.0,
        wheelset_mass=1200.0,
        realisations=3,
    )
    assert other.vehicle.wheelset_mass == 1200.0
    assert (other.method, other.realisations) == ("monte-carlo", 3)
    same = railvib.fmu_case(scenario="standard", speed=40.0, stiffness_scatter=0.5, distance=10.0)
    assert same == case and hash(same) == hash(case)


def test_predict_case_is_predict(standard):
    case = railvib.fmu_case(scenario="standard", speed=35.0, stiffness_scatter=0.3, distance=8.0)
    railvib.clear_caches()
    direct = railvib.predict(scenario=standard, speed=35.0, stiffness_scatter=0.3, distance=8.0)
    railvib.clear_caches()
    via_case = railvib.predict_case(case)
    assert via_case is not direct
    for name in ("total", "static", "dynamic", "quasi_static", "scattered", "dynamic_load"):
        assert np.array_equal(getattr(via_case, name), getattr(direct, name))


def test_clear_caches_makes_the_next_prediction_cold(standard):
    arguments = dict(scenario=standard, speed=30.0, distance=[4.0, 12.0], **FAST)
    first = railvib.predict(**arguments)
    assert railvib.predict(**arguments) is first  # a whole-prediction hit
    assert not first.total.flags.writeable  # shared: read-only
    railvib.clear_caches()
    info = railvib.cache_info()
    assert info["entries"] == info["nbytes"] == info["hits"] == info["misses"] == 0
    again = railvib.predict(**arguments)
    assert again is not first
    assert np.array_equal(again.total, first.total)
    info = railvib.cache_info()
    assert info["misses"] > 0 and 0 < info["nbytes"] <= info["max_bytes"]
    assert transfer_cache.misses > 0  # the soil's tables were recomputed too: one cache


def test_unseeded_monte_carlo_is_not_cached(standard):
    arguments = dict(scenario=standard, speed=30.0, method="monte-carlo", realisations=2, **FAST)
    first = railvib.predict(seed=None, **arguments)
    second = railvib.predict(seed=None, **arguments)
    assert first is not second
    assert not np.array_equal(first.scattered, second.scattered)


def test_passage_signal_case_is_passage_signal(standard):
    grid = BandGrid(points_per_band=2)
    kwargs = dict(speed=40.0, stiffness_scatter=0.5, distance=10.0, seed=3, grid=grid)
    signal = railvib.passage_signal(scenario=standard, sampling_rate=2048.0, **kwargs)
    case = railvib.fmu_case(scenario="standard", speed=40.0, stiffness_scatter=0.5,
                            distance=10.0, seed=3)  # fmt: skip
    from dataclasses import replace

    from_case = railvib.passage_signal_case(replace(case, grid=grid), sampling_rate=2048.0)
    assert np.array_equal(from_case.velocity, signal.velocity)
    with pytest.raises(railvib.ArgumentError) as caught:
        railvib.passage_signal_case(case, sampling_rate=100.0)
    assert caught.value.argument == "sampling_rate"


def test_one_cache_counts_bytes_of_every_kind_of_result():
    from concurrent.futures import ThreadPoolExecutor

    from railvib.base.memo import Cache

    cache = Cache(max_bytes=10_000)
    prediction_like = (np.zeros(100), {"a": np.zeros(50)})  # 800 + 400 bytes
    cache.get_or_compute(("prediction", 1), lambda: prediction_like)
    assert cache.nbytes == 1200 and not prediction_like[1]["a"].flags.writeable

    def store(i: int) -> None:
        cache.get_or_compute(f"table-{i % 40}", lambda: np.zeros(125))  # 1000 bytes each

    with ThreadPoolExecutor(max_workers=4) as pool:
        list(pool.map(store, range(400)))
    held = sum(size for _, size in cache._entries.values())
    assert cache.nbytes == held <= 10_000
    assert cache.hits + cache.misses == 401
    assert cache.forget(("prediction",)) in (0, 1)  # evicted by the tables, or dropped now
    assert all(not isinstance(key, tuple) for key in cache._entries)


def test_fmu_case_takes_a_loaded_scenario_and_the_models_folder_in_use(standard, tmp_path):
    import shutil

    from railvib.io.models import models_directory, using_models

    by_object = railvib.fmu_case(scenario=standard, speed=40.0, stiffness_scatter=0.5, distance=5.0)
    by_name = railvib.fmu_case(scenario="standard", speed=40.0, stiffness_scatter=0.5, distance=5.0)
    assert by_object == by_name
    folder = tmp_path / "models"
    shutil.copytree(models_directory(), folder)
    (folder / "scenarios" / "site_w.toml").unlink()
    with using_models(folder), pytest.raises(railvib.ArgumentError, match="got 'site_w'") as caught:
        railvib.fmu_case(scenario="site_w", speed=40.0, stiffness_scatter=0.5, distance=5.0)
    assert caught.value.allowed == "standard"


# ----------------------------------------------------------------------------------------------
# The options are declared once (railvib.engine.options); the signatures agree with them
# ----------------------------------------------------------------------------------------------
def test_the_public_signatures_have_the_declared_options_and_defaults():
    import inspect

    from railvib.engine.case import PARTS
    from railvib.engine.options import defaults

    for function, scope in ((railvib.predict, "prediction"), (railvib.passage_signal, "signal")):
        parameters = inspect.signature(function).parameters
        declared = defaults(scope)
        options = {name: p for name, p in parameters.items() if name not in (*PARTS, "progress")}
        assert set(options) == set(declared), function.__name__
        for name, parameter in options.items():
            default = None if parameter.default is inspect.Parameter.empty else parameter.default
            assert default == declared[name], (function.__name__, name)


def test_the_command_line_states_the_declared_ranges_and_defaults(capsys):
    from railvib.engine.options import OPTION
    from railvib.shells.cli import main

    with pytest.raises(SystemExit):
        main(["predict", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "else 0.5), in [0, 0.95]" in text  # --scatter, q of formula 24: the track's, or 0.5
    assert f"in [1, {OPTION['realisations'].high}]; default 100" in text
    for choice in OPTION["pulse_filter"].choices + OPTION["method"].choices:
        assert choice in text


def test_a_case_refuses_an_unknown_argument():
    from railvib.engine.case import prediction_case

    with pytest.raises(TypeError, match="unexpected argument 'pulse_filtre'"):
        prediction_case({"scenario": "standard", "speed": 30.0, "pulse_filtre": "paper"})
    with pytest.raises(TypeError, match="speed"):
        prediction_case({"scenario": "standard"})


def test_distances_beyond_the_bound_or_too_many_are_refused_before_any_work(standard):
    """Issue 29: one bound of the distance (200 m, docs/resources.md) for predict,
    passage_signal and the FMU; at most MAX_DISTANCES distances; refused before any soil
    table is computed (1e7 m took 24 GB)."""
    from railvib.engine.options import FMU_LIMITS, MAX_DISTANCE, MAX_DISTANCES, OPTION

    assert OPTION["distance"].high == MAX_DISTANCE == FMU_LIMITS["distance"].high == 200.0
    railvib.clear_caches()
    for call in (railvib.predict, railvib.passage_signal):
        with pytest.raises(railvib.ArgumentError) as caught:
            call(scenario=standard, speed=40.0, distance=1e7)
        error = caught.value
        assert (error.argument, error.value, error.allowed) == ("distance", 1e7, "(0, 200] m")
        assert str(error).startswith("distance must lie in (0, 200] m")
        assert str(error).endswith("got 10000000.0")
    with pytest.raises(railvib.ArgumentError, match=r"at most 100 distances, got 101"):
        railvib.predict(scenario=standard, speed=40.0, distance=np.linspace(1, 200, 101))
    with pytest.raises(railvib.ArgumentError, match=r"\(0, 200\] m.*got 200.5"):
        railvib.predict(scenario=standard, speed=40.0, distance=[10.0, 200.5])
    assert railvib.cache_info()["entries"] == 0  # nothing was computed
    edge = railvib.predict(scenario=standard, speed=40.0, distance=MAX_DISTANCE, **FAST)
    assert edge.distance == MAX_DISTANCE and np.all(np.isfinite(edge.total))
    assert MAX_DISTANCES == 100
