"""Exponential time weighting of a sound pressure: L_p,F(t) and L_p,S(t) (IEC 61672-1).

    L_p,τ(t) = 10 lg( (1/τ) ∫_{−∞}^{t} p²(ξ) e^{−(t − ξ)/τ} dξ / p₀² ),

τ = 0.125 s (Fast) or 1 s (Slow), p₀ = 20 µPa, evaluated on the samples as the recursion
m[n] = a m[n − 1] + (1 − a) p²[n], a = e^{−1/(f_s τ)} (the record starts from silence). A
level is floored at :data:`LEVEL_FLOOR` (silence is not −inf).
"""

from __future__ import annotations

import math

import numpy as np

from ._noise import REFERENCE_PRESSURE

__all__ = ["LEVEL_FLOOR", "TIME_CONSTANTS", "time_weighted_level"]

#: The time constants of the exponential time weightings, s.
TIME_CONSTANTS = {"fast": 0.125, "slow": 1.0}
#: The lowest level reported, dB (silence).
LEVEL_FLOOR = -100.0


def time_weighted_level(pressure: np.ndarray, sampling_rate: float, weighting: str = "fast"):
    """L_p,F(t) or L_p,S(t) of a pressure record (Pa, last axis time), dB re 20 µPa."""
    from scipy import signal  # deferred: scipy.signal costs a start-up that a step need not pay

    tau = TIME_CONSTANTS[weighting]
    a = math.exp(-1.0 / (sampling_rate * tau))
    square = np.asarray(pressure, dtype=float) ** 2
    mean = signal.lfilter([1.0 - a], [1.0, -a], square, axis=-1)
    level = 10.0 * np.log10(np.maximum(mean, 1e-300) / REFERENCE_PRESSURE**2)
    return np.maximum(level, LEVEL_FLOOR)
