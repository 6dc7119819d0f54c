"""The building's physics against what the code did not produce: closed forms and limits.

- rigid footings on a homogeneous half-space (D = 0.001): a circle's static stiffness against
  4GR/(1 − ν), |K(ω)| against Lysmer's analog; a square's against Gazetas' 4.54 G b/(1 − ν);
- floors: the first resonance of the floor centre over its walls against Leissa's plate
  frequencies (simply supported rectangle, clamped square);
- walls: a uniform column on a rigid base against f_n = (2n − 1) c/(4H);
- limits: a massless rigid building moves with the free field's footprint average; a rigid
  soil makes the foundation follow the free field;
- the room: the diffuse-field formula for a known floor velocity; the A-weighting at its
  defining frequencies (IEC 61672-1 Table E.1).
"""

import math

import numpy as np
import pytest

import railvib
from railvib.physics.building import (
    Building,
    Floor,
    Foundation,
    Plan,
    Walls,
    a_weighting,
    building_transfer,
    floor_modes,
    foundation_stiffness,
    level_offset,
    radiation_efficiency,
    room_level,
)

VS, NU, RHO = 200.0, 1.0 / 3.0, 2000.0
G = RHO * VS**2
LIGHT_SOIL = railvib.HalfSpace(shear_wave_velocity=VS, poisson_ratio=NU, density=RHO, damping=0.001)


def test_circle_static_stiffness_is_4GR_over_1_minus_nu():
    radius = 1.5
    k = foundation_stiffness(LIGHT_SOIL, [0.01], shape="circle", size=radius)
    assert abs(k[0].real / (4.0 * G * radius / (1.0 - NU)) - 1.0) < 0.02


def test_circle_dynamic_stiffness_against_lysmers_analog():
    radius = 1.0
    a0 = np.array([0.1, 0.25, 0.5, 0.75, 1.0])
    f = a0 * VS / (2.0 * np.pi * radius)
    k = foundation_stiffness(LIGHT_SOIL, f, shape="circle", size=radius)
    lysmer = 4.0 * G * radius / (1.0 - NU) + 1j * 2.0 * np.pi * f * 3.4 * radius**2 * np.sqrt(
        RHO * G
    ) / (1.0 - NU)
    np.testing.assert_array_less(np.abs(np.abs(k) / np.abs(lysmer) - 1.0), 0.10)
    # radiation damping grows with frequency, the real part falls: the analog's known trend
    assert np.all(np.diff(k.imag) > 0.0) and np.all(np.diff(k.real) < 0.0)


def test_square_static_stiffness_against_gazetas():
    half_width = 1.0
    k = foundation_stiffness(LIGHT_SOIL, [0.01], shape="square", size=half_width)
    assert abs(k[0].real / (4.54 * G * half_width / (1.0 - NU)) - 1.0) < 0.06


def _direct_compliance(lattice, table, column=0):
    """The lattice's compliance from the kernel evaluated at every (cell, mirror image) pair's
    own offset (:meth:`Lattice.offsets`): four images summed, nothing gathered."""
    from railvib.physics.building._footing import (
        _MEAN_SQUARE_DISTANCE,
        static_coefficient,
        unit_cell_integrals,
    )

    da, db = lattice.offsets()
    radius = lattice.h * np.hypot(da, db)
    radius[(da == 0) & (db == 0)] = _MEAN_SQUARE_DISTANCE * lattice.h
    kernel = (
        static_coefficient(LIGHT_SOIL) / (2.0 * np.pi) * lattice.h * unit_cell_integrals(da, db)
    )
    return (kernel + lattice.h**2 * table.at(column, radius)).sum(axis=0)


def test_the_gathered_compliance_is_the_four_mirror_images_sum():
    """The compliance gathered from the kernel on the offset grid with one axis's mirror
    images summed first equals the four images' sum evaluated pair by pair, for a strip
    footprint with fewer distinct columns than rows and the same transposed (either axis
    summed first)."""
    from railvib.physics.building._footing import (
        _MEAN_SQUARE_DISTANCE,
        Lattice,
        _offset_geometry,
        regular_table,
        static_coefficient,
    )

    i, j = np.meshgrid(np.arange(5), np.arange(9), indexing="ij")
    under = (i == 0) | (i == 4) | (j == 3) | (j == 8)  # an L of strips and a cross wall
    table = regular_table(LIGHT_SOIL, np.array([60.0]), 4.0)
    for ix, iy in ((i[under], j[under]), (j[under], i[under])):
        lattice = Lattice(0.25, ix, iy)
        geometry = _offset_geometry(lattice.ix, lattice.iy)
        a, b = geometry.offsets
        radius = lattice.h * np.hypot(a, b)
        radius[(a == 0) & (b == 0)] = _MEAN_SQUARE_DISTANCE * lattice.h
        kernel = static_coefficient(LIGHT_SOIL) / (2.0 * np.pi) * lattice.h * geometry.singular
        kernel = kernel + lattice.h**2 * table.at(0, radius)
        gathered = geometry.compliance(kernel, np.empty((lattice.cells,) * 2, dtype=complex))
        direct = _direct_compliance(lattice, table)
        np.testing.assert_allclose(gathered, direct, rtol=1e-12, atol=0.0)


def test_the_mixed_precision_solve_matches_a_double_solve_and_falls_back():
    """The footing's single-precision LU refined in double gives the double-precision answer
    (a square footing's system at 80 Hz); a system too ill-conditioned for single precision
    (a complex Hilbert matrix, condition about 1e13) is solved in double instead."""
    from railvib.physics.building._footing import Lattice, _solve, regular_table

    i, j = np.meshgrid(np.arange(12), np.arange(12), indexing="ij")
    lattice = Lattice(1.0 / 12, i.ravel(), j.ravel())
    table = regular_table(LIGHT_SOIL, np.array([80.0]), 3.0)
    compliance = _direct_compliance(lattice, table)
    exact = np.linalg.solve(compliance, np.ones(lattice.cells))
    np.testing.assert_allclose(_solve(compliance), exact, rtol=1e-11, atol=0.0)
    k = np.arange(10)
    hilbert = (1.0 + 0.1j) / (k[:, None] + k[None, :] + 1.0)
    assert np.linalg.cond(hilbert) > 1e12
    solution = _solve(hilbert)
    assert np.max(np.abs(hilbert @ solution - 1.0)) < 1e-6


def test_footing_stiffness_scales_with_size_and_modulus():
    """Static stiffness ∝ G R (dimensional analysis), a check of the whole chain of units."""
    stiff = railvib.HalfSpace(
        shear_wave_velocity=2 * VS, poisson_ratio=NU, density=RHO, damping=0.001
    )
    k1 = foundation_stiffness(LIGHT_SOIL, [0.01], shape="square", size=1.0)[0].real
    k2 = foundation_stiffness(stiff, [0.02], shape="square", size=2.0)[0].real
    assert k2 / k1 == pytest.approx(8.0, rel=2e-3)


def _building(*, floors, walls=None, foundation=None, plan=None):
    return Building(
        plan=plan or Plan(length=8.0, depth=6.0),
        foundation=foundation or Foundation(kind="strip", footing_width=0.6, thickness=0.5),
        walls=walls or Walls(cross_section=0.25, youngs_modulus=5e9, density=1800.0),
        floors=floors,
        name="test",
    )


def _peak_frequency(f, values):
    k = int(np.argmax(np.abs(values)))
    # parabola through the three points around the peak (in f): sub-grid peak position
    y = np.abs(values[k - 1 : k + 2])
    x = f[k - 1 : k + 2]
    a, b, _ = np.polyfit(x, y, 2)
    return -b / (2.0 * a)


def test_simply_supported_floor_resonance_in_the_building():
    a, b, h, e, rho, nu = 4.0, 5.0, 0.2, 30e9, 2400.0, 0.2
    floor = Floor(
        span_x=a,
        span_y=b,
        damping_ratio=0.01,
        thickness=h,
        youngs_modulus=e,
        density=rho,
        poisson_ratio=nu,
    )
    bending = e * h**3 / (12 * (1 - nu**2))
    f11 = math.pi / 2 * (1 / a**2 + 1 / b**2) * math.sqrt(bending / (rho * h))  # Leissa 4.20
    building = _building(floors=(floor,))
    f = np.linspace(0.8 * f11, 1.2 * f11, 801)
    t = building_transfer(building, LIGHT_SOIL, f, distance=20.0)
    assert _peak_frequency(f, t.floor[0] / t.wall[0]) == pytest.approx(f11, rel=0.03)


def test_clamped_square_floor_resonance_against_leissa():
    a, h, e, rho, nu = 4.5, 0.18, 30e9, 2400.0, 0.2
    floor = Floor(
        span_x=a,
        span_y=a,
        damping_ratio=0.01,
        thickness=h,
        youngs_modulus=e,
        density=rho,
        poisson_ratio=nu,
        support="clamped",
    )
    bending = e * h**3 / (12 * (1 - nu**2))
    f1 = 35.99 / a**2 * math.sqrt(bending / (rho * h)) / (2 * math.pi)  # Leissa 1969 Table 4.23
    building = _building(floors=(floor,))
    f = np.linspace(0.8 * f1, 1.2 * f1, 801)
    t = building_transfer(building, LIGHT_SOIL, f, distance=20.0)
    assert _peak_frequency(f, t.floor[0] / t.wall[0]) == pytest.approx(f1, rel=0.03)


def _weightless_floor(**plate):
    return Floor(
        span_x=4.0,
        span_y=4.0,
        damping_ratio=0.02,
        thickness=0.2,
        youngs_modulus=plate.get("youngs_modulus", 30e9),
        density=1e-6,
    )


RIGID_SOIL = railvib.HalfSpace(
    shear_wave_velocity=1e5, poisson_ratio=NU, density=RHO, damping=0.001
)


def test_wall_column_on_a_rigid_base_resonates_at_odd_quarter_waves():
    storeys, height = 4, 3.0
    walls = Walls(
        cross_section=0.3,
        youngs_modulus=3e9,
        density=1800.0,
        loss_factor=0.002,
        storey_height=height,
    )
    building = _building(floors=(_weightless_floor(),) * storeys, walls=walls)
    c = walls.wave_speed
    total = storeys * height
    f = np.linspace(10.0, 3.2 * c / (4 * total), 3000)
    t = building_transfer(building, RIGID_SOIL, f, distance=200.0)
    top = np.abs(t.wall[-1] / t.foundation)
    peaks = f[1:-1][(top[1:-1] > top[:-2]) & (top[1:-1] > top[2:])]
    expected = (2 * np.arange(1, 3) - 1) * c / (4 * total)
    np.testing.assert_allclose(peaks[:2], expected, rtol=0.01)


def test_massless_rigid_building_moves_with_the_input_motion():
    walls = Walls(cross_section=1.0, youngs_modulus=1e16, density=1e-6)
    foundation = Foundation(kind="strip", footing_width=0.6, thickness=0.5, density=1e-6)
    stiff_floor = _weightless_floor(youngs_modulus=1e18)
    building = _building(floors=(stiff_floor,) * 2, walls=walls, foundation=foundation)
    f = np.geomspace(0.5, 40.0, 30)
    t = building_transfer(building, LIGHT_SOIL, f, distance=10.0)
    np.testing.assert_allclose(t.foundation, t.input_motion, rtol=1e-6)
    np.testing.assert_allclose(t.floor, np.broadcast_to(t.input_motion, t.floor.shape), rtol=1e-5)
    # at long wavelengths the input motion is the free field's spreading √(d/x) averaged over
    # the footprint, between its values at the two outer edges
    depth = 6.0 + 0.6
    low = np.abs(t.input_motion[0])
    assert math.sqrt(10.0 / (10.0 + depth)) < low < 1.0


def test_rigid_soil_foundation_follows_the_free_field():
    building = _building(
        floors=(
            Floor(
                span_x=4.0,
                span_y=4.0,
                damping_ratio=0.03,
                thickness=0.2,
                youngs_modulus=30e9,
                density=2400.0,
            ),
        )
    )
    f = np.geomspace(1.0, 20.0, 12)
    t = building_transfer(building, RIGID_SOIL, f, distance=1000.0)  # far: spreading < 0.4 %
    np.testing.assert_allclose(t.foundation, 1.0, atol=0.01)


def test_floor_modes_sum_to_the_panel_mass():
    """Σ L_n²/m_n → M (completeness) for the simply supported panel's modes (to 1 kHz)."""
    floor = Floor(
        span_x=4.0,
        span_y=5.0,
        damping_ratio=0.03,
        thickness=0.1,
        youngs_modulus=30e9,
        density=2400.0,
    )
    modes = floor_modes(floor)
    assert 0.85 < modes.effective_mass.sum() / modes.mass <= 1.0
    # the fundamental's share is 64/π⁴ (Leissa's modal quantities of sin·sin)
    assert modes.effective_mass[0] / modes.mass == pytest.approx(64 / math.pi**4, rel=1e-12)


def test_room_level_by_the_diffuse_field_formula():
    """Above f_c, σ = 1/√(1 − f_c/f): L_p from the formula written out here."""
    floor = Floor(
        span_x=4.0,
        span_y=5.0,
        damping_ratio=0.03,
        thickness=0.2,
        youngs_modulus=30e9,
        density=2400.0,
    )
    bending = 30e9 * 0.2**3 / (12 * (1 - 0.2**2))
    fc = 343.2**2 / (2 * math.pi) * math.sqrt(2400 * 0.2 / bending)
    f = np.array([2.0 * fc, 3.0 * fc])
    v = np.array([1e-4, 2e-5])  # m/s
    area, height, reverberation = 20.0, 2.7, 0.6
    absorption = 0.161 * area * height / reverberation
    sigma = 1 / np.sqrt(1 - fc / f)
    expected = (
        20 * np.log10(v / 5e-8)
        + 10 * np.log10(sigma)
        + 10 * np.log10(4 * area / absorption)
        + 20 * np.log10(1.204 * 343.2 * 5e-8 / 2e-5)
    )
    np.testing.assert_allclose(room_level(v, floor, height, reverberation, f), expected, atol=1e-9)
    assert 20 * np.log10(1.204 * 343.2 * 5e-8 / 2e-5) == pytest.approx(0.3, abs=0.06)


def test_radiation_efficiency_rises_to_one_above_the_critical_frequency():
    floor = Floor(
        span_x=4.0,
        span_y=5.0,
        damping_ratio=0.03,
        thickness=0.2,
        youngs_modulus=30e9,
        density=2400.0,
    )
    f = np.geomspace(5.0, 5000.0, 200)
    sigma = radiation_efficiency(floor, f)
    assert np.all((sigma > 0) & (sigma <= 2.0))
    assert sigma[-1] == pytest.approx(1.0, abs=0.05)
    assert sigma[0] < 0.05


@pytest.mark.parametrize(
    "frequency, weight",  # IEC 61672-1:2013 Table E.1 (nominal frequencies' exact values)
    [(10.0, -70.4), (31.5, -39.4), (63.0, -26.2), (125.0, -16.1), (250.0, -8.6), (1000.0, 0.0)],
)
def test_a_weighting_at_the_standards_frequencies(frequency, weight):
    exact = 1000.0 * 10 ** (0.1 * round(10 * math.log10(frequency / 1000.0)))
    assert a_weighting(exact) == pytest.approx(weight, abs=0.1)


def test_level_offset_is_finite_for_a_measured_floor():
    floor = Floor(
        span_x=4.0, span_y=4.0, damping_ratio=0.03, natural_frequency=18.0, modal_mass=900.0
    )
    offset = level_offset(floor, 2.7, 0.5, np.array([20.0, 100.0]))
    assert np.all(np.isfinite(offset))


def test_building_transfer_refuses_bad_arguments():
    building = _building(floors=(_weightless_floor(),))
    with pytest.raises(ValueError, match="distance must lie in"):
        building_transfer(building, LIGHT_SOIL, [10.0], distance=-1.0)
    with pytest.raises(ValueError, match="frequencies"):
        building_transfer(building, LIGHT_SOIL, [0.0], distance=10.0)
    with pytest.raises(ValueError, match="shape must be"):
        foundation_stiffness(LIGHT_SOIL, [1.0], shape="hexagon", size=1.0)


def _band_levels(building, soil, numerics=None):
    from railvib.base.numerics import NUMERICS
    from railvib.physics.bands import BandGrid
    from railvib.physics.building import _building_transfer

    grid = BandGrid()
    railvib.clear_caches()
    t = _building_transfer(building, soil, grid.frequencies, 10.0, numerics or NUMERICS)
    return grid, [
        10 * np.log10(grid.band_means(np.abs(h) ** 2)) for h in (t.foundation, t.floor[0])
    ]


SMALL = Building(
    plan=Plan(length=6.0, depth=5.0),
    foundation=Foundation(kind="strip", footing_width=0.5, thickness=0.6),
    walls=Walls(cross_section=0.2, youngs_modulus=5e9, density=1700.0),
    floors=(
        Floor(
            span_x=5.0,
            span_y=6.0,
            damping_ratio=0.03,
            thickness=0.18,
            youngs_modulus=30e9,
            density=2400.0,
        ),
    ),
    name="small",
)
SOFT = railvib.HalfSpace(shear_wave_velocity=180.0)


@pytest.mark.parametrize(
    "setting, refined, tolerance, top",
    [
        # twice the footing's frequencies per octave: the band levels of the transfers
        ("footing_per_octave", 16, 0.6, 250.0),
        # twice the cells per wavelength (the cap lifted): below 80 Hz (0.31 dB at 80 Hz)
        ("footing_cells_per_wavelength", 12.0, 0.5, 80.0),
    ],
)
def test_the_footing_numerics_are_converged(monkeypatch, setting, refined, tolerance, top):
    import dataclasses

    import railvib.physics.building._foundation as foundation
    from railvib.base.numerics import NUMERICS

    grid, base = _band_levels(SMALL, SOFT)
    if setting == "footing_cells_per_wavelength":  # the cap lifted as far as the bands need
        footprint = foundation.foundation_lattice(SMALL.plan, SMALL.foundation)
        monkeypatch.setattr(foundation, "MAX_CELLS", 10**9)
        above = np.array([1.25 * top * 2.0 ** (1.0 / 6.0)])  # the top band's edge and more
        (level,) = foundation._levels(footprint, SOFT, above, refined)
        monkeypatch.setattr(foundation, "MAX_CELLS", footprint.lattice.cells * 4 ** int(level))
    else:
        monkeypatch.setattr(foundation, "MAX_CELLS", 4000)
    _, fine = _band_levels(SMALL, SOFT, dataclasses.replace(NUMERICS, **{setting: refined}))
    keep = grid.nominal <= top
    changed = False
    for coarse, better in zip(base, fine, strict=True):
        assert np.max(np.abs(coarse - better)[keep]) < tolerance
        changed = changed or not np.array_equal(coarse, better)
    assert changed  # the setting reached the footing
    railvib.clear_caches()


def test_the_refinement_scales_the_buildings_settings():
    """At refinement 1 the footing frequencies are 0.25 · 2^(k/8) Hz, k = 0 … 83 (to 332 Hz),
    6 cells and 16 radius steps per shear wavelength, the signal's transfer at 96 per octave;
    refinement r multiplies each count by r, and the frequencies reach just as far as the cubic
    interpolation at the top band's upper edge needs (its stencil two-sided, ending on the
    last frequency)."""
    from railvib.base.interpolation import geometric_lagrange
    from railvib.base.numerics import TOP_BAND_EDGE, numerics
    from railvib.engine.building import SIGNAL_TRANSFER_PER_OCTAVE
    from railvib.physics.bands import band_edges
    from railvib.physics.building._footing import RADIUS_POINTS_PER_WAVELENGTH
    from railvib.physics.building._foundation import CELLS_PER_WAVELENGTH, FOOTING_FREQUENCIES

    assert TOP_BAND_EDGE == band_edges()[1][-1]
    k = np.arange(84)
    np.testing.assert_array_equal(FOOTING_FREQUENCIES, 0.25 * 2.0 ** (k / 8.0))
    assert (CELLS_PER_WAVELENGTH, RADIUS_POINTS_PER_WAVELENGTH) == (6.0, 16)
    assert SIGNAL_TRANSFER_PER_OCTAVE == 96
    for r in (0.25, 0.5, 1.0, 2.0, 4.0):
        refined = numerics(r)
        f = refined.footing_frequencies
        assert f[0] == 0.25 and f[-3] < TOP_BAND_EDGE < f[-2]
        stencil = geometric_lagrange(f, np.array([TOP_BAND_EDGE])).indices
        assert stencil.max() == f.size - 1 and stencil.min() == f.size - 4
        np.testing.assert_allclose(np.diff(np.log2(f)), 1.0 / (8 * r), rtol=1e-12)
        assert refined.footing_cells_per_wavelength == 6.0 * r
        assert refined.footing_radius_points == round(16 * r)
        assert refined.building_signal_per_octave == round(96 * r)
