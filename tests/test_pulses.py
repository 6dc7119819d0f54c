"""Axle pulses: filter statistics, the closed-form expectation against the stochastic simulation."""

import numpy as np
import pytest

from railvib.physics.pulses import (
    ExcitationPoints,
    filter_statistics,
    paper_filter,
    scattered_energy_density,
    scattered_realisations,
)

SPEED = 160 / 3.6


def test_excitation_points_follow_the_paper():
    points = ExcitationPoints()
    assert points.spacing == 0.6
    assert points.positions[0] == pytest.approx(-points.positions[-1])
    assert np.all(np.abs(points.positions) <= 50.0)
    assert points.count == 167  # the paper: n = 168 points on 100 m
    assert points.window[points.count // 2] == 1.0
    assert np.all(points.window[[0, -1]] < 1e-3)


def test_paper_filter_cut_off_scales_with_speed_and_stiffness():
    h = paper_filter(SPEED)
    assert abs(h(np.array(13.0), np.array(1.0))) == pytest.approx(0.5)
    assert abs(paper_filter(SPEED / 2)(np.array(6.5), np.array(1.0))) == pytest.approx(0.5)
    assert abs(h(np.array(13.0 * 2**0.25), np.array(2.0))) == pytest.approx(0.5)


def test_filter_statistics_match_sampling_and_refinement():
    h = paper_filter(SPEED)
    f = np.linspace(1.0, 100.0, 60)
    mean, variance = filter_statistics(h, f, 0.5)
    fine_mean, fine_variance = filter_statistics(h, f, 0.5, nodes=192)
    np.testing.assert_allclose(mean, fine_mean, rtol=1e-12)
    np.testing.assert_allclose(variance, fine_variance, rtol=1e-5, atol=1e-16)
    rng = np.random.default_rng(3)
    scale = 1.0 + 0.5 * rng.uniform(-1, 1, size=(200_000, 1))
    samples = h(f[None, :], scale)
    np.testing.assert_allclose(mean, samples.mean(axis=0), atol=3e-3)
    np.testing.assert_allclose(variance, samples.var(axis=0), atol=2e-3)
    zero_mean, zero_variance = filter_statistics(h, f, 0.0)
    np.testing.assert_allclose(zero_mean, h(f, np.ones(1)))
    assert np.all(zero_variance == 0.0)


def test_bad_scatter_is_refused():
    with pytest.raises(ValueError, match=r"stiffness_scatter must lie in \[0, 1\)"):
        filter_statistics(paper_filter(SPEED), np.ones(3), 1.0)


def test_expected_scattered_energy_equals_realisation_average():
    # any transfer table will do: the identity E|Σ c_j δ_j|² = σ² Σ |c_j|² is pure statistics
    rng = np.random.default_rng(11)
    points = ExcitationPoints(spacing=0.6, length=12.0)
    f = np.array([5.0, 12.0, 20.0, 31.5])
    transfer = rng.normal(size=(2, points.count, f.size)) + 1j * rng.normal(
        size=(2, points.count, f.size)
    )
    h = paper_filter(SPEED)
    mean, variance = filter_statistics(h, f, 0.5)
    expected = scattered_energy_density(transfer, variance, f, points, axle_load=1e5, speed=SPEED)
    realisations = scattered_realisations(
        transfer,
        h,
        mean,
        f,
        points,
        scatter=0.5,
        realisations=20_000,
        rng=np.random.default_rng(5),
        axle_load=1e5,
        speed=SPEED,
    )
    simulated = np.mean(np.abs(realisations) ** 2, axis=0)
    # relative standard error of a mean of |.|^2 over 20000 nearly Gaussian samples: ~0.7 %
    np.testing.assert_allclose(simulated, expected, rtol=0.04)
    assert np.abs(np.mean(realisations, axis=0)).max() < 0.05 * np.sqrt(expected).max()


def test_realisations_are_reproducible_for_a_seed():
    points = ExcitationPoints(length=6.0)
    f = np.array([10.0, 20.0])
    transfer = np.ones((1, points.count, f.size), dtype=complex)
    h = paper_filter(SPEED)
    mean, _ = filter_statistics(h, f, 0.3)

    def run(seed):
        return scattered_realisations(
            transfer,
            h,
            mean,
            f,
            points,
            scatter=0.3,
            realisations=4,
            rng=np.random.default_rng(seed),
            axle_load=1e5,
            speed=SPEED,
        )

    np.testing.assert_array_equal(run(1), run(1))
    assert not np.allclose(run(1), run(2))


def test_filter_table_interpolates_the_filter():
    from railvib.physics.pulses import FilterTable

    h = paper_filter(SPEED)
    f = np.geomspace(1.0, 250.0, 80)
    table = FilterTable.build(h, f, 0.5)
    rand = np.random.default_rng(2).uniform(-1, 1, size=(7, 11))
    interpolated = table.interpolate(rand, slice(None))
    exact = h(f[:, None, None], 1.0 + 0.5 * rand[None, :, :])
    assert np.max(np.abs(interpolated - exact)) < 2e-5


def test_scattered_spectra_of_the_drawn_supports_are_the_realisations(monkeypatch):
    """scattered_realisations draws rand_rj, then scattered_spectra; taken in chunks of
    frequencies (here 20 per chunk) the numbers are those of one pass."""
    import railvib.physics.pulses as pulses

    points = ExcitationPoints(length=12.0)
    f = np.linspace(2.0, 60.0, 50)
    rng = np.random.default_rng(4)
    shape = (2, points.count, f.size)
    transfer = rng.normal(size=shape) + 1j * rng.normal(size=shape)
    h = paper_filter(SPEED)
    mean, _ = filter_statistics(h, f, 0.4)
    options = dict(axle_load=1e5, speed=SPEED)
    drawn = scattered_realisations(
        transfer, h, mean, f, points, scatter=0.4, realisations=3, rng=np.random.default_rng(8),
        **options,
    )  # fmt: skip
    rand = np.random.default_rng(8).uniform(-1.0, 1.0, size=(3, points.count))
    table = pulses.FilterTable.build(h, f, 0.4)

    def deviation(part):
        return table.interpolate(rand, part) - mean[part, None, None]

    options.update(realisations=3)
    np.testing.assert_array_equal(
        pulses.scattered_spectra(transfer, deviation, f, points, **options), drawn
    )
    monkeypatch.setattr(pulses, "_SCATTERED_CHUNK", 20 * 3 * points.count)
    np.testing.assert_array_equal(
        pulses.scattered_spectra(transfer, deviation, f, points, **options), drawn
    )


def test_filter_statistics_in_chunks_equal_one_pass(monkeypatch):
    import railvib.physics.pulses as pulses

    h = paper_filter(SPEED)
    f = np.linspace(0.5, 250.0, 1001)
    mean, variance = pulses._filter_statistics(h, f, 0.5)
    monkeypatch.setattr(pulses, "_STATISTICS_CHUNK", 300)
    chunked_mean, chunked_variance = pulses._filter_statistics(h, f, 0.5)
    # the same numbers but for the rounding of the quadrature's matrix product
    np.testing.assert_allclose(chunked_mean, mean, rtol=1e-14, atol=0)
    np.testing.assert_allclose(chunked_variance, variance, rtol=1e-13, atol=1e-16 * variance.max())


@pytest.mark.parametrize("kind", ["paper", "track"])
def test_the_log_frequency_filter_reproduces_the_filter_on_the_lines(kind):
    """Splines in log f on nodes 1.01 apart: μ, σ² and the deviations of a drawn support within
    1e-6 of their largest values of those on every line (a slow train's 28 000 lines; the
    track's filter of the standard scenario at 1 m/s, the paper's at 160 km/h)."""
    import railvib
    from railvib.physics.pulses import FilterTable, LogFrequencyFilter, _filter_statistics
    from railvib.physics.track_response import support_filter

    if kind == "paper":
        h = paper_filter(SPEED)
    else:
        scenario = railvib.load_scenario("standard")

        def h(f, scale):
            return support_filter(scenario.track, scenario.soil, f, 1.0, support_scale=scale)

    f = np.arange(1, 28_001) * 0.01  # 0.01 to 280 Hz
    smooth = LogFrequencyFilter.build(h, f[0], f[-1], 0.5)
    assert smooth.nodes.size == LogFrequencyFilter.node_count(f[0], f[-1]) < f.size / 25
    mean, variance = _filter_statistics(h, f, 0.5)
    spline_mean, spline_variance = smooth.statistics(f)
    assert np.max(np.abs(spline_mean - mean)) < 1e-6 * np.max(np.abs(mean))
    assert np.max(np.abs(spline_variance - variance)) < 1e-6 * np.max(variance)
    rand = np.random.default_rng(6).uniform(-1.0, 1.0, size=(2, 30))
    exact = FilterTable.build(h, f, 0.5).interpolate(rand, slice(None)) - mean[:, None, None]
    interpolated = smooth.deviation(rand)(f)
    assert interpolated.shape == exact.shape == (f.size, 2, 30)
    assert np.max(np.abs(interpolated - exact)) < 1e-6 * np.max(np.abs(exact))


# ----------------------------------------------------------------------------------------------
# The moving load's quasi-static transfer (formula of Ĥ_S / v_T): its quadrature
# ----------------------------------------------------------------------------------------------
def _moving(soil, x, f, speed, monkeypatch=None, rules=None):
    import railvib.physics.pulses as pulses

    if rules is not None:
        monkeypatch.setattr(pulses, "_MOVING_LOAD_RULES", rules)
    return pulses._moving_load_transfer.__wrapped__(soil, x, f, speed)  # the kernel, uncached


@pytest.mark.parametrize("speed", [30.0, 60.0])
def test_moving_load_transfer_converges_under_4x_refinement(speed, monkeypatch):
    from railvib.physics.soil import HalfSpace, Layer, LayeredSoil

    soil = LayeredSoil(
        layers=(Layer(thickness=4.0, shear_wave_velocity=180.0),),
        halfspace=HalfSpace(shear_wave_velocity=400.0),
    )
    x = np.array([3.0, 10.0, 30.0])
    f = np.geomspace(1.0, 250.0, 60)
    adaptive = _moving(soil, x, f, speed)
    fine = _moving(soil, x, f, speed, monkeypatch, rules=(1280,))  # every frequency 4x finer
    live = np.abs(fine) > 1e-12 * np.abs(fine).max()
    assert np.count_nonzero(live) > 60
    assert np.max(np.abs(adaptive[live] / fine[live] - 1.0)) < 1e-6
    assert np.all(adaptive[~live] == 0.0)


def test_moving_load_transfer_is_the_track_fourier_transform_of_the_point_load():
    """Ĥ_S(x, ξ) = ∫ H_S(sqrt(x² + y²)) e^{−iξy} dy, here by the trapezoidal rule over y with
    a smooth window (the integrand decays and oscillates: the window's error is negligible)."""
    from railvib.physics.soil import HalfSpace

    soil = HalfSpace(shear_wave_velocity=200.0)
    x, speed = 5.0, 60.0
    f = np.array([4.0, 8.0])
    xi = 2.0 * np.pi * f / speed
    y = np.arange(0.0, 1500.0, 0.1)
    transfer = soil.point_load_transfer(np.sqrt(x**2 + y[:, None] ** 2), f[None, :])
    window = np.where(y < 1000.0, 1.0, np.cos(0.5 * np.pi * (y - 1000.0) / 500.0) ** 2)
    weights = np.full(y.shape, 0.1)
    weights[0] = 0.05  # the even integrand: 2 ∫_0^∞, trapezoidal
    spatial = 2.0 * np.sum((weights * window)[:, None] * transfer * np.cos(xi * y[:, None]), 0)
    model = _moving(soil, np.array([x]), f, speed)[0] * speed
    np.testing.assert_allclose(model, spatial, rtol=2e-3)


def test_the_filter_variance_does_not_cancel_where_the_filter_hardly_varies():
    """σ² = E|H_F − μ|² directly: at 1 Hz the track filter of site W at 160 km/h is 1 − 1e-5 and
    its variance over the random support 2.4e-12, which E|H_F|² − |μ|² gave to 3.5e-4 only
    (cancellation). Against the same quadrature of the deviations in extended precision (the
    filter's values from the same function), to 1e-9."""
    import railvib
    from railvib.physics.pulses import _filter_statistics
    from railvib.physics.track_response import support_filter

    scenario = railvib.load_scenario("site_w")

    def h(f, scale):
        return support_filter(
            scenario.track, scenario.soil, f, SPEED, support_scale=scale, support="winkler"
        )

    f = np.geomspace(0.9, 5.0, 12)
    _, variance = _filter_statistics(h, f, 0.5, 48)
    r, w = np.polynomial.legendre.leggauss(48)
    values = h(f[None, :], (1.0 + 0.5 * r)[:, None]).astype(np.clongdouble)
    weights = 0.5 * w.astype(np.longdouble)
    mean = weights @ values
    exact = weights @ np.abs(values - mean) ** 2
    np.testing.assert_allclose(variance, exact.astype(float), rtol=1e-9)
    assert np.max(np.abs(values[:, 0] - 1.0)) < 1e-3  # the regime where the difference cancels
