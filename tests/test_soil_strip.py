"""Soil: strip compliance and stiffness under the track, Winkler fit (paper A2, A3)."""

from __future__ import annotations

import numpy as np
import pytest
from reference import soil_analytic as ref

from railvib.physics.soil import HalfSpace, Layer, LayeredSoil, Quadrature

NU = 1.0 / 3.0
WIDTH = 3.0


def site_w() -> LayeredSoil:
    return LayeredSoil(
        layers=(Layer(thickness=11.0, shear_wave_velocity=270.0),),
        halfspace=HalfSpace(shear_wave_velocity=1000.0),
    )


SOILS = [HalfSpace(shear_wave_velocity=200.0), site_w()]
IDS = ["halfspace", "site-W"]


@pytest.mark.parametrize("width", [1.0, 2.6])
def test_static_strip_on_halfspace_matches_quadrature(width):
    soil = HalfSpace(shear_wave_velocity=200.0, damping=0.0)
    xi = np.array([1e-3, 0.05, 0.7, 5.0, 60.0])
    value = soil.strip_compliance(xi, 0.0, width)
    expected = [ref.static_strip_compliance(x, width, soil.shear_modulus, NU) for x in xi]
    assert np.allclose(value, expected, rtol=1e-8, atol=0.0)
    assert np.all(value.imag == 0.0)


@pytest.mark.parametrize("soil", SOILS, ids=IDS)
@pytest.mark.parametrize(("f", "xi"), [(10.0, 0.0), (10.0, 0.3), (50.0, 2.0), (200.0, 0.5)])
def test_dynamic_strip_matches_independent_quadrature(soil, f, xi):
    k_max = 2.0 * np.pi * f / 200.0
    dense = np.linspace(0.0, 2.5 * k_max, int(2.5 * k_max / 0.004) + 2)  # panels ≪ pole widths
    breakpoints = np.unique(np.concatenate((dense, np.geomspace(2.5 * k_max, 2000.0, 400))))
    expected = ref.strip_compliance_by_quadrature(
        soil.surface_compliance, xi, f, WIDTH, breakpoints
    )
    assert soil.strip_compliance(xi, f, WIDTH) == pytest.approx(expected, rel=1e-5)


@pytest.mark.parametrize("soil", SOILS, ids=IDS)
def test_strip_converges_under_refinement(soil):
    xi = np.geomspace(1e-3, 50.0, 40)[None, :]
    f = np.array([0.0, 3.0, 30.0, 150.0])[:, None]
    coarse = soil.strip_compliance(xi, f, WIDTH)
    fine = soil.strip_compliance(xi, f, WIDTH, quadrature=Quadrature().refined(2.0))
    # documented: up to 2e-4 at a layered soil's mode peak (railvib.physics.soil._strip)
    assert np.max(np.abs(coarse / fine - 1.0)) < 3e-4


@pytest.fixture(scope="module", params=SOILS, ids=IDS)
def track_grid(request):
    """A track-model-like request: every frequency has its own wavenumber grid."""
    soil = request.param
    f = np.linspace(1.0, 300.0, 40)[:, None]
    scale = 1.0 + 0.5 * np.random.default_rng(3).random((40, 1))
    xi = np.geomspace(1e-3, 100.0, 2500)[None, :] * scale
    return soil, f, xi, soil.strip_stiffness(xi, f, WIDTH)


def test_strip_interpolation_matches_direct_evaluation(track_grid):
    soil, f, xi, stiffness = track_grid
    assert np.all(np.isfinite(stiffness))
    rng = np.random.default_rng(7)
    rows, columns = rng.integers(0, 40, 150), rng.integers(0, 2500, 150)
    direct = np.array(
        [soil.strip_stiffness(xi[i, j], f[i, 0], WIDTH) for i, j in zip(rows, columns, strict=True)]
    )
    error = np.abs(stiffness[rows, columns] / direct - 1.0)
    assert np.max(error) < 1e-3  # documented: below 1e-3 (the brief's bound is 0.5 %)


def test_strip_static_limits_and_line_load():
    soil = HalfSpace(shear_wave_velocity=200.0)
    # ξ = 0 (a 2-D line load) is finite at f > 0 and continuous
    at_zero = soil.strip_compliance(0.0, 10.0, WIDTH)
    near_zero = soil.strip_compliance(1e-5, 10.0, WIDTH)
    assert np.isfinite(at_zero) and at_zero == pytest.approx(near_zero, rel=1e-6)
    # low frequency tends to the static strip
    assert soil.strip_compliance(1.0, 0.005, WIDTH) == pytest.approx(
        soil.strip_compliance(1.0, 0.0, WIDTH), rel=1e-4
    )
    with pytest.raises(ValueError, match="xi = 0 rad/m and f = 0 Hz"):
        soil.strip_compliance(np.array([0.0, 1.0]), 0.0, WIDTH)
    with pytest.raises(ValueError, match="width must lie in"):
        soil.strip_stiffness(1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="xi must lie in"):
        soil.strip_stiffness(-1.0, 1.0, 1.0)
    assert soil.strip_stiffness(0.5, 20.0, WIDTH) == pytest.approx(
        1.0 / soil.strip_compliance(0.5, 20.0, WIDTH), rel=1e-14
    )


def test_layered_static_strip_between_its_two_halfspaces():
    soil = site_w()
    top = HalfSpace(shear_wave_velocity=270.0)
    base = HalfSpace(shear_wave_velocity=1000.0)
    xi = np.array([1e-3, 0.01, 0.1, 1.0, 10.0])
    layered = np.abs(soil.strip_compliance(xi, 0.0, WIDTH))
    assert np.all(layered[:3] < 0.9 * np.abs(top.strip_compliance(xi[:3], 0.0, WIDTH)))
    assert np.all(layered > np.abs(base.strip_compliance(xi, 0.0, WIDTH)))
    # wavelengths far below the layer thickness only see the layer (e^{−2ξh} < 1e-9)
    assert np.allclose(layered[3:], np.abs(top.strip_compliance(xi[3:], 0.0, WIDTH)), rtol=1e-6)


@pytest.mark.parametrize("soil", SOILS, ids=IDS)
def test_winkler_fit(soil):
    stiffness, damping = soil.winkler_fit(WIDTH, 0.5)
    assert stiffness == pytest.approx(soil.strip_stiffness(0.5, 0.0, WIDTH).real, rel=1e-14)
    assert damping > 0.0
    # c_W solves the normal equation of the least-squares fit Im k_S = ω c_W on 2–80 Hz
    f = np.linspace(2.0, 80.0, 40)
    omega = 2.0 * np.pi * f
    imaginary = soil.strip_stiffness(0.5, f, WIDTH).imag
    assert np.sum(omega * (imaginary - omega * damping)) == pytest.approx(
        0.0, abs=1e-9 * np.sum(np.abs(omega * imaginary))
    )
    # the order of a strip's radiation dashpot ρ v_P b (a plane P wave under a wide strip)
    dashpot = 2000.0 * 2.0 * 200.0 * WIDTH
    assert 0.5 * dashpot < damping < 2.0 * dashpot


def test_winkler_fit_arguments():
    soil = HalfSpace(shear_wave_velocity=200.0)
    with pytest.raises(ValueError, match="wavenumber must lie in"):
        soil.winkler_fit(WIDTH, 0.0)
    with pytest.raises(ValueError, match="f_low < f_high"):
        soil.winkler_fit(WIDTH, 1.0, (80.0, 2.0))
    with pytest.raises(ValueError, match="f_range must be a pair"):
        soil.winkler_fit(WIDTH, 1.0, 5.0)
    with pytest.raises(ValueError, match="f_range\\[0\\] must lie in"):
        soil.winkler_fit(WIDTH, 1.0, (0.0, 5.0))


@pytest.mark.parametrize("damping", [0.025, 0.005])
def test_windowed_remainder_matches_direct_evaluation(damping):
    """The layered remainder, evaluated at the fine nodes only in each frequency's pole window
    and interpolated from a 2 % grid elsewhere, equals direct evaluation at every node to
    1e-6 of the column's largest value (the documented bound)."""
    from railvib.physics.soil import DEFAULT_QUADRATURE
    from railvib.physics.soil import _strip as strip
    from railvib.physics.soil._spectral import taper

    soil = LayeredSoil(
        layers=(Layer(thickness=4.0, shear_wave_velocity=125.0, damping=damping),),
        halfspace=HalfSpace(shear_wave_velocity=350.0, damping=damping),
    )
    model = soil._spectral_model(2.0 * np.pi * np.geomspace(0.9, 280.0, 25))
    rows = strip.table_nodes(1e-4, 100.0, model, DEFAULT_QUADRATURE)
    nodes = strip.strip_nodes(model, rows, DEFAULT_QUADRATURE)
    limits = model.remainder_cutoff(DEFAULT_QUADRATURE.truncation)
    every = np.arange(model.omega.size)
    windowed = strip._remainder_columns(model, nodes, limits, every)
    xi = nodes[:, None]
    direct = model.remainder(xi, every) * taper(xi / limits[None, :])
    scale = np.max(np.abs(direct), axis=0)
    assert np.all(np.isfinite(windowed))
    assert np.max(np.abs(windowed - direct) / scale) < 1e-6


def test_chebyshev_values_below_the_window_equal_evaluation():
    """Below 0.8 ω/v_P,max (on the 2^(k/8) ladder) the strip's tabulation takes the values it
    would evaluate from a 24-point Chebyshev interpolant in ξ²: against the same tabulation
    evaluating them (low_points=0), the remainder changes by less than 1e-13 of each column's
    largest value, and fewer H_zz values are computed."""
    import dataclasses

    from soil_counting import counted_pairs

    from railvib.physics.soil import DEFAULT_QUADRATURE
    from railvib.physics.soil import _spectral as spectral
    from railvib.physics.soil import _strip as strip

    soil = LayeredSoil(
        layers=(Layer(thickness=11.0, shear_wave_velocity=270.0),),
        halfspace=HalfSpace(shear_wave_velocity=1000.0),
    )
    model = soil._spectral_model(2.0 * np.pi * np.geomspace(0.9, 280.0, 40))
    rows = strip.table_nodes(1e-4, 100.0, model, DEFAULT_QUADRATURE)
    nodes = strip.strip_nodes(model, rows, DEFAULT_QUADRATURE)
    limits = model.remainder_cutoff(DEFAULT_QUADRATURE.truncation)
    every = np.arange(model.omega.size)
    below = strip.pole_band(model)[0]
    counted, tables = [], []
    evaluated = dataclasses.replace(spectral.STRIP_SMOOTHING, low_points=0)
    for smoothing in (spectral.STRIP_SMOOTHING, evaluated):
        with counted_pairs() as count:
            tables.append(
                spectral.tabulate_remainder(
                    model, nodes, limits, every, direct_below=below, smoothing=smoothing
                )
            )
        counted.append(count[0])
    chebyshev, direct = tables
    scale = np.max(np.abs(direct), axis=0)
    assert np.max(np.abs(chebyshev - direct) / scale) < 1e-13
    assert counted[0] < 0.8 * counted[1]


def test_strip_columns_evicted_by_a_later_call_are_recomputed(monkeypatch):
    """Issue 29 item 3: on site W at Quadrature().refined(4), predict's ξ_y = 0 strip call was
    NaN at 163–218 Hz after the track's strip calls. The remainder's cached columns of the
    earlier calls were found by a membership test, then evicted from the bounded cache by the
    new columns of the same call before they were read (read back as None, i.e. NaN). The same
    sequence here, with the cache bound just above what the track's calls left in it."""
    from railvib import clear_caches
    from railvib.physics.soil import transfer_cache

    soil = site_w()
    f = np.geomspace(0.89125094, 281.83829313, 401)  # predict's grid frequencies
    xi = np.geomspace(1e-3, 30.0, 300)[None, :]  # a track's wavenumbers at every frequency
    clear_caches()
    alone = soil.strip_compliance(np.zeros(f.size), f, WIDTH)
    clear_caches()
    for chunk in (f[256:320:2], f[320:384:2]):  # two of the track's chunks, high frequencies
        soil.strip_compliance(xi, chunk[:, None], WIDTH)
    monkeypatch.setattr(transfer_cache, "max_bytes", transfer_cache.nbytes + 1e6)
    after = soil.strip_compliance(np.zeros(f.size), f, WIDTH)
    monkeypatch.undo()
    clear_caches()
    assert np.all(np.isfinite(after))
    assert np.array_equal(after, alone)


def test_tabulated_strip_kernels_equal_their_closed_forms():
    """S, G3, G5 interpolated from their table (ln eta, step 1/512) are within 2e-10 of the
    closed forms at arguments between the table's nodes, across and beyond its range (where
    the closed forms are evaluated), for scalars and arrays alike; within 3e-11 from eta = 0.01
    up (below it the closed forms' own terms cancel)."""
    from railvib.physics.soil._kernels import evaluate_strip_kernels, strip_kernels

    rng = np.random.default_rng(7)
    eta = np.exp(rng.uniform(np.log(1e-11), np.log(1e8), 200_000)).reshape(400, 500)
    away = eta >= 0.01
    for tabulated, direct in zip(strip_kernels(eta), evaluate_strip_kernels(eta), strict=True):
        assert tabulated.shape == eta.shape
        error = np.abs(tabulated / direct - 1.0)
        assert np.max(error) < 2e-10
        assert np.max(error[away]) < 3e-11
    scalar = strip_kernels(np.float64(2.0))
    assert all(np.ndim(v) == 0 for v in scalar)
    assert np.allclose(scalar, evaluate_strip_kernels(2.0), rtol=1e-10, atol=0.0)
