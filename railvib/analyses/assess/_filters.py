r"""Frequency and time weightings of a velocity record: KB_F(t), L_v(t) in VdB, v_w(t).

All three run on the sampled velocity v[n] (m/s) at the sampling rate f_s, as an instrument does,
with causal digital filters; a record is taken to start from rest (zero filter state), so the
output at sample n depends only on the samples up to n. The same filters serve whole records
(:func:`kb_f`) and a stream (:class:`KBFRunning`), which therefore agree sample by sample.

KB_F(t), DIN 4150-2:1999 section 3.5 / DIN 45669-1
--------------------------------------------------
Velocity v(t), frequency-weighted by

    H_KB(f) = 1 / (1 - i f_0/f),   |H_KB| = 1/sqrt(1 + (f_0/f)^2),   f_0 = 5.6 Hz,

(a first-order high-pass on velocity) and band-limited as the building-range instrument of
DIN 45669-1 (1–80 Hz: second-order Butterworth high-pass at 0.8 Hz and low-pass at 100 Hz),
divided by v_0 = 1 mm/s (KB is dimensionless), then the exponential running rms

    KB_F(t) = sqrt( (1/tau) * integral_{-inf}^{t} exp(-(t - xi)/tau) KB(xi)^2 d xi ),
    tau = 0.125 s ("F", fast).

Sources: the measured quantity, the DIN 45669-1 weighting and the running rms with tau = 0.125 s
are as summarised by Aymans & Breuer, "Erschütterungen aus oberirdischem Bahnverkehr", EI – Der
Eisenbahningenieur 57 (7/2006) (eq. 1 there), and akustikbuero.de/glossar/din-4150-2 (KB_F(t),
KB_Fmax). The weighting's formula (f_0 = 5.6 Hz) and the band limits are taken from the
project's issue 14; no public summary found with the search tool states them.

L_v(t) in VdB, FTA Transit Noise and Vibration Impact Assessment Manual (2018)
-------------------------------------------------------------------------------
    L_v(t) = 20 log10( v_rms(t) / v_ref ),   v_ref = 1 micro-inch/s = 2.54e-8 m/s

(VdB "re 1 micro-inch/sec", as the FTA criteria tables reproduced in environmental impact
statements state). v_rms(t) is the rms over a TRAILING RECTANGULAR window of 1 s (the samples
t - 1 s < t_k <= t; before the record starts the velocity counts as zero), the "typically one
second" averaging time of the manual (taken from the issue; the search tool found no summary).
Levels below 0 VdB are reported as 0 VdB, so a silent record gives 0 VdB, not -inf.

v_w(t), ISO 2631-2:2003 W_m as NS 8176 uses it
-----------------------------------------------
ISO 8041 realises W_m (for acceleration) as the band limitation (second-order Butterworth
high-pass at f_1 = 10^-0.1 Hz = 0.794 Hz, low-pass at f_2 = 100 Hz, Q = 1/sqrt 2) and the a-v
transition (1 + s/w_3)/(1 + s/(Q_4 w_4) + s^2/w_4^2) with f_3 = f_4 = 1/(2 pi 0.028 s) =
5.684 Hz, Q_4 = 0.5, no upward step, gain 1 (ISO 8041 Table 3.1 as reproduced in the Larson Davis
HVM200 reference manual). With f_3 = f_4 and Q_4 = 1/2 the transition is 1/(1 + s/w_4). The
weighted VELOCITY is v_w = a_w / w_4, i.e. v weighted by the band limits and the first-order
high-pass (s/w_4)/(1 + s/w_4): unity gain above f_4, so weighted velocity and weighted
acceleration convert by the constant factor 2 pi f_4 (standard.no, "Vibrasjonsklasser": NS 8176
gives its limits as weighted velocity, convertible to weighted acceleration; NS 8176 uses the
NS-EN ISO 8041 weighting filters). The running rms is the exponential "slow" one, tau = 1 s
(as the maximum transient vibration value of W_m, e.g. Cesva SC310 manual 10.12.5), and
v_w,max is its maximum over a passage.

Digital realisation and its accuracy
------------------------------------
Each analogue stage is mapped to a digital filter by the bilinear transform, prewarped at its
corner frequency (:func:`scipy.signal.butter`), so corner frequencies are exact and the DC and
high-frequency gains of the high-passes are exact; the running mean square uses the exact
step response of the first-order lag for samples held over one step,
m[n] = a m[n-1] + (1 - a) x[n], a = exp(-1/(f_s tau)). The magnitude of the digital KB weighting
differs from the analogue one by less than 0.15 % from 1 to 40 Hz and 0.7 % at 80 Hz at
f_s = 1024 Hz (the bilinear warping of the 100 Hz low-pass), by less than 0.05 % up to 80 Hz at
4096 Hz, and by up to 3 % at 80 Hz at the lowest rate accepted, 500 Hz;
``tests/test_assess_filters.py`` checks this and the check values of the issue.
"""

from __future__ import annotations

import math

import numpy as np

from ...base.validate import as_real_array, check_range, shown

__all__ = [
    "KBFRunning",
    "KB_BAND",
    "KB_CORNER",
    "KB_TIME_CONSTANT",
    "VDB_REFERENCE",
    "WM_CORNER",
    "kb_f",
    "kb_fmax",
    "kb_weighting",
    "v_w",
    "v_w_max",
    "vdb",
    "vdb_max",
]

#: Corner frequency f_0 of the KB weighting (first-order high-pass on velocity), Hz.
KB_CORNER = 5.6
#: Band limits of the DIN 45669-1 building-range instrument (second-order Butterworth), Hz.
KB_BAND = (0.8, 100.0)
#: Time constant tau of the running rms KB_F ("fast"), s.
KB_TIME_CONSTANT = 0.125
#: Reference velocity of KB (KB = weighted velocity / 1 mm/s), m/s.
KB_REFERENCE = 1e-3
#: Reference velocity of VdB, 1 micro-inch/s in m/s.
VDB_REFERENCE = 2.54e-8
#: Averaging window of the FTA velocity level, s (trailing, rectangular).
VDB_WINDOW = 1.0
#: a-v transition frequency f_3 = f_4 of W_m (ISO 8041), Hz: 1/(2 pi 0.028 s).
WM_CORNER = 1.0 / (2.0 * math.pi * 0.028)
#: Band limits of W_m (ISO 8041): f_1 = 10^-0.1 Hz, f_2 = 100 Hz.
WM_BAND = (10.0**-0.1, 100.0)
#: Time constant of the "slow" running rms of v_w (NS 8176), s.
WM_TIME_CONSTANT = 1.0
#: Sampling rates accepted, Hz: above 5 times the 100 Hz low-pass, at most 100 kHz.
SAMPLING_RANGE = (500.0, 100e3)


def _check_rate(sampling_rate: object) -> float:
    low, high = SAMPLING_RANGE
    return check_range("sampling_rate", sampling_rate, low, high, unit="Hz")


def _velocity(velocity: object) -> np.ndarray:
    """The record as a float array (last axis time), finite, at least one sample."""
    v = as_real_array("velocity", velocity, unit="m/s")
    if v.ndim == 0 or v.shape[-1] == 0:
        raise ValueError(f"velocity must hold at least one sample, got shape {v.shape}")
    return v


def _signal():
    """scipy.signal, imported at its first use: with the scipy.stats it imports, it is the
    heaviest import of railvib, and a prediction (an FMU's first step) needs no filter."""
    from scipy import signal  # deferred: the start of a process that filters nothing

    return signal


def _weighting_sos(sampling_rate: float, corner: float, band: tuple[float, float]) -> np.ndarray:
    """Second-order sections: band-limit high-pass, low-pass, first-order high-pass at corner."""
    high = _signal().butter(2, band[0], "highpass", fs=sampling_rate, output="sos")
    low = _signal().butter(2, band[1], "lowpass", fs=sampling_rate, output="sos")
    weight = _signal().butter(1, corner, "highpass", fs=sampling_rate, output="sos")
    return np.vstack([high, low, weight])


def kb_weighting(sampling_rate: float) -> np.ndarray:
    """The digital KB weighting with the DIN 45669-1 band limits, as second-order sections.

    Parameters
    ----------
    sampling_rate : float
        f_s, Hz, in [500, 100000].

    Returns
    -------
    ndarray, shape (3, 6)
        ``scipy.signal`` SOS array: 0.8 Hz high-pass, 100 Hz low-pass, H_KB (f_0 = 5.6 Hz).
    """
    return _weighting_sos(_check_rate(sampling_rate), KB_CORNER, KB_BAND)


def _lag(sampling_rate: float, tau: float) -> float:
    return math.exp(-1.0 / (sampling_rate * tau))


def _running_mean_square(x2: np.ndarray, a: float, m0: np.ndarray | None = None):
    """m[n] = a m[n-1] + (1-a) x2[n] along the last axis; returns (m, last m)."""
    zi = None if m0 is None else (a * np.asarray(m0, dtype=float))[..., None]
    if zi is None:
        m = _signal().lfilter([1.0 - a], [1.0, -a], x2, axis=-1)
    else:
        m, _ = _signal().lfilter([1.0 - a], [1.0, -a], x2, axis=-1, zi=zi)
    return m


def kb_f(velocity: object, sampling_rate: float) -> np.ndarray:
    """KB_F(t) of a velocity record (DIN 4150-2 / DIN 45669-1), dimensionless.

    Parameters
    ----------
    velocity : array_like
        Velocity v(t), m/s, sampled at ``sampling_rate``; the last axis is time (several records
        of equal length may be stacked along the leading axes). The record starts from rest.
    sampling_rate : float
        f_s, Hz, in [500, 100000].

    Returns
    -------
    ndarray
        KB_F at every sample, the shape of ``velocity``.
    """
    v = _velocity(velocity)
    fs = _check_rate(sampling_rate)
    weighted = _signal().sosfilt(_weighting_sos(fs, KB_CORNER, KB_BAND), v, axis=-1)
    m = _running_mean_square((weighted / KB_REFERENCE) ** 2, _lag(fs, KB_TIME_CONSTANT))
    return np.sqrt(np.maximum(m, 0.0))


def kb_fmax(velocity: object, sampling_rate: float) -> np.ndarray | float:
    """KB_Fmax: the maximum of KB_F(t) over the record (DIN 4150-2 section 3.5.2).

    Same arguments as :func:`kb_f`; returns a float for one record, else an array over the
    leading axes.
    """
    peak = np.max(kb_f(velocity, sampling_rate), axis=-1)
    return float(peak) if np.ndim(peak) == 0 else peak


def vdb(velocity: object, sampling_rate: float) -> np.ndarray:
    """The FTA velocity level L_v(t) = 20 log10(v_rms / 1 µin/s), VdB, 1 s trailing window.

    Parameters
    ----------
    velocity : array_like
        Velocity, m/s; last axis time, zero before the record.
    sampling_rate : float
        f_s, Hz, in [500, 100000].

    Returns
    -------
    ndarray
        L_v at every sample, VdB re 1 µin/s, at least 0 (the floor of a silent record).
    """
    v = _velocity(velocity)
    fs = _check_rate(sampling_rate)
    n = max(1, int(round(VDB_WINDOW * fs)))
    energy = np.cumsum(v * v, axis=-1)
    shifted = np.zeros_like(energy)
    shifted[..., n:] = energy[..., :-n]
    mean_square = np.maximum(energy - shifted, 0.0) / n
    return 10.0 * np.log10(np.maximum(mean_square, VDB_REFERENCE**2) / VDB_REFERENCE**2)


def vdb_max(velocity: object, sampling_rate: float) -> np.ndarray | float:
    """The maximum of :func:`vdb` over the record, VdB re 1 µin/s (float for one record)."""
    peak = np.max(vdb(velocity, sampling_rate), axis=-1)
    return float(peak) if np.ndim(peak) == 0 else peak


def v_w(velocity: object, sampling_rate: float) -> np.ndarray:
    """The W_m-weighted velocity, slow (1 s) running rms v_w(t), m/s (NS 8176, ISO 2631-2).

    Parameters
    ----------
    velocity : array_like
        Velocity, m/s; last axis time; the record starts from rest.
    sampling_rate : float
        f_s, Hz, in [500, 100000].

    Returns
    -------
    ndarray
        v_w at every sample, m/s, the shape of ``velocity``.
    """
    v = _velocity(velocity)
    fs = _check_rate(sampling_rate)
    weighted = _signal().sosfilt(_weighting_sos(fs, WM_CORNER, WM_BAND), v, axis=-1)
    m = _running_mean_square(weighted**2, _lag(fs, WM_TIME_CONSTANT))
    return np.sqrt(np.maximum(m, 0.0))


def v_w_max(velocity: object, sampling_rate: float) -> np.ndarray | float:
    """v_w,max: the maximum of :func:`v_w` over the record, m/s (float for one record)."""
    peak = np.max(v_w(velocity, sampling_rate), axis=-1)
    return float(peak) if np.ndim(peak) == 0 else peak


class KBFRunning:
    """KB_F(t) of a velocity stream at a fixed sampling rate, sample by sample or in chunks.

    The filters are those of :func:`kb_f`, so feeding a record in any chunks gives
    ``kb_f(record, sampling_rate)`` (to rounding). The whole state is a small float array
    (:attr:`state`) that a host can save and restore (an FMU's get/set FMU state).

    Parameters
    ----------
    sampling_rate : float
        f_s of the samples to come, Hz, in [500, 100000].

    Examples
    --------
    >>> k = KBFRunning(4096.0)
    >>> values = k.update(v_chunk)  # KB_F at each sample of the chunk
    >>> value = k.step(v_sample)  # one sample, KB_F at it
    >>> k.maximum  # KB_Fmax since the last reset
    >>> saved = k.state  # 8 floats; k.state = saved restores
    """

    #: Length of :attr:`state`: 3 filter sections x 2, the mean square, the running maximum.
    STATE_SIZE = 8
    #: Chunks up to this many samples are filtered sample by sample in Python.
    SMALL_CHUNK = 16

    def __init__(self, sampling_rate: float) -> None:
        self.sampling_rate = _check_rate(sampling_rate)
        self._sos = _weighting_sos(self.sampling_rate, KB_CORNER, KB_BAND)
        self._a = _lag(self.sampling_rate, KB_TIME_CONSTANT)
        self._coefficients = [tuple(float(c) for c in row) for row in self._sos]
        self.reset()

    def reset(self) -> None:
        """Back to rest: zero filter state, mean square and maximum."""
        self._zi = np.zeros((self._sos.shape[0], 2))
        self._mean_square = 0.0
        self._maximum = 0.0

    @property
    def maximum(self) -> float:
        """KB_Fmax of the samples since the last reset (0 before any)."""
        return self._maximum

    @property
    def value(self) -> float:
        """KB_F at the last sample (0 at rest)."""
        return math.sqrt(max(self._mean_square, 0.0))

    @property
    def state(self) -> np.ndarray:
        """A copy of the state: filter states (6), mean square (1), maximum (1)."""
        return np.concatenate([self._zi.ravel(), [self._mean_square, self._maximum]])

    @state.setter
    def state(self, values: object) -> None:
        x = as_real_array("state", values)
        if x.shape != (self.STATE_SIZE,):
            raise ValueError(f"state must have shape ({self.STATE_SIZE},), got {x.shape}")
        if x[6] < 0.0 or x[7] < 0.0:
            raise ValueError(
                "state: mean square and maximum must lie in [0, inf), got "
                f"{float(x[6])!r}, {float(x[7])!r}"
            )
        self._zi = x[:6].reshape(3, 2).copy()
        self._mean_square = float(x[6])
        self._maximum = float(x[7])

    def update(self, samples: object) -> np.ndarray:
        """Feed velocity samples (m/s) and return KB_F at each of them.

        Parameters
        ----------
        samples : float or array_like, 1-D
            The next samples of the stream, m/s, finite.

        Returns
        -------
        ndarray, 1-D
            KB_F at each sample (one value for a scalar).
        """
        if np.size(samples) == 0:
            return np.zeros(0)
        x = np.atleast_1d(as_real_array("samples", samples, unit="m/s"))
        if x.ndim != 1:
            raise ValueError(f"samples must be a scalar or 1-D, got shape {x.shape}")
        if x.size <= self.SMALL_CHUNK:  # a Python loop beats sosfilt's call overhead
            return np.array([self._step(float(value)) for value in x])
        weighted, self._zi = _signal().sosfilt(self._sos, x, zi=self._zi)
        m = _running_mean_square((weighted / KB_REFERENCE) ** 2, self._a, self._mean_square)
        self._mean_square = float(m[-1])
        values = np.sqrt(np.maximum(m, 0.0))
        self._maximum = max(self._maximum, float(values.max()))
        return values

    def step(self, sample: float) -> float:
        """Feed one velocity sample (m/s) and return KB_F at it (the cheapest call, ~6 µs).

        Raises
        ------
        ValueError
            If ``sample`` is not a finite real number.
        """
        if isinstance(sample, bool) or not isinstance(sample, int | float | np.floating):
            raise ValueError(f"sample must be a real number (m/s), got {shown(sample)}")
        if not math.isfinite(sample):
            raise ValueError(f"sample must be finite (m/s), got {shown(sample)}")
        return self._step(float(sample))

    def _step(self, x: float) -> float:
        """One sample through the direct-form-II-transposed sections (as scipy's sosfilt)."""
        zi = self._zi
        for k, (b0, b1, b2, _, a1, a2) in enumerate(self._coefficients):
            y = b0 * x + zi[k, 0]
            zi[k, 0] = b1 * x - a1 * y + zi[k, 1]
            zi[k, 1] = b2 * x - a2 * y
            x = y
        kb = x / KB_REFERENCE
        self._mean_square = self._a * self._mean_square + (1.0 - self._a) * kb * kb
        value = math.sqrt(max(self._mean_square, 0.0))
        if value > self._maximum:
            self._maximum = value
        return value
