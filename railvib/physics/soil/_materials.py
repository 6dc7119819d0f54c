"""The material constants a soil's half-space and layers share: checks and derived velocities."""

from __future__ import annotations

import math

from ...base.validate import check_positive, check_range
from ._media import Medium, gamma_from_poisson, rayleigh_velocity_ratio


def _validate_medium(obj: object, *, layer: bool) -> None:
    if layer:
        check_positive("thickness", obj.thickness, unit="m")
    check_positive("shear_wave_velocity", obj.shear_wave_velocity, unit="m/s")
    check_range("poisson_ratio", obj.poisson_ratio, 0.0, 0.5, high_open=True)
    check_positive("density", obj.density, unit="kg/m^3")
    check_range("damping", obj.damping, 0.0, 0.5, high_open=True)


class _MaterialProperties:
    """Derived properties shared by HalfSpace and Layer."""

    shear_wave_velocity: float
    poisson_ratio: float
    density: float
    damping: float

    @property
    def shear_modulus(self) -> float:
        """G = ρ v_S², Pa (undamped; the complex modulus is G (1 + 2iD))."""
        return self.density * self.shear_wave_velocity**2

    @property
    def compressional_wave_velocity(self) -> float:
        """v_P = v_S sqrt(2(1 − ν)/(1 − 2ν)), m/s (undamped)."""
        nu = self.poisson_ratio
        return self.shear_wave_velocity * math.sqrt(2.0 * (1.0 - nu) / (1.0 - 2.0 * nu))

    @property
    def rayleigh_wave_velocity(self) -> float:
        """v_R from the Rayleigh equation of the undamped medium, m/s."""
        return self.shear_wave_velocity * rayleigh_velocity_ratio(self.poisson_ratio)

    def _medium(self, thickness: float = math.inf) -> Medium:
        return Medium(
            self.shear_modulus,
            gamma_from_poisson(self.poisson_ratio),
            self.density,
            self.damping,
            thickness,
        )
