"""Slab tracks as multi-beam chains: a slab track and a floating slab track (issue 32).

Both are whole tracks in the conventions of :mod:`railvib.physics.track` (both rails in one top
level, two fastenings per support, stiffnesses per length of track) at grade:

- :func:`slab_track`: the rails on discrete fastenings (spacing d, stiffness k_F each) on a
  continuous concrete slab (E, h, b, ρ: EI = E b h³/12, m' = ρ b h), bonded to a base layer
  (a hydraulically bound layer; bonded: the two move as one level, EI and m' added) that rests
  on the soil over its width;
- :func:`floating_slab_track`: the same rails and fastenings on a floating slab, on a
  continuous mat of stiffness k' per length (N/m²) and loss factor η, over a base slab on the
  soil. Its tuned frequency ``f0 = sqrt(k'/m')/2π`` is that of the slab with the rails
  (m' = their mass per length) on the mat over a rigid base (:attr:`Track.tuned_frequency`).

The load reaches the soil as in every railvib track: the dynamic loads as the chain's resultant
force H_T (formula 5) at each moving load point, the quasi-static part through the track's
deflection at the moving wavenumber (H_sT of formula 16), the scattered pulses at the support
points. How much the distribution along the track that a slab's deflection gives would change
the dynamic part is measured by :func:`railvib.analyses.load_spread.load_spread_effect` (README,
"Mitigation"; docs/validation.md).
"""

from __future__ import annotations

import dataclasses
import math

from ..base.validate import check_non_negative, check_positive, check_range
from .irregularity import IrregularitySpectra
from .pulses import ExcitationPoints
from .track import Beam, Coupling, Track, check_tuned_frequency

__all__ = ["floating_slab_track", "slab_track", "track_excitation"]


def _plate(name: str, thickness, width, youngs_modulus, density, *, allow_zero=False) -> Beam:
    """A concrete layer as a beam along the track: EI = E b h³/12 (N·m²), m' = ρ b h (kg/m)."""
    check = check_non_negative if allow_zero else check_positive
    h = check(f"{name}_thickness", thickness, unit="m")
    b = check_positive(f"{name}_width", width, unit="m")
    e = check_positive(f"{name}_youngs_modulus", youngs_modulus, unit="Pa")
    rho = check_positive(f"{name}_density", density, unit="kg/m^3")
    return Beam(name=name, bending_stiffness=e * b * h**3 / 12.0, mass=rho * b * h)


def _rails_on_fastenings(
    rail_bending_stiffness, rail_mass, fastener_stiffness, fastener_spacing, fastener_loss_factor
) -> tuple[Beam, Coupling]:
    """Both rails and their fastenings (two per support), smeared over the support spacing."""
    check_positive("rail_bending_stiffness", rail_bending_stiffness, unit="N m^2")
    check_positive("rail_mass", rail_mass, unit="kg/m")
    check_positive("fastener_stiffness", fastener_stiffness, unit="N/m", allow_inf=True)
    check_positive("fastener_spacing", fastener_spacing, unit="m")
    check_range("fastener_loss_factor", fastener_loss_factor, 0.0, 2.0, high_open=True)
    rails = Beam(name="rail", bending_stiffness=2.0 * rail_bending_stiffness, mass=2.0 * rail_mass)
    fastenings = Coupling.discrete(
        "fastening",
        element_stiffness=fastener_stiffness,
        spacing=fastener_spacing,
        elements_per_spacing=2,
        loss_factor=fastener_loss_factor,
    )
    return rails, fastenings


def slab_track(
    *,
    rail_bending_stiffness: float = 6.4e6,
    rail_mass: float = 60.0,
    fastener_stiffness: float = 40e6,
    fastener_spacing: float = 0.65,
    fastener_loss_factor: float = 0.2,
    slab_thickness: float = 0.24,
    slab_width: float = 2.8,
    slab_youngs_modulus: float = 34e9,
    slab_density: float = 2500.0,
    base_thickness: float = 0.3,
    base_width: float = 3.8,
    base_youngs_modulus: float = 5e9,
    base_density: float = 2300.0,
) -> Track:
    """A slab track at grade: rails on fastenings on a concrete slab bonded to its base layer.

    Levels: rail (both rails), slab, base (bonded to the slab: one level after merging); the
    base rests on the soil over ``base_width`` (the soil strip). Without a base
    (``base_thickness = 0``) the slab rests on the soil over ``slab_width``. The excitation
    points and the support passage follow ``fastener_spacing``. The defaults are the values of
    ``models/tracks/slab_track.toml`` (their sources are given there).

    Parameters
    ----------
    rail_bending_stiffness : float
        Bending stiffness of one rail, N·m² (UIC 60: 6.4e6).
    rail_mass : float
        Mass of one rail, kg/m.
    fastener_stiffness : float
        Dynamic stiffness of one fastening (rail pad and baseplate pad), N/m; two per support.
    fastener_spacing : float
        Distance between the supports d, m.
    fastener_loss_factor : float
        Hysteretic loss factor of the fastenings, 1, in [0, 2).
    slab_thickness, slab_width : float
        The concrete slab's thickness h and width b, m.
    slab_youngs_modulus : float
        Its Young's modulus E, Pa.
    slab_density : float
        Its density ρ, kg/m³.
    base_thickness : float
        The base layer's thickness, m, >= 0 (0: no base layer).
    base_width : float
        Its width on the soil, m (the soil strip).
    base_youngs_modulus, base_density : float
        Its Young's modulus (Pa) and density (kg/m³).
    """
    rails, fastenings = _rails_on_fastenings(
        rail_bending_stiffness, rail_mass, fastener_stiffness, fastener_spacing,
        fastener_loss_factor,
    )  # fmt: skip
    slab = _plate("slab", slab_thickness, slab_width, slab_youngs_modulus, slab_density)
    base = _plate("base", base_thickness, base_width, base_youngs_modulus, base_density,
                  allow_zero=True)  # fmt: skip
    width = base_width if base_thickness > 0.0 else slab_width
    return Track(
        levels=(rails, slab, base),
        couplings=(fastenings, Coupling(name="bond", stiffness=float("inf"))),
        width=width,
        sleeper_spacing=fastener_spacing,
        name=f"slab track, fastenings {fastener_stiffness / 1e6:g} MN/m every "
        f"{fastener_spacing:g} m",
    )


def floating_slab_track(
    *,
    mat_stiffness: float,
    mat_loss_factor: float = 0.2,
    rail_bending_stiffness: float = 6.4e6,
    rail_mass: float = 60.0,
    fastener_stiffness: float = 40e6,
    fastener_spacing: float = 0.65,
    fastener_loss_factor: float = 0.2,
    slab_thickness: float = 0.4,
    slab_width: float = 3.0,
    slab_youngs_modulus: float = 34e9,
    slab_density: float = 2500.0,
    base_thickness: float = 0.3,
    base_width: float = 3.8,
    base_youngs_modulus: float = 33e9,
    base_density: float = 2500.0,
) -> Track:
    """A floating slab track at grade: rails on fastenings on a slab, on a mat, on a base slab.

    Levels: rail, floating slab, base slab (on the soil over ``base_width``). Its isolator is the
    mat; the tuned frequency f0 = sqrt(k'/m')/2π (m' the slab's and the rails' mass per length)
    must be at least 2 Hz. The defaults are those of ``models/tracks/floating_slab_*.toml``.

    Parameters
    ----------
    mat_stiffness : float
        The mat's stiffness per length of track k', N/m² (its bedding modulus in N/m³ times the
        slab's width in m), in (0, inf] (inf: the slab mounted rigidly on its base).
    mat_loss_factor : float
        Hysteretic loss factor of the mat η, 1, in [0, 2) (η = 2ζ for a damping ratio ζ).
    rail_bending_stiffness, rail_mass, fastener_stiffness, fastener_spacing,
    fastener_loss_factor :
        As for :func:`slab_track`.
    slab_thickness, slab_width, slab_youngs_modulus, slab_density :
        The floating slab (m, m, Pa, kg/m³).
    base_thickness, base_width, base_youngs_modulus, base_density :
        The base slab on the soil (m, m, Pa, kg/m³); ``base_width`` is the soil strip.
    """
    rails, fastenings = _rails_on_fastenings(
        rail_bending_stiffness, rail_mass, fastener_stiffness, fastener_spacing,
        fastener_loss_factor,
    )  # fmt: skip
    slab = _plate("slab", slab_thickness, slab_width, slab_youngs_modulus, slab_density)
    base = _plate("base", base_thickness, base_width, base_youngs_modulus, base_density)
    check_positive("mat_stiffness", mat_stiffness, unit="N/m^2", allow_inf=True)
    check_range("mat_loss_factor", mat_loss_factor, 0.0, 2.0, high_open=True)
    above = rails.mass + slab.mass
    check_tuned_frequency("mat_stiffness", mat_stiffness, stiffness=mat_stiffness, mass=above)
    mat = Coupling(name="mat", stiffness=mat_stiffness, loss_factor=mat_loss_factor)
    tuned = "" if mat.rigid else f", f0 = {math.sqrt(mat_stiffness / above) / (2 * math.pi):.3g} Hz"
    return Track(
        levels=(rails, slab, base),
        couplings=(fastenings, mat),
        width=base_width,
        sleeper_spacing=fastener_spacing,
        name=f"floating slab track, mat {mat_stiffness / 1e6:g} MN/m^2{tuned}",
        isolator="mat",
    )


def track_excitation(
    track: Track, irregularities: IrregularitySpectra, points: ExcitationPoints
) -> tuple[IrregularitySpectra, ExcitationPoints]:
    """The irregularities and excitation points of ``track`` (issue 32).

    ``irregularities`` and ``points`` (a scenario's, or the defaults) with the track's support
    spacing (``track.sleeper_spacing``: the spacing of the points, one random support each, and
    the support-passage frequency v_T/d of s_D) and the irregularity parameters its
    :class:`~railvib.physics.track.TrackExcitation` sets; the arguments themselves where
    nothing changes.
    """
    changes = {} if track.excitation is None else track.excitation.irregularity_overrides()
    spacing = track.sleeper_spacing
    if irregularities.sleeper_spacing != spacing:
        changes["sleeper_spacing"] = spacing
    if any(getattr(irregularities, name) != value for name, value in changes.items()):
        irregularities = dataclasses.replace(irregularities, **changes)
    if points.spacing != spacing:
        points = dataclasses.replace(points, spacing=spacing)
    return irregularities, points
