"""Tests of railvib.engine.signal: the passage as a time signal, against railvib.predict's bands.

One case throughout (the standard scenario at 10 m, 160 km/h): its predictions are computed once
per module, and the soil and track caches make every further seed cost about 0.2 s.

Tolerances (what the synthesis reaches, with margin):

- the quasi-static part (q = 0, deterministic) reproduces predict's bands to 3 % wherever it
  carries at least 1e-3 of its largest band value (1–8 Hz here);
- the static part of seed s reproduces ``predict(method="monte-carlo", realisations=1, seed=s)``,
  the same support realisation, to 5 % in 1–20 Hz (above, predict's 16 points per band do not
  resolve one realisation's spectrum);
- the dynamic part of every realisation has predict's band values to 1 % from 1.6 Hz on (it is
  matched band by band); the 1 and 1.25 Hz bands, only one or two lines of the single-axle
  source window wide, to 30 % (the dynamic loads carry less than 5 % of the energy there);
- the total, energy-averaged over 16 seeds, lies within 25 % (≈ 2 dB) of predict's expectation
  in every band and within 4 standard errors of the seed average; v_rms within 2 %.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy import fft, integrate

import railvib
from railvib.engine.case import slowest_shear_wave_velocity
from railvib.engine.signal import PassageSignal, dynamic_density, passage_signal
from railvib.physics.bands import band_values_from_signal
from railvib.physics.passage import BandGrid, train_band_integrals
from railvib.physics.soil import _hankel

SPEED = 160 / 3.6
DISTANCE = 10.0
SEEDS = range(16)


@pytest.fixture(scope="module")
def scenario():
    return railvib.load_scenario("standard")


@pytest.fixture(scope="module")
def expected(scenario):
    return railvib.predict(scenario=scenario, speed=SPEED, distance=DISTANCE)


@pytest.fixture(scope="module")
def signals(scenario):
    return {
        seed: passage_signal(scenario=scenario, speed=SPEED, distance=DISTANCE, seed=seed)
        for seed in SEEDS
    }


def bands(signal: PassageSignal, values: np.ndarray | None = None) -> np.ndarray:
    """Band values of a signal's velocity (or of ``values`` on its time axis), finely padded."""
    values = signal.velocity if values is None else values
    return band_values_from_signal(values, signal.sampling_rate, n_fft=8 * values.size)


def test_dynamic_density_is_predicts(scenario, expected):
    amplitudes, responses = dynamic_density(
        scenario.track,
        scenario.soil,
        scenario.soil,
        scenario.vehicle,
        scenario.irregularities,
        scenario.points,
        DISTANCE,
        BandGrid(),
        SPEED,
        "continuous",
    )
    grid = BandGrid()
    integrals = train_band_integrals(grid, responses, scenario.vehicle, SPEED)
    energy = np.sum(amplitudes**2 * integrals, axis=0) / grid.widths
    np.testing.assert_allclose(np.sqrt(energy / 2.0), expected.dynamic, rtol=1e-10)


def test_quasi_static_part_reproduces_predict(scenario):
    regular = railvib.predict(
        scenario=scenario, speed=SPEED, distance=DISTANCE, stiffness_scatter=0.0
    )
    signal = passage_signal(
        scenario=scenario, speed=SPEED, distance=DISTANCE, stiffness_scatter=0.0, seed=3
    )
    values = bands(signal, signal.static)
    live = regular.static > 1e-3 * regular.static.max()
    assert live.sum() >= 8
    np.testing.assert_allclose(values[live], regular.static[live], rtol=0.03)


def test_static_part_is_predicts_realisation_of_the_same_seed(scenario, signals):
    for seed in (3, 4):
        realisation = railvib.predict(
            scenario=scenario,
            speed=SPEED,
            distance=DISTANCE,
            method="monte-carlo",
            realisations=1,
            seed=seed,
        )
        low = realisation.nominal_centres <= 20.0
        values = bands(signals[seed], signals[seed].static)
        np.testing.assert_allclose(values[low], realisation.static[low], rtol=0.05)


def test_dynamic_part_has_predicts_bands(signals, expected):
    centres = expected.nominal_centres
    for signal in signals.values():
        values = bands(signal, signal.dynamic)
        ratio = values / expected.dynamic
        np.testing.assert_allclose(ratio[centres >= 1.6], 1.0, atol=0.01)
        np.testing.assert_allclose(ratio[centres < 1.6], 1.0, atol=0.3)


def test_seed_average_reproduces_predict_expectation(signals, expected):
    energies = np.array([bands(signal) ** 2 for signal in signals.values()])
    mean = energies.mean(axis=0)
    error = energies.std(axis=0, ddof=1) / np.sqrt(len(energies))
    np.testing.assert_allclose(np.sqrt(mean), expected.total, rtol=0.25)
    assert np.all(np.abs(mean - expected.total**2) < 4.0 * error + 1e-6 * expected.total**2)
    rms = np.sqrt(energies.sum(axis=1).mean())
    assert rms == pytest.approx(expected.v_rms, rel=0.02)


def test_time_axis_and_passage_window(scenario, signals):
    signal = signals[1]
    half = 0.5 * scenario.points.length
    margin = signal.settings["margin"]
    assert margin == pytest.approx(max(0.25, 50.0 / SPEED))
    assert signal.start == pytest.approx(-half / SPEED - margin)
    assert signal.first_axle == 0.0
    last = scenario.vehicle.axle_offsets[-1] / SPEED
    assert signal.last_axle == pytest.approx(last)
    travel = signal.settings["travel_time"]
    assert signal.end >= last + half / SPEED + travel + margin - 1e-9
    assert signal.end < last + half / SPEED + travel + margin + 0.1
    assert signal.time[0] == signal.start and signal.time[-1] == pytest.approx(signal.end)
    np.testing.assert_allclose(np.diff(signal.time), 1.0 / signal.sampling_rate)
    np.testing.assert_array_equal(signal.velocity, signal.static + signal.dynamic)
    for name in ("time", "velocity", "acceleration", "static", "dynamic"):
        assert not getattr(signal, name).flags.writeable, name


def test_the_source_window_holds_the_travel_time_and_at_most_the_snapped_radius(scenario, signals):
    # module docstring: the source window runs over L/v_T + r/c + 2 x 0.25 s, r between r_max
    # (the waves must be in it) and r_max snapped up to 2^(k/2) m (rounded up to a fast FFT size)
    signal = signals[1]
    fs, half = signal.sampling_rate, 0.5 * scenario.points.length
    c = 0.9 * slowest_shear_wave_velocity(scenario.soil)
    r_max = np.hypot(DISTANCE, half)
    assert signal.settings["travel_time"] == pytest.approx(r_max / c)
    snapped = 2.0 ** (np.ceil(2.0 * np.log2(r_max) - 1e-9) / 2.0)
    assert r_max <= snapped < np.sqrt(2.0) * r_max
    longest = fft.next_fast_len(int(np.ceil((2.0 * half / SPEED + snapped / c + 0.5) * fs))) / fs
    window = signal.settings["source_window"]
    assert 2.0 * half / SPEED + r_max / c + 0.5 <= window <= longest


def test_passages_at_10_and_30_m_share_their_source_lines_and_soil_integrands(monkeypatch):
    # r_max = 51 and 58 m snap to the same 64 m: the 30 m passage's H_S at the source lines
    # takes the 10 m passage's cached point-load integrands (only the Bessel products are new)
    site = railvib.load_scenario("site_w")
    layer = dataclasses.replace(site.soil.layers[0], thickness=10.5, shear_wave_velocity=281.0)
    soil = dataclasses.replace(site.soil, layers=(layer,))  # a soil no other test computes
    computed = []
    original = _hankel._integrands

    def counting(model, settings, r_max, *args, **kwargs):
        computed.append((model.omega.size, r_max))
        return original(model, settings, r_max, *args, **kwargs)

    monkeypatch.setattr(_hankel, "_integrands", counting)
    passages, on_lines = [], []
    for x in (10.0, 30.0):
        before = len(computed)
        passages.append(passage_signal(scenario=site, soil=soil, speed=SPEED, distance=x, seed=3))
        lines = passages[-1].settings["source_lines"]
        on_lines.append([call for call in computed[before:] if call[0] == lines])
    (near, far), (near_lines, far_lines) = passages, on_lines
    for key in ("source_window", "source_lines", "line_spacing"):
        assert near.settings[key] == far.settings[key], key
    assert near_lines == [(near.settings["source_lines"], 64.0)]  # computed once, for 64 m
    assert far_lines == []  # from the cache


def test_zero_before_and_after_the_passage(scenario, signals):
    signal = signals[1]
    assert signal.velocity[0] == 0.0 and signal.velocity[-1] == 0.0
    peak = np.abs(signal.velocity).max()
    t = np.array([signal.start - 10.0, signal.start - 1e-9, signal.end + 1e-9, signal.end + 5.0])
    v, a = signal.at(t)
    np.testing.assert_array_equal(v, 0.0)
    np.testing.assert_array_equal(a, 0.0)
    # the fade only takes the edges: while the train is near, the signal is large
    v_near, _ = signal.at(np.linspace(0.0, signal.last_axle, 200))
    assert np.abs(v_near).max() > 0.5 * peak
    longer = passage_signal(
        scenario=scenario,
        speed=SPEED,
        distance=DISTANCE,
        seed=1,
        duration=signal.duration + 3.0,
    )
    n = signal.time.size
    np.testing.assert_allclose(longer.velocity[:n], signal.velocity, rtol=0, atol=1e-12 * peak)
    assert longer.end == signal.end
    np.testing.assert_array_equal(longer.velocity[n:], 0.0)
    assert longer.time[-1] == pytest.approx(signal.start + signal.duration + 3.0, abs=2e-3)


def test_same_seed_same_signal(scenario, signals):
    again = passage_signal(scenario=scenario, speed=SPEED, distance=DISTANCE, seed=1)
    np.testing.assert_array_equal(again.velocity, signals[1].velocity)
    np.testing.assert_array_equal(again.acceleration, signals[1].acceleration)
    assert not np.allclose(signals[2].velocity, signals[1].velocity)
    assert not np.allclose(signals[2].static, signals[1].static)


def test_acceleration_is_the_derivative_of_the_velocity(scenario):
    signal = passage_signal(
        scenario=scenario, speed=SPEED, distance=DISTANCE, seed=5, sampling_rate=4096.0
    )
    integrated = integrate.cumulative_trapezoid(signal.acceleration, signal.time, initial=0.0)
    peak = np.abs(signal.velocity).max()
    assert np.abs(integrated - signal.velocity).max() < 0.02 * peak
    assert np.abs(signal.acceleration).max() > 2 * np.pi * 20.0 * peak


def test_interpolation_between_samples(signals):
    signal = signals[1]
    k = signal.time.size // 2
    middle = 0.5 * (signal.time[k] + signal.time[k + 1])
    v, a = signal.at([signal.time[k], middle])
    assert v[0] == signal.velocity[k]
    assert v[1] == pytest.approx(0.5 * (signal.velocity[k] + signal.velocity[k + 1]))
    assert a[1] == pytest.approx(0.5 * (signal.acceleration[k] + signal.acceleration[k + 1]))


@pytest.mark.parametrize(
    ("changes", "fragment"),
    [
        ({"sampling_rate": 500.0}, "sampling_rate must lie in (563.677"),
        ({"sampling_rate": float("nan")}, "sampling_rate"),
        ({"distance": [3.0, 10.0]}, "distance must be one distance"),
        ({"distance": -1.0}, "distance"),
        ({"duration": 1.0}, "duration must be at least the passage window"),
        ({"speed": 500.0}, "speed must lie in [1"),
        ({"speed": 0.9}, "speed must lie in [1"),
        ({"stiffness_scatter": 1.5}, "stiffness_scatter"),
        ({"pulse_filter": "none"}, "pulse_filter"),
        ({"support": "rigid"}, "support"),
    ],
)
def test_arguments_are_checked(scenario, changes, fragment):
    arguments = {"scenario": scenario, "speed": SPEED, "distance": DISTANCE, **changes}
    with pytest.raises(ValueError) as error:
        passage_signal(**arguments)
    assert fragment in str(error.value)


def test_a_slow_trains_soil_table_is_interpolated_from_the_soils_own_step():
    """Fine source lines (a slow train's long window) take H_S on the soil's step
    1/(16 tau_max) and a cubic spline: within 1e-3 of the direct table on lines 4x finer than
    that step (a half-space at 10 m; tau_max from the farthest excitation point)."""
    from railvib.engine.signal import soil_line_step, source_transfer
    from railvib.engine.source_lines import SOURCE_LINE_QUADRATURE
    from railvib.physics.soil import HalfSpace, point_transfer_table

    soil = HalfSpace(shear_wave_velocity=200.0)
    points = railvib.load_scenario("standard").points
    x = np.array([10.0])
    step = soil_line_step(soil, x, points)
    r_max = np.hypot(10.0, np.max(np.abs(points.positions)))
    assert step == pytest.approx(0.85 * 200.0 / (16 * r_max))
    f = 2.0 + np.arange(200) * step / 4  # 2 Hz to about 12 Hz
    direct = point_transfer_table(soil, x, f, points)
    interpolated = source_transfer(soil, x, f, points)
    error = np.abs(interpolated - direct) / np.max(np.abs(direct), axis=-1, keepdims=True)
    assert np.max(error) < 1e-3
    coarse = 2.0 + np.arange(50) * step * 1.01  # lines coarser than the step: the direct table
    assert np.array_equal(
        source_transfer(soil, x, coarse, points),
        point_transfer_table(soil, x, coarse, points, SOURCE_LINE_QUADRATURE),
    )


@pytest.mark.parametrize("x", [3.0, 30.0])
def test_the_source_lines_take_h_s_to_the_documented_accuracy(x):
    """SOURCE_LINE_QUADRATURE (the default's 2 nodes per period of J0): H_S at the excitation
    points within 2e-6 of its largest value per radius against 8 nodes per period, on site W
    and a soft half-space, 0.3-282 Hz (railvib.base.numerics); half a node per period is not."""
    from railvib.engine.source_lines import SOURCE_LINE_QUADRATURE
    from railvib.physics.soil import HalfSpace, point_transfer_table

    points = railvib.load_scenario("site_w").points
    f = np.linspace(1.0 / 3.0, 282.0, 61)
    fine = dataclasses.replace(SOURCE_LINE_QUADRATURE, points_per_period=8.0)
    crude = dataclasses.replace(SOURCE_LINE_QUADRATURE, points_per_period=0.5)
    for soil in (railvib.load_scenario("site_w").soil, HalfSpace(shear_wave_velocity=150.0)):
        reference = point_transfer_table(soil, np.array([x]), f, points, fine)
        scale = np.max(np.abs(reference), axis=-1, keepdims=True)

        def error(quadrature, soil=soil, reference=reference, scale=scale):
            table = point_transfer_table(soil, np.array([x]), f, points, quadrature)
            return np.max(np.abs(table - reference) / scale)

        assert error(SOURCE_LINE_QUADRATURE) < 2e-6 < error(crude)


def test_the_matching_gain_steps_at_the_nearest_edge_only():
    """band_gain takes the log gain of the band below the nearest edge plus that edge's raised
    cosine step: the sum over all edges' steps (every other edge is 0 or 1), to rounding."""
    from railvib.engine.matching import GAIN_TRANSITION, band_gain, gain_steps

    grid = BandGrid()
    f = np.linspace(0.0, 400.0, 20_001)
    log_gains = np.random.default_rng(3).uniform(-2.0, 2.0, grid.centres.size)
    lower, _ = grid.edges
    p = 10.0 * np.log10(np.maximum(f, f[1]) / lower[0])
    edges = np.arange(1, log_gains.size)
    z = np.clip((p[:, None] - edges[None, :] + GAIN_TRANSITION) / (2 * GAIN_TRANSITION), 0, 1)
    every_edge = np.exp(log_gains[0] + (0.5 - 0.5 * np.cos(np.pi * z)) @ np.diff(log_gains))
    np.testing.assert_allclose(band_gain(gain_steps(f, grid), log_gains), every_edge, rtol=1e-13)
    one_band = BandGrid(f_min=10.0, f_max=10.0)
    np.testing.assert_array_equal(band_gain(gain_steps(f, one_band), np.array([0.5])), np.exp(0.5))


def test_a_long_record_is_matched_on_a_less_padded_analysis():
    from railvib.engine.matching import ANALYSIS_PADDING, analysis_padding

    grid = BandGrid()
    assert analysis_padding(10.3, grid) == ANALYSIS_PADDING  # 160 km/h: 10 s
    assert analysis_padding(39.0, grid) == ANALYSIS_PADDING
    assert analysis_padding(100.0, grid) == 3
    assert analysis_padding(446.0, grid) == 1  # 1 m/s: 446 s, 100 lines in the 1 Hz band


def test_a_1_m_per_s_passage_is_the_direct_routes(monkeypatch):
    """At 1 m/s (the FMU's lowest train_speed) the source lines are taken in blocks, the filter
    comes from its spline in log f, the match analyses a less padded record and the axle
    sequence is summed from blocks of lines. The direct route of a fast train (one block, the
    filter on every line, 8 times padded, one exponential per line and axle) gives the same
    passage: band levels within 0.1 dB, the signal within 1 % rms (measured 3e-6 rms and
    0.006 dB). A short case, so that both routes are cheap: the standard scenario at 10 m, one
    car, a track section of 32 m (a window of 152 s, 9 247 source lines)."""
    from railvib.base.memo import forget_results
    from railvib.engine import matching, signal, source_lines
    from railvib.physics.pulses import ExcitationPoints, LogFrequencyFilter

    scenario = railvib.load_scenario("standard")
    arguments = dict(
        scenario=scenario,
        speed=1.0,
        distance=10.0,
        seed=1,
        points=ExcitationPoints(length=32.0),
        vehicle=dataclasses.replace(scenario.vehicle, cars=1),
    )
    blocked = passage_signal(**arguments)
    lines, step = blocked.settings["source_lines"], blocked.settings["line_spacing"]
    assert lines > 4 * source_lines.SOURCE_BLOCK  # the slow route: blocks, ...
    nodes = LogFrequencyFilter.node_count(step, lines * step)
    assert lines > source_lines.FILTER_LINES_PER_NODE * nodes  # ... the filter's spline, ...
    padding = matching.analysis_padding(blocked.duration, BandGrid())
    assert padding < matching.ANALYSIS_PADDING  # ... a less padded analysis ...
    n_fft = round(blocked.sampling_rate / blocked.settings["fine_line_spacing"])
    assert n_fft // 2 + 1 >= signal.SEQUENCE_BLOCKED_LINES  # ... and the blocked axle sequence
    forget_results()
    monkeypatch.setattr(source_lines, "SOURCE_BLOCK", 10**9)
    monkeypatch.setattr(source_lines, "FILTER_LINES_PER_NODE", np.inf)
    monkeypatch.setattr(matching, "ANALYSIS_LINES_PER_BAND", 10**9)
    monkeypatch.setattr(signal, "SEQUENCE_BLOCKED_LINES", 10**9)
    direct = passage_signal(**arguments)
    forget_results()
    assert not np.array_equal(blocked.velocity, direct.velocity)
    for part in ("velocity", "static", "dynamic"):
        new, old = np.asarray(getattr(blocked, part)), np.asarray(getattr(direct, part))
        assert np.sqrt(np.mean((new - old) ** 2) / np.mean(old**2)) < 0.01, part
        bands_new = band_values_from_signal(new, blocked.sampling_rate)
        bands_old = band_values_from_signal(old, direct.sampling_rate)
        live = bands_old > 0.0
        decibels = 20.0 * np.log10(bands_new[live] / bands_old[live])
        assert np.max(np.abs(decibels)) < 0.1, part


def test_a_long_records_axle_sequence_from_blocks_is_the_direct_sum():
    from railvib.engine import signal

    f = np.fft.rfftfreq(456_680, 1.0 / 1024.0)  # the fine grid of a 1 m/s passage
    arrivals = railvib.load_scenario("standard").vehicle.axle_offsets / 1.0
    assert f.size >= signal.SEQUENCE_BLOCKED_LINES
    blocked = signal._axle_sequence(f, arrivals)
    direct = np.zeros(f.size, dtype=complex)
    for arrival in arrivals:
        direct += np.exp(-2j * np.pi * f * arrival)
    assert np.max(np.abs(blocked - direct)) < 1e-9 * arrivals.size
