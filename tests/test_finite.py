"""No NaN or inf reaches a user (issue 29 item 3): the checks where results are made, and a
property test of random cases in random order within one process against each case alone."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import railvib
from railvib import HalfSpace, Layer, LayeredSoil, NonFiniteResult
from railvib.base.finite import check_fields, check_finite


# --------------------------------------------------------------------------- the checks
def test_check_finite_names_the_quantity_the_case_and_the_coordinates():
    values = np.ones((2, 5))
    values[1, 2] = np.nan
    values[1, 4] = np.inf
    centres = np.array([100.0, 125.0, 160.0, 200.0, 250.0])
    with pytest.raises(NonFiniteResult) as caught:
        check_finite(
            "Prediction.total",
            values,
            case="the case X",
            axes=(("distance", [3.0, 30.0], "m"), ("band centre", centres, "Hz")),
        )
    error = caught.value
    assert isinstance(error, ArithmeticError)
    assert (error.quantity, error.case) == ("Prediction.total", "the case X")
    assert error.where == "2 of 10 values; band centre 160, 250 Hz; distance 30 m"
    assert "Prediction.total is not finite (NaN or inf) at 2 of 10 values" in str(error)
    check_finite("finite", np.ones(3) + 1j, case="-")  # finite values pass


def test_check_fields_finds_a_nan_anywhere_in_a_result():
    @dataclasses.dataclass
    class Result:
        name: str
        numbers: dict
        pairs: tuple

    check_fields("Result", Result("a", {"x": [1.0, 2.0]}, ((1.0, None),)), case="-")
    bad = Result("a", {"x": [1.0, 2.0], "y": {"z": [0.5, float("nan")]}}, ((1.0, None),))
    with pytest.raises(NonFiniteResult, match=r"Result\.numbers\['y'\]\['z'\]\[1\] is not"):
        check_fields("Result", bad, case="-")
    with pytest.raises(NonFiniteResult, match=r"Result\.pairs\[0\]\[0\]"):
        check_fields("Result", Result("a", {}, ((np.array([np.inf]), None),)), case="-")


@dataclasses.dataclass(frozen=True)
class _FailingSoil(HalfSpace):
    """A half-space whose point-load transfer is NaN between 150 and 210 Hz (a stand-in for a
    numerical failure inside the soil's integrals)."""

    def _point_load_transfer(self, r, f, quadrature=None):
        values = super()._point_load_transfer(r, f, quadrature)
        return np.where((np.asarray(f) > 150.0) & (np.asarray(f) < 210.0), np.nan, values)


def test_a_nan_inside_predict_raises_naming_the_part_case_and_bands():
    soil = _FailingSoil(shear_wave_velocity=200.0)
    with pytest.raises(NonFiniteResult) as caught:
        railvib.predict(
            scenario="standard", soil=soil, speed=30.0, distance=[5.0, 20.0], support="winkler"
        )
    error = caught.value
    assert error.quantity == "Prediction.total"
    assert "band centre 158.489, 199.526 Hz" in error.where  # the bands 160 and 200 Hz
    assert "distance 5, 20 m" in error.where
    assert "speed 30 m/s" in error.case and "_FailingSoil(shear_wave_velocity=200.0" in error.case


def test_a_nan_inside_a_passage_signal_raises_naming_the_bands():
    soil = _FailingSoil(shear_wave_velocity=200.0)
    with pytest.raises(NonFiniteResult) as caught:
        railvib.passage_signal(
            scenario="standard", soil=soil, speed=40.0, distance=10.0, support="winkler"
        )
    assert "dynamic loads' band energy" in caught.value.quantity
    assert "band centre 158.489, 199.526 Hz" in caught.value.where


def test_a_nan_in_the_buildings_results_raises_naming_them(monkeypatch):
    """The building's bands and signals are checked like the free field's: a NaN in the
    building's transfer (which the free field never sees) names the building's quantity."""
    from railvib.engine import building as engine_building
    from railvib.engine import predict as engine_predict

    railvib.clear_caches()
    weights = engine_building.building_weights

    def failing_weights(case, x, f):
        values = weights(case, x, f).copy()
        values[1, :, f > 150.0] = np.nan  # the floor's |H|² above 150 Hz
        return values

    monkeypatch.setattr(engine_predict, "building_weights", failing_weights)
    arguments = dict(scenario="site_w", speed=30.0, building="house_masonry_2storey")
    with pytest.raises(NonFiniteResult) as caught:
        railvib.predict(**arguments, distance=[10.0, 20.0])
    assert caught.value.quantity == "Prediction.floor"
    assert "band centre 158.489" in caught.value.where and "distance 10, 20 m" in caught.value.where
    assert "building 'house" in caught.value.case

    signals = engine_building.building_signals

    def failing_signals(case, velocity, fs, n_pad):
        through = signals(case, velocity, fs, n_pad)
        level = through.room_level_a.copy()
        level[-3:] = np.nan
        return dataclasses.replace(through, room_level_a=level)

    monkeypatch.setattr(engine_building, "building_signals", failing_signals)
    with pytest.raises(NonFiniteResult) as caught:
        railvib.passage_signal(**arguments, distance=10.0)
    assert caught.value.quantity == "PassageSignal.room_level_A"
    assert "time" in caught.value.where
    railvib.clear_caches()


# --------------------------------------------------------------------------- the property
def _medium(rng, layer: bool, lowest_damping: float):
    values = dict(
        shear_wave_velocity=float(10 ** rng.uniform(np.log10(80.0), np.log10(1500.0))),
        poisson_ratio=float(rng.uniform(0.0, 0.49)),
        density=float(rng.uniform(1500.0, 2400.0)),
        damping=float(10 ** rng.uniform(np.log10(lowest_damping), np.log10(0.2))),
    )
    if layer:
        return Layer(thickness=float(10 ** rng.uniform(0.0, np.log10(40.0))), **values)
    return HalfSpace(**values)


def _random_case(rng, wide: bool) -> dict:
    """A case drawn over the public ranges (``wide``), or over the cheaper part of them (the
    default suite's: damping from 1 %, refinement up to 0.5; the cost grows like 1/D)."""
    lowest_damping, high_refinement = (0.001, 4.0) if wide else (0.01, 0.5)
    count = int(rng.integers(0, 3))
    if count == 0:
        soil = _medium(rng, False, lowest_damping)
    else:
        layers = tuple(_medium(rng, True, lowest_damping) for _ in range(count))
        soil = LayeredSoil(layers=layers, halfspace=_medium(rng, False, lowest_damping))
    slowest = min(m.shear_wave_velocity for m in getattr(soil, "layers", ())) if count else None
    slowest = min(x for x in (slowest, getattr(soil, "halfspace", soil).shear_wave_velocity) if x)
    signal = bool(rng.random() < 0.25)
    low_speed = 10.0 if signal else 1.0  # a slow passage's signal is long: kept to the option
    speed = float(10 ** rng.uniform(np.log10(low_speed), np.log10(0.84 * slowest)))
    distance = [float(x) for x in np.sort(10 ** rng.uniform(0.0, 2.0, 1 if signal else 2))]
    case = dict(
        scenario="standard",
        soil=soil,
        speed=speed,
        stiffness_scatter=float(rng.uniform(0.0, 0.95)),
        distance=distance[0] if signal else distance,
        refinement=float(2 ** rng.uniform(-2.0, np.log2(high_refinement))),
        support=str(rng.choice(["continuous", "winkler"])),
    )
    return {"signal": signal, "arguments": case}


def _compute(case: dict):
    if case["signal"]:
        signal = railvib.passage_signal(**case["arguments"])
        return {"velocity": signal.velocity, "acceleration": signal.acceleration}
    prediction = railvib.predict(**case["arguments"])
    parts = ("total", "static", "dynamic", "quasi_static", "scattered", "dynamic_load")
    return {name: getattr(prediction, name) for name in parts}


def test_random_cases_in_random_order_are_finite_and_as_computed_alone(request):
    """Soils of 0–2 layers over a half-space (v_S 80–1500 m/s, ν 0–0.49, D 0.1–20 %, h 1–40 m),
    speeds up to 0.84 of the slowest v_S, distances 1–100 m, every scatter, both supports and
    refinements from 0.25 up: one after the other in one process (each case's tables meeting
    those of the cases before), every result finite and equal to the same case computed alone
    (cache cleared) to a few ulp (8 of the largest value). Default: a seeded handful of the
    cheaper cases (damping from 1 %, refinement up to 0.5); the option ``--property-cases N``
    runs N cases over the whole ranges (damping from 0.1 %, refinement up to 4)."""
    cases = request.config.getoption("--property-cases")
    seed = request.config.getoption("--property-seed")
    rng = np.random.default_rng(seed)
    drawn = [_random_case(rng, wide=bool(cases)) for _ in range(cases or 4)]
    railvib.clear_caches()
    together = [_compute(case) for case in drawn]  # in the drawn (random) order, one cache
    for case, result in zip(drawn, together, strict=True):
        railvib.clear_caches()
        alone = _compute(case)
        for name, values in result.items():
            assert np.all(np.isfinite(values)), (name, case)
            scale = np.max(np.abs(alone[name]))
            difference = np.max(np.abs(values - alone[name])) / scale if scale > 0 else 0.0
            assert difference <= 8 * np.finfo(float).eps, (name, difference, case)
    railvib.clear_caches()
