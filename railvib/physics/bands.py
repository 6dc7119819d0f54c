r"""One-third-octave bands and band values of spectra (paper formula 23).

Bands
-----
railvib uses the IEC 61260-1 base-10 one-third-octave bands. Band ``n`` (an integer) has the exact
mid-band frequency ``f_m = 1000 · 10^(n/10)`` Hz and the edges ``f_m · 10^(∓1/20)``, so adjacent
bands share an edge and the bandwidth is ``(10^(1/20) − 10^(−1/20)) f_m ≈ 0.2308 f_m`` (the
paper's ``df_T ≈ 0.23 f_T``; base-2 edges 2^(∓1/6) would give 0.2316 f_m). Bands are selected
and labelled by their *nominal* frequencies (1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8 times a
power of ten); computations always use the exact values. The paper's range 1–250 Hz is 25
bands, n = −30 … −6, with edges 0.891 … 281.8 Hz.

Normalisation (the project's definition)
-----------------------------------------
For a transient ``v(t)`` with the Fourier transform

    V(f) = ∫ v(t) e^{−i2πft} dt        (unit of v times s; used one-sided, f ≥ 0),

the energy in band b is

    E_b = 2 ∫_{f_lo}^{f_hi} |V(f)|² df                (unit of v squared times s),

so that, for a real signal, the band energies of bands that together cover the spectrum add up
to ``∫ v(t)² dt`` (Parseval). The band value is the rms over a reference time ``T_ref``:

    v_b = sqrt(E_b / T_ref),   T_ref = 1 / df_ref = 2 s by default,

where ``df_ref = 0.5 Hz`` is the reference bandwidth of formula 23.

Why this is formula 23: the paper's band value from the ``n_T`` spectral samples ``f_l`` inside a
band reads (its layout lost in the text) ``v(f_T) = sqrt(2 · (1/n_T) Σ_l |v(f_l)|² · df · df_T)``
with ``df = df_ref = 0.5 Hz``. Observing the transient in a window of length ``T_ref = 1/df_ref``
turns ``V`` into spectral lines spaced ``df_ref``: the Fourier-series coefficient of the line at
``f_l`` is ``c_l = V(f_l) df_ref`` and the real harmonic ``2|c_l| cos(...)`` has the rms amplitude
``a_l = sqrt(2)·|V(f_l)|·df_ref``. The band holds ``df_T/df_ref`` such lines, incoherent with each
other, so its rms is

    sqrt((1/n_T) Σ_l a_l² · df_T/df_ref) = sqrt(2 · (1/n_T) Σ_l |V(f_l)|² · df_T · df_ref)

(the reading notes' form ``sqrt((1/n_T) Σ v² df_T/df)`` with ``v`` the line amplitudes; the
paper's form with ``v`` the spectral density). With the band mean ``(1/n_T) Σ_l |V(f_l)|²``
replaced by the exact band average ``(1/df_T) ∫ |V|² df`` this is
``sqrt(2 ∫|V|² df · df_ref) = sqrt(E_b / T_ref)``, i.e. exactly the definition above.

Integration
-----------
Spectra given on a frequency grid are integrated exactly as their piecewise-linear interpolant:
band edges that fall between samples split the cell, so no energy is lost or counted twice
between neighbouring bands. The grid must cover every requested band completely (to a relative
1e-9 at the outermost edges); otherwise a :class:`ValueError` names the band. The grid step
should be small against the narrowest bandwidth (0.23 Hz at 1 Hz): zero-pad time signals
(``n_fft``) for fine resolution.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..base.validate import as_real_array, check_int, check_positive, check_range

__all__ = [
    "BandGrid",
    "REFERENCE_BANDWIDTH",
    "REFERENCE_TIME",
    "band_centres",
    "band_edges",
    "band_energies",
    "band_mean_square",
    "band_number",
    "band_rms_average",
    "band_values",
    "band_values_from_signal",
    "band_widths",
    "energy_sum",
    "fourier_transform",
    "nominal_centres",
]

#: Reference bandwidth df_ref of formula 23, Hz.
REFERENCE_BANDWIDTH = 0.5
#: Reference time T_ref = 1 / df_ref of the band values, s.
REFERENCE_TIME = 1.0 / REFERENCE_BANDWIDTH

# Nominal mantissas (times 100) of the ten bands of a decade, indexed by n mod 10.
_NOMINAL_MANTISSA = (100, 125, 160, 200, 250, 315, 400, 500, 630, 800)
# Frequencies that band selection accepts, Hz (1 µHz to 1 GHz keeps every edge finite).
_F_LOW, _F_HIGH = 1e-6, 1e9
# Relative slack for comparing nominal labels and grid ends with band limits.
_REL_TOL = 1e-9


def _nominal(n: int) -> float:
    """Nominal mid-band frequency of band ``n``, Hz, as the correctly rounded decimal."""
    mantissa = _NOMINAL_MANTISSA[n % 10]
    exponent = n // 10 + 1
    if exponent >= 0:
        return float(mantissa * 10**exponent)
    return mantissa / 10**-exponent


def _band_numbers(f_min: object, f_max: object) -> np.ndarray:
    """Integers n of the bands whose nominal frequency lies in [f_min, f_max]."""
    f_min = check_range("f_min", f_min, _F_LOW, _F_HIGH, unit="Hz")
    f_max = check_range("f_max", f_max, _F_LOW, _F_HIGH, unit="Hz")
    if f_max < f_min:
        raise ValueError(
            f"f_max must lie in [f_min, {_F_HIGH:g}] = [{f_min!r}, {_F_HIGH:g}] Hz, got {f_max!r}"
        )
    first = int(np.floor(10.0 * np.log10(f_min / 1000.0))) - 2
    last = int(np.ceil(10.0 * np.log10(f_max / 1000.0))) + 2
    numbers = [
        n
        for n in range(first, last + 1)
        if f_min * (1.0 - _REL_TOL) <= _nominal(n) <= f_max * (1.0 + _REL_TOL)
    ]
    if not numbers:
        raise ValueError(
            f"f_min, f_max = {f_min!r}, {f_max!r} Hz hold no nominal one-third-octave frequency; "
            "widen the range (e.g. f_min=1, f_max=250)"
        )
    return np.asarray(numbers, dtype=int)


def _exact_centres(numbers: np.ndarray) -> np.ndarray:
    return 1000.0 * 10.0 ** (numbers / 10.0)


def _exact_edges(numbers: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # Written as 1000·10^((2n ∓ 1)/20) so that the upper edge of band n and the lower edge of
    # band n + 1 are the same floating-point number.
    return (
        1000.0 * 10.0 ** ((2 * numbers - 1) / 20.0),
        1000.0 * 10.0 ** ((2 * numbers + 1) / 20.0),
    )


def band_centres(f_min: float = 1.0, f_max: float = 250.0) -> np.ndarray:
    """Exact IEC 61260-1 base-10 mid-band frequencies f_m = 1000·10^(n/10) Hz.

    Parameters
    ----------
    f_min, f_max : float
        Range of *nominal* mid-band frequencies to include, Hz, both in [1e-6, 1e9] with
        ``f_min <= f_max``. The defaults give the paper's 25 bands 1 … 250 Hz.

    Returns
    -------
    numpy.ndarray
        Exact mid-band frequencies, Hz, increasing (1.0, 1.2589, …, 251.19 for the defaults).
    """
    return _exact_centres(_band_numbers(f_min, f_max))


def nominal_centres(f_min: float = 1.0, f_max: float = 250.0) -> np.ndarray:
    """Nominal mid-band frequencies (the labels 1, 1.25, 1.6, …, 250), Hz.

    Parameters
    ----------
    f_min, f_max : float
        Range of nominal mid-band frequencies to include, Hz (see :func:`band_centres`).

    Returns
    -------
    numpy.ndarray
        Nominal frequencies, Hz, one per band of :func:`band_centres` with the same arguments.
    """
    return np.asarray([_nominal(int(n)) for n in _band_numbers(f_min, f_max)], dtype=float)


def band_edges(f_min: float = 1.0, f_max: float = 250.0) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper band edges f_m·10^(∓1/20), Hz.

    Parameters
    ----------
    f_min, f_max : float
        Range of nominal mid-band frequencies to include, Hz (see :func:`band_centres`).

    Returns
    -------
    lower, upper : numpy.ndarray
        Edges, Hz; ``upper[k] == lower[k + 1]`` exactly (adjacent bands share edges).
    """
    return _exact_edges(_band_numbers(f_min, f_max))


def band_widths(f_min: float = 1.0, f_max: float = 250.0) -> np.ndarray:
    """Bandwidths f_hi − f_lo ≈ 0.2308·f_m, Hz, for the bands of :func:`band_centres`.

    Parameters
    ----------
    f_min, f_max : float
        Range of nominal mid-band frequencies to include, Hz (see :func:`band_centres`).
    """
    lower, upper = band_edges(f_min, f_max)
    return upper - lower


def band_number(f: object) -> np.ndarray:
    """Index n of the base-10 one-third-octave band that contains each frequency.

    Band n covers [1000·10^((2n−1)/20), 1000·10^((2n+1)/20)) Hz. Exact and nominal mid-band
    frequencies both map to their own band.

    Parameters
    ----------
    f : array_like of float
        Frequencies, Hz, > 0.

    Returns
    -------
    numpy.ndarray of int
        Band indices, same shape as ``f`` (−30 for the 1 Hz band, −15 for 31.5 Hz).
    """
    return _band_number(as_real_array("f", f, unit="Hz", low=0.0, low_open=True))


def _band_number(f: np.ndarray) -> np.ndarray:
    """:func:`band_number` of checked frequencies (a float array, > 0)."""
    return np.floor(10.0 * np.log10(f / 1000.0) + 0.5).astype(int)


# --------------------------------------------------------------------------------------------
# Spectra on grids
# --------------------------------------------------------------------------------------------


def _as_grid(f: object) -> np.ndarray:
    f = as_real_array("f", f, unit="Hz", low=0.0)
    if f.ndim != 1 or f.size < 2:
        raise ValueError(
            f"f must be a one-dimensional grid of at least 2 frequencies (Hz), got shape {f.shape}"
        )
    if not np.all(np.diff(f) > 0.0):
        step = np.flatnonzero(np.diff(f) <= 0.0)[0]
        raise ValueError(
            f"f must be strictly increasing, got f[{step}] = {float(f[step])!r} Hz followed by "
            f"f[{step + 1}] = {float(f[step + 1])!r} Hz"
        )
    return f


def _as_amplitudes(name: str, values: object, *, unit: str = "") -> np.ndarray:
    """Finite real or complex array (complex kept complex)."""
    try:
        array = np.asarray(values)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real or complex numbers") from None
    if np.iscomplexobj(array):
        array = array.astype(complex)
        if array.size == 0:
            raise ValueError(f"{name} must not be empty")
        if not np.all(np.isfinite(array)):
            raise ValueError(f"{name} must be finite, got non-finite values")
        return array
    return as_real_array(name, array, unit=unit)


def _check_samples(name: str, values: np.ndarray, f: np.ndarray) -> None:
    if values.ndim < 1 or values.shape[-1] != f.size:
        raise ValueError(
            f"{name} must have the frequency axis last with {f.size} samples (the length of f), "
            f"got shape {values.shape}"
        )


def _band_integrals(
    f: np.ndarray, y: np.ndarray, numbers: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Exact integrals of the piecewise-linear interpolant of ``y`` (last axis on ``f``) per band.

    Returns the integrals, shape ``y.shape[:-1] + (n_bands,)``, and the bandwidths.
    """
    lower, upper = _exact_edges(numbers)
    for k in range(numbers.size):
        if lower[k] < f[0] * (1.0 - _REL_TOL) or upper[k] > f[-1] * (1.0 + _REL_TOL):
            raise ValueError(
                f"band {_nominal(int(numbers[k])):g} Hz (edges {lower[k]:.6g}–{upper[k]:.6g} Hz) "
                f"is not covered by the frequency grid f = [{f[0]:.6g}, {f[-1]:.6g}] Hz; extend "
                "the grid or choose fewer bands with f_min / f_max"
            )
    # Contiguous edges e_0 < e_1 < … < e_N, the outermost clipped onto the grid (within tolerance).
    edges = np.concatenate([lower, upper[-1:]])
    edges = np.clip(edges, f[0], f[-1])
    x = np.union1d(f, edges)
    x = x[(x >= edges[0]) & (x <= edges[-1])]
    cell = np.clip(np.searchsorted(f, x, side="right") - 1, 0, f.size - 2)
    weight = (x - f[cell]) / (f[cell + 1] - f[cell])
    y_x = y[..., cell] * (1.0 - weight) + y[..., cell + 1] * weight
    areas = np.diff(x) * (0.5 * y_x[..., :-1] + 0.5 * y_x[..., 1:])
    starts = np.searchsorted(x, edges[:-1])
    return np.add.reduceat(areas, starts, axis=-1), upper - lower


def _scaled_band_integrals(
    f: np.ndarray, amplitudes: np.ndarray, numbers: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Band integrals of |a/s|² with s = max|a| per spectrum (guards against overflow)."""
    magnitude = np.abs(amplitudes)
    if not np.all(np.isfinite(magnitude)):
        raise ValueError("spectrum values are too large: their magnitudes overflow")
    scale = np.max(magnitude, axis=-1, keepdims=True)
    scale = np.where(scale > 0.0, scale, 1.0)
    integrals, widths = _band_integrals(f, (magnitude / scale) ** 2, numbers)
    return integrals, widths, scale


def _scaled(scale: np.ndarray, factor: np.ndarray, name: str) -> np.ndarray:
    """``scale * factor`` (factor >= 0), refusing an input so large that the product overflows."""
    bad = (factor > 1.0) & (scale > np.finfo(float).max / np.maximum(factor, 1.0))
    if np.any(bad):
        raise ValueError(f"{name} is too large: the result overflows the float range")
    return scale * factor


def band_energies(
    f: object, spectrum_squared: object, *, f_min: float = 1.0, f_max: float = 250.0
) -> np.ndarray:
    """Band energies E_b = 2 ∫_band |V(f)|² df from |V|² sampled on a grid.

    The piecewise-linear interpolant of ``spectrum_squared`` is integrated exactly over each
    band; samples outside all bands are ignored.

    Parameters
    ----------
    f : array_like of float
        Strictly increasing frequency grid, Hz, >= 0, covering every requested band.
    spectrum_squared : array_like of float
        |V(f)|², (unit of v · s)², >= 0; the last axis runs along ``f`` (leading axes are
        independent spectra).
    f_min, f_max : float, keyword-only
        Nominal range of the bands, Hz (see :func:`band_centres`).

    Returns
    -------
    numpy.ndarray
        E_b, (unit of v)² · s, shape ``spectrum_squared.shape[:-1] + (n_bands,)``.

    Raises
    ------
    ValueError
        For invalid arguments, or if a band is not (completely) covered by ``f``.
    """
    f = _as_grid(f)
    spectrum_squared = as_real_array("spectrum_squared", spectrum_squared, low=0.0)
    _check_samples("spectrum_squared", spectrum_squared, f)
    return _band_energies(f, spectrum_squared, _band_numbers(f_min, f_max))


def _band_energies(f: np.ndarray, spectrum_squared: np.ndarray, numbers: np.ndarray) -> np.ndarray:
    """:func:`band_energies` of a checked grid, samples and band numbers (the engine's kernel,
    :mod:`railvib.engine.signal`; no argument checks)."""
    # Integrate y / max(y) and scale back, refusing a result beyond the float range.
    scale = np.max(spectrum_squared, axis=-1, keepdims=True)
    scale = np.where(scale > 0.0, scale, 1.0)
    integrals, _ = _band_integrals(f, spectrum_squared / scale, numbers)
    return _scaled(scale, 2.0 * integrals, "spectrum_squared")


def band_values(
    f: object,
    spectrum: object,
    *,
    reference_time: float = REFERENCE_TIME,
    f_min: float = 1.0,
    f_max: float = 250.0,
) -> np.ndarray:
    """One-third-octave band values v_b = sqrt(E_b / T_ref) of a Fourier spectrum (formula 23).

    Parameters
    ----------
    f : array_like of float
        Strictly increasing frequency grid, Hz, >= 0, covering every requested band.
    spectrum : array_like of complex or float
        Fourier transform V(f), unit of v times s; the last axis runs along ``f``.
    reference_time : float, keyword-only
        Reference time T_ref, s, > 0 (default 2 s = 1/(0.5 Hz), the paper's reference band).
    f_min, f_max : float, keyword-only
        Nominal range of the bands, Hz (see :func:`band_centres`).

    Returns
    -------
    numpy.ndarray
        Band rms values, unit of v, shape ``spectrum.shape[:-1] + (n_bands,)``.
    """
    f = _as_grid(f)
    spectrum = _as_amplitudes("spectrum", spectrum)
    _check_samples("spectrum", spectrum, f)
    reference_time = check_positive("reference_time", reference_time, unit="s")
    numbers = _band_numbers(f_min, f_max)
    integrals, _, scale = _scaled_band_integrals(f, spectrum, numbers)
    return _scaled(scale, np.sqrt(2.0 * integrals / reference_time), "spectrum")


def fourier_transform(
    signal: object, sampling_rate: float, *, n_fft: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Fourier transform V(f) = dt · rfft(v) of a real, sampled transient.

    Parameters
    ----------
    signal : array_like of float
        Samples v(t_k), any unit; time along the last axis, at least 2 samples.
    sampling_rate : float
        Sampling rate 1/dt, Hz, > 0.
    n_fft : int, optional, keyword-only
        FFT length (zero-padding for a finer grid df = sampling_rate / n_fft), in
        [len(signal), 2**27]; default len(signal).

    Returns
    -------
    f : numpy.ndarray
        Frequencies 0 … sampling_rate/2, Hz.
    spectrum : numpy.ndarray of complex
        V(f), unit of v times s.
    """
    if np.iscomplexobj(signal):
        raise ValueError("signal must be an array of real numbers, got complex values")
    signal = as_real_array("signal", signal)
    if signal.ndim < 1 or signal.shape[-1] < 2:
        raise ValueError(
            f"signal must have at least 2 samples along its last axis, got shape {signal.shape}"
        )
    sampling_rate = check_positive("sampling_rate", sampling_rate, unit="Hz")
    length = signal.shape[-1]
    n_fft = length if n_fft is None else check_int("n_fft", n_fft, length, 2**27)
    dt = 1.0 / sampling_rate
    return np.fft.rfftfreq(n_fft, dt), dt * np.fft.rfft(signal, n=n_fft, axis=-1)


def band_values_from_signal(
    signal: object,
    sampling_rate: float,
    *,
    reference_time: float = REFERENCE_TIME,
    n_fft: int | None = None,
    f_min: float = 1.0,
    f_max: float = 250.0,
) -> np.ndarray:
    """Band values of a real time signal: V = dt·rfft(v), then :func:`band_values`.

    By Parseval, ``Σ_b band_value² · T_ref`` equals ``∫ v² dt`` for a signal whose spectrum lies
    inside the bands. The sampling rate must exceed twice the upper edge of the highest band
    (563.7 Hz for the 250 Hz band, upper edge 281.8 Hz).

    Parameters
    ----------
    signal : array_like of float
        Samples v(t_k), any unit; time along the last axis.
    sampling_rate : float
        Sampling rate 1/dt, Hz, > 0.
    reference_time : float, keyword-only
        Reference time T_ref, s, > 0 (default 2 s).
    n_fft : int, optional, keyword-only
        FFT length for zero-padding (see :func:`fourier_transform`).
    f_min, f_max : float, keyword-only
        Nominal range of the bands, Hz (see :func:`band_centres`).

    Returns
    -------
    numpy.ndarray
        Band rms values, unit of v, shape ``signal.shape[:-1] + (n_bands,)``.
    """
    f, spectrum = fourier_transform(signal, sampling_rate, n_fft=n_fft)
    return band_values(f, spectrum, reference_time=reference_time, f_min=f_min, f_max=f_max)


def band_mean_square(
    f: object, values: object, *, f_min: float = 1.0, f_max: float = 250.0
) -> np.ndarray:
    """Band average of |H|²: (1/df_T) ∫_band |H(f)|² df of the piecewise-linear interpolant.

    Use it for a transfer function sampled on a fine grid; a band value then follows from a band
    value of the input as ``v_b = sqrt(band_mean_square(H)) · u_b`` for a smooth input.

    Parameters
    ----------
    f : array_like of float
        Strictly increasing frequency grid, Hz, >= 0, covering every requested band.
    values : array_like of complex or float
        H(f), any unit; the last axis runs along ``f``.
    f_min, f_max : float, keyword-only
        Nominal range of the bands, Hz (see :func:`band_centres`).

    Returns
    -------
    numpy.ndarray
        Mean of |H|² per band, (unit of H)², shape ``values.shape[:-1] + (n_bands,)``.
    """
    f = _as_grid(f)
    values = _as_amplitudes("values", values)
    _check_samples("values", values, f)
    numbers = _band_numbers(f_min, f_max)
    integrals, widths, scale = _scaled_band_integrals(f, values, numbers)
    return _scaled(scale, _scaled(scale, integrals / widths, "values"), "values")


def band_rms_average(
    f: object, values: object, *, f_min: float = 1.0, f_max: float = 250.0
) -> np.ndarray:
    """Band rms average sqrt((1/df_T) ∫_band |H(f)|² df) of a sampled function.

    Parameters
    ----------
    f : array_like of float
        Strictly increasing frequency grid, Hz, >= 0, covering every requested band.
    values : array_like of complex or float
        H(f), any unit; the last axis runs along ``f``.
    f_min, f_max : float, keyword-only
        Nominal range of the bands, Hz (see :func:`band_centres`).

    Returns
    -------
    numpy.ndarray
        rms of |H| per band, unit of H, shape ``values.shape[:-1] + (n_bands,)``.
    """
    f = _as_grid(f)
    values = _as_amplitudes("values", values)
    _check_samples("values", values, f)
    numbers = _band_numbers(f_min, f_max)
    integrals, widths, scale = _scaled_band_integrals(f, values, numbers)
    return _scaled(scale, np.sqrt(integrals / widths), "values")


def energy_sum(*components: object) -> np.ndarray:
    """Total of incoherent components, sqrt(Σ_i |c_i|²), elementwise (scaled against overflow).

    Parameters
    ----------
    *components : array_like of float or complex
        Band values (any one unit, the same for all), broadcast against each other; at least
        one.

    Returns
    -------
    numpy.ndarray
        Energy sum, the unit of the components, in the broadcast shape.
    """
    if not components:
        raise ValueError("components must hold at least one array, got none")
    arrays = [np.abs(_as_amplitudes(f"components[{i}]", c)) for i, c in enumerate(components)]
    try:
        arrays = np.broadcast_arrays(*arrays)
    except ValueError:
        shapes = ", ".join(str(a.shape) for a in arrays)
        raise ValueError(f"components must broadcast to one shape, got shapes {shapes}") from None
    stack = np.stack(arrays)
    scale = np.max(stack, axis=0)
    scale = np.where(scale > 0.0, scale, 1.0)
    return _scaled(scale, np.sqrt(np.sum((stack / scale) ** 2, axis=0)), "components")


@dataclass(frozen=True, kw_only=True)
class BandGrid:
    """A frequency grid whose nodes include every band edge, geometric inside each band.

    Parameters
    ----------
    points_per_band : int
        Sub-intervals per one-third-octave band (16: spacing 1.5 % of the frequency).
    f_min, f_max : float
        Nominal centres of the first and last band, Hz (1 and 250).
    """

    points_per_band: int = 16
    f_min: float = 1.0
    f_max: float = 250.0

    def __post_init__(self) -> None:
        check_int("points_per_band", self.points_per_band, 1, 4096)

    @cached_property
    def _numbers(self) -> np.ndarray:
        """The band numbers n of the grid (f_min and f_max checked here, once per grid)."""
        return _band_numbers(self.f_min, self.f_max)

    @cached_property
    def centres(self) -> np.ndarray:
        """Exact band centre frequencies, Hz (as :func:`band_centres`)."""
        return _exact_centres(self._numbers)

    @cached_property
    def nominal(self) -> np.ndarray:
        """Nominal band centre frequencies, Hz (as :func:`nominal_centres`)."""
        return np.asarray([_nominal(int(n)) for n in self._numbers], dtype=float)

    @cached_property
    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper band edges, Hz (as :func:`band_edges`)."""
        return _exact_edges(self._numbers)

    @cached_property
    def widths(self) -> np.ndarray:
        """Band widths, Hz."""
        lower, upper = self.edges
        return upper - lower

    @cached_property
    def frequencies(self) -> np.ndarray:
        """Grid nodes, Hz, from the lowest lower edge to the highest upper edge."""
        lower, upper = self.edges
        m = self.points_per_band
        ratio = (upper / lower)[:, None] ** (np.arange(m)[None, :] / m)
        return np.append((lower[:, None] * ratio).ravel(), upper[-1])

    @cached_property
    def cell_band(self) -> np.ndarray:
        """Band index of every grid cell."""
        return np.repeat(np.arange(self.centres.size), self.points_per_band)

    def band_sums(self, cell_values: np.ndarray) -> np.ndarray:
        """Sum cell values (last axis: cells) into bands."""
        shape = cell_values.shape[:-1] + (self.centres.size, self.points_per_band)
        return cell_values.reshape(shape).sum(axis=-1)

    def band_means(self, values: np.ndarray) -> np.ndarray:
        """Band average (1/Δf) ∫_band g df of the linear interpolant of ``values`` at the nodes."""
        f = self.frequencies
        cells = 0.5 * (values[..., :-1] + values[..., 1:]) * np.diff(f)
        return self.band_sums(cells) / self.widths
