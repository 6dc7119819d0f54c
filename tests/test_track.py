"""Track model: closed forms of a beam on Winkler soil, chain condensation, convergence."""

import math

import numpy as np
import pytest
from reference import beam_on_winkler as ref

import railvib
from railvib.base.numerics import WavenumberQuadrature
from railvib.physics.track import chain_response

EI = 1.28e7  # N m^2, two UIC 60 rails
MASS = 120.0  # kg/m
K = 1.46e8  # N/m^2
C = 2.0e5  # N s/m^2
SPEED = 160 / 3.6


@pytest.fixture
def beam():
    return railvib.single_beam_track(bending_stiffness=EI, mass=MASS)


@pytest.fixture
def winkler():
    return railvib.WinklerSupport(stiffness=K, damping=C)


def test_static_compliance_matches_point_load_on_winkler_beam(beam):
    support = railvib.WinklerSupport(stiffness=K)
    compliance = railvib.track_compliance(beam, support, 0.0)
    assert compliance.real == pytest.approx(ref.static_deflection(1.0, K, EI), rel=1e-10)
    assert railvib.static_track_stiffness(beam, support) == pytest.approx(
        2 * K / ref.decay_wavenumber(K, EI), rel=1e-10
    )


def test_dynamic_receptance_matches_residue_solution(beam, winkler):
    f = np.linspace(0.5, 300.0, 400)
    omega = 2 * np.pi * f
    expected = ref.receptance(omega, bending_stiffness=EI, mass=MASS, stiffness=K, damping=C)
    computed = railvib.track_compliance(beam, winkler, f)
    np.testing.assert_allclose(computed, expected, rtol=1e-9)


def test_weakly_damped_resonance_is_resolved(beam):
    # a small dashpot only (loss factor about 0.01 at 300 Hz): a sharp peak of the propagating
    # bending wave above the beam-on-foundation resonance, resolved to the documented 1e-4
    support = railvib.WinklerSupport(stiffness=K, damping=2e3)
    f = np.linspace(1.0, 300.0, 300)
    expected = ref.receptance(
        2 * np.pi * f, bending_stiffness=EI, mass=MASS, stiffness=K, damping=2e3
    )
    np.testing.assert_allclose(railvib.track_compliance(beam, support, f), expected, rtol=1e-4)


def test_filter_of_single_beam_is_fourth_order_low_pass(beam, winkler):
    f = np.linspace(0.0, 100.0, 201)
    expected = ref.filter_function(2 * np.pi * f, SPEED, K, EI)
    np.testing.assert_allclose(
        railvib.support_filter(beam, winkler, f, SPEED), expected, atol=1e-14
    )


def test_stiffness_variation_long_wave_limit_is_three_quarters_of_deflection(beam):
    support = railvib.WinklerSupport(stiffness=K)
    value = railvib.stiffness_variation_filter(beam, support, 0.0, SPEED)
    assert value.real == pytest.approx(0.75 * ref.static_deflection(1.0, K, EI), rel=1e-9)


@pytest.mark.parametrize("f", [2.0, 8.0, 13.0, 20.0, 40.0, 100.0])
def test_stiffness_variation_equals_deflection_line_integral(beam, f):
    support = railvib.WinklerSupport(stiffness=K)
    computed = railvib.stiffness_variation_filter(beam, support, f, SPEED)
    expected = ref.stiffness_variation_response(2 * np.pi * f / SPEED, K, EI)
    assert computed.real == pytest.approx(expected, rel=1e-7, abs=1e-20)
    assert abs(computed.imag) < 1e-15 * abs(computed.real) + 1e-30


def test_chain_condensation_equals_dense_solve():
    rng = np.random.default_rng(7)
    bending = np.array([1.3e7, 0.0, 4.0e8, 0.0])
    mass = np.array([120.0, 560.0, 900.0, 700.0])
    kappa = np.array([1e9 * (1 + 0.2j), 1.7e8 * (1 + 0.1j), 4e9 * (1 + 0.1j)])
    track = railvib.Track(
        levels=tuple(
            railvib.Beam(name=f"l{j}", bending_stiffness=b, mass=m)
            for j, (b, m) in enumerate(zip(bending, mass, strict=True))
        ),
        couplings=tuple(
            railvib.Coupling(name=f"c{j}", stiffness=k.real, loss_factor=k.imag / k.real)
            for j, k in enumerate(kappa)
        ),
    ).reduced()
    for _ in range(20):
        omega, xi = rng.uniform(0, 2000), rng.uniform(0, 8)
        soil = rng.uniform(1e7, 1e9) * (1 + 0.3j)
        top, bottom = chain_response(track, np.array(omega), np.array(xi), np.array(soil))
        expected_top, expected_bottom = ref.dense_chain_receptance(
            bending, mass, kappa, soil, omega, xi
        )
        assert complex(top) == pytest.approx(expected_top, rel=1e-10)
        assert complex(bottom) == pytest.approx(expected_bottom, rel=1e-10)


def test_quadrature_refinement_converges_for_ballast_track(winkler):
    track = railvib.ballast_track(sleeper_pad_stiffness=20e6)
    f = np.linspace(0.0, 300.0, 151)
    coarse = railvib.track_compliance(track, winkler, f)
    fine = railvib.track_compliance(track, winkler, f, quadrature=WavenumberQuadrature().refined(4))
    np.testing.assert_allclose(coarse, fine, rtol=1e-7)
    crude = railvib.track_compliance(
        track, winkler, f, quadrature=WavenumberQuadrature(panel_width=1.0, tail_nodes=2)
    )
    assert np.max(np.abs(crude / fine - 1)) > 1e-4  # the check above can fail


def test_rigid_rail_pad_merges_rail_and_sleeper(winkler):
    rigid = railvib.ballast_track(rail_pad_stiffness=math.inf)
    assert rigid.reduced().level_count == 2
    assert railvib.ballast_track(rail_pad_stiffness=None).reduced().names == rigid.reduced().names
    with_pad = railvib.ballast_track(sleeper_pad_stiffness=40e6).reduced()
    assert with_pad.level_count == 4
    assert rigid.reduced().mass.sum() == pytest.approx(with_pad.mass.sum())
    # a rigid pad is the limit of ever stiffer pads
    f = np.array([5.0, 50.0, 200.0])
    stiff = railvib.track_compliance(railvib.ballast_track(rail_pad_stiffness=1e15), winkler, f)
    np.testing.assert_allclose(railvib.track_compliance(rigid, winkler, f), stiff, rtol=1e-5)


def test_discrete_pads_are_smeared_over_the_sleeper_distance():
    pad = railvib.Coupling.discrete(
        "pad", element_stiffness=3e8, spacing=0.6, elements_per_spacing=2, element_damping=3e4
    )
    assert pad.stiffness == pytest.approx(1e9)
    assert pad.damping == pytest.approx(1e5)
    assert pad.dynamic_stiffness(np.array(10.0)) == pytest.approx(1e9 + 1e6j)


def test_massless_track_passes_the_whole_force_to_the_soil():
    track = railvib.Track(
        levels=(
            railvib.Beam(name="rail", bending_stiffness=EI, mass=0.0),
            railvib.Beam(name="sleeper", bending_stiffness=0.0, mass=0.0),
        ),
        couplings=(railvib.Coupling(name="pad", stiffness=1e9, loss_factor=0.2),),
    )
    f = np.array([0.0, 5.0, 50.0, 250.0])
    transfer = railvib.track_force_transfer(
        track, railvib.WinklerSupport(stiffness=K, damping=C), f
    )
    np.testing.assert_allclose(transfer, 1.0, atol=1e-12)


def test_track_force_transfer_of_mass_on_spring(winkler):
    # one rigid mass level on the soil at xi = 0: F_S/F_T = k_S / (k_S - m w^2)
    track = railvib.single_beam_track(bending_stiffness=EI, mass=2000.0)
    f = np.linspace(0.0, 100.0, 51)
    omega = 2 * np.pi * f
    k_s = K + 1j * omega * C
    expected = k_s / (k_s - 2000.0 * omega**2)
    np.testing.assert_allclose(
        railvib.track_force_transfer(track, winkler, f), expected, rtol=1e-12
    )


def test_bending_stiffness_factor_scales_the_rail():
    base = railvib.ballast_track()
    stiff = railvib.ballast_track(bending_stiffness_factor=100.0)
    assert stiff.levels[0].bending_stiffness == pytest.approx(
        100 * base.levels[0].bending_stiffness
    )
    assert stiff.levels[0].mass == base.levels[0].mass
    assert "100 EI" in stiff.name


def test_results_are_finite_over_the_whole_band(winkler):
    track = railvib.ballast_track(sleeper_pad_stiffness=10e6, bending_stiffness_factor=100.0)
    f = np.linspace(0.0, 400.0, 300)
    for values in (
        railvib.track_stiffness(track, winkler, f),
        railvib.track_force_transfer(track, winkler, f),
        railvib.support_filter(track, winkler, f, 17.5),
        railvib.stiffness_variation_filter(track, winkler, f, 17.5),
    ):
        assert np.all(np.isfinite(values))


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda t, s: railvib.support_filter(t, s, [1.0], 0.0), "speed"),
        (lambda t, s: railvib.support_filter(t, s, [1.0], -3.0), "speed"),
        (lambda t, s: railvib.track_stiffness(t, s, []), "f must not be empty"),
        (lambda t, s: railvib.track_stiffness(t, s, [1.0, np.nan]), "f must be finite"),
        (lambda t, s: railvib.track_stiffness(t, s, [-1.0]), r"f must lie in \[0, inf\)"),
        (lambda t, s: railvib.track_stiffness(t, "soft", [1.0]), "soil must be"),
        (lambda t, s: railvib.track_stiffness("track", s, [1.0]), "track must be"),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(call, match, winkler):
    with pytest.raises(ValueError, match=match):
        call(railvib.ballast_track(), winkler)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rail_pad_stiffness": 0.0}, "rail pad.element_stiffness"),
        ({"sleeper_pad_stiffness": -1e6}, "sleeper pad.element_stiffness"),
        ({"bending_stiffness_factor": 0.0}, "bending_stiffness_factor"),
        ({"rail_mass": -60.0}, "rail_mass"),
        ({"ballast_poisson_ratio": 0.5}, "ballast_poisson_ratio"),
        ({"width": 0.5}, "width must exceed"),
    ],
)
def test_bad_track_parameters_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        railvib.ballast_track(**kwargs)


def test_bad_supports_are_refused():
    with pytest.raises(ValueError, match="stiffness"):
        railvib.WinklerSupport(stiffness=0.0)
    with pytest.raises(ValueError, match="damping"):
        railvib.WinklerSupport(stiffness=1e8, damping=-1.0)
    with pytest.raises(ValueError, match="top level"):
        railvib.single_beam_track(bending_stiffness=0.0, mass=100.0)


def test_support_scale_shifts_the_cut_off_by_its_fourth_root(beam):
    support = railvib.WinklerSupport(stiffness=K)
    f = np.linspace(0.0, 60.0, 121)
    scale = np.array([[0.5], [1.0], [1.5]])
    computed = railvib.support_filter(beam, support, f, SPEED, support_scale=scale)
    assert computed.shape == (3, f.size)
    for row, a in zip(computed, scale.ravel(), strict=True):
        np.testing.assert_allclose(row, ref.filter_function(2 * np.pi * f, SPEED, a * K, EI))


def test_static_quadrature_of_the_stiffness_variation_is_converged():
    support = railvib.WinklerSupport(stiffness=4.5e8, damping=2e6)
    f = np.geomspace(0.9, 282.0, 120)
    for track in (
        railvib.ballast_track(),
        railvib.ballast_track(sleeper_pad_stiffness=10e6, bending_stiffness_factor=100.0),
    ):
        for speed in (17.5, SPEED):
            default = railvib.stiffness_variation_filter(track, support, f, speed)
            fine = railvib.stiffness_variation_filter(
                track, support, f, speed, quadrature=WavenumberQuadrature().refined(2)
            )
            assert np.max(np.abs(default - fine)) < 1e-7 * np.max(np.abs(fine))


def test_cached_results_are_read_only(winkler):
    track = railvib.ballast_track()
    first = railvib.track_compliance(track, winkler, np.array([1.0, 2.0]))
    second = railvib.track_compliance(track, winkler, np.array([1.0, 2.0]))
    assert first is second
    with pytest.raises(ValueError):
        first[0] = 0.0
