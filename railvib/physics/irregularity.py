"""Irregularity spectra of site W (paper §5.1, formula 26), as amplitudes per third-octave band.

A spatial irregularity of wavelength λ is passed by a train at speed v_T with the frequency
f = v_T / λ, so every spectrum here is a function of the band centre frequency ``f`` and the
speed, through ``λ = v_T / f``:

- geometric irregularity of the track support (subgrade), ``s_S = s_S1 (λ/λ_1)²`` with
  s_S1 = 0.02 mm at λ_1 = 1.2 m;
- combined unevenness of wheel and rail, ``s_W = s_W1 (λ/λ_1)`` with s_W1 = 0.01 mm at
  λ_1 = 1.2 m;
- relative variation of the support stiffness, ``k_1/k_0 = 20 %`` in every band;
- the sleeper-passage excitation, an effective irregularity ``s_D = 0.012 mm``.

All values are amplitudes per one-third-octave band, in the same band normalisation as the
rest of railvib (see :mod:`railvib.physics.bands`); they enter the force transfer functions of
formulas 6 and 7 band by band. Units are SI: metres, m/s, Hz.

Sleeper passage (a reading of the paper). The paper says only that "the stiffness variation by
the sleeper passage is included as an effective irregularity of s_D = 0.012 mm". The stiffness
of the track varies periodically between the sleepers and over them, with the sleeper spacing
d, so a passing wheel sees it at the sleeper-passing frequency ``f_D = v_T / d``: a line, not a
broad spectrum. railvib therefore puts the whole amplitude s_D into the one third-octave band
that contains f_D and zero into all others (its harmonics are not modelled). This agrees with
the axle-box measurements of the paper, which show the sleeper passage as a raised 32 Hz band
at 63 km/h (f_D = 17.5 m/s / 0.6 m = 29.2 Hz, inside the 31.5 Hz band, 28.2–35.5 Hz). Such an
effective irregularity from a stiffness variation belongs with the vehicle–track transfer
function H_V* of formula 7 (static track stiffness in the numerator), as the paper states.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.validate import as_frequencies, check_non_negative, check_positive, check_range, shown
from .bands import _band_number

__all__ = [
    "IrregularityBands",
    "IrregularitySpectra",
    "sleeper_passage_irregularity",
    "stiffness_variation",
    "support_irregularity",
    "unevenness",
]


def _wavelength_ratio(f: object, speed: object, reference_wavelength: object) -> np.ndarray:
    """λ/λ_1 = v_T / (f λ_1), refused where it would leave 1e-150 … 1e150 (its square overflows)."""
    f = as_frequencies(f, allow_zero=False)
    speed = check_positive("speed", speed, unit="m/s")
    reference_wavelength = check_positive("reference_wavelength", reference_wavelength, unit="m")
    return _ratio(f, speed, reference_wavelength)


def _ratio(f: np.ndarray, speed: float, reference_wavelength: float) -> np.ndarray:
    """:func:`_wavelength_ratio` of checked arguments (its overflow guard kept)."""
    exponent = np.log10(speed) - np.log10(f) - np.log10(reference_wavelength)
    if np.any(np.abs(exponent) > 150.0):
        raise ValueError(
            "f must keep the wavelength ratio v_T / (f λ_1) within [1e-150, 1e150], got "
            f"10^{exponent.flat[np.argmax(np.abs(exponent))]:.0f} (speed = {shown(speed)} m/s, "
            f"reference_wavelength = {shown(reference_wavelength)} m)"
        )
    return speed / (f * reference_wavelength)


def support_irregularity(
    f: object, speed: float, *, amplitude: float = 0.02e-3, reference_wavelength: float = 1.2
) -> np.ndarray:
    """Geometric irregularity of the track support, s_S = s_S1 (λ/λ_1)², per band (formula 26).

    Parameters
    ----------
    f : array_like of float
        Band centre frequencies, Hz, > 0.
    speed : float
        Train speed v_T, m/s, > 0; the wavelength is λ = v_T / f.
    amplitude : float, keyword-only
        s_S1, the band amplitude at λ = λ_1, m, >= 0 (paper: 0.02 mm).
    reference_wavelength : float, keyword-only
        λ_1, m, > 0 (paper: 1.2 m).

    Returns
    -------
    numpy.ndarray
        s_S, m, same shape as ``f``.
    """
    ratio = _wavelength_ratio(f, speed, reference_wavelength)
    amplitude = check_non_negative("amplitude", amplitude, unit="m")
    return amplitude * ratio**2


def unevenness(
    f: object, speed: float, *, amplitude: float = 0.01e-3, reference_wavelength: float = 1.2
) -> np.ndarray:
    """Combined wheel and rail unevenness, s_W = s_W1 (λ/λ_1), per band (formula 26).

    Parameters
    ----------
    f : array_like of float
        Band centre frequencies, Hz, > 0.
    speed : float
        Train speed v_T, m/s, > 0; the wavelength is λ = v_T / f.
    amplitude : float, keyword-only
        s_W1, the band amplitude at λ = λ_1, m, >= 0 (paper: 0.01 mm).
    reference_wavelength : float, keyword-only
        λ_1, m, > 0 (paper: 1.2 m).

    Returns
    -------
    numpy.ndarray
        s_W, m, same shape as ``f``.
    """
    ratio = _wavelength_ratio(f, speed, reference_wavelength)
    amplitude = check_non_negative("amplitude", amplitude, unit="m")
    return amplitude * ratio


def stiffness_variation(f: object, *, relative_amplitude: float = 0.2) -> np.ndarray:
    """Relative variation of the support stiffness k_1/k_0 per band, constant (paper: 20 %).

    Parameters
    ----------
    f : array_like of float
        Band centre frequencies, Hz, > 0 (only their shape is used).
    relative_amplitude : float, keyword-only
        k_1/k_0, dimensionless, in [0, 1) so that the support stays positive (paper: 0.2).

    Returns
    -------
    numpy.ndarray
        k_1/k_0, dimensionless, same shape as ``f``.
    """
    f = as_frequencies(f, allow_zero=False)
    relative_amplitude = check_range(
        "relative_amplitude", relative_amplitude, 0.0, 1.0, high_open=True
    )
    return np.full(f.shape, relative_amplitude)


def sleeper_passage_irregularity(
    f: object, speed: float, *, sleeper_spacing: float = 0.6, amplitude: float = 0.012e-3
) -> np.ndarray:
    """Effective irregularity of the sleeper passage s_D, in the band of f_D = v_T / d.

    The whole amplitude goes to the one-third-octave band that contains the sleeper-passing
    frequency; every other band gets zero (see the module notes for this reading of the paper).
    Each ``f`` is read as the centre of its IEC base-10 band, so exact and nominal centres give
    the same result; on a grid finer than the bands every frequency inside the band is marked.

    Parameters
    ----------
    f : array_like of float
        Band centre frequencies, Hz, > 0.
    speed : float
        Train speed v_T, m/s, > 0.
    sleeper_spacing : float, keyword-only
        Sleeper distance d, m, > 0 (paper: 0.6 m).
    amplitude : float, keyword-only
        s_D, m, >= 0 (paper: 0.012 mm).

    Returns
    -------
    numpy.ndarray
        s_D in the sleeper-passing band, else 0, m, same shape as ``f``.
    """
    f = as_frequencies(f, allow_zero=False)
    speed = check_positive("speed", speed, unit="m/s")
    sleeper_spacing = check_positive("sleeper_spacing", sleeper_spacing, unit="m")
    amplitude = check_non_negative("amplitude", amplitude, unit="m")
    return _sleeper_passage(f, speed, sleeper_spacing, amplitude)


def _sleeper_passage(
    f: np.ndarray, speed: float, sleeper_spacing: float, amplitude: float
) -> np.ndarray:
    """:func:`sleeper_passage_irregularity` of checked arguments."""
    # Band of f_D = v_T / d, as in band_number but in logarithms (no overflow for any input).
    passing = np.floor(10.0 * (np.log10(speed) - np.log10(sleeper_spacing) - 3.0) + 0.5)
    return np.where(_band_number(f) == passing, amplitude, 0.0)


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class IrregularityBands:
    """Band amplitudes of the four irregularity components at one train speed.

    Attributes
    ----------
    frequency : numpy.ndarray
        Band centre frequencies, Hz.
    speed : float
        Train speed v_T, m/s.
    wavelength : numpy.ndarray
        λ = v_T / f, m.
    support : numpy.ndarray
        Geometric track-support irregularity s_S, m.
    unevenness : numpy.ndarray
        Wheel and rail unevenness s_W, m.
    stiffness : numpy.ndarray
        Relative support-stiffness variation k_1/k_0, dimensionless.
    sleeper : numpy.ndarray
        Sleeper-passage effective irregularity s_D (non-zero in one band only), m.
    """

    frequency: np.ndarray
    speed: float
    wavelength: np.ndarray
    support: np.ndarray
    unevenness: np.ndarray
    stiffness: np.ndarray
    sleeper: np.ndarray

    def as_dict(self) -> dict[str, np.ndarray]:
        """The four irregularity components by name (support, unevenness, stiffness, sleeper)."""
        return {
            "support": self.support,
            "unevenness": self.unevenness,
            "stiffness": self.stiffness,
            "sleeper": self.sleeper,
        }


@dataclass(frozen=True, kw_only=True)
class IrregularitySpectra:
    """Parameters of the irregularity spectra of formula 26 (defaults: the paper's site W).

    Parameters
    ----------
    support_amplitude : float
        s_S1, band amplitude of the track-support irregularity at λ_1, m, >= 0 (0.02 mm).
    unevenness_amplitude : float
        s_W1, band amplitude of the wheel and rail unevenness at λ_1, m, >= 0 (0.01 mm).
    reference_wavelength : float
        λ_1, m, > 0 (1.2 m).
    stiffness_variation : float
        k_1/k_0, relative support-stiffness variation, in [0, 1) (0.2).
    sleeper_spacing : float
        Sleeper distance d, m, > 0 (0.6 m).
    sleeper_amplitude : float
        s_D, effective sleeper-passage irregularity, m, >= 0 (0.012 mm).
    """

    support_amplitude: float = 0.02e-3
    unevenness_amplitude: float = 0.01e-3
    reference_wavelength: float = 1.2
    stiffness_variation: float = 0.2
    sleeper_spacing: float = 0.6
    sleeper_amplitude: float = 0.012e-3

    def __post_init__(self) -> None:
        checked = {
            "support_amplitude": check_non_negative(
                "support_amplitude", self.support_amplitude, unit="m"
            ),
            "unevenness_amplitude": check_non_negative(
                "unevenness_amplitude", self.unevenness_amplitude, unit="m"
            ),
            "reference_wavelength": check_positive(
                "reference_wavelength", self.reference_wavelength, unit="m"
            ),
            "stiffness_variation": check_range(
                "stiffness_variation", self.stiffness_variation, 0.0, 1.0, high_open=True
            ),
            "sleeper_spacing": check_positive("sleeper_spacing", self.sleeper_spacing, unit="m"),
            "sleeper_amplitude": check_non_negative(
                "sleeper_amplitude", self.sleeper_amplitude, unit="m"
            ),
        }
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    def bands(self, f_centres: object, speed: float) -> IrregularityBands:
        """Band amplitudes of all components for the band centres ``f_centres`` at ``speed``.

        Parameters
        ----------
        f_centres : array_like of float
            Band centre frequencies, Hz, > 0 (e.g. :func:`railvib.physics.bands.band_centres`).
        speed : float
            Train speed v_T, m/s, > 0.

        Returns
        -------
        IrregularityBands
            Read-only arrays of the shape of ``f_centres``.
        """
        f = as_frequencies(f_centres, "f_centres", allow_zero=False)
        return self._bands(f, check_positive("speed", speed, unit="m/s"))

    def _bands(self, f: np.ndarray, speed: float) -> IrregularityBands:
        """:meth:`bands` of checked band centres (a float array, Hz, > 0) and speed (> 0): the
        engine's kernel, no argument checks."""
        f = np.asarray(f, dtype=float)
        lam1 = self.reference_wavelength
        ratio = _ratio(f, speed, lam1)  # the components' formulas on checked values
        return IrregularityBands(
            frequency=_frozen(f),
            speed=speed,
            wavelength=_frozen(lam1 * ratio),
            support=_frozen(self.support_amplitude * ratio**2),
            unevenness=_frozen(self.unevenness_amplitude * ratio),
            stiffness=_frozen(np.full(f.shape, self.stiffness_variation)),
            sleeper=_frozen(
                _sleeper_passage(f, speed, self.sleeper_spacing, self.sleeper_amplitude)
            ),
        )
