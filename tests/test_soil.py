"""Soil: materials, H_zz, point-load transfer functions (paper Appendix A, A1)."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
from reference import soil_analytic as ref

import railvib
from railvib.physics.soil import HalfSpace, Layer, LayeredSoil, Quadrature
from railvib.physics.soil._layered import layered_stiffness

NU = 1.0 / 3.0


def site_w(damping: float = 0.025) -> LayeredSoil:
    """Site W of the paper: 11 m at 270 m/s over a half-space of 1000 m/s."""
    return LayeredSoil(
        layers=(Layer(thickness=11.0, shear_wave_velocity=270.0, damping=damping),),
        halfspace=HalfSpace(shear_wave_velocity=1000.0, damping=damping),
    )


# --------------------------------------------------------------------------- construction
@pytest.mark.parametrize(
    ("field", "value", "fragment"),
    [
        ("shear_wave_velocity", 0.0, "shear_wave_velocity must lie in (0, inf)"),
        ("shear_wave_velocity", -5.0, "shear_wave_velocity"),
        ("poisson_ratio", 0.5, "poisson_ratio must lie in [0, 0.5)"),
        ("poisson_ratio", -0.1, "poisson_ratio"),
        ("density", 0.0, "density must lie in (0, inf)"),
        ("damping", 0.5, "damping must lie in [0, 0.5)"),
        ("damping", -0.01, "damping"),
        ("damping", float("nan"), "damping must be a real number"),
    ],
)
def test_halfspace_validation_names_argument(field, value, fragment):
    arguments = {"shear_wave_velocity": 200.0, field: value}
    with pytest.raises(ValueError, match=re.escape(fragment)):
        HalfSpace(**arguments)


def test_layer_and_layered_validation():
    with pytest.raises(ValueError, match="thickness must lie in"):
        Layer(thickness=0.0, shear_wave_velocity=200.0)
    with pytest.raises(ValueError, match="layers\\[1\\] must be a Layer"):
        LayeredSoil(
            layers=(Layer(thickness=1.0, shear_wave_velocity=100.0), 3.0),
            halfspace=HalfSpace(shear_wave_velocity=200.0),
        )
    with pytest.raises(ValueError, match="halfspace must be a HalfSpace"):
        LayeredSoil(layers=(), halfspace=Layer(thickness=1.0, shear_wave_velocity=100.0))
    with pytest.raises(ValueError, match="layers must be a sequence of Layer"):
        LayeredSoil(
            layers=Layer(thickness=1.0, shear_wave_velocity=100.0),
            halfspace=HalfSpace(shear_wave_velocity=200.0),
        )
    with pytest.raises(TypeError):
        HalfSpace(200.0)  # keyword-only


def test_frozen_hashable_and_layers_stored_as_tuple():
    soil = LayeredSoil(
        layers=[Layer(thickness=2.0, shear_wave_velocity=150.0)],
        halfspace=HalfSpace(shear_wave_velocity=300.0),
    )
    assert isinstance(soil.layers, tuple)
    same = LayeredSoil(
        layers=(Layer(thickness=2.0, shear_wave_velocity=150.0),),
        halfspace=HalfSpace(shear_wave_velocity=300.0),
    )
    assert soil == same and hash(soil) == hash(same)
    with pytest.raises(dataclasses.FrozenInstanceError):
        soil.halfspace = HalfSpace(shear_wave_velocity=100.0)
    assert len({HalfSpace(shear_wave_velocity=200.0), HalfSpace(shear_wave_velocity=200.0)}) == 1


def test_material_properties():
    soil = HalfSpace(shear_wave_velocity=200.0, density=1800.0)
    assert soil.shear_modulus == pytest.approx(1800.0 * 200.0**2)
    assert soil.compressional_wave_velocity == pytest.approx(400.0)  # ν = 1/3: v_P = 2 v_S
    assert soil.rayleigh_wave_velocity / 200.0 == pytest.approx(ref.rayleigh_ratio(NU), rel=1e-12)
    assert ref.rayleigh_ratio(NU) == pytest.approx(0.9325, abs=1e-4)
    for nu in (0.0, 0.25, 0.45):
        value = HalfSpace(shear_wave_velocity=100.0, poisson_ratio=nu).rayleigh_wave_velocity
        assert value / 100.0 == pytest.approx(ref.rayleigh_ratio(nu), rel=1e-12)


# --------------------------------------------------------------------------- H_zz
def test_static_compliance_of_halfspace():
    xi = np.geomspace(1e-4, 1e4, 9)
    undamped = HalfSpace(shear_wave_velocity=200.0, damping=0.0)
    expected = (1.0 - NU) / (undamped.shear_modulus * xi)
    assert np.allclose(undamped.surface_compliance(xi, 0.0), expected, rtol=1e-13, atol=0.0)
    damped = HalfSpace(shear_wave_velocity=200.0, damping=0.05)
    complex_modulus = damped.shear_modulus * (1.0 + 0.1j)
    assert np.allclose(
        damped.surface_compliance(xi, 0.0),
        expected * undamped.shear_modulus / complex_modulus,
        rtol=1e-13,
        atol=0.0,
    )
    # low frequency tends to the static value
    low = damped.surface_compliance(xi[2:], 1e-4)  # k_S ≈ 3e-6 rad/m ≪ ξ
    assert np.allclose(low, damped.surface_compliance(xi[2:], 0.0), rtol=1e-6, atol=0.0)


def test_compliance_is_passive_and_finite():
    xi = np.concatenate(([0.0], np.geomspace(1e-4, 1e6, 400)))[:, None]
    f = np.array([0.5, 3.0, 12.0, 80.0, 300.0])[None, :]
    for soil in (HalfSpace(shear_wave_velocity=150.0), site_w()):
        h = soil.surface_compliance(xi, f)
        assert np.all(np.isfinite(h))
        assert np.all(h.imag <= 1e-12 * np.abs(h))  # exp(+iωt): energy goes into the soil


def test_layered_with_equal_layers_is_the_halfspace():
    halfspace = HalfSpace(shear_wave_velocity=180.0, poisson_ratio=0.3, damping=0.03)
    layer = Layer(thickness=3.0, shear_wave_velocity=180.0, poisson_ratio=0.3, damping=0.03)
    thick = dataclasses.replace(layer, thickness=400.0)
    soil = LayeredSoil(layers=(layer, thick), halfspace=halfspace)
    xi = np.concatenate(([0.0], np.geomspace(1e-3, 1e3, 200)))[:, None]
    f = np.array([0.0, 1.0, 20.0, 150.0])[None, :]
    xi, f = np.broadcast_arrays(xi, f)
    keep = ~((xi == 0.0) & (f == 0.0))
    assert np.allclose(
        soil.surface_compliance(xi[keep], f[keep]),
        halfspace.surface_compliance(xi[keep], f[keep]),
        rtol=1e-9,
        atol=0.0,
    )


def test_static_layer_on_rigid_base_matches_burmister():
    layer = Layer(thickness=4.0, shear_wave_velocity=150.0, damping=0.0)
    soil = LayeredSoil(layers=(layer,), halfspace=HalfSpace(shear_wave_velocity=1.5e5, damping=0.0))
    xi = np.geomspace(0.02, 20.0, 25)
    expected = ref.layer_on_rigid_base(xi, 4.0, layer.shear_modulus, NU)
    assert np.allclose(soil.surface_compliance(xi, 0.0).real, expected, rtol=1e-4, atol=0.0)


def test_stiffness_matrix_is_symmetric_and_stable_for_thick_layers():
    soil = LayeredSoil(
        layers=(
            Layer(thickness=2.0, shear_wave_velocity=120.0),
            Layer(thickness=900.0, shear_wave_velocity=250.0, poisson_ratio=0.45),
        ),
        halfspace=HalfSpace(shear_wave_velocity=600.0, poisson_ratio=0.2),
    )
    layers, halfspace = soil._media
    xi = np.geomspace(1e-3, 1e5, 300)[:, None]
    omega = 2.0 * np.pi * np.array([0.0, 2.0, 50.0, 300.0])[None, :]
    xi, omega = np.broadcast_arrays(xi, omega)
    k = layered_stiffness(xi, omega, layers, halfspace)
    for entry in k:
        assert np.all(np.isfinite(entry))
    assert np.allclose(k.b, k.c, rtol=1e-10, atol=1e-10 * np.max(np.abs(k.a)))
    # at large ξ the top layer alone counts
    top = HalfSpace(shear_wave_velocity=120.0)
    big = np.array([50.0, 500.0, 5e4])
    assert np.allclose(
        soil.surface_compliance(big, 30.0), top.surface_compliance(big, 30.0), rtol=1e-10, atol=0.0
    )


def test_vertical_wavenumber_is_the_principal_root_with_the_outgoing_branch():
    """ν = sqrt(ξ² − k²) in real arithmetic: np.sqrt's principal root to a few ulp over 450
    decades of magnitude (a² + b² overflowing above 1e154 takes hypot, without a warning);
    Im ν = +|ν| for an undamped medium inside its wavenumber (outgoing waves)."""
    import warnings

    from railvib.physics.soil._media import vertical_wavenumber

    rng = np.random.default_rng(7)
    magnitude = 10.0 ** rng.uniform(-150.0, 300.0, 4000)
    xi2 = magnitude * rng.uniform(0.0, 2.0, magnitude.size)
    k2 = magnitude * (
        rng.uniform(0.0, 2.0, magnitude.size) - 1j * rng.uniform(0, 1, magnitude.size)
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        nu = vertical_wavenumber(xi2, k2)
    expected = np.sqrt(xi2 - k2)  # Im(ξ² − k²) > 0: the principal branch has Re, Im >= 0
    assert np.all(np.isfinite(nu))
    assert np.max(np.abs(nu - expected) / np.abs(expected)) < 1e-15
    undamped = vertical_wavenumber(np.array([1.0, 4.0]), np.array([4.0 + 0j, 1.0 + 0j]))
    np.testing.assert_allclose(undamped, [np.sqrt(3.0) * 1j, np.sqrt(3.0)], rtol=1e-15)


def test_compliance_arguments():
    soil = HalfSpace(shear_wave_velocity=200.0)
    with pytest.raises(ValueError, match="xi = 0 rad/m and f = 0 Hz"):
        soil.surface_compliance([0.0, 1.0], 0.0)
    with pytest.raises(ValueError, match="xi must lie in"):
        soil.surface_compliance(-1.0, 2.0)
    with pytest.raises(ValueError, match="f must lie in"):
        soil.surface_compliance(1.0, -2.0)
    with pytest.raises(ValueError, match="must broadcast together"):
        soil.surface_compliance(np.ones(3), np.ones(4))
    assert soil.surface_compliance(np.ones((3, 1)), np.ones(4)).shape == (3, 4)


# --------------------------------------------------------------------------- point load
def test_boussinesq_limit_at_low_frequency():
    soil = HalfSpace(shear_wave_velocity=200.0, damping=0.025)
    r = np.array([0.5, 1.0, 3.0, 5.0])
    h = soil.point_load_transfer(r, 0.01)
    static = ref.boussinesq(r, soil.shear_modulus * (1.0 + 0.05j), NU)
    assert np.allclose(h, static, rtol=2e-3, atol=0.0)
    layered = site_w().point_load_transfer(r, 0.01)
    top = ref.boussinesq(r, 2000.0 * 270.0**2 * (1.0 + 0.05j), NU)
    # the stiff half-space lowers the static settlement of the layer, more so far away
    assert np.all(np.abs(layered) < np.abs(top))


def test_far_field_rayleigh_wave_undamped():
    soil = HalfSpace(shear_wave_velocity=200.0, damping=0.0)
    f = 40.0
    r = np.linspace(150.0, 400.0, 1201)
    h = soil.point_load_transfer(r, f)
    slope = np.polyfit(r, np.unwrap(np.angle(h)), 1)[0]
    velocity = 2.0 * np.pi * f / -slope
    assert velocity / 200.0 == pytest.approx(ref.rayleigh_ratio(NU), rel=5e-4)
    decay = np.polyfit(np.log(r), np.log(np.abs(h)), 1)[0]
    assert decay == pytest.approx(-0.5, abs=0.01)


def test_low_damping_attenuates_like_exp_minus_d_k_r():
    damping = 0.002
    soil = HalfSpace(shear_wave_velocity=200.0, damping=damping)
    undamped = HalfSpace(shear_wave_velocity=200.0, damping=0.0)
    f, r = 40.0, np.array([100.0, 200.0, 300.0])
    ratio = np.abs(soil.point_load_transfer(r, f) / undamped.point_load_transfer(r, f))
    k_r = 2.0 * np.pi * f / (200.0 * ref.rayleigh_ratio(NU))
    assert np.allclose(ratio, np.exp(-damping * k_r * r), rtol=0.02)


@pytest.mark.parametrize(
    "soil", [HalfSpace(shear_wave_velocity=200.0), site_w()], ids=["halfspace", "site-W"]
)
def test_point_load_converges_under_refinement(soil):
    r = np.array([3.0, 10.0, 50.0])[:, None]
    f = np.geomspace(1.0, 250.0, 40)[None, :]
    coarse = soil.point_load_transfer(r, f)
    fine = soil.point_load_transfer(r, f, quadrature=Quadrature().refined(2.0))
    assert np.max(np.abs(coarse / fine - 1.0)) < 1e-4
    assert np.all(np.isfinite(coarse))


def test_layered_equal_to_halfspace_gives_halfspace_transfer():
    halfspace = HalfSpace(shear_wave_velocity=200.0)
    soil = LayeredSoil(
        layers=(Layer(thickness=5.0, shear_wave_velocity=200.0),), halfspace=halfspace
    )
    r = np.array([3.0, 20.0, 50.0])[:, None]
    f = np.geomspace(1.0, 200.0, 30)[None, :]
    # two different routes: Rayleigh pole subtracted (half-space) or resolved (layered)
    assert np.allclose(
        soil.point_load_transfer(r, f), halfspace.point_load_transfer(r, f), rtol=1e-4, atol=0.0
    )


def test_point_load_arguments_and_broadcasting():
    soil = HalfSpace(shear_wave_velocity=200.0)
    with pytest.raises(ValueError, match="r must lie in \\(0, inf\\)"):
        soil.point_load_transfer(0.0, 10.0)
    with pytest.raises(ValueError, match="f must lie in \\(0, inf\\)"):
        soil.point_load_transfer(1.0, 0.0)
    with pytest.raises(ValueError, match="quadrature must be a Quadrature"):
        soil.point_load_transfer(1.0, 1.0, quadrature="fine")
    with pytest.raises(ValueError, match="needs damping >= 0.001"):
        site_w(damping=0.0).point_load_transfer(5.0, 10.0)
    grid = soil.point_load_transfer(np.array([[3.0], [5.0]]), np.array([10.0, 20.0, 30.0]))
    pairs = soil.point_load_transfer(np.array([3.0, 5.0]), np.array([20.0, 30.0]))
    assert grid.shape == (2, 3) and pairs.shape == (2,)
    # (other distance sets give other wavenumber grids: equal within the quadrature error)
    assert np.allclose(pairs, [grid[0, 1], grid[1, 2]], rtol=1e-5, atol=0.0)


# --------------------------------------------------------------------------- site W
@pytest.fixture(scope="module")
def site_w_transfer():
    f = np.geomspace(1.0, 100.0, 81)
    r = np.array([3.0, 5.0, 10.0, 20.0, 30.0])
    layered = site_w().point_load_transfer(r[:, None], f[None, :])
    soft = HalfSpace(shear_wave_velocity=270.0).point_load_transfer(r[:, None], f[None, :])
    return f, r, layered, soft


def test_site_w_small_low_frequency_amplitudes_and_strong_rise(site_w_transfer):
    f, r, layered, soft = site_w_transfer
    ratio = np.abs(layered / soft)
    low = f < 4.0
    # the stiff half-space keeps the low frequencies small, the more so the farther away
    assert np.all(ratio[1:, low] < 0.6)
    assert np.all(ratio[2:, low] < 0.25)
    velocity = np.abs(layered) * 2.0 * np.pi * f
    at = np.searchsorted(f, [5.0, 10.0])
    assert np.all(velocity[:, at[1]] > 3.0 * velocity[:, at[0]])  # strong rise, 5 → 10 Hz
    high = f > 40.0
    assert np.allclose(np.mean(ratio[:, high], axis=1), 1.0, atol=0.25)  # the soft layer


def test_site_w_moderate_resonance_near_12_hz(site_w_transfer):
    f, r, layered, soft = site_w_transfer
    ratio = np.abs(layered / soft)
    band = (f > 6.0) & (f < 30.0)
    peaks = f[band][np.argmax(ratio[:, band], axis=1)]
    # the model's layer resonance: between the S (v_S1/4h = 6.1 Hz) and P (v_P1/4h = 12.3 Hz)
    # resonances, at 10–13 Hz; the paper: "a moderate resonance at 12.5 Hz"
    assert np.all((peaks > 9.5) & (peaks < 14.0))
    assert np.all(ratio[2:, band].max(axis=1) < 4.0)  # moderate, amplification 2–3
    assert np.all(ratio[2:, band].max(axis=1) > 1.5)


# --------------------------------------------------------------------------- dispersion (Fig. A1)
@pytest.fixture(scope="module")
def figure_a1():
    soil = LayeredSoil(
        layers=(Layer(thickness=4.0, shear_wave_velocity=125.0),),
        halfspace=HalfSpace(shear_wave_velocity=350.0),
    )
    f = np.geomspace(2.0, 100.0, 41)
    r = np.array([4.0, 8.0, 16.0, 32.0, 64.0])
    exact = soil.point_load_transfer(r[:, None], f[None, :])
    approximate = soil.dispersion_approximation(r[:, None], f[None, :])
    return soil, f, r, exact, approximate


def test_fundamental_mode_tends_to_the_rayleigh_velocities(figure_a1):
    soil = figure_a1[0]
    c = soil.fundamental_mode_velocity(np.array([0.2, 200.0]))
    ratio = ref.rayleigh_ratio(NU)
    assert c[0] == pytest.approx(350.0 * ratio, rel=0.01)
    assert c[1] == pytest.approx(125.0 * ratio, rel=1e-4)
    v = soil.equivalent_velocity(np.geomspace(0.5, 200.0, 30))
    assert np.all(np.diff(v) < 1e-9)  # normal dispersion: slower as the wavelength shrinks
    assert np.all((v > 124.0) & (v < 351.0))


def test_dispersion_approximation_holds_at_low_and_high_frequencies(figure_a1):
    _, f, r, exact, approximate = figure_a1
    ratio = np.abs(approximate / exact)
    assert np.all(np.isfinite(approximate))
    low, high = f < 4.0, f > 40.0
    # the approximation follows the stiff half-space at long and the soft layer at short waves
    assert np.all(np.abs(np.log(ratio[2:, low])) < np.log(1.3))
    mean = np.exp(np.mean(np.log(ratio[:, high]), axis=1))  # geometric mean over 40–100 Hz
    assert np.all(np.abs(np.log(mean[:4])) < np.log(1.3))
    assert np.abs(np.log(mean[4])) < np.log(1.6)  # at 64 m higher modes interfere
    # documented difference: around the layer resonance (8–15 Hz here) the phase velocity alone
    # misses the amplification of the slow fundamental mode; the approximation is lower there
    middle = (f > 8.0) & (f < 15.0)
    assert np.all(ratio[:, middle] < 1.0)


def test_point_load_tables_of_nearby_distance_sets_share_their_grid():
    """Tables for distance sets whose largest distances round to the same 2^(k/2) m share the
    distance-independent part of the integral; a value does not depend on the set it is
    computed in beyond the quadrature's accuracy (1e-5)."""
    from railvib.base.memo import CACHE
    from railvib.physics.soil._hankel import snapped_radius

    soil = LayeredSoil(
        layers=(Layer(thickness=6.0, shear_wave_velocity=210.0),),
        halfspace=HalfSpace(shear_wave_velocity=500.0),
    )
    f = np.linspace(2.0, 120.0, 40)
    assert snapped_radius(16.5) == snapped_radius(22.5) == 2.0**4.5
    assert snapped_radius(16.0) == 16.0 and snapped_radius(50.8) == snapped_radius(58.1) == 64.0
    railvib.clear_caches()
    together = soil.point_load_transfer(np.array([3.0, 21.0])[:, None], f[None, :])
    alone = soil.point_load_transfer(np.array([[22.5], [21.0]]), f[None, :])
    grids = [k for k in CACHE._entries if isinstance(k, str) and k.startswith("point_integr")]
    assert len(grids) == 1
    np.testing.assert_allclose(alone[1], together[1], rtol=1e-12)  # same grid: same numbers
    other = soil.point_load_transfer(np.array([[21.0], [40.0]]), f[None, :])  # another grid
    assert np.max(np.abs(other[0] / together[1] - 1.0)) < 1e-5


@pytest.mark.parametrize("thickness", [3.0, 11.0])
def test_interpolated_point_integrand_matches_evaluation_at_every_node(thickness):
    """Outside each frequency's pole window the point-load remainder is interpolated
    (POINT_SMOOTHING); against evaluating H_zz at every node of the same grid (the route of
    ``smoothing=None``), H_S agrees to 5e-10 at 3–64 m and 0.3–282 Hz for a thin and a thick
    layer over a stiff half-space, and that route needs at least 3 times as many H_zz values."""
    from soil_counting import counted_pairs

    from railvib.physics.soil import DEFAULT_QUADRATURE, _hankel

    soil = LayeredSoil(
        layers=(Layer(thickness=thickness, shear_wave_velocity=270.0),),
        halfspace=HalfSpace(shear_wave_velocity=1000.0),
    )
    f = np.concatenate((np.arange(1, 846, 7) / 3.0, [282.0]))
    model = soil._spectral_model(2.0 * np.pi * f)
    r = np.array([3.0, 10.0, 30.0, 45.0, 64.0])
    counted, tables = [], []
    for smoothing in (None, _hankel.POINT_SMOOTHING):
        with counted_pairs() as count:
            integrands = _hankel.remainder_integrands(model, DEFAULT_QUADRATURE, 64.0, smoothing)
        counted.append(count[0])
        tables.append(_hankel.point_load_table(model, r, DEFAULT_QUADRATURE, integrands))
    direct, smoothed = tables
    assert np.all(np.isfinite(smoothed))
    assert np.max(np.abs(smoothed / direct - 1.0)) < 5e-10
    assert counted[0] > 3 * counted[1]
