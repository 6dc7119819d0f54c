"""Multi-beam track on a soil support, in the frequency–wavenumber domain (paper §3.1, §3.4).

The track is a chain of levels (rail, sleeper, ballast, slab, ...), each a beam with bending
stiffness EI_j (N·m²; 0 for a level that is only a mass, such as discrete sleepers) and mass per
length m'_j (kg/m). Neighbouring levels are coupled by spring–damper elements smeared along the
track (N/m² per length: a rail pad of stiffness k_R every d metres is k_R/d per length), and the
bottom level rests on the soil stiffness k_S(ω, ξ) (N/m²). With the time factor exp(+iωt) and the
wavenumber ξ along the track (formula 3)::

    (ξ⁴ EI − ω² M + iωC + K + k_S e_n e_nᵀ) u(ω, ξ) = F'_T(ω, ξ).

Because the levels form a chain, this matrix is tridiagonal and every quantity railvib needs is
a continued fraction condensed from the bottom level upwards (see :func:`chain_response`): the
receptance of the top level e₁ᵀA⁻¹e₁ and the transmission e_nᵀA⁻¹e₁ = e₁ᵀA⁻¹e_n (A is symmetric).

Whole track, not one rail
-------------------------
railvib models the whole track: both rails in one top level (2 EI, 2 m'), two rail pads per
sleeper, the whole sleeper, the ballast and the soil strip under the full track width. The force
on the track is then the full axle load (both wheels of a wheelset), the wheelset mass is the
whole unsprung mass per axle, and K_T is the dynamic stiffness per axle. A per-rail model gives
the same filters (they are ratios) but half the stiffness; mixing the two would double or halve
the dynamic loads, so railvib never does.

Mitigation measures (issue 32)
------------------------------
A track may name its vibration isolator (``Track.isolator``: the under-sleeper pad, the
under-ballast mat, a floating slab's mat) and carry what it brings to the excitation besides its
support spacing (``Track.excitation``, :class:`TrackExcitation`). Its tuned frequency
``f0 = sqrt(k'/m')/2π`` is that of the mass m' above the isolator (kg/m) on the isolator's
stiffness k' (N/m²) over a rigid base (:attr:`Track.tuned_frequency`). The slab tracks are in
:mod:`railvib.physics.track_types`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.validate import ArgumentError, check_non_negative, check_positive, check_range, shown


@dataclass(frozen=True, kw_only=True)
class Beam:
    """One level of the track: a beam along the track, or a smeared mass (EI = 0).

    Parameters
    ----------
    name : str
        What the level is ("rail", "sleeper", ...).
    bending_stiffness : float
        Bending stiffness EI of the level, N·m², >= 0 (0 for discrete sleepers or ballast).
    mass : float
        Mass per length of track m', kg/m, >= 0.
    """

    name: str
    bending_stiffness: float
    mass: float

    def __post_init__(self) -> None:
        check_non_negative(f"{self.name}.bending_stiffness", self.bending_stiffness, unit="N m^2")
        check_non_negative(f"{self.name}.mass", self.mass, unit="kg/m")


@dataclass(frozen=True, kw_only=True)
class Coupling:
    """A spring–damper layer between two neighbouring levels, per length of track.

    The dynamic stiffness is ``k (1 + i η) + i ω c`` (N/m²). An infinite ``stiffness`` makes the
    connection rigid: the two levels then move as one (their EI and masses add).

    Parameters
    ----------
    name : str
        What the element is ("rail pad", "ballast", ...).
    stiffness : float
        Stiffness per length k, N/m², in (0, inf].
    damping : float
        Viscous damping per length c, N·s/m², >= 0.
    loss_factor : float
        Hysteretic loss factor η, 1, in [0, 2).
    """

    name: str
    stiffness: float
    damping: float = 0.0
    loss_factor: float = 0.0

    def __post_init__(self) -> None:
        check_positive(f"{self.name}.stiffness", self.stiffness, unit="N/m^2", allow_inf=True)
        check_non_negative(f"{self.name}.damping", self.damping, unit="N s/m^2")
        check_range(f"{self.name}.loss_factor", self.loss_factor, 0.0, 2.0, high_open=True)

    @classmethod
    def discrete(
        cls,
        name: str,
        *,
        element_stiffness: float,
        spacing: float,
        elements_per_spacing: int = 1,
        element_damping: float = 0.0,
        loss_factor: float = 0.0,
    ) -> Coupling:
        """Smear discrete elements (pads, springs) over their spacing.

        Parameters
        ----------
        element_stiffness : float
            Stiffness of one element, N/m (inf for rigid).
        spacing : float
            Distance between element rows along the track, m (the sleeper distance).
        elements_per_spacing : int
            Elements per row (2 rail pads per sleeper for a whole track).
        element_damping : float
            Viscous damping of one element, N·s/m.
        loss_factor : float
            Hysteretic loss factor of the element, 1.
        """
        check_positive(f"{name}.element_stiffness", element_stiffness, unit="N/m", allow_inf=True)
        spacing = check_positive(f"{name}.spacing", spacing, unit="m")
        factor = elements_per_spacing / spacing
        return cls(
            name=name,
            stiffness=element_stiffness * factor,
            damping=element_damping * factor,
            loss_factor=loss_factor,
        )

    @property
    def rigid(self) -> bool:
        """True if the coupling is infinitely stiff."""
        return math.isinf(self.stiffness)

    def dynamic_stiffness(self, omega: np.ndarray) -> np.ndarray:
        """Dynamic stiffness per length k(1 + iη) + iωc, N/m², at circular frequencies ``omega``."""
        return self.stiffness * (1.0 + 1j * self.loss_factor) + 1j * omega * self.damping


#: Lowest tuned frequency of a track's isolator, Hz (below it a track would carry the train on
#: static deflections of decimetres: 100 kN on 2 Hz is 6 cm per tonne per metre of slab).
MIN_TUNED_FREQUENCY = 2.0
#: Largest support stiffness scatter q a track may carry (the case option's range, 1).
MAX_STIFFNESS_SCATTER = 0.95


@dataclass(frozen=True, kw_only=True)
class TrackExcitation:
    """What a track brings to the excitation besides its support spacing (issue 32).

    Every field left ``None`` keeps the value of the scenario (the irregularities of formula 26)
    or of the case (the scatter q). The excitation points and the support-passage frequency
    always follow the track's own support spacing :attr:`Track.sleeper_spacing`.

    Parameters
    ----------
    support_amplitude : float or None
        s_S1, the geometric irregularity of the track support at λ_1, m, >= 0.
    sleeper_amplitude : float or None
        s_D, the effective irregularity of the support passage (sleepers or fastenings), m, >= 0.
    stiffness_variation : float or None
        k_1/k_0, the relative variation of the support stiffness, 1, in [0, 1).
    stiffness_scatter : float or None
        q of formula 24, the scatter of the support stiffness from point to point, 1, in
        [0, 0.95] (the case option's range).
    """

    support_amplitude: float | None = None
    sleeper_amplitude: float | None = None
    stiffness_variation: float | None = None
    stiffness_scatter: float | None = None

    def __post_init__(self) -> None:
        for name in ("support_amplitude", "sleeper_amplitude"):
            if getattr(self, name) is not None:
                check_non_negative(name, getattr(self, name), unit="m")
        if self.stiffness_variation is not None:
            check_range("stiffness_variation", self.stiffness_variation, 0.0, 1.0, high_open=True)
        if self.stiffness_scatter is not None:
            check_range("stiffness_scatter", self.stiffness_scatter, 0.0, MAX_STIFFNESS_SCATTER)

    def irregularity_overrides(self) -> dict[str, float]:
        """The irregularity parameters this track sets (names of IrregularitySpectra)."""
        names = ("support_amplitude", "sleeper_amplitude", "stiffness_variation")
        return {name: getattr(self, name) for name in names if getattr(self, name) is not None}


@dataclass(frozen=True, kw_only=True)
class Track:
    """A chain of levels from the top (rail, loaded by the wheels) to the bottom (on the soil).

    Parameters
    ----------
    levels : sequence of Beam
        Levels from top to bottom; the top level must have EI > 0 (a rail).
    couplings : sequence of Coupling
        One coupling between each pair of neighbouring levels (``len(levels) - 1``).
    width : float
        Width b of the track's contact strip on the soil, m (the strip load of Appendix A).
    sleeper_spacing : float
        Distance between the discrete supports d (sleepers, a slab's fastenings), m: the spacing
        of the excitation points and of the support passage.
    name : str
        Short description for tables and plots.
    isolator : str or None
        The name of the coupling that isolates (a pad, a mat), whose tuned frequency
        :attr:`tuned_frequency` reports; None: no isolator.
    excitation : TrackExcitation or None
        What the track brings to the excitation (None: the scenario's irregularities and the
        case's scatter).
    """

    levels: tuple[Beam, ...]
    couplings: tuple[Coupling, ...]
    width: float = 3.0
    sleeper_spacing: float = 0.6
    name: str = "track"
    isolator: str | None = None
    excitation: TrackExcitation | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "levels", tuple(self.levels))
        object.__setattr__(self, "couplings", tuple(self.couplings))
        if not self.levels:
            raise ArgumentError(
                "levels must hold at least one Beam (the rail)", argument="levels", value=()
            )
        if not all(isinstance(level, Beam) for level in self.levels):
            raise ArgumentError("levels must be Beam objects", argument="levels", value=self.levels)
        if not all(isinstance(coupling, Coupling) for coupling in self.couplings):
            raise ArgumentError(
                "couplings must be Coupling objects", argument="couplings", value=self.couplings
            )
        if len(self.couplings) != len(self.levels) - 1:
            raise ArgumentError(
                f"couplings must number len(levels) - 1 = {len(self.levels) - 1}, "
                f"got {len(self.couplings)}",
                argument="couplings",
                value=self.couplings,
            )
        check_positive("width", self.width, unit="m")
        check_positive("sleeper_spacing", self.sleeper_spacing, unit="m")
        if not self.reduced().bending_stiffness[0] > 0.0:
            raise ValueError(
                f"the top level {self.levels[0].name!r} must have bending_stiffness > 0 N m^2 "
                "(a rail), otherwise the point compliance under the wheel is infinite"
            )
        self._check_mitigation()

    def _check_mitigation(self) -> None:
        names = [coupling.name for coupling in self.couplings]
        if self.isolator is not None and self.isolator not in names:
            raise ArgumentError(
                f"isolator must name one of the couplings ({', '.join(names)}), "
                f"got {self.isolator!r}",
                argument="isolator",
                value=self.isolator,
                allowed=", ".join(names),
            )
        if self.excitation is not None and not isinstance(self.excitation, TrackExcitation):
            raise ArgumentError(
                "excitation must be a TrackExcitation or None",
                argument="excitation",
                value=self.excitation,
            )
        if self.isolator is not None:
            index = names.index(self.isolator)
            stiffness = self.couplings[index].stiffness
            mass = sum(level.mass for level in self.levels[: index + 1])
            check_tuned_frequency("isolator", stiffness, stiffness=stiffness, mass=mass)

    def reduced(self) -> ReducedTrack:
        """The track with every rigid coupling removed by merging the levels it joins."""
        bending = [self.levels[0].bending_stiffness]
        mass = [self.levels[0].mass]
        names = [self.levels[0].name]
        couplings: list[Coupling] = []
        for coupling, level in zip(self.couplings, self.levels[1:], strict=True):
            if coupling.rigid:
                bending[-1] += level.bending_stiffness
                mass[-1] += level.mass
                names[-1] += f"+{level.name}"
            else:
                couplings.append(coupling)
                bending.append(level.bending_stiffness)
                mass.append(level.mass)
                names.append(level.name)
        return ReducedTrack(
            bending_stiffness=np.array(bending),
            mass=np.array(mass),
            couplings=tuple(couplings),
            names=tuple(names),
        )

    @property
    def total_mass(self) -> float:
        """Mass of the whole track per length, kg/m."""
        return float(sum(level.mass for level in self.levels))

    @property
    def bending_stiffness(self) -> float:
        """Sum of the bending stiffnesses of all levels, N·m²."""
        return float(sum(level.bending_stiffness for level in self.levels))

    @property
    def tuned_frequency(self) -> float | None:
        """Tuned frequency of the isolator f0 = sqrt(k'/m')/2π, Hz (None without one).

        k' is the isolator's stiffness per length (N/m²), m' the mass per length of every level
        above it (kg/m, the couplings above taken rigid): the natural frequency of that mass on
        the isolator over a rigid base. None for no isolator, a rigid one or a massless top.
        """
        if self.isolator is None:
            return None
        index = [coupling.name for coupling in self.couplings].index(self.isolator)
        coupling = self.couplings[index]
        mass = sum(level.mass for level in self.levels[: index + 1])
        if coupling.rigid or mass == 0.0:
            return None
        return math.sqrt(coupling.stiffness / mass) / (2.0 * math.pi)

    @property
    def static_coupling_stiffness(self) -> float:
        """Series stiffness of all couplings per length, N/m² (inf if all are rigid)."""
        flexibility = sum(1.0 / c.stiffness for c in self.couplings if not c.rigid)
        return math.inf if flexibility == 0.0 else 1.0 / flexibility


@dataclass(frozen=True)
class ReducedTrack:
    """A track with rigid couplings merged: arrays over the remaining levels, top first."""

    bending_stiffness: np.ndarray
    mass: np.ndarray
    couplings: tuple[Coupling, ...]
    names: tuple[str, ...]

    @property
    def level_count(self) -> int:
        """Number of levels after merging."""
        return int(self.bending_stiffness.size)

    def coupling_stiffnesses(self, omega: np.ndarray, *, static: bool = False) -> list:
        """Dynamic coupling stiffnesses (N/m²) at ``omega``; real stiffness only if ``static``."""
        if static:
            return [c.stiffness for c in self.couplings]
        return [c.dynamic_stiffness(omega) for c in self.couplings]


def check_tuned_frequency(key: str, value: float, *, stiffness: float, mass: float) -> None:
    """Refuse an isolator whose tuned frequency sqrt(stiffness/mass)/2π lies below
    :data:`MIN_TUNED_FREQUENCY`, naming ``key`` (the parameter that set it), its ``value`` and
    the smallest value allowed (``value`` is ``stiffness`` in the key's unit).

    Parameters
    ----------
    key : str
        The parameter that sets the isolator's stiffness (``mat_stiffness``, ...).
    value : float
        Its value (N/m², or N/m for a pad under every sleeper).
    stiffness : float
        The isolator's stiffness per length k', N/m² (inf: rigid, no tuned frequency).
    mass : float
        The mass per length above it m', kg/m.
    """
    if math.isinf(stiffness) or mass == 0.0:
        return
    f0 = math.sqrt(stiffness / mass) / (2.0 * math.pi)
    if f0 >= MIN_TUNED_FREQUENCY:
        return
    lowest = value * (MIN_TUNED_FREQUENCY / f0) ** 2
    allowed = f"[{lowest:.4g}, inf]"
    raise ArgumentError(
        f"{key} must lie in {allowed} for a tuned frequency f0 = sqrt(k'/m')/2pi of at least "
        f"{MIN_TUNED_FREQUENCY:g} Hz under {mass:g} kg/m, got {value!r} (f0 = {f0:.3g} Hz)",
        argument=key,
        value=value,
        allowed=allowed,
    )


def chain_response(
    track: ReducedTrack,
    omega: np.ndarray,
    xi: np.ndarray,
    soil_stiffness: np.ndarray,
    *,
    static: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Top receptance and top-to-bottom transmission of the chain at (ω, ξ).

    Parameters
    ----------
    track : ReducedTrack
        Levels and couplings (rigid ones merged).
    omega : ndarray
        Circular frequency, rad/s, broadcastable against ``xi``.
    xi : ndarray
        Wavenumber along the track, rad/m.
    soil_stiffness : ndarray
        Soil stiffness under the bottom level k_S(ω, ξ), N/m², broadcastable.
    static : bool
        Use static stiffnesses: no mass, real coupling stiffnesses (``omega`` ignored).

    Returns
    -------
    receptance : ndarray
        e₁ᵀ A⁻¹ e₁, m/N per (N/m) of line load: the rail displacement per rail load.
    transmission : ndarray
        e_nᵀ A⁻¹ e₁ = e₁ᵀ A⁻¹ e_n, m/N: the bottom displacement per rail load.
    """
    xi4 = xi**4
    kappa = track.coupling_stiffnesses(omega, static=static)
    inertia = 0.0 if static else omega**2
    n = track.level_count

    def diagonal(j: int) -> np.ndarray:
        value = track.bending_stiffness[j] * xi4 - track.mass[j] * inertia
        if j > 0:
            value = value + kappa[j - 1]
        if j < n - 1:
            value = value + kappa[j]
        return value

    condensed = diagonal(n - 1) + soil_stiffness
    transfer = np.ones_like(condensed)
    for j in range(n - 2, -1, -1):
        ratio = kappa[j] / condensed
        transfer = transfer * ratio
        condensed = diagonal(j) - kappa[j] * ratio
    receptance = 1.0 / condensed
    return receptance, receptance * transfer


def ballast_track(
    *,
    rail_pad_stiffness: float | None = 3e8,
    sleeper_pad_stiffness: float | None = None,
    bending_stiffness_factor: float = 1.0,
    rail_bending_stiffness: float = 6.4e6,
    rail_mass: float = 60.0,
    rail_pad_loss_factor: float = 0.2,
    sleeper_mass: float = 340.0,
    sleeper_spacing: float = 0.6,
    sleeper_length: float = 2.6,
    sleeper_width: float = 0.26,
    sleeper_pad_loss_factor: float = 0.2,
    ballast_height: float = 0.3,
    ballast_shear_wave_velocity: float = 300.0,
    ballast_poisson_ratio: float = 1.0 / 3.0,
    ballast_density: float = 1800.0,
    ballast_damping: float = 0.05,
    width: float = 3.0,
    mat_stiffness: float | None = None,
    mat_loss_factor: float = 0.15,
) -> Track:
    """The paper's standard ballast track (§4) with its variants, as a whole track.

    Levels: rail (both rails), sleeper, ballast top, ballast bottom (on the soil). The ballast is a
    soil column: its constrained modulus ρ v_P² acting over a width that spreads linearly from
    the sleeper footprint (sleeper_length · sleeper_width / sleeper_spacing per length) to the
    track ``width`` across the ballast height, which gives the stiffness per length
    ``ρ v_P² (b_bot − b_top) / (h ln(b_bot / b_top))``; half its mass moves with the sleepers,
    half with the bottom. Damping values are not given in the paper: the loss factors of the
    pads and the ballast damping D (loss factor 2D) are railvib's choices. An under-ballast mat
    (``mat_stiffness``) adds a massless level under the ballast (the subgrade's top, on the
    soil) and the mat between the two; its isolator (for :attr:`Track.tuned_frequency`) is the
    mat, else an under-sleeper pad if there is one.

    Parameters
    ----------
    rail_pad_stiffness : float or None
        Stiffness of one rail pad k_R, N/m (3e8; ``None`` or ``inf``: rigid). Two per sleeper.
    sleeper_pad_stiffness : float or None
        Stiffness of the under-sleeper pad of one sleeper k_P, N/m (the paper: 10e6 … 160e6);
        ``None`` (no pad) or ``inf`` gives a rigid sleeper–ballast contact.
    bending_stiffness_factor : float
        Factor on the rail bending stiffness (1, or 10 and 100 for the stiff-track variants).
    rail_bending_stiffness : float
        Bending stiffness of one rail, N·m² (UIC 60: 6.4e6).
    rail_mass : float
        Mass of one rail, kg/m.
    rail_pad_loss_factor, sleeper_pad_loss_factor : float
        Hysteretic loss factors of the pads, 1.
    sleeper_mass : float
        Mass of one sleeper, kg.
    sleeper_spacing : float
        Sleeper distance d, m.
    sleeper_length, sleeper_width : float
        Sleeper footprint on the ballast, m.
    ballast_height : float
        Ballast height h_B, m.
    ballast_shear_wave_velocity : float
        Shear-wave velocity of the ballast, m/s.
    ballast_poisson_ratio : float
        Poisson's ratio of the ballast, 1, in [0, 0.5).
    ballast_density : float
        Density of the ballast, kg/m³.
    ballast_damping : float
        Hysteretic damping ratio D of the ballast, 1 (loss factor 2D).
    width : float
        Width b of the ballast bed on the soil (the soil strip), m; > footprint width.
    mat_stiffness : float or None
        An under-ballast mat between ballast and subgrade: its stiffness per length of track,
        N/m² (the bedding modulus in N/m³ times the mat's width in m), in (0, inf] (inf: rigid,
        the track without a mat); None: no mat.
    mat_loss_factor : float
        Hysteretic loss factor of the mat, 1, in [0, 2).
    """
    factor = check_positive("bending_stiffness_factor", bending_stiffness_factor)
    check_positive("rail_bending_stiffness", rail_bending_stiffness, unit="N m^2")
    check_positive("rail_mass", rail_mass, unit="kg/m")
    check_positive("sleeper_mass", sleeper_mass, unit="kg")
    spacing = check_positive("sleeper_spacing", sleeper_spacing, unit="m")
    height = check_positive("ballast_height", ballast_height, unit="m")
    nu = check_range("ballast_poisson_ratio", ballast_poisson_ratio, 0.0, 0.5, high_open=True)
    v_s = check_positive("ballast_shear_wave_velocity", ballast_shear_wave_velocity, unit="m/s")
    rho = check_positive("ballast_density", ballast_density, unit="kg/m^3")
    check_range("ballast_damping", ballast_damping, 0.0, 0.5, high_open=True)
    width = check_positive("width", width, unit="m")
    top_width = _footprint_width(sleeper_length, sleeper_width, spacing, width)
    ballast_stiffness, ballast_mass = _ballast_column(rho, v_s, nu, height, width, top_width)
    levels = (
        Beam(
            name="rail", bending_stiffness=2.0 * rail_bending_stiffness * factor, mass=2 * rail_mass
        ),
        Beam(name="sleeper", bending_stiffness=0.0, mass=sleeper_mass / spacing),
        Beam(name="ballast top", bending_stiffness=0.0, mass=0.5 * ballast_mass),
        Beam(name="ballast bottom", bending_stiffness=0.0, mass=0.5 * ballast_mass),
    )
    pads = _pad_couplings(
        spacing, rail_pad_stiffness, rail_pad_loss_factor, sleeper_pad_stiffness,
        sleeper_pad_loss_factor,
    )  # fmt: skip
    ballast = Coupling(
        name="ballast", stiffness=ballast_stiffness, loss_factor=2.0 * ballast_damping
    )
    levels, couplings, isolator = _isolation(
        levels, (*pads, ballast), sleeper_pad_stiffness, mat_stiffness, mat_loss_factor
    )
    name = _ballast_track_name(rail_pad_stiffness, sleeper_pad_stiffness, factor, mat_stiffness)
    return Track(
        levels=levels,
        couplings=couplings,
        width=width,
        sleeper_spacing=spacing,
        name=name,
        isolator=isolator,
    )


def _isolation(levels: tuple, couplings: tuple, sleeper_pad, mat_stiffness, mat_loss_factor):
    """The ballast track's levels and couplings with its under-ballast mat (if any: a massless
    subgrade level under the mat) and the name of its isolator (the mat, else a sleeper pad),
    each isolator's tuned frequency checked."""
    isolator = None if couplings[1].rigid else "sleeper pad"
    if isolator:
        above = levels[0].mass + levels[1].mass
        stiffness = couplings[1].stiffness
        check_tuned_frequency("sleeper_pad_stiffness", sleeper_pad, stiffness=stiffness, mass=above)
    check_range("mat_loss_factor", mat_loss_factor, 0.0, 2.0, high_open=True)
    if mat_stiffness is None:
        return levels, couplings, isolator
    check_positive("mat_stiffness", mat_stiffness, unit="N/m^2", allow_inf=True)
    mat = Coupling(name="mat", stiffness=mat_stiffness, loss_factor=mat_loss_factor)
    above = sum(level.mass for level in levels)
    check_tuned_frequency("mat_stiffness", mat_stiffness, stiffness=mat_stiffness, mass=above)
    subgrade = Beam(name="subgrade", bending_stiffness=0.0, mass=0.0)
    return (*levels, subgrade), (*couplings, mat), isolator if mat.rigid else "mat"


def _footprint_width(sleeper_length, sleeper_width, spacing: float, width: float) -> float:
    """The sleeper footprint per length of track, m (checked; the ballast bed must be wider)."""
    top_width = (
        check_positive("sleeper_length", sleeper_length, unit="m")
        * check_positive("sleeper_width", sleeper_width, unit="m")
        / spacing
    )
    if not width > top_width:
        raise ArgumentError(
            f"width must exceed the sleeper footprint per length {top_width:g} m, "
            f"got {shown(width)} m",
            argument="width",
            value=width,
            allowed=f"({top_width:g}, inf) m",
        )
    return top_width


def _ballast_column(rho, v_s, nu, height, width, top_width) -> tuple[float, float]:
    """Stiffness per length (N/m²) and mass per length (kg/m) of the ballast column spreading
    from ``top_width`` to ``width`` over ``height`` (see :func:`ballast_track`)."""
    constrained_modulus = rho * v_s**2 * 2.0 * (1.0 - nu) / (1.0 - 2.0 * nu)
    stiffness = constrained_modulus * (width - top_width) / (height * math.log(width / top_width))
    return stiffness, rho * height * 0.5 * (width + top_width)


def _pad_couplings(spacing, rail_pad, rail_pad_loss, sleeper_pad, sleeper_pad_loss) -> tuple:
    """The rail pads (two per sleeper) and the sleeper pad of a ballast track."""
    return (
        Coupling.discrete(
            "rail pad",
            element_stiffness=_rigid_if_none(rail_pad),
            spacing=spacing,
            elements_per_spacing=2,
            loss_factor=rail_pad_loss,
        ),
        Coupling.discrete(
            "sleeper pad",
            element_stiffness=_rigid_if_none(sleeper_pad),
            spacing=spacing,
            loss_factor=sleeper_pad_loss,
        ),
    )


def _rigid_if_none(stiffness: float | None) -> float:
    return math.inf if stiffness is None else stiffness


def _ballast_track_name(rail_pad, sleeper_pad, factor: float, mat=None) -> str:
    parts = ["ballast track"]
    if rail_pad is None or math.isinf(rail_pad):
        parts.append("rigid rail pads")
    if sleeper_pad is not None and not math.isinf(sleeper_pad):
        parts.append(f"sleeper pads {sleeper_pad / 1e6:g} MN/m")
    if factor != 1.0:
        parts.append(f"{factor:g} EI")
    if mat is not None and not math.isinf(mat):
        parts.append(f"under-ballast mat {mat / 1e6:g} MN/m^2")
    return ", ".join(parts)


def single_beam_track(
    *, bending_stiffness: float, mass: float, width: float = 3.0, name: str = "beam"
) -> Track:
    """A single beam directly on the soil (the closed-form reference case of formulas 17–18).

    Parameters
    ----------
    bending_stiffness : float
        EI, N·m².
    mass : float
        Mass per length, kg/m.
    width : float
        Width of the strip on the soil, m.
    name : str
        Name of the beam level (in messages and plots).
    """
    return Track(
        levels=(Beam(name=name, bending_stiffness=bending_stiffness, mass=mass),),
        couplings=(),
        width=width,
        name=name,
    )
