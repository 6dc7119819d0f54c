"""The building in predict and passage_signal: the plumbing of the energy weights, the bands and
signals through the building against independent computations, the free field untouched."""

from __future__ import annotations

import numpy as np
import pytest

import railvib
from railvib.engine import building as engine_building
from railvib.engine import predict as engine_predict
from railvib.io.buildings import load_building
from railvib.physics.bands import band_values_from_signal
from railvib.physics.building import a_weighted_total, building_transfer, room_level

SPEED = 160 / 3.6
HOUSE = "house_masonry_2storey"


@pytest.fixture(scope="module")
def free_and_house():
    free = railvib.predict(scenario="site_w", speed=SPEED, distance=[10.0, 30.0])
    house = railvib.predict(scenario="site_w", speed=SPEED, distance=[10.0, 30.0], building=HOUSE)
    return free, house


def test_the_free_field_is_the_same_with_a_building(free_and_house):
    free, house = free_and_house
    for name in ("total", "static", "dynamic", "quasi_static", "scattered", "dynamic_load"):
        assert np.array_equal(getattr(free, name), getattr(house, name)), name
    assert free.floor is None and free.noise is None and free.noise_A is None
    assert house.settings["building"] == HOUSE and house.settings["storey"] == 1


def test_the_building_results_are_finite_and_shaped(free_and_house):
    _, house = free_and_house
    for name in ("foundation", "floor", "noise"):
        values = getattr(house, name)
        assert values.shape == house.total.shape and np.all(np.isfinite(values)), name
    assert np.shape(house.noise_A) == (2,) and np.all(np.isfinite(house.noise_A))
    # farther from the track, quieter in the room
    assert house.noise_A[1] < house.noise_A[0]


@pytest.mark.parametrize("method", ["expectation", "monte-carlo"])
def test_constant_weights_scale_every_band_exactly(monkeypatch, method):
    """With |H|² ≡ 4 (foundation), 9 (floor), w (mean square), the building's bands are 2, 3,
    √w times the free field's total, the noise the room formula of √w · total."""
    railvib.clear_caches()
    mean_square = 0.25

    def constant(case, x, f):
        weights = np.empty((3, x.size, f.size))
        weights[0], weights[1], weights[2] = 4.0, 9.0, mean_square
        return weights

    monkeypatch.setattr(engine_predict, "building_weights", constant)
    p = railvib.predict(
        scenario="site_w",
        speed=SPEED,
        distance=[10.0, 30.0],
        building=HOUSE,
        method=method,
        realisations=20,
    )
    np.testing.assert_allclose(p.foundation, 2.0 * p.total, rtol=1e-12)
    np.testing.assert_allclose(p.floor, 3.0 * p.total, rtol=1e-12)
    building = load_building(HOUSE)
    floor = building.floors[0]
    expected = room_level(np.sqrt(mean_square) * p.total, floor, 2.75, 0.5, p.band_centres)
    np.testing.assert_allclose(p.noise, expected, atol=1e-9)
    np.testing.assert_allclose(p.noise_A, a_weighted_total(expected, p.band_centres), atol=1e-9)
    railvib.clear_caches()


def test_weights_are_the_building_transfer_at_the_grid(free_and_house):
    """The weights the prediction uses are |building_transfer|² at its grid frequencies."""
    _, house = free_and_house
    case = railvib.engine.case.prediction_case(
        {"scenario": "site_w", "speed": SPEED, "distance": [10.0], "building": HOUSE}
    )
    f = case.grid.frequencies
    weights = engine_building.building_weights(case, np.array([10.0]), f)
    transfer = building_transfer(load_building(HOUSE), case.soil, f, distance=10.0)
    np.testing.assert_allclose(weights[1, 0], np.abs(transfer.floor[0]) ** 2, rtol=1e-12)
    np.testing.assert_allclose(weights[2, 0], transfer.floor_mean_square[0], rtol=1e-12)


def test_passages_through_the_building_match_the_predicted_floor_on_average():
    """The building's filtering of passage signals (their band analysis, Parseval) against the
    prediction's, floor over ground, from 5 Hz to 63 Hz. The prediction is the expectation over
    realisations, one signal a realisation: the band energies of 16 seeds are averaged, and each
    band may be off by 0.25 dB plus three standard errors of the seeds' own spread in it.
    One seed alone is no check: where the house's floor mode lies inside a band (16, 20 Hz),
    |H|^2 varies by 20 dB in the band and one realisation's few strong train lines weight it
    otherwise than the average (one seed's ratio there is off by 0.7-6.5 dB, 1.7-2.1 dB standard
    deviation; below 13 Hz and at 25-50 Hz by 0.01-0.3 dB)."""
    arguments = {"scenario": "site_w", "speed": SPEED, "distance": 10.0, "building": HOUSE}
    prediction = railvib.predict(**arguments)
    keep = (prediction.band_centres > 5.0) & (prediction.band_centres < 70.0)
    floor, ground = [], []
    for seed in range(16):
        signal = railvib.passage_signal(**arguments, seed=seed)
        n_fft = 8 * signal.velocity.size
        floor.append(
            band_values_from_signal(signal.floor_velocity, signal.sampling_rate, n_fft=n_fft)
        )
        ground.append(band_values_from_signal(signal.velocity, signal.sampling_rate, n_fft=n_fft))
    floor, ground = np.array(floor)[:, keep] ** 2, np.array(ground)[:, keep] ** 2
    ratio_signals = 10 * np.log10(floor.mean(axis=0) / ground.mean(axis=0))
    ratio_prediction = 20 * np.log10(prediction.floor[keep] / prediction.total[keep])
    spread = np.std(10 * np.log10(floor / ground), axis=0, ddof=1)
    tolerance = 0.25 + 3.0 * spread / np.sqrt(len(floor))
    assert np.all(np.abs(ratio_signals - ratio_prediction) <= tolerance), (
        prediction.band_centres[keep],
        ratio_signals - ratio_prediction,
        tolerance,
    )


def test_the_room_level_of_a_passage(free_and_house):
    signal = railvib.passage_signal(scenario="site_w", speed=SPEED, distance=10.0, building=HOUSE)
    fast, slow = signal.room_level_A, signal.room_level("slow")
    assert fast.shape == signal.time.shape and np.all(np.isfinite(fast))
    assert np.max(slow) <= np.max(fast) + 1e-9  # the slower average cannot peak higher
    assert np.max(fast) > 20.0
    with pytest.raises(ValueError, match="weighting must be"):
        signal.room_level("impulse")
    free = railvib.passage_signal(scenario="site_w", speed=SPEED, distance=10.0)
    assert free.floor_velocity is None and free.room_level_A is None
    np.testing.assert_array_equal(free.velocity, signal.velocity)


def test_the_docs_building_table_is_what_the_code_gives():
    """docs/building_site_w.csv (the README's and the guide's table, written by
    docs/building_figure.py) holds what the code gives for its house row at 10 m: the same
    passages as the test above (seed 1 by default), the values to the CSV's digits (one unit of
    the last digit allowed). A change of the passage synthesis that moves the table fails here
    until the figure script is run again."""
    import csv
    from pathlib import Path

    from railvib.analyses.assess import kb_fmax, vdb_max

    path = Path(__file__).resolve().parents[1] / "docs" / "building_site_w.csv"
    with open(path, encoding="utf-8") as stream:
        rows = [r for r in csv.DictReader(stream) if r["building"] == HOUSE and r["storey"] == "1"]
    row = next(r for r in rows if float(r["distance_m"]) == 10.0)
    signal = railvib.passage_signal(scenario="site_w", speed=SPEED, distance=10.0, building=HOUSE)
    free = railvib.passage_signal(scenario="site_w", speed=SPEED, distance=10.0)
    rate = signal.sampling_rate
    computed = {
        "KB_Fmax_free_field": kb_fmax(free.velocity, rate),
        "KB_Fmax_floor": kb_fmax(signal.floor_velocity, rate),
        "VdB_max_free_field": vdb_max(free.velocity, rate),
        "VdB_max_floor": vdb_max(signal.floor_velocity, rate),
        "LpA_Fmax_dBA": np.max(signal.room_level_A),
    }
    for key, value in computed.items():
        unit = 10.0 ** -len(row[key].partition(".")[2])
        assert abs(float(value) - float(row[key])) <= unit, (
            f"{path.name} {key}: {row[key]}, the code {float(value):.4g}"
            " (run docs/building_figure.py)"
        )


def test_the_refinement_reaches_the_building():
    """A case's refinement solves the footing with its settings (the footing table of those
    settings is what the prediction cached) and the building's bands move with it."""
    from railvib.base.numerics import numerics
    from railvib.physics.building._foundation import footing_table
    from railvib.physics.soil import transfer_cache

    railvib.clear_caches()
    arguments = dict(scenario="site_w", speed=SPEED, distance=10.0, building=HOUSE)
    coarse = railvib.predict(**arguments, refinement=0.5)
    building, soil = load_building(HOUSE), railvib.load_scenario("site_w").soil
    misses = transfer_cache.misses
    table = footing_table(building.plan, building.foundation, soil, numerics(0.5))
    assert transfer_cache.misses == misses  # the prediction's own table
    assert table.frequencies.size == 43  # 4 per octave, 0.25 Hz to 362 Hz
    default = railvib.predict(**arguments)
    assert not np.allclose(coarse.floor, default.floor, rtol=1e-6, atol=0.0)
    railvib.clear_caches()
