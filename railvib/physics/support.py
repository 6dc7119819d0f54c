"""The soil under the track as a stiffness per length k_S(ω, ξ) (paper formula 3, Appendix A).

The track model needs only the soil stiffness under its bottom level, never a soil class. Three
kinds of support provide it, all with the same small interface (``__call__(omega, xi)``,
``static(xi)`` and ``reference_stiffness``):

- :class:`WinklerSupport` — k_S*(ω) = k_W + iωc_W, the same for every wavenumber;
- :class:`ContinuousSupport` — the strip stiffness 1/H_SS(ξ, ω) of a continuous soil of width b
  (half-space or layered; anything with ``strip_stiffness(xi, f, width)``);
- :class:`CallableSupport` — any user function k_S(ω, ξ).

:func:`track_support` turns what a user passes as ``soil`` into one of these: a support is used as
it is, a callable is wrapped, and a soil object becomes its continuous strip stiffness or its
fitted Winkler approximation (:func:`winkler_support`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from ..base.memo import memoize
from ..base.validate import check_non_negative, check_positive

SupportKind = Literal["continuous", "winkler"]


class Support(Protocol):
    """What the track model asks of the soil."""

    reference_stiffness: float

    def __call__(self, omega: np.ndarray, xi: np.ndarray) -> np.ndarray: ...

    def static(self, xi: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True, kw_only=True)
class WinklerSupport:
    """Winkler support k_S*(ω) = k_W + iωc_W, independent of the wavenumber.

    Parameters
    ----------
    stiffness : float
        k_W, N/m² (stiffness per length of track).
    damping : float
        c_W, N·s/m² (viscous damping per length of track).
    """

    stiffness: float
    damping: float = 0.0

    def __post_init__(self) -> None:
        check_positive("stiffness", self.stiffness, unit="N/m^2")
        check_non_negative("damping", self.damping, unit="N s/m^2")

    @property
    def reference_stiffness(self) -> float:
        """Static stiffness k_W, N/m²."""
        return self.stiffness

    def __call__(self, omega: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """k_W + iωc_W broadcast against ``xi``, N/m²."""
        omega = np.asarray(omega, dtype=float)
        return (self.stiffness + 1j * omega * self.damping) + 0.0 * np.asarray(xi)

    def static(self, xi: np.ndarray) -> np.ndarray:
        """Static stiffness k_W for every wavenumber, N/m²."""
        return np.full(np.shape(xi), self.stiffness, dtype=complex)


@dataclass(frozen=True, kw_only=True)
class ContinuousSupport:
    """Strip stiffness of a continuous soil under a track of width b (formulas A2, A3).

    Parameters
    ----------
    soil : object
        Anything with ``strip_stiffness(xi, f, width)`` and ``winkler_fit(width, wavenumber)``
        (:class:`railvib.HalfSpace`, :class:`railvib.LayeredSoil`).
    width : float
        Track width b on the soil, m.
    reference_stiffness : float
        Static stiffness of the Winkler fit at the track's characteristic wavenumber, N/m²; used
        to scale the wavenumber quadrature and as k_0 of the stiffness variation (formula 15).
    quadrature : railvib.base.numerics.Quadrature, optional
        The soil's numerical settings (None: its default); another soil object is called
        without them.
    """

    soil: object
    width: float
    reference_stiffness: float
    quadrature: object = None

    def __call__(self, omega: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """Dynamic strip stiffness k_S(ω, ξ), N/m²."""
        strip_stiffness = soil_kernel(self.soil, "strip_stiffness", self.quadrature)
        return strip_stiffness(xi, np.asarray(omega) / (2.0 * np.pi), self.width)

    def static(self, xi: np.ndarray) -> np.ndarray:
        """Static strip stiffness k_S(0, ξ), N/m² (ξ > 0)."""
        return soil_kernel(self.soil, "strip_stiffness", self.quadrature)(xi, 0.0, self.width)


def soil_kernel(soil: object, method: str, quadrature: object = None) -> Callable:
    """The soil's ``method`` for the engine: a railvib soil's unchecked kernel ``_<method>``
    (the engine's wavenumbers, frequencies and widths are in range by construction; the public
    method checks its arguments), given the numerical settings ``quadrature`` where they are
    not None; else the public method of any other soil object."""
    kernel = getattr(soil, "_" + method, None)
    if kernel is None:
        return getattr(soil, method)
    if quadrature is None:
        return kernel
    return functools.partial(kernel, quadrature=quadrature)


@dataclass(frozen=True, kw_only=True)
class CallableSupport:
    """Any user-supplied soil stiffness k_S(ω, ξ) in N/m² (ω in rad/s, ξ in rad/m)."""

    # compared (and hashed) by identity: two functions are two supports, whatever their values
    function: Callable[[np.ndarray, np.ndarray], np.ndarray]
    reference_stiffness: float

    def __call__(self, omega: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """The user's k_S(ω, ξ), checked for finite values."""
        value = np.asarray(self.function(omega, xi), dtype=complex)
        if not np.all(np.isfinite(value)):
            raise ValueError("the soil stiffness function returned non-finite values")
        return np.broadcast_to(value, np.broadcast_shapes(np.shape(omega), np.shape(xi)))

    def static(self, xi: np.ndarray) -> np.ndarray:
        """The user's k_S(0, ξ)."""
        return self(np.zeros(1), xi)


def characteristic_wavenumber(stiffness: float, bending_stiffness: float) -> float:
    """β = (k / 4EI)^¼, rad/m: the decay wavenumber of a beam on a Winkler foundation."""
    return (stiffness / (4.0 * bending_stiffness)) ** 0.25


def winkler_support(
    soil: object,
    *,
    width: float,
    bending_stiffness: float,
    iterations: int = 8,
    quadrature: object = None,
) -> WinklerSupport:
    """Fitted Winkler approximation of a continuous soil under a track.

    The soil's strip stiffness depends on the wavenumber; a Winkler support needs one value. It
    is taken at the track's own characteristic wavenumber β = (k_W / 4EI)^¼, which itself depends
    on k_W: the fixed point is found by iteration (k_W grows about linearly with β, so the
    iteration contracts by about ¼ per step; 8 steps leave a relative error below 1e-4).

    Parameters
    ----------
    soil : object
        Anything with ``winkler_fit(width, wavenumber)`` returning (k_W in N/m², c_W in N·s/m²).
    width : float
        Track width b on the soil, m.
    bending_stiffness : float
        Bending stiffness of the whole track, N·m².
    iterations : int
        Fixed-point iterations.
    quadrature : railvib.base.numerics.Quadrature, optional
        The soil's numerical settings (None: its default).
    """
    winkler_fit = soil_kernel(soil, "winkler_fit", quadrature)
    wavenumber = 1.0
    for _ in range(iterations):
        stiffness, damping = winkler_fit(width, wavenumber)
        wavenumber = characteristic_wavenumber(stiffness, bending_stiffness)
    stiffness, damping = winkler_fit(width, wavenumber)
    return WinklerSupport(stiffness=float(stiffness), damping=float(damping))


@memoize()
def track_support(
    soil: object,
    *,
    width: float,
    bending_stiffness: float,
    kind: SupportKind = "continuous",
    quadrature: object = None,
) -> Support:
    """Turn ``soil`` into a support for a track of the given width and bending stiffness.

    Parameters
    ----------
    soil : WinklerSupport, ContinuousSupport, CallableSupport, callable or soil object
        A support is returned as it is; a callable ``k_S(omega, xi)`` (N/m²) is wrapped; a soil
        (half-space or layered) gives its strip stiffness (``kind="continuous"``) or its fitted
        Winkler approximation (``kind="winkler"``).
    width : float
        Track width b on the soil, m.
    bending_stiffness : float
        Bending stiffness of the whole track, N·m² (for the Winkler fit).
    kind : {"continuous", "winkler"}
        How a soil object supports the track.
    quadrature : railvib.base.numerics.Quadrature, optional
        The soil's numerical settings for its strip stiffness and Winkler fit (None: its
        default; :func:`railvib.engine.sources.resolved_support` gives the case's).
    """
    if isinstance(soil, WinklerSupport | ContinuousSupport | CallableSupport):
        return soil
    if hasattr(soil, "strip_stiffness") and hasattr(soil, "winkler_fit"):
        winkler = winkler_support(
            soil, width=width, bending_stiffness=bending_stiffness, quadrature=quadrature
        )
        if kind == "winkler":
            return winkler
        if kind == "continuous":
            return ContinuousSupport(
                soil=soil,
                width=width,
                reference_stiffness=winkler.reference_stiffness,
                quadrature=quadrature,
            )
        raise ValueError(f"support must be 'continuous' or 'winkler', got {kind!r}")
    if callable(soil):
        reference = float(abs(np.asarray(soil(np.zeros(1), np.ones(1)))).ravel()[0])
        if not (np.isfinite(reference) and reference > 0.0):
            raise ValueError(
                "a soil stiffness function must give a finite k_S(0, 1 rad/m) > 0 N/m^2, "
                f"got {reference!r}"
            )
        return CallableSupport(function=soil, reference_stiffness=reference)
    raise ValueError(
        "soil must be a HalfSpace, LayeredSoil, WinklerSupport or a function k_S(omega, xi), "
        f"got {type(soil).__name__}"
    )
