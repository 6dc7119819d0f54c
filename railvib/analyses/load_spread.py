"""How a track's load spreads into the soil: the resultant per load point against the
distribution along the track that the track's deflection gives (issue 32, item 2).

railvib's dynamic loads reach the soil as the chain's resultant force H_T(ω) = F_S/F_T
(formula 5, the ξ = 0 value of the force density's spectrum) at the moving load point, a point
load on the soil surface. A slab spreads that force along the track: a rail force at y = 0 loads
the soil with the density whose spectrum is H_T(ω, ξ) = k_S(ω, ξ) e_nᵀ K_TS(ω, ξ)⁻¹ e₁. At the
receiver (x, y) the two give

    resultant:     u_R(x, y, ω) = H_T(ω, 0) H_S(x, y, ω)
    distributed:   u_D(x, y, ω) = (1/2π) ∫ H_T(ω, ξ) Ĥ_S(x, ξ, ω) e^{iξy} dξ,

Ĥ_S the transform of H_S along the track. :func:`load_spread_effect` computes both for the load
points y_j of the moving-point weight G (:func:`railvib.engine.sources.moving_point_weights`:
Σ_j h_j² |ω u(x, y_j)|²) by FFT along the track and returns the ratio of the two weights per
frequency, i.e. how much the distribution changes the dynamic part's band energy, in dB.

Numerics: H_S on a grid of ``step`` along |y| < ``half_length`` (Hann-tapered over its outer
quarter), its FFT, the chain's H_T(ω, ξ) on the FFT's wavenumbers, the inverse FFT. The
periodic images of the load lie 2 ``half_length`` away; at 8 Hz on site W (soil damping 2.5 %)
they weigh e^{−2.5} of the direct field at 512 m, less above. The comparison is a measurement,
not part of :func:`railvib.predict`.
"""

from __future__ import annotations

import numpy as np

from ..base.validate import as_real_array, check_positive
from ..physics.pulses import ExcitationPoints
from ..physics.soil import point_transfer_table
from ..physics.track import Track, chain_response
from ..physics.track_response import resolve_support

__all__ = ["load_spread_effect"]


def load_spread_effect(
    track: Track,
    soil: object,
    x: object,
    f: object,
    *,
    points: ExcitationPoints | None = None,
    half_length: float = 256.0,
    step: float = 0.25,
) -> np.ndarray:
    """10 lg(G_distributed / G_resultant): the change of the dynamic loads' moving-point
    weight when the load spreads along the track as the track's deflection gives, dB.

    Parameters
    ----------
    track : Track
        The track (on its continuous strip support of ``soil``).
    soil : HalfSpace or LayeredSoil
        The soil.
    x : array_like
        Receiver distances, m, > 0, shape (n_x,).
    f : array_like
        Frequencies, Hz, > 0, shape (n_f,).
    points : ExcitationPoints, optional
        The load points and their window (default: the track's spacing, 100 m).
    half_length : float
        Half the length of the FFT's record along the track, m.
    step : float
        Its step, m.

    Returns
    -------
    ndarray
        dB, shape (n_x, n_f): positive where the distributed load gives the larger weight.
    """
    x = as_real_array("x", x, unit="m", low=0.0, low_open=True).ravel()
    f = as_real_array("f", f, unit="Hz", low=0.0, low_open=True).ravel()
    half_length = check_positive("half_length", half_length, unit="m")
    step = check_positive("step", step, unit="m")
    points = ExcitationPoints(spacing=track.sleeper_spacing) if points is None else points
    n = 2 * int(round(half_length / step))
    grid = ExcitationPoints(spacing=step, length=n * step)
    y = grid.positions[:-1]  # n points: -L ... L - step
    table = point_transfer_table(soil, x, f, grid)[:, :-1, :]  # (n_x, n, n_f)
    taper = _tukey(y, half_length)
    spectrum = np.fft.fft(np.fft.ifftshift(table * taper[None, :, None], axes=1), axis=1)
    xi = 2.0 * np.pi * np.fft.fftfreq(n, d=step)
    h_t = _force_density_spectrum(track, soil, f, np.abs(xi))  # (n, n_f), even in ξ
    distributed = np.fft.fftshift(np.fft.ifft(spectrum * h_t[None], axis=1), axes=1)
    resultant = table * h_t[0][None, None, :]
    at = np.rint(points.positions / step).astype(int) + n // 2  # the load points on the grid
    weights = points.window[None, :, None] ** 2
    g_d = np.sum(weights * np.abs(distributed[:, at, :]) ** 2, axis=1)
    g_r = np.sum(weights * np.abs(resultant[:, at, :]) ** 2, axis=1)
    return 10.0 * np.log10(g_d / g_r)


def _tukey(y: np.ndarray, half_length: float) -> np.ndarray:
    """1 over |y| < 3L/4, a raised cosine to 0 at |y| = L."""
    outer = np.clip((np.abs(y) - 0.75 * half_length) / (0.25 * half_length), 0.0, 1.0)
    return 0.5 * (1.0 + np.cos(np.pi * outer))


def _force_density_spectrum(track: Track, soil: object, f: np.ndarray, xi: np.ndarray):
    """H_T(ω, ξ) = k_S(ω, ξ) e_nᵀ K_TS(ω, ξ)⁻¹ e₁ on the continuous support, (n_ξ, n_f)."""
    support = resolve_support(track, soil, "continuous")
    omega = 2.0 * np.pi * f[None, :]
    xi = xi[:, None]
    soil_stiffness = support(omega, xi)
    _, transmission = chain_response(track.reduced(), omega, xi, soil_stiffness)
    return soil_stiffness * transmission
