"""The free parameters of a soil fit: names, bounds, scales, and the soil they make.

A candidate is a point u of the unit cube [0, 1]^k (what the optimiser sees); each coordinate
maps to one free parameter between its bounds, logarithmically for thicknesses, velocities and
dampings (they are positive and their effect scales with ratios), linearly for Poisson's ratio.
Parameter names are those of the soil TOML files: ``layers[0].thickness``,
``layers[0].shear_wave_velocity``, ``layers[0].damping``, ``layers[0].poisson_ratio``,
``halfspace.shear_wave_velocity``, ``halfspace.damping``; with shared damping the one damping
is called ``damping``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...physics.soil import HalfSpace, Layer, LayeredSoil

#: Default bounds per kind of parameter (SI: m, m/s, 1, 1).
DEFAULT_BOUNDS = {
    "thickness": (0.5, 40.0),
    "shear_wave_velocity": (60.0, 3000.0),
    "damping": (0.003, 0.10),
    "poisson_ratio": (0.20, 0.48),
}
_LOGARITHMIC = ("thickness", "shear_wave_velocity", "damping")
LAYERS_RANGE = (1, 3)


@dataclass(frozen=True, kw_only=True)
class Parameter:
    """One free parameter: TOML-style ``name``, its ``kind`` (thickness, shear_wave_velocity,
    damping, poisson_ratio), bounds and scale."""

    name: str
    kind: str
    low: float
    high: float
    logarithmic: bool

    def value(self, u: np.ndarray) -> np.ndarray:
        """The parameter's value for unit-cube coordinates ``u``."""
        if self.logarithmic:
            return self.low * (self.high / self.low) ** u
        return self.low + (self.high - self.low) * u

    def coordinate(self, value: float) -> float:
        """The unit-cube coordinate of ``value`` (inverse of :meth:`value`)."""
        if self.logarithmic:
            return math.log(value / self.low) / math.log(self.high / self.low)
        return (value - self.low) / (self.high - self.low)


@dataclass(frozen=True, kw_only=True)
class SoilSpace:
    """How a vector of free parameters becomes a soil.

    Attributes
    ----------
    layers : int
        Number of layers over the half-space, 1–3.
    densities : tuple of float
        Density of each medium from the top, the half-space last, kg/m³.
    poisson_ratios : tuple of float or None
        Poisson's ratio of each medium; None where it is free (the top layer by default).
    shared_damping : bool
        One damping for all media.
    increasing : bool
        Velocities must increase with depth (candidates that violate it are refused).
    parameters : tuple of Parameter
        The free parameters, in the order of the optimiser's vector.
    """

    layers: int
    densities: tuple[float, ...]
    poisson_ratios: tuple[float | None, ...]
    shared_damping: bool
    increasing: bool
    parameters: tuple[Parameter, ...]

    @property
    def names(self) -> tuple[str, ...]:
        """The free parameters' names."""
        return tuple(parameter.name for parameter in self.parameters)

    def values(self, u: np.ndarray) -> dict[str, float]:
        """The free parameters' values at unit-cube coordinates ``u``."""
        return {p.name: float(p.value(x)) for p, x in zip(self.parameters, u, strict=True)}

    def coordinates(self, soil: LayeredSoil) -> np.ndarray:
        """The unit-cube coordinates of ``soil`` (which must lie within the bounds)."""
        known = soil_values(soil)
        if self.shared_damping:
            known["damping"] = soil.halfspace.damping
        return np.array([p.coordinate(known[p.name]) for p in self.parameters])

    def soil(self, u: np.ndarray) -> LayeredSoil:
        """The soil of unit-cube coordinates ``u``."""
        values = self.values(np.clip(np.asarray(u, dtype=float), 0.0, 1.0))
        layers = []
        for i in range(self.layers):
            layers.append(
                Layer(
                    thickness=values[f"layers[{i}].thickness"],
                    shear_wave_velocity=values[f"layers[{i}].shear_wave_velocity"],
                    poisson_ratio=self._poisson(i, values),
                    density=self.densities[i],
                    damping=self._damping(f"layers[{i}]", values),
                )
            )
        halfspace = HalfSpace(
            shear_wave_velocity=values["halfspace.shear_wave_velocity"],
            poisson_ratio=self._poisson(self.layers, values),
            density=self.densities[-1],
            damping=self._damping("halfspace", values),
        )
        return LayeredSoil(layers=tuple(layers), halfspace=halfspace)

    def violation(self, u: np.ndarray) -> float:
        """How far velocities decrease with depth (relative), 0 where allowed."""
        if not self.increasing:
            return 0.0
        values = self.values(np.clip(np.asarray(u, dtype=float), 0.0, 1.0))
        names = [f"layers[{i}].shear_wave_velocity" for i in range(self.layers)]
        velocities = [values[name] for name in (*names, "halfspace.shear_wave_velocity")]
        return float(
            sum(max(0.0, a / b - 1.0) for a, b in zip(velocities[:-1], velocities[1:], strict=True))
        )

    def _poisson(self, index: int, values: dict) -> float:
        fixed = self.poisson_ratios[index]
        return values[f"layers[{index}].poisson_ratio"] if fixed is None else fixed

    def _damping(self, medium: str, values: dict) -> float:
        return values["damping"] if self.shared_damping else values[f"{medium}.damping"]


def soil_values(soil: LayeredSoil) -> dict[str, float]:
    """Every parameter of ``soil`` by its TOML-style name."""
    values = {}
    for i, layer in enumerate(soil.layers):
        for key in ("thickness", "shear_wave_velocity", "damping", "poisson_ratio", "density"):
            values[f"layers[{i}].{key}"] = float(getattr(layer, key))
    for key in ("shear_wave_velocity", "damping", "poisson_ratio", "density"):
        values[f"halfspace.{key}"] = float(getattr(soil.halfspace, key))
    return values


def soil_space(
    *,
    layers: int = 1,
    densities: tuple[float, ...] | None = None,
    poisson_ratio: float | None = None,
    halfspace_poisson: float = 1.0 / 3.0,
    shared_damping: bool = False,
    increasing: bool = False,
    bounds: dict | None = None,
) -> SoilSpace:
    """The parameter space of a fit (arguments as :func:`railvib.fit_soil`, checked there)."""
    limits = dict(DEFAULT_BOUNDS)
    limits.update(bounds or {})
    if densities is None:
        densities = (2000.0,) * (layers + 1)
    poissons = (poisson_ratio, *([halfspace_poisson] * layers))

    def parameter(name: str, kind: str) -> Parameter:
        low, high = limits[kind]
        return Parameter(name=name, kind=kind, low=low, high=high, logarithmic=kind in _LOGARITHMIC)

    parameters = []
    for i in range(layers):
        parameters.append(parameter(f"layers[{i}].thickness", "thickness"))
        parameters.append(parameter(f"layers[{i}].shear_wave_velocity", "shear_wave_velocity"))
        if not shared_damping:
            parameters.append(parameter(f"layers[{i}].damping", "damping"))
        if i == 0 and poisson_ratio is None:
            parameters.append(parameter("layers[0].poisson_ratio", "poisson_ratio"))
    parameters.append(parameter("halfspace.shear_wave_velocity", "shear_wave_velocity"))
    parameters.append(parameter("damping" if shared_damping else "halfspace.damping", "damping"))
    return SoilSpace(
        layers=layers,
        densities=tuple(float(d) for d in densities),
        poisson_ratios=poissons,
        shared_damping=shared_damping,
        increasing=increasing,
        parameters=tuple(parameters),
    )
