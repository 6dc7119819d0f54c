"""Vehicle (wheelset) and train: dynamic stiffness, axle positions, axle-sequence spectra.

Paper §3.1 (formula 1) and §3.5.1 (formula 22). The wheelset is a rigid mass, so the vehicle's
dynamic stiffness at the wheel–rail contact is ``K_V(ω) = −m_W ω²`` (time factor ``exp(+iωt)``).

The standard train of the paper has 40 axles (20 two-axle bogies, 10 cars) on 250 m. The paper
gives the train length, the axle count and the bogie axle distance 2 l_B = 2.5 m, not the car
layout; railvib uses 25 m cars with bogie centres 17.5 m apart (a typical passenger coach), so the
first and last axles of a car are 2.5 m from its ends and the train is exactly 250 m long.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..base.validate import (
    ArgumentError,
    as_frequencies,
    as_real_array,
    check_int,
    check_positive,
    shown,
)


@dataclass(frozen=True, kw_only=True)
class Vehicle:
    """A train of identical cars on two-axle bogies, with rigid wheelsets.

    Parameters
    ----------
    wheelset_mass : float
        Unsprung mass per axle m_W, kg (the paper: 1500 kg; 1000–3000 kg in variants).
    axle_load : float
        Static load per axle F_0, N (the paper: 100 kN).
    bogie_axle_distance : float
        Distance 2 l_B between the two axles of a bogie, m (the paper: 2.5 m).
    bogie_distance : float
        Distance between the two bogie centres of a car, m (not in the paper; 17.5 m).
    car_length : float
        Length of one car over couplers, m (25 m, so that 10 cars make the paper's 250 m).
    cars : int
        Number of cars (10, i.e. 20 bogies and 40 axles).
    axle_positions : array_like of float, optional
        Explicit axle positions along the train, m, measured backwards from the first axle
        (0 for the first axle). Overrides the car layout above when given.
    """

    wheelset_mass: float = 1500.0
    axle_load: float = 100e3
    bogie_axle_distance: float = 2.5
    bogie_distance: float = 17.5
    car_length: float = 25.0
    cars: int = 10
    axle_positions: tuple[float, ...] | None = field(default=None)

    def __post_init__(self) -> None:
        check_positive("wheelset_mass", self.wheelset_mass, unit="kg")
        check_positive("axle_load", self.axle_load, unit="N")
        check_positive("bogie_axle_distance", self.bogie_axle_distance, unit="m")
        check_positive("bogie_distance", self.bogie_distance, unit="m")
        check_positive("car_length", self.car_length, unit="m")
        check_int("cars", self.cars, 1, 1000)
        if self.bogie_distance <= self.bogie_axle_distance:
            raise ArgumentError(
                "bogie_distance must exceed bogie_axle_distance = "
                f"{shown(self.bogie_axle_distance)} m, "
                f"got {shown(self.bogie_distance)} m",
                argument="bogie_distance",
                value=self.bogie_distance,
            )
        if self.bogie_distance + self.bogie_axle_distance > self.car_length:
            raise ArgumentError(
                "car_length must be at least bogie_distance + bogie_axle_distance = "
                f"{shown(self.bogie_distance + self.bogie_axle_distance)} m, "
                f"got {shown(self.car_length)} m",
                argument="car_length",
                value=self.car_length,
            )
        if self.axle_positions is not None:
            positions = as_real_array("axle_positions", self.axle_positions, unit="m", low=0.0)
            if positions.ndim != 1:
                raise ArgumentError(
                    "axle_positions must be a one-dimensional sequence of metres",
                    argument="axle_positions",
                    value=self.axle_positions,
                )
            object.__setattr__(self, "axle_positions", tuple(float(p) for p in positions))

    @property
    def axle_offsets(self) -> np.ndarray:
        """Axle positions along the train, m, from the first axle (0) backwards."""
        if self.axle_positions is not None:
            return np.asarray(self.axle_positions, dtype=float)
        half_bogie = 0.5 * self.bogie_axle_distance
        first_bogie = 0.5 * (self.car_length - self.bogie_distance)
        in_car = first_bogie + np.array(
            [
                -half_bogie,
                half_bogie,
                self.bogie_distance - half_bogie,
                self.bogie_distance + half_bogie,
            ]
        )
        offsets = (np.arange(self.cars)[:, None] * self.car_length + in_car[None, :]).ravel()
        return offsets - offsets[0]

    @property
    def axle_count(self) -> int:
        """Number of axles of the train."""
        return int(self.axle_offsets.size)

    @property
    def bogie_count(self) -> int:
        """Number of bogies n_B (two axles each) for the car layout."""
        return self.axle_count // 2

    @property
    def train_length(self) -> float:
        """Length over the cars, m (car layout) or first to last axle (explicit positions)."""
        if self.axle_positions is not None:
            return float(np.ptp(self.axle_offsets))
        return self.cars * self.car_length

    def dynamic_stiffness(self, f: object) -> np.ndarray:
        """Dynamic stiffness at the contact K_V = −m_W ω², N/m, at frequencies ``f`` (Hz)."""
        omega = 2.0 * np.pi * as_frequencies(f)
        return (-self.wheelset_mass * omega**2).astype(complex)

    def axle_sequence(self, f: object, speed: float) -> np.ndarray:
        """Exact axle-sequence spectrum ``X(f) = |Σ_k exp(−iω T_k)|`` (formula 22), dimensionless.

        Parameters
        ----------
        f : array_like
            Frequencies, Hz.
        speed : float
            Train speed v_T, m/s; axle k arrives at T_k = offset_k / v_T.
        """
        omega = 2.0 * np.pi * as_frequencies(f)
        speed = check_positive("speed", speed, unit="m/s")
        arrival = self.axle_offsets / speed
        phases = np.exp(-1j * omega[..., None] * arrival)
        return np.abs(phases.sum(axis=-1))

    def bogie_sequence(self, f: object, speed: float) -> np.ndarray:
        """Axle-sequence spectrum of one bogie X_A(f) = 2|cos(π f 2l_B / v_T)| (formula 22)."""
        f = as_frequencies(f)
        speed = check_positive("speed", speed, unit="m/s")
        return 2.0 * np.abs(np.cos(np.pi * f * self.bogie_axle_distance / speed))

    def sequence_cell_weights(self, f: object, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """Exact integrals of ``|X(f)|²`` against the linear hat functions of a frequency grid.

        For a function S sampled at ``f`` and interpolated linearly, the integral of ``S |X|²`` over
        the cell [f_i, f_{i+1}] is ``left[i] S_i + right[i] S_{i+1}``. ``|X|² = N + 2 Σ_{k<l}
        cos(2πf ΔT_kl)`` is integrated in closed form, so the narrow lines of the train spectrum
        (about v_T / train length wide) need no fine sampling (the reading notes' grid trap).

        Parameters
        ----------
        f : array_like
            Strictly increasing frequency grid, Hz, >= 0.
        speed : float
            Train speed v_T, m/s.

        Returns
        -------
        left, right : ndarray
            Weights per cell, Hz, shape (len(f) − 1,).
        """
        f = as_frequencies(f)
        speed = check_positive("speed", speed, unit="m/s")
        if f.ndim != 1 or f.size < 2 or np.any(np.diff(f) <= 0.0):
            raise ValueError("f must be a strictly increasing grid of at least 2 frequencies")
        delays, counts = self._delay_multiplicities(speed)
        a, b = f[:-1, None], f[1:, None]
        h = b - a
        c = 2.0 * np.pi * delays[None, :]
        integral = (np.sin(c * b) - np.sin(c * a)) / c
        first_moment = h * np.sin(c * b) / c + (np.cos(c * b) - np.cos(c * a)) / c**2
        n = float(self.axle_count)
        right = 0.5 * n * h[:, 0] + 2.0 * (first_moment @ counts) / h[:, 0]
        whole = n * h[:, 0] + 2.0 * (integral @ counts)
        return whole - right, right

    def _delay_multiplicities(self, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """Distinct arrival-time differences ΔT_kl > 0 (k < l), s, and how often each occurs."""
        offsets = self.axle_offsets
        differences = (offsets[None, :] - offsets[:, None])[np.triu_indices(offsets.size, 1)]
        rounded = np.round(differences, 9)
        distances, counts = np.unique(rounded, return_counts=True)
        return distances / speed, counts.astype(float)
