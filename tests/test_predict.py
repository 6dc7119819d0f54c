"""predict(): bookkeeping, reproducibility, convergence, and the paper's statements (§4.3–5)."""

import numpy as np
import pytest

import railvib
from railvib.physics.passage import BandGrid
from railvib.physics.soil import HalfSpace, Layer, LayeredSoil

SPEED = 160 / 3.6
NOMINAL = railvib.physics.bands.nominal_centres()


def band(value):
    return int(np.argmin(np.abs(NOMINAL - value)))


@pytest.fixture(scope="module")
def soil():
    return HalfSpace(shear_wave_velocity=200.0)


@pytest.fixture(scope="module")
def site_w():
    return LayeredSoil(
        layers=(Layer(thickness=11.0, shear_wave_velocity=270.0),),
        halfspace=HalfSpace(shear_wave_velocity=1000.0),
    )


@pytest.fixture(scope="module")
def regular(soil):
    return railvib.predict(
        speed=SPEED,
        stiffness_scatter=0.0,
        distance=[3.0, 5.0, 10.0],
        track=railvib.ballast_track(),
        soil=soil,
    )


@pytest.fixture(scope="module")
def scattered(soil):
    return railvib.predict(
        speed=SPEED,
        stiffness_scatter=0.5,
        distance=[3.0, 5.0, 10.0],
        track=railvib.ballast_track(),
        soil=soil,
    )


def test_components_add_in_energy(scattered):
    p = scattered
    np.testing.assert_allclose(p.total**2, p.static**2 + p.dynamic**2, rtol=1e-12)
    np.testing.assert_allclose(p.static**2, p.quasi_static**2 + p.scattered**2, rtol=1e-12)
    assert p.total.shape == (3, 25)
    assert p.dynamic_load.shape == (25,)
    for values in (p.total, p.static, p.dynamic, p.dynamic_load):
        assert np.all(np.isfinite(values)) and np.all(values >= 0)


def test_scalar_distance_gives_one_spectrum(soil):
    p = railvib.predict(speed=SPEED, distance=5.0, track=railvib.ballast_track(), soil=soil)
    assert p.total.shape == (25,)
    assert np.ndim(p.distance) == 0
    assert "distance 5 m" in p.table()


def test_regular_track_response_is_quasi_static_near_field(regular):
    """§4.3: below 12 Hz at 3 m, below 6 Hz at 5 m, below 3 Hz at 10 m; strongly falling with
    frequency and distance."""
    q = regular.quasi_static
    upper = []
    for row in q:
        main = row >= 0.1 * row.max()
        upper.append(NOMINAL[np.nonzero(main)[0].max()])
    assert upper[0] > upper[1] > upper[2]
    assert upper[0] <= 16.0 and upper[1] <= 8.0 and upper[2] <= 4.0
    low = band(2.0)
    assert q[0, low] > 2 * q[1, low] > 4 * q[2, low]
    assert np.all(regular.scattered == 0.0)


def test_random_support_adds_a_weakly_attenuated_mid_frequency_component(regular, scattered):
    """§4.4: q = 50 % makes a mid-frequency component (8–30 Hz) between minima near 8 Hz and
    25–32 Hz (the bogie minima, v_T/(2·2l_B)·(1, 3) = 8.9 and 26.7 Hz at 160 km/h), weakly
    attenuated with distance, unlike the quasi-static component."""
    mid = slice(band(10.0), band(20.0) + 1)
    # at 3 m the quasi-static response still reaches 10–12.5 Hz (§4.3: "below 12 Hz at 3 m")
    assert np.all(
        scattered.static[0, band(12.5) : band(20.0) + 1]
        > 2 * regular.static[0, band(12.5) : band(20.0) + 1]
    )
    assert np.all(scattered.static[1:, mid] > 10 * regular.static[1:, mid])
    # weak attenuation: 3 m -> 10 m loses less than a factor 3 mid-band, the quasi-static
    # part more than a factor 10 at 2 Hz
    attenuation_mid = scattered.scattered[0, mid] / scattered.scattered[2, mid]
    assert np.all(attenuation_mid < 3.0)
    assert regular.quasi_static[0, band(2.0)] > 5 * regular.quasi_static[2, band(2.0)]
    # the minimum near 8 Hz separates the quasi-static from the mid-frequency component
    for row in scattered.static:
        low = band(6.3) + np.argmin(row[band(6.3) : band(10.0) + 1])
        assert row[low] < row[band(5.0)] and row[low] < row[band(12.5)]
    # the bogie minimum at 26.7 Hz: the model shows it as a dip of the 25 Hz band below the
    # geometric mean of its neighbours (the spectrum still falls above it, so no local minimum
    # as in the paper's Fig. 6d; the filter's variance decreases above its cut-off)
    for row in scattered.scattered:
        assert row[band(25.0)] < 0.9 * np.sqrt(row[band(20.0)] * row[band(31.5)])


def test_scattered_component_grows_with_the_scatter(soil):
    values = [
        railvib.predict(
            speed=SPEED, stiffness_scatter=q, distance=5.0, track=railvib.ballast_track(), soil=soil
        ).scattered[band(16.0)]
        for q in (0.03, 0.1, 0.3, 0.5)
    ]
    assert np.all(np.diff(values) > 0)
    # small q: the scattered amplitude grows linearly with q
    assert values[1] / values[0] == pytest.approx(0.1 / 0.03, rel=0.05)


def test_stiff_track_reduces_the_scattered_pulses(soil):
    """§4.4: 10 EI and 100 EI reduce the mid-frequency component, to less than 1/10 at 100 EI."""
    mid = slice(band(10.0), band(25.0) + 1)
    levels = []
    for factor in (1.0, 10.0, 100.0):
        p = railvib.predict(
            speed=SPEED,
            stiffness_scatter=0.5,
            distance=5.0,
            soil=soil,
            track=railvib.ballast_track(bending_stiffness_factor=factor),
        )
        levels.append(np.sqrt(np.sum(p.scattered[mid] ** 2)))
    assert levels[0] > levels[1] > levels[2]
    assert levels[2] < 0.1 * levels[0]


def test_same_seed_same_stochastic_result(soil):
    kwargs = dict(
        speed=SPEED,
        stiffness_scatter=0.5,
        distance=5.0,
        soil=soil,
        track=railvib.ballast_track(),
        method="monte-carlo",
        realisations=8,
    )
    a = railvib.predict(seed=3, **kwargs)
    b = railvib.predict(seed=3, **kwargs)
    c = railvib.predict(seed=4, **kwargs)
    np.testing.assert_array_equal(a.total, b.total)
    assert not np.allclose(a.scattered, c.scattered)


def test_stochastic_simulation_converges_to_the_expectation(soil):
    """The paper's 100-realisation simulation scatters by a few percent; the average settles on
    the closed-form expectation as the number of realisations grows."""
    kwargs = dict(
        speed=SPEED, stiffness_scatter=0.5, distance=5.0, soil=soil, track=railvib.ballast_track()
    )
    exact = railvib.predict(**kwargs).scattered
    mid = slice(band(10.0), band(50.0) + 1)
    errors = []
    for count in (25, 400):
        runs = [
            railvib.predict(method="monte-carlo", realisations=count, seed=s, **kwargs).scattered
            for s in range(3)
        ]
        errors.append(np.mean([np.abs(r[mid] ** 2 / exact[mid] ** 2 - 1).mean() for r in runs]))
    assert errors[1] < errors[0]
    assert errors[1] < 0.08


def test_band_values_converge_with_the_frequency_grid(soil):
    kwargs = dict(
        speed=SPEED,
        stiffness_scatter=0.5,
        distance=[3.0, 10.0],
        soil=soil,
        track=railvib.ballast_track(),
    )
    coarse = railvib.predict(grid=BandGrid(points_per_band=16), **kwargs)
    fine = railvib.predict(grid=BandGrid(points_per_band=48), **kwargs)
    np.testing.assert_allclose(coarse.static, fine.static, rtol=0.02)
    np.testing.assert_allclose(coarse.dynamic, fine.dynamic, rtol=0.02)


def test_scattered_pulses_converge_with_the_track_length(soil):
    """Near the track the 100 m section of the paper is long enough: doubling it changes the
    mid-frequency scattered component at 3 m by a few percent only."""
    kwargs = dict(
        speed=SPEED, stiffness_scatter=0.5, distance=3.0, soil=soil, track=railvib.ballast_track()
    )
    short = railvib.predict(points=railvib.ExcitationPoints(length=100.0), **kwargs)
    long = railvib.predict(points=railvib.ExcitationPoints(length=200.0), **kwargs)
    mid = slice(band(10.0), band(31.5) + 1)
    np.testing.assert_allclose(short.scattered[mid], long.scattered[mid], rtol=0.1)


def test_site_w_dynamic_loads(site_w):
    """§5.1: dynamic axle loads about 0.4 kN at 100 km/h and 1 kN at 160 km/h per band, nearly
    flat in frequency, growing like v_T²."""
    mid = slice(band(8.0), band(63.0) + 1)
    loads = {}
    for kmh in (100, 160):
        p = railvib.predict(
            speed=kmh / 3.6, distance=30.0, soil=site_w, track=railvib.ballast_track()
        )
        loads[kmh] = p.dynamic_load[mid]
    typical = {k: np.exp(np.mean(np.log(v))) for k, v in loads.items()}
    assert 0.2e3 < typical[100] < 0.8e3
    assert 0.5e3 < typical[160] < 2.0e3
    assert typical[160] / typical[100] == pytest.approx((160 / 100) ** 2, rel=0.3)
    assert loads[160].max() / loads[160].min() < 10.0


def test_site_w_static_and_dynamic_loads_at_30_m(site_w):
    """§5.3: at 30 m the static loads on the varying support give a clearly higher
    mid-frequency maximum than the dynamic loads from the irregularities.

    The model reproduces this with the paper's prescribed pulse filter (f_0 = 13 Hz at
    160 km/h, formulas 17–18). With the filter computed from the track on the continuous site-W
    soil the cut-off lies near 17 Hz: the support irregularities are filtered less (larger
    dynamic loads below 20 Hz) and the scattered pulses are weaker, so the two maxima come out
    of the same order (docs/theory/modelling.md, "Differences from the paper").
    """
    kwargs = dict(
        speed=SPEED,
        stiffness_scatter=0.5,
        distance=30.0,
        soil=site_w,
        track=railvib.ballast_track(),
    )
    mid = slice(band(8.0), band(25.0) + 1)
    paper = railvib.predict(pulse_filter="paper", **kwargs)
    assert paper.static[mid].max() > 1.3 * paper.dynamic[mid].max()
    computed = railvib.predict(**kwargs)
    ratio = computed.static[mid].max() / computed.dynamic[mid].max()
    assert 0.4 < ratio < 1.3
    # both maxima lie in the mid-frequency bands of the layered soil's rise (10–25 Hz)
    for p in (paper, computed):
        assert 10.0 <= NOMINAL[mid][np.argmax(p.static[mid])] <= 25.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speed": 0.0}, "speed"),
        ({"speed": 190.0}, "speed must lie in"),
        ({"stiffness_scatter": 0.99}, "stiffness_scatter"),
        ({"distance": -1.0}, "distance"),
        ({"distance": []}, "distance must not be empty"),
        ({"method": "magic"}, "method"),
        ({"realisations": 0, "method": "monte-carlo"}, "realisations"),
        ({"wheelset_mass": -5.0}, "wheelset_mass"),
    ],
)
def test_bad_arguments_are_refused(kwargs, match, soil):
    arguments = dict(speed=SPEED, track=railvib.ballast_track(), soil=soil)
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=match):
        railvib.predict(**arguments)


def test_interpolated_track_stiffness_matches_the_direct_one(site_w):
    """predict computes K_T at 8 points per band and interpolates: check the H_V it uses."""
    from railvib.engine.sources import vehicle_track_transfers as _vehicle_track_transfers

    grid = BandGrid(points_per_band=16)
    track = railvib.ballast_track(sleeper_pad_stiffness=10e6)
    vehicle = railvib.Vehicle()
    h_v, h_v_eff = _vehicle_track_transfers(vehicle, track, site_w, grid)
    f = grid.frequencies
    direct = railvib.vehicle_track_transfer(vehicle, track, site_w, f)
    direct_eff = railvib.vehicle_track_transfer(vehicle, track, site_w, f, effective=True)
    np.testing.assert_allclose(h_v, direct, rtol=1e-3)
    np.testing.assert_allclose(h_v_eff, direct_eff, rtol=1e-3)


def test_point_spacing_is_physical_for_the_scattered_pulses_only(soil):
    """The quasi-static part is the continuous moving-load integral: independent of the point
    spacing. Each point has its own random support, so the scattered energy is proportional to
    the spacing (σ² (F_0 dy/v)² Σ_j ... → σ² F_0² (dy/v²) ∫ ... dy): halving dy halves it, which
    also checks that the point sum has converged to the integral."""
    kwargs = dict(
        speed=SPEED, stiffness_scatter=0.5, distance=5.0, soil=soil, track=railvib.ballast_track()
    )
    coarse = railvib.predict(points=railvib.ExcitationPoints(spacing=0.6), **kwargs)
    fine = railvib.predict(points=railvib.ExcitationPoints(spacing=0.3), **kwargs)
    np.testing.assert_allclose(fine.quasi_static, coarse.quasi_static, rtol=1e-12)
    mid = slice(band(8.0), band(63.0) + 1)
    np.testing.assert_allclose(
        fine.scattered[mid] ** 2 / coarse.scattered[mid] ** 2, 0.5, rtol=0.03
    )
