"""Excitation inputs of the dynamic axle loads: unevenness spectra and measured axle-box data.

By default railvib derives the dynamic axle loads from the irregularity spectra of the paper
(§5.1, formula 26, :mod:`railvib.physics.irregularity`). This module offers the two other inputs a
user may have, and computes what they mean for the dynamic load of every band;
:func:`railvib.predict` and :func:`railvib.passage_signal` only pass them through
(``unevenness=...``, ``axle_box_acceleration=...``).

Combined wheel/rail unevenness (``unevenness=``)
------------------------------------------------
- ``"paper"`` (default): s_W = s_W1 (λ/λ_1) of formula 26, extrapolated to every wavelength.
  With it, railvib's results are exactly those it gave before this option existed.
- a **roughness spectrum**: one-third-octave band levels L(λ) in dB re 1 µm over a wavelength
  range, as rail and wheel roughness is measured and specified for rolling noise (EN 15610,
  ISO 3095). ``"iso3095"`` (``models/roughness/iso3095.toml``) is the rail roughness limit of
  the ISO 3095:2013 reference track; the name of any other file in ``models/roughness/``, the
  path of a CSV file (:func:`read_roughness_csv`) or a :class:`RoughnessSpectrum` work alike.

  A band of centre f at train speed v_T sees the wavelength λ = v_T / f. Its unevenness is the
  band rms ``s_W = 1 µm · 10^(L(λ)/20)``, with L interpolated linearly in log λ between the
  spectrum's points: a one-third-octave band in wavelength maps onto a one-third-octave band
  in frequency (the same relative width), so the band rms carries over. railvib's band
  amplitudes are band rms values (the force F_b = s_b sqrt(<|H_V|²>_b) is a band rms force,
  :mod:`railvib.predict`), so the level enters without a further factor. A roughness spectrum
  describes SHORT wavelengths; for bands whose wavelength is longer than the spectrum's longest
  point the paper's s_W of formula 26 is kept, and a band whose wavelength is shorter than the
  spectrum's shortest point is refused (the spectrum must cover it). No contact filter is
  applied: at 1–250 Hz and 100–300 km/h the wavelengths are 0.1 m and longer, many times the
  contact patch length (about 1 cm), where the filter is close to 1.
  Only s_W changes; the support irregularity, the stiffness variation and the sleeper passage
  stay those of formula 26.

Measured axle-box acceleration (``axle_box_acceleration=``)
------------------------------------------------------------
25 band rms values a_b in m/s² on predict's band grid (1–250 Hz), measured on the axle box at
the speed of the prediction. The paper derives its loads this way (§5.1): the rigid wheelset
(formula 1, K_V = −m_W ω²) is a mass, so the force between wheel and rail is its inertia force,
|F_T| = m_W |a_W| in every band, and "the accelerations aW multiplied by the wheelset mass ...
are almost identical to the excitation forces F acting on the track (Figure 8c)". The dynamic
load of band b is then F_b = m_W a_b, bypassing the irregularity model (all four components);
it acts on the rail, and the track's force transfer H_T carries it to the soil as for every
other dynamic load. Inside a band the force spectrum is taken flat (|F(f)|² = F_b² over the
band), the band-smooth shape the paper's measured spectra have. The paper's primary-suspension
(bogie) contributions at low frequencies, which make the measured force deviate slightly from
m_W a_W there, are outside railvib's vehicle model and are not corrected for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..base.validate import as_real_array, check_positive, shown

__all__ = [
    "AXLE_BOX_ACCELERATION_RANGE",
    "LEVEL_RANGE",
    "Excitation",
    "RoughnessSpectrum",
    "axle_box_loads",
    "check_axle_box_acceleration",
    "unevenness_bands",
]

#: Allowed roughness levels, dB re 1 µm (1 nm … 10 mm band rms).
LEVEL_RANGE = (-60.0, 80.0)
#: Allowed band rms axle-box accelerations, m/s² (0 … about 1000 g).
AXLE_BOX_ACCELERATION_RANGE = (0.0, 1.0e4)
#: Reference of the roughness level, m.
REFERENCE_ROUGHNESS = 1.0e-6


@dataclass(frozen=True, kw_only=True, eq=False)
class RoughnessSpectrum:
    """A one-third-octave band roughness spectrum L(λ), dB re 1 µm.

    Parameters
    ----------
    wavelength : array_like of float
        Band centre wavelengths λ, m, > 0, distinct, at least two (any order; stored in
        decreasing order).
    level : array_like of float
        Band rms roughness level L = 20 lg(r / 1 µm) at each wavelength, dB, in [-60, 80].
    name : str
        Where the spectrum comes from (a file name, ``"iso3095"``), for messages and settings.
    source : str
        The citation of the values.
    """

    wavelength: np.ndarray
    level: np.ndarray
    name: str = "roughness spectrum"
    source: str = ""
    _log_wavelength: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        wavelength = as_real_array("wavelength", self.wavelength, unit="m", low=0.0, low_open=True)
        level = as_real_array("level", self.level, unit="dB re 1 µm")
        if wavelength.ndim != 1 or wavelength.shape != level.shape:
            raise ValueError(
                f"{self.name}: wavelength and level must be 1-d arrays of one length, got "
                f"shapes {wavelength.shape} and {level.shape}"
            )
        if wavelength.size < 2:
            raise ValueError(f"{self.name}: needs at least 2 wavelengths, got {wavelength.size}")
        _check_levels(level, self.name)
        order = np.argsort(-wavelength, kind="stable")
        wavelength, level = wavelength[order], level[order]
        if np.any(np.diff(wavelength) == 0.0):
            twice = wavelength[np.nonzero(np.diff(wavelength) == 0.0)[0][0]]
            raise ValueError(f"{self.name}: wavelength {twice!r} m appears twice")
        for name, array in (("wavelength", wavelength), ("level", level)):
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        object.__setattr__(self, "_log_wavelength", np.log10(wavelength[::-1]))

    @property
    def longest(self) -> float:
        """Longest wavelength of the spectrum, m."""
        return float(self.wavelength[0])

    @property
    def shortest(self) -> float:
        """Shortest wavelength of the spectrum, m."""
        return float(self.wavelength[-1])

    def rms(self, wavelength: object) -> np.ndarray:
        """Band rms roughness r = 1 µm · 10^(L/20) at ``wavelength`` (m), L linear in lg λ.

        Parameters
        ----------
        wavelength : array_like of float
            Wavelengths, m, inside [shortest, longest].

        Returns
        -------
        numpy.ndarray
            r, m, the shape of ``wavelength``.
        """
        lam = as_real_array("wavelength", wavelength, unit="m", low=0.0, low_open=True)
        outside = (lam < self.shortest * (1 - 1e-12)) | (lam > self.longest * (1 + 1e-12))
        if np.any(outside):
            raise ValueError(
                f"wavelength must lie in [{self.shortest:g}, {self.longest:g}] m (the range of "
                f"{self.name}), got {float(lam[outside].flat[0])!r}"
            )
        log_lam = np.clip(np.log10(lam), self._log_wavelength[0], self._log_wavelength[-1])
        level = np.interp(log_lam, self._log_wavelength, self.level[::-1])
        return REFERENCE_ROUGHNESS * 10.0 ** (level / 20.0)


def _check_levels(level: np.ndarray, name: str) -> None:
    low, high = LEVEL_RANGE
    bad = (level < low) | (level > high)
    if np.any(bad):
        raise ValueError(
            f"{name}: level must lie in [{low:g}, {high:g}] dB re 1 µm, "
            f"got {float(level[bad].flat[0])!r}"
        )


# --------------------------------------------------------------------------- band values
def unevenness_bands(
    spectrum: RoughnessSpectrum, f_centres: object, speed: float, paper: object
) -> np.ndarray:
    """Band unevenness s_W (m) from a roughness spectrum at train speed ``speed``.

    Parameters
    ----------
    spectrum : RoughnessSpectrum
        The roughness spectrum.
    f_centres : array_like of float
        Band centre frequencies, Hz, > 0.
    speed : float
        Train speed v_T, m/s; band b sees λ_b = v_T / f_b.
    paper : array_like of float
        Formula 26's s_W per band, m: kept where λ_b is longer than the spectrum's range.

    Returns
    -------
    numpy.ndarray
        s_W per band, m.

    Raises
    ------
    ValueError
        If a band's wavelength is shorter than the spectrum's shortest.
    """
    f = as_real_array("f_centres", f_centres, unit="Hz", low=0.0, low_open=True)
    speed = check_positive("speed", speed, unit="m/s")
    lam = speed / f
    short = lam < spectrum.shortest * (1.0 - 1e-12)
    if np.any(short):
        raise ValueError(
            f"unevenness: {spectrum.name} reaches down to {spectrum.shortest:g} m only, but the "
            f"{f[short].flat[-1]:.4g} Hz band at {speed * 3.6:g} km/h needs λ = "
            f"{lam[short].flat[-1]:.4g} m"
        )
    inside = lam <= spectrum.longest * (1.0 + 1e-12)
    result = np.array(paper, dtype=float, copy=True)
    result[inside] = spectrum.rms(np.minimum(lam[inside], spectrum.longest))
    return result


def axle_box_loads(acceleration: object, wheelset_mass: float) -> np.ndarray:
    """Dynamic axle load per band F_b = m_W a_b, N (paper §5.1, formula 1: a rigid wheelset).

    Parameters
    ----------
    acceleration : array_like of float
        Band rms axle-box acceleration a_b, m/s², in [0, 1e4].
    wheelset_mass : float
        Unsprung mass per axle m_W, kg, >= 0.

    Returns
    -------
    numpy.ndarray
        F_b, N.
    """
    a = check_axle_box_acceleration(acceleration)
    mass = float(wheelset_mass)
    if not (math.isfinite(mass) and mass >= 0.0):
        raise ValueError(f"wheelset_mass must lie in [0, inf) kg, got {shown(wheelset_mass)}")
    return mass * a


def check_axle_box_acceleration(acceleration: object) -> np.ndarray:
    a = as_real_array("axle_box_acceleration", acceleration, unit="m/s²", low=0.0)
    high = AXLE_BOX_ACCELERATION_RANGE[1]
    if np.any(a > high):
        raise ValueError(
            f"axle_box_acceleration must lie in [0, {high:g}] m/s², "
            f"got {float(a[a > high].flat[0])!r}"
        )
    return a


# --------------------------------------------------------------------------- the option
@dataclass(frozen=True, kw_only=True, eq=False)
class Excitation:
    """A non-default excitation input, as :func:`resolve_excitation` resolves it.

    Attributes
    ----------
    roughness : RoughnessSpectrum or None
        Replaces formula 26's unevenness s_W on its wavelength range (None: formula 26).
    axle_box_acceleration : numpy.ndarray or None
        Band rms axle-box accelerations a_b, m/s² (None: the irregularity model).
    """

    roughness: RoughnessSpectrum | None = None
    axle_box_acceleration: np.ndarray | None = None

    def transfers(self, transfers: dict, *, grid, speed: float, vehicle) -> dict:
        """Replace predict's per-type (H at the grid nodes, band amplitude) pairs.

        ``transfers`` maps support, unevenness, stiffness, sleeper to (H in N/m, s_b in m), so
        that F_b = s_b sqrt(<|H|²>_b). With axle-box accelerations the whole map becomes one
        entry ``axle_box``: H = 1 (N/N, a flat force spectrum inside each band) and
        s_b = F_b = m_W a_b (N). With a roughness spectrum only ``unevenness`` changes.
        """
        if self.axle_box_acceleration is not None:
            loads = axle_box_loads(self.axle_box_acceleration, vehicle.wheelset_mass)
            return {"axle_box": (np.ones(grid.frequencies.shape), loads)}
        h_v, paper = transfers["unevenness"]
        changed = dict(transfers)
        changed["unevenness"] = (h_v, unevenness_bands(self.roughness, grid.centres, speed, paper))
        return changed

    def settings(self) -> dict:
        """What the prediction's ``settings`` records of this input."""
        if self.axle_box_acceleration is not None:
            return {"excitation": "axle_box_acceleration"}
        return {"excitation": "irregularities", "unevenness": self.roughness.name}
