r"""BS 6472-1:2008: the W_b-weighted acceleration, the vibration dose value and its estimate.

W_b, vertical whole-body vibration (BS 6472-1:2008 Figure 1, as BS 6841 and ISO 2631-4 define it)
-----------------------------------------------------------------------------------------------
The weighting of ISO 8041 by its parameters (ISO 8041 Table 3.1 as reproduced in the Larson Davis
HVM200 reference manual; ``models/criteria/bs6472_1.toml`` names the sources): on acceleration,

    W_b(s) = K · H_h(s) H_l(s) · (1 + s/w_3) / (1 + s/(Q_4 w_4) + s²/w_4²)
                 · (w_5/w_6)² (1 + s/(Q_5 w_5) + s²/w_5²) / (1 + s/(Q_6 w_6) + s²/w_6²),

H_h, H_l second-order Butterworth high- and low-passes at f_1 = 0.4 Hz and f_2 = 100 Hz
(Q_1 = Q_2 = 1/sqrt 2, the band limitation), the a-v transition f_3 = f_4 = 16 Hz, Q_4 = 0.55,
the upward step f_5 = 2.5 Hz, Q_5 = 0.9, f_6 = 4 Hz, Q_6 = 0.95, and the gain K = 1.024
(w = 2 pi f). Its magnitude reproduces the design-goal factors of ISO 8041-1:2017 Annex B,
Table B.1 to their four printed figures from 0.1 Hz to 400 Hz (``tests/test_assess_bs6472.py``).

VDV, eVDV (BS 6472-1:2008, the issue's definitions)
--------------------------------------------------
    VDV = ( integral a_w(t)^4 dt )^(1/4)                       m/s^1.75,
    VDV_period = ( sum_i VDV_i^4 )^(1/4)      over the N passages of the period,
    eVDV = 1.4 a_w,rms t^(1/4)                                  the estimated VDV,

a_w,rms the rms of a_w over the passage, t the passage's duration (first to last axle at the
receiver, :attr:`railvib.PassageSignal.first_axle` ... ``last_axle``; the period's eVDV takes
the N passages' total t). The VDV of a record is that of the whole record, which starts from
rest (a passage signal is zero outside its window); the filter's ringing after the record's end
is not counted (for a passage signal, whose window holds the approach and the departure, ten
more seconds of silence change its VDV by less than 1e-9, ``tests/test_assess_bs6472.py``).

Digital realisation
-------------------
As the KB weighting (:mod:`._filters`): the band limits by :func:`scipy.signal.butter`
(bilinear, prewarped at their corners), the a-v transition and the upward step by the bilinear
transform prewarped at f_4 and at sqrt(f_5 f_6) respectively, so that each section is exact at
that frequency. The digital magnitude is within 0.3 % of the analogue one from 0.5 to 40 Hz and
1.3 % at 80 Hz at f_s = 1024 Hz, 0.02 % and 0.08 % at 4096 Hz, 1.2 % and 5.4 % at the lowest
rate, 500 Hz (the 100 Hz low-pass's warping). The integral of a_w^4 is the sum over samples
times 1/f_s.
"""

from __future__ import annotations

import math

import numpy as np

from ...base.validate import as_real_array, check_non_negative, check_positive
from ._filters import _check_rate

__all__ = [
    "EVDV_FACTOR",
    "WB_PARAMETERS",
    "a_w",
    "evdv",
    "vdv",
    "vdv_period",
    "wb_response",
    "wb_weighting",
]

#: The W_b parameters of ISO 8041 (Hz and 1): band limits, a-v transition, upward step, gain.
WB_PARAMETERS = {
    "f1": 0.4,
    "q1": 1.0 / math.sqrt(2.0),
    "f2": 100.0,
    "q2": 1.0 / math.sqrt(2.0),
    "f3": 16.0,
    "f4": 16.0,
    "q4": 0.55,
    "f5": 2.5,
    "q5": 0.9,
    "f6": 4.0,
    "q6": 0.95,
    "k": 1.024,
}
#: The factor of the estimated vibration dose value eVDV = 1.4 a_rms t^(1/4).
EVDV_FACTOR = 1.4


def _transition_and_step() -> tuple[tuple, tuple, float]:
    """Analogue (b, a) of the a-v transition and of the upward step, highest power first."""
    p = WB_PARAMETERS
    w3, w4 = 2 * math.pi * p["f3"], 2 * math.pi * p["f4"]
    w5, w6 = 2 * math.pi * p["f5"], 2 * math.pi * p["f6"]
    transition = ([1.0 / w3, 1.0], [1.0 / w4**2, 1.0 / (p["q4"] * w4), 1.0])
    scale = (w5 / w6) ** 2
    step = (
        [scale / w5**2, scale / (p["q5"] * w5), scale],
        [1.0 / w6**2, 1.0 / (p["q6"] * w6), 1.0],
    )
    return transition, step, p["k"]


def wb_response(f: object) -> np.ndarray:
    """The analogue W_b(i 2 pi f) (complex, 1), the definition the digital filter realises.

    Parameters
    ----------
    f : array_like
        Frequencies, Hz, > 0.
    """
    f = as_real_array("f", f, low=0.0, unit="Hz")
    s = 2j * np.pi * f
    p = WB_PARAMETERS
    w1, w2 = 2 * math.pi * p["f1"], 2 * math.pi * p["f2"]
    high = s**2 / (s**2 + w1 / p["q1"] * s + w1**2)
    low = w2**2 / (s**2 + w2 / p["q2"] * s + w2**2)
    (bt, at), (bs, as_), k = _transition_and_step()
    return (
        k
        * high
        * low
        * np.polyval(bt, s)
        / np.polyval(at, s)
        * np.polyval(bs, s)
        / (np.polyval(as_, s))
    )


def _prewarped(b: list, a: list, fs: float, f_warp: float) -> np.ndarray:
    """The bilinear transform of the analogue b/a, exact at ``f_warp``, as SOS."""
    from scipy import signal  # deferred: the start of a process that filters nothing

    fs_warp = math.pi * f_warp / math.tan(math.pi * f_warp / fs)
    bz, az = signal.bilinear(b, a, fs=fs_warp)
    return signal.tf2sos(bz, az)


def wb_weighting(sampling_rate: float) -> np.ndarray:
    """The digital W_b weighting (on acceleration) as second-order sections.

    Parameters
    ----------
    sampling_rate : float
        f_s, Hz, in [500, 100000].

    Returns
    -------
    ndarray, shape (4, 6)
        ``scipy.signal`` SOS: 0.4 Hz high-pass, 100 Hz low-pass, a-v transition and upward step
        (the gain K in the last section).
    """
    from scipy import signal  # deferred: the start of a process that filters nothing

    fs = _check_rate(sampling_rate)
    p = WB_PARAMETERS
    high = signal.butter(2, p["f1"], "highpass", fs=fs, output="sos")
    low = signal.butter(2, p["f2"], "lowpass", fs=fs, output="sos")
    (bt, at), (bs, as_), k = _transition_and_step()
    transition = _prewarped(bt, at, fs, p["f4"])
    step = _prewarped(bs, as_, fs, math.sqrt(p["f5"] * p["f6"]))
    step[:, :3] *= k
    return np.vstack([high, low, transition, step])


def a_w(acceleration: object, sampling_rate: float) -> np.ndarray:
    """The W_b-weighted acceleration a_w(t), m/s², of a record that starts from rest.

    Parameters
    ----------
    acceleration : array_like
        Vertical acceleration, m/s², last axis time (records of equal length may be stacked).
    sampling_rate : float
        f_s, Hz, in [500, 100000].
    """
    a = as_real_array("acceleration", acceleration, unit="m/s^2")
    if a.ndim == 0 or a.shape[-1] == 0:
        raise ValueError(f"acceleration must hold at least one sample, got shape {a.shape}")
    from scipy import signal  # deferred: the start of a process that filters nothing

    return signal.sosfilt(wb_weighting(sampling_rate), a, axis=-1)


def vdv(acceleration: object, sampling_rate: float) -> np.ndarray | float:
    """The vibration dose value (integral a_w^4 dt)^(1/4) of a record, m/s^1.75.

    Same arguments as :func:`a_w`; a float for one record, else an array over the leading axes.
    """
    fs = _check_rate(sampling_rate)
    weighted = a_w(acceleration, fs)
    value = np.sum(weighted**4, axis=-1) ** 0.25 / fs**0.25
    return float(value) if np.ndim(value) == 0 else value


def vdv_period(vdvs: object, passages: float) -> float:
    """The VDV of a period of ``passages`` passages, each a random draw of ``vdvs``, m/s^1.75.

    ``(passages * mean(VDV_i^4))^(1/4)``: the fourth-power sum of BS 6472-1 with the passages'
    fourth powers replaced by their mean over the simulated ones (one per seed); for N equal
    passages N^(1/4) times one.
    """
    values = np.ravel(as_real_array("vdvs", vdvs, low=0.0))
    if values.size == 0:
        raise ValueError("vdvs must hold at least one passage's VDV")
    n = check_non_negative("passages", passages)
    return float((n * np.mean(values**4)) ** 0.25)


def evdv(a_rms: float, duration: float, factor: float = EVDV_FACTOR) -> float:
    """The estimated vibration dose value 1.4 a_rms t^(1/4), m/s^1.75.

    Parameters
    ----------
    a_rms : float
        rms of the W_b-weighted acceleration over the exposure, m/s², >= 0.
    duration : float
        The exposure time t, s, > 0.
    factor : float
        The factor, 1.4 (``models/criteria/bs6472_1.toml``'s ``evdv_factor``).
    """
    a_rms = check_non_negative("a_rms", a_rms, unit="m/s^2")
    duration = check_positive("duration", duration, unit="s")
    return check_positive("factor", factor) * a_rms * duration**0.25
