"""Ground-borne (re-radiated) noise in a room: diffuse-field level from a floor's velocity.

The floor of a room (area S, the panel) vibrating with spatial mean-square velocity <v²> radiates
the sound power W = ρ₀c₀ S σ <v²>; in a diffuse field with absorption area A (Sabine,
A = 0.161 V/T) the mean-square pressure is p² = 4ρ₀c₀W/A, hence per band

    L_p = L_v + 10 lg σ + 10 lg(4S/A) + 20 lg(ρ₀c₀ v₀/p₀),   L_v = 20 lg(v/v₀),

v₀ = 5·10⁻⁸ m/s, p₀ = 20 µPa (the last term is +0.25 dB with ρ₀c₀ = 1.204 · 343.2). The room is
the panel's floor area times the storey height; only its floor radiates (the walls and the
ceiling, the floor of the storey above, would add to it). The diffuse-field formula is an
estimate below the room's Schroeder frequency 2000 √(T/V) (about 400 Hz for a 40 m³ room with
T = 0.5 s, i.e. in every band here), where the room's few modes make the level vary by several
decibels with position.

Radiation efficiency σ of the panel (l₁ × l₂, critical frequency f_c = c₀²/(2π) √(μ/B)) after the
formulas of EN 12354-1:2000 Annex B (Maidanik 1962, with Leppington's corrections), at most 2:
σ₁ = (1 − f_c/f)^{−½}, σ₂ = 4 l₁ l₂ (f/c₀)², σ₃ = √(2πf (l₁ + l₂)/(16 c₀)); below f_c with
λ = √(f/f_c), δ₁ = ((1 − λ²) ln((1 + λ)/(1 − λ)) + 2λ)/(4π² (1 − λ²)^{3/2}) and, below f_c/2,
δ₂ = 8c₀² (1 − 2λ²)/(f_c² π⁴ l₁ l₂ λ √(1 − λ²)): σ = 2(l₁ + l₂) c₀ δ₁/(l₁ l₂ f_c) + δ₂ (and at
most σ₂ below the first mode f₁₁ = c₀²/(4f_c) (1/l₁² + 1/l₂²)); above f_c σ₁; a panel whose
f₁₁ > f_c/2 takes σ₂ below f_c, σ₁ above, each where smaller than σ₃, else σ₃. A measured
floor without plate data has no f_c: σ = 1 (an upper estimate above its first modes).

A-weighting: IEC 61672-1:2013 eq. (E.6), A(f) = 20 lg R_A(f) + 2.00 dB.
"""

from __future__ import annotations

import numpy as np

from ._parts import Floor

__all__ = [
    "AIR_DENSITY",
    "REFERENCE_PRESSURE",
    "REFERENCE_VELOCITY",
    "SOUND_SPEED",
    "a_weighting",
    "critical_frequency",
    "level_offset",
    "radiation_efficiency",
    "room_level",
]

#: ρ₀, kg/m³, and c₀, m/s (air at 20 °C).
AIR_DENSITY = 1.204
SOUND_SPEED = 343.2
#: p₀ = 20 µPa and v₀ = 5·10⁻⁸ m/s.
REFERENCE_PRESSURE = 2e-5
REFERENCE_VELOCITY = 5e-8
#: Sabine's constant 24 ln 10 / c₀, s/m.
SABINE = 0.161


def critical_frequency(floor: Floor) -> float | None:
    """f_c = c₀²/(2π) √(μ/B) of a plate floor, Hz (None for a measured floor)."""
    stiffness = floor.bending_stiffness
    if stiffness is None:
        return None
    return SOUND_SPEED**2 / (2.0 * np.pi) * np.sqrt(floor.mass_per_area / stiffness)


def _below_critical(f: np.ndarray, fc: float, l1: float, l2: float) -> np.ndarray:
    lam = np.sqrt(f / fc)
    delta1 = ((1.0 - lam**2) * np.log((1.0 + lam) / (1.0 - lam)) + 2.0 * lam) / (
        4.0 * np.pi**2 * (1.0 - lam**2) ** 1.5
    )
    delta2 = np.where(
        f < 0.5 * fc,
        8.0
        * SOUND_SPEED**2
        * (1.0 - 2.0 * lam**2)
        / (fc**2 * np.pi**4 * l1 * l2 * lam * np.sqrt(1.0 - lam**2)),
        0.0,
    )
    return 2.0 * (l1 + l2) * SOUND_SPEED * delta1 / (l1 * l2 * fc) + delta2


def radiation_efficiency(floor: Floor, f: object) -> np.ndarray:
    """σ(f) of the floor panel (see the module's description), 1, in (0, 2]."""
    f = np.asarray(f, dtype=float)
    fc = critical_frequency(floor)
    if fc is None:
        return np.ones(f.shape)
    l1, l2 = floor.span_x, floor.span_y
    sigma1 = 1.0 / np.sqrt(np.maximum(1.0 - fc / np.maximum(f, fc * (1 + 1e-9)), 1e-12))
    sigma2 = 4.0 * l1 * l2 * (f / SOUND_SPEED) ** 2
    sigma3 = np.sqrt(2.0 * np.pi * f * (l1 + l2) / (16.0 * SOUND_SPEED))
    f11 = SOUND_SPEED**2 / (4.0 * fc) * (1.0 / l1**2 + 1.0 / l2**2)
    above = f >= fc
    if f11 <= 0.5 * fc:
        below = _below_critical(np.where(above, 0.5 * fc, f), fc, l1, l2)
        below = np.where(f < f11, np.minimum(below, sigma2), below)
        sigma = np.where(above, sigma1, below)
    else:
        sigma = np.where(
            ~above & (sigma2 < sigma3), sigma2, np.where(above & (sigma1 < sigma3), sigma1, sigma3)
        )
    return np.minimum(sigma, 2.0)


def level_offset(floor: Floor, height: float, reverberation_time: float, f: object):
    """L_p − L_v = 10 lg σ + 10 lg(4S/A) + 20 lg(ρ₀c₀v₀/p₀), dB, per frequency (A = 0.161V/T,
    V = S · height)."""
    area = floor.area
    absorption = SABINE * area * height / reverberation_time
    return (
        10.0 * np.log10(radiation_efficiency(floor, f))
        + 10.0 * np.log10(4.0 * area / absorption)
        + 20.0 * np.log10(AIR_DENSITY * SOUND_SPEED * REFERENCE_VELOCITY / REFERENCE_PRESSURE)
    )


def room_level(
    velocity: np.ndarray, floor: Floor, height: float, reverberation_time: float, f: object
) -> np.ndarray:
    """L_p per band, dB re 20 µPa, from the floor's band rms (spatial mean) velocity, m/s (a
    band without velocity reads −100 dB, not −inf)."""
    velocity = np.asarray(velocity, dtype=float)
    level = 20.0 * np.log10(np.maximum(velocity, 1e-300) / REFERENCE_VELOCITY)
    return np.maximum(level + level_offset(floor, height, reverberation_time, f), -100.0)


def a_weighting(f: object) -> np.ndarray:
    """A(f), dB (IEC 61672-1:2013 eq. E.6; 0 dB at 1 kHz within 0.01 dB)."""
    f2 = np.asarray(f, dtype=float) ** 2
    ra = (12194.0**2 * f2**2) / (
        (f2 + 20.6**2) * np.sqrt((f2 + 107.7**2) * (f2 + 737.9**2)) * (f2 + 12194.0**2)
    )
    return 20.0 * np.log10(ra) + 2.0


def a_weighted_total(levels: np.ndarray, f: object) -> np.ndarray:
    """L_pA = 10 lg Σ 10^{(L_p,b + A(f_b))/10} over the last axis (bands at centres f), dB(A)."""
    weighted = np.asarray(levels, dtype=float) + a_weighting(f)
    return 10.0 * np.log10(np.sum(10.0 ** (weighted / 10.0), axis=-1))
