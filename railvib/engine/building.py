"""The receiver in a building: a case's building resolved, its transfers applied to the bands.

A case may carry a building (:class:`railvib.physics.building.Building`) and a storey. Then

- :func:`building_weights` gives, at every receiver distance and grid frequency, the energy
  weights |H_foundation|², |H_floor|² (the floor centre of the case's storey) and the floor's
  spatial mean-square ratio (what radiates into the room), by which every energy density of
  the free field is multiplied before its band integral: the building's bands are the band
  integrals of the free field's spectrum through the building, not band values scaled
  afterwards;
- :func:`building_bands` turns the weighted band energies into the floor's and foundation's
  band velocities, the room's band levels L_p and L_pA;
- :func:`building_signals` filters a passage's ground velocity through the building: the floor
  centre's velocity, and the room's A-weighted level L_pA(t) with the Fast (or Slow) time
  weighting.

Without a building nothing here runs, and results are those of the free field, bit for bit.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from ..base.memo import memoize
from ..base.numerics import NUMERICS, Numerics
from ..base.validate import ArgumentError, check_int
from ..io.buildings import load_building
from ..physics.building import Building, a_weighted_total, room_level
from ..physics.building import _building_transfer as building_kernel
from ..physics.building._noise import (
    REFERENCE_PRESSURE,
    REFERENCE_VELOCITY,
    a_weighting,
    level_offset,
)
from ..physics.building._time import time_weighted_level

__all__ = [
    "BuildingBands",
    "BuildingSignals",
    "building_bands",
    "building_records",
    "building_signals",
    "building_weights",
    "resolve_building",
]

#: Frequencies per octave of the transfer a passage signal is filtered with (interpolated to
#: the signal's FFT lines; floor resonances of ζ ≥ 1 % are 2ζ = 2 % wide, 3 of these steps):
#: ``building_signal_per_octave`` of the case's numerics, this at refinement 1.
SIGNAL_TRANSFER_PER_OCTAVE = NUMERICS.building_signal_per_octave


def resolve_building(building: object, storey: object) -> tuple[Building | None, int]:
    """``building`` (None, a name in models/buildings, a file path or a Building) and
    ``storey`` (an int in [1, the building's storeys]) checked."""
    if building is None or (isinstance(building, str) and building == ""):
        storey = check_int("storey", storey, 1, 1)
        return None, storey
    if isinstance(building, str | os.PathLike):
        building = load_building(building)
    if not isinstance(building, Building):
        raise ArgumentError(
            "building must be a name in models/buildings, a building file's path or a "
            f"railvib Building, got {type(building).__name__}",
            argument="building",
            value=building,
        )
    return building, building.check_storey(storey)


def building_weights(case, x: np.ndarray, f: np.ndarray) -> np.ndarray:
    """(3, n_x, n_f): |H_foundation|², |H_floor|² of the case's storey and the floor's mean
    square ratio, at distances ``x`` (m) and frequencies ``f`` (Hz); read-only, cached (they
    do not depend on the train: another speed or scatter reuses them)."""
    x = np.asarray(x, float)
    return _weights(case.building, case.soil, case.storey, x, f, case.numerics)


@memoize
def _weights(
    building: Building, soil, storey: int, x: np.ndarray, f: np.ndarray, numerics: Numerics
) -> np.ndarray:
    weights = np.empty((3, x.size, f.size))
    for i, distance in enumerate(x):
        transfer = building_kernel(building, soil, f, float(distance), numerics)
        weights[0, i] = np.abs(transfer.foundation) ** 2
        weights[1, i] = np.abs(transfer.floor[storey - 1]) ** 2
        weights[2, i] = transfer.floor_mean_square[storey - 1]
    weights.setflags(write=False)
    return weights


@dataclass(frozen=True)
class BuildingBands:
    """The building's band results (shapes as the prediction's, without or with distances)."""

    foundation: np.ndarray
    floor: np.ndarray
    noise: np.ndarray
    noise_a: np.ndarray


def building_bands(case, energy: np.ndarray, centres: np.ndarray) -> BuildingBands:
    """From weighted band energies (3, n_x, n_bands), (m/s)²·s: band velocities over T_ref and
    the room's levels (dB re 20 µPa, dB(A))."""
    velocity = np.sqrt(np.maximum(energy, 0.0) / case.reference_time)
    floor = case.building.floors[case.storey - 1]
    height = case.building.walls.storey_height
    noise = room_level(velocity[2], floor, height, case.building.reverberation_time, centres)
    noise_a = a_weighted_total(noise, centres)
    if case.scalar:
        return BuildingBands(velocity[0][0], velocity[1][0], noise[0], float(noise_a[0]))
    return BuildingBands(velocity[0], velocity[1], noise, noise_a)


@dataclass(frozen=True)
class BuildingSignals:
    """A passage through the building: the floor centre's velocity (m/s) and acceleration
    (m/s², spectral derivative), the room's A-weighted pressure (Pa, a zero-phase signal whose
    spectrum is the diffuse-field estimate's) and its Fast level L_pA,F(t) (dB)."""

    floor_velocity: np.ndarray
    floor_acceleration: np.ndarray
    room_pressure_a: np.ndarray
    room_level_a: np.ndarray


def _signal_transfer(case, fs: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The floor's transfer and the room's pressure gain on a log grid up to fs/2 (Hz)."""
    top = 0.5 * fs
    octaves = np.log2(top / 0.25)
    per_octave = case.numerics.building_signal_per_octave
    f = 0.25 * 2.0 ** np.linspace(0.0, octaves, int(np.ceil(octaves * per_octave)))
    transfer = building_kernel(case.building, case.soil, f, case.distance[0], case.numerics)
    storey = case.storey - 1
    floor = case.building.floors[storey]
    height = case.building.walls.storey_height
    offset = level_offset(floor, height, case.building.reverberation_time, f)
    # p_A / v_ff: √(mean square) · 10^{(L_p − L_v)/20} · v₀/p₀ scaled back to pascals
    gain = np.sqrt(transfer.floor_mean_square[storey]) * 10.0 ** ((offset + a_weighting(f)) / 20.0)
    return f, transfer.floor[storey], gain * REFERENCE_PRESSURE / REFERENCE_VELOCITY


def building_signals(case, velocity: np.ndarray, fs: float, n_pad: int) -> BuildingSignals:
    """The passage's ground ``velocity`` (m/s, sampled at ``fs``) through the building,
    filtered in the frequency domain with ``n_pad`` zeros after it (the building's ringing)."""
    n = velocity.size
    n_fft = int(2 ** np.ceil(np.log2(n + n_pad)))
    spectrum = np.fft.rfft(velocity, n=n_fft)
    lines = np.fft.rfftfreq(n_fft, 1.0 / fs)
    f, floor, pressure = _signal_transfer(case, fs)
    at = np.clip(lines, f[0], f[-1])
    floor_lines = np.interp(at, f, floor.real) + 1j * np.interp(at, f, floor.imag)
    floor_lines[0] = 1.0  # the mean moves with the ground
    pressure_lines = np.interp(at, f, pressure)
    pressure_lines[0] = 0.0  # no sound at 0 Hz
    floor_velocity = np.fft.irfft(spectrum * floor_lines, n=n_fft)[:n]
    derivative = 2.0j * np.pi * lines * floor_lines
    floor_acceleration = np.fft.irfft(spectrum * derivative, n=n_fft)[:n]
    pressure_a = np.fft.irfft(spectrum * pressure_lines, n=n_fft)[:n]
    return BuildingSignals(
        floor_velocity=floor_velocity,
        floor_acceleration=floor_acceleration,
        room_pressure_a=pressure_a,
        room_level_a=time_weighted_level(pressure_a, fs, "fast"),
    )


def building_records(case, velocity: np.ndarray, fs: float, n_pad: int) -> dict:
    """:func:`building_signals` under the names of :class:`railvib.engine.signal.PassageSignal`'s
    fields, each as long as ``velocity``."""
    through = building_signals(case, velocity, fs, n_pad)
    return {
        "floor_velocity": through.floor_velocity,
        "floor_acceleration": through.floor_acceleration,
        "room_pressure_A": through.room_pressure_a,
        "room_level_A": through.room_level_a,
    }
