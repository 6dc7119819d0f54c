"""The soil classes: homogeneous half-space, layer, layered soil (paper Appendix A)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from ...base.numerics import NUMERICS, Quadrature
from ...base.validate import (
    ArgumentError,
    as_frequencies,
    as_real_array,
    check_positive,
    check_range,
    shown,
)
from ._cache import cache_key, transfer_cache
from ._dispersion import fundamental_wavenumber
from ._halfspace import halfspace_compliance, rayleigh_pole
from ._hankel import cached_integrands, point_load_table, snapped_radius
from ._layered import layered_compliance
from ._materials import _MaterialProperties, _validate_medium
from ._media import Medium, gamma_from_poisson, rayleigh_velocity_ratio
from ._spectral import SpectralModel, slice_medium
from ._strip import interpolate_table, sharp_pole_strip, stencil_rows, strip_table, table_nodes

_MIN_QUADRATURE_DAMPING = 1e-3
_FLAT_CHUNK = 200_000
_WINKLER_POINTS = 40


# --------------------------------------------------------------------------- argument helpers
def _broadcast(first: str, a: np.ndarray, second: str, b: np.ndarray) -> tuple[int, ...]:
    try:
        return np.broadcast_shapes(a.shape, b.shape)
    except ValueError:
        raise ValueError(
            f"{first} (shape {a.shape}) and {second} (shape {b.shape}) must broadcast together"
        ) from None


def _unique(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    unique, inverse = np.unique(values.ravel(), return_inverse=True)
    return unique, inverse.reshape(values.shape)


def _settings(quadrature: Quadrature | None) -> Quadrature:
    if quadrature is None:
        return NUMERICS.soil
    if not isinstance(quadrature, Quadrature):
        raise ValueError(f"quadrature must be a Quadrature, got {type(quadrature).__name__}")
    return quadrature


# --------------------------------------------------------------------------- shared methods
class _SoilMethods:
    """The soil protocol: every method of HalfSpace and LayeredSoil the rest of railvib uses."""

    # ---- to be provided by the classes
    def _compliance(self, xi: np.ndarray, omega: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _spectral_model(self, omega: np.ndarray) -> SpectralModel:
        raise NotImplementedError

    def _check_quadrature_damping(self, method: str) -> None:
        return None

    # ---- H_zz
    def surface_compliance(self, xi: object, f: object) -> np.ndarray:
        """Vertical surface compliance H_zz(ξ, ω) in the wavenumber domain.

        Parameters
        ----------
        xi : array_like
            Radial wavenumber ξ, rad/m, ≥ 0.
        f : array_like
            Frequency, Hz, ≥ 0 (broadcast against ``xi``; not both 0).

        Returns
        -------
        ndarray of complex
            H_zz, m³/N: vertical displacement per vertical traction (time factor exp(+iωt)).
        """
        xi = as_real_array("xi", xi, unit="rad/m", low=0.0)
        return self._surface_compliance(xi, as_frequencies(f))

    def _surface_compliance(self, xi: object, f: object) -> np.ndarray:
        """:meth:`surface_compliance` of arguments known to be in range (the engine's kernel,
        :func:`railvib.physics.pulses.moving_load_transfer`; no argument checks)."""
        xi, f = np.asarray(xi, dtype=float), np.asarray(f, dtype=float)
        shape = _broadcast("xi", xi, "f", f)
        xi, f = np.broadcast_to(xi, shape), np.broadcast_to(f, shape)
        if np.any((xi == 0.0) & (f == 0.0)):
            raise ValueError(
                "surface_compliance diverges at xi = 0 rad/m and f = 0 Hz together "
                "(a static load uniform over the whole surface); use xi > 0 or f > 0"
            )
        return self._chunked_compliance(xi, 2.0 * np.pi * f)

    def _chunked_compliance(self, xi: np.ndarray, omega: np.ndarray) -> np.ndarray:
        flat_xi, flat_omega = xi.ravel(), omega.ravel()
        result = np.empty(flat_xi.shape, dtype=complex)
        for start in range(0, flat_xi.size, _FLAT_CHUNK):
            part = slice(start, start + _FLAT_CHUNK)
            result[part] = self._compliance(flat_xi[part], flat_omega[part])
        return result.reshape(xi.shape)

    # ---- point load
    def point_load_transfer(
        self, r: object, f: object, *, quadrature: Quadrature | None = None
    ) -> np.ndarray:
        """Surface displacement per point load, H_S(r, ω) = (1/2π) ∫₀^∞ H_zz J₀(ξr) ξ dξ.

        The integral is evaluated as described in :mod:`railvib.physics.soil` (closed-form static,
        asymptotic and — for a half-space — Rayleigh-pole parts; trapezoidal rule on a mapped
        grid for the remainder). Accuracy with the default quadrature: relative change below
        1e-5 (median 2e-7) when all steps are halved and the cut-off doubled, for
        r = 3–50 m, f = 1–250 Hz, D = 2.5 %. Results are cached per soil, distance set and
        frequency set (:data:`railvib.physics.soil.transfer_cache`). A layered soil needs a damping
        of at least 0.001 in every medium (its mode poles are resolved on the real axis); a
        half-space takes any damping, D = 0 included.

        Parameters
        ----------
        r : array_like
            Distance from the load, m, > 0.
        f : array_like
            Frequency, Hz, > 0 (broadcast against ``r``).
        quadrature : Quadrature, optional
            Numerical settings (default :data:`railvib.physics.soil.DEFAULT_QUADRATURE`).

        Returns
        -------
        ndarray of complex
            H_S, m/N (time factor exp(+iωt)).
        """
        r = as_real_array("r", r, unit="m", low=0.0, low_open=True)
        f = as_frequencies(f, allow_zero=False)
        return self._point_load_transfer(r, f, quadrature)

    def _point_load_transfer(
        self, r: object, f: object, quadrature: Quadrature | None = None
    ) -> np.ndarray:
        """:meth:`point_load_transfer` of arguments known to be in range (the engine's kernel,
        :func:`railvib.physics.soil.point_transfer_table`; no argument checks)."""
        r, f = np.asarray(r, dtype=float), np.asarray(f, dtype=float)
        settings = _settings(quadrature)
        shape = _broadcast("r", r, "f", f)
        self._check_quadrature_damping("point_load_transfer")
        r_unique, r_index = _unique(r)
        f_unique, f_index = _unique(f)
        table = self._point_load_table(r_unique, f_unique, settings)
        return table[np.broadcast_to(r_index, shape), np.broadcast_to(f_index, shape)]

    def _point_load_table(self, r: np.ndarray, f: np.ndarray, settings: Quadrature) -> np.ndarray:
        def compute() -> np.ndarray:
            model = self._spectral_model(2.0 * np.pi * f)
            radius = snapped_radius(float(np.max(r)))
            integrands = cached_integrands(self, model, settings, radius, f)
            return point_load_table(model, r, settings, integrands)

        key = cache_key("point_load", self, settings, r, f)
        return transfer_cache.get_or_compute(key, compute, copy=False)

    def line_load_transfer(
        self,
        x: object,
        f: object,
        *,
        length: float,
        spacing: float,
        quadrature: Quadrature | None = None,
    ) -> np.ndarray:
        """Incoherent sum of point loads along the track (paper Fig. 9c).

        sqrt(Σ_j |H_S(sqrt(x² + y_j²), ω)|² · spacing) with y_j = (j − (n − 1)/2)·spacing,
        j = 0 … n − 1, n = ⌊length/spacing⌋ + 1 (symmetric about the receiver, spanning at most
        ``length``). The caller normalises by speed and averaging time.

        Parameters
        ----------
        x : array_like
            Distance from the track, m, > 0.
        f : array_like
            Frequency, Hz, > 0 (broadcast against ``x``).
        length : float
            Length of the loaded track, m, > 0.
        spacing : float
            Distance of the load points, m, in (0, length].
        quadrature : Quadrature, optional
            Numerical settings of the point-load integral.

        Returns
        -------
        ndarray of float
            m/N·m^½.
        """
        x = as_real_array("x", x, unit="m", low=0.0, low_open=True)
        f = as_frequencies(f, allow_zero=False)
        length = check_positive("length", length, unit="m")
        spacing = check_range("spacing", spacing, 0.0, length, unit="m", low_open=True)
        settings = _settings(quadrature)
        shape = _broadcast("x", x, "f", f)
        self._check_quadrature_damping("line_load_transfer")
        count = int(math.floor(length / spacing * (1.0 + 1e-12))) + 1
        y = (np.arange(count) - 0.5 * (count - 1)) * spacing
        x_unique, x_index = _unique(x)
        f_unique, f_index = _unique(f)
        radius = np.sqrt(x_unique[:, None] ** 2 + y[None, :] ** 2)
        r_unique, r_index = _unique(np.round(radius, 12))
        table = self._point_load_table(r_unique, f_unique, settings)
        energy = np.sum(np.abs(table[r_index]) ** 2, axis=1) * spacing  # (n_x, n_f)
        summed = np.sqrt(energy)
        return summed[np.broadcast_to(x_index, shape), np.broadcast_to(f_index, shape)]

    # ---- strip
    def strip_compliance(
        self, xi: object, f: object, width: float, *, quadrature: Quadrature | None = None
    ) -> np.ndarray:
        """Compliance of a strip of width b per length of track, H_SS(ξ_y, ω) (paper A2).

        H_SS = (1/2π) ∫ H_zz(sqrt(ξ_x² + ξ_y²), ω) p²(ξ_x) dξ_x, p = sin(ξ_x b/2)/(ξ_x b/2):
        the displacement averaged over the strip per force per length of a load
        exp(iξ_y y) uniform across the strip. Closed-form parts exact, the remainder by product
        integration, tabulated in ξ_y and interpolated (cubic in ln ξ_y) when many wavenumbers
        are asked for; quadrature error up to 2e-4 at a mode peak, interpolation error below
        3e-4 of |H_SS| (see :mod:`railvib.physics.soil`). Cached per soil, width and input
        arrays.

        Parameters
        ----------
        xi : array_like
            Wavenumber ξ_y along the track, rad/m, ≥ 0.
        f : array_like
            Frequency, Hz, ≥ 0 (broadcast against ``xi``; f = 0 gives the static compliance).
        width : float
            Strip width b, m, > 0.
        quadrature : Quadrature, optional
            Numerical settings.

        Returns
        -------
        ndarray of complex
            H_SS, m²/N.
        """
        xi = as_real_array("xi", xi, unit="rad/m", low=0.0)
        f = as_frequencies(f)
        width = check_positive("width", width, unit="m")
        return self._strip_compliance(xi, f, width, quadrature)

    def _strip_compliance(
        self, xi: object, f: object, width: float, quadrature: Quadrature | None = None
    ) -> np.ndarray:
        """:meth:`strip_compliance` of arguments known to be in range (the engine's kernel,
        :mod:`railvib.physics.support`; no argument checks)."""
        xi, f, width = np.asarray(xi, dtype=float), np.asarray(f, dtype=float), float(width)
        settings = _settings(quadrature)
        shape = _broadcast("xi", xi, "f", f)
        xi_b, f_b = np.broadcast_to(xi, shape), np.broadcast_to(f, shape)
        if np.any((xi_b == 0.0) & (f_b == 0.0)):
            raise ValueError(
                "strip_compliance diverges at xi = 0 rad/m and f = 0 Hz together (a static "
                "line load on a continuous soil has no finite settlement); use xi > 0 or f > 0"
            )
        if np.any(f_b > 0.0):
            self._check_quadrature_damping("strip_compliance")
        f_unique, f_index = _unique(f)
        f_index = np.broadcast_to(f_index, shape)
        key = cache_key("strip", self, settings, width, xi, f, shape)
        cached = transfer_cache.get_or_compute(
            key, lambda: self._strip(xi_b, f_index, f_unique, width, settings), copy=False
        )
        return cached.copy()  # the cached array is shared and read-only

    def _strip(self, xi, f_index, f_unique, width, settings) -> np.ndarray:
        model = self._spectral_model(2.0 * np.pi * f_unique)
        xi_flat, index_flat = xi.ravel(), f_index.ravel()
        unique_xi, xi_inverse = np.unique(xi_flat, return_inverse=True)
        positive = unique_xi[unique_xi > 0.0]
        nodes = (
            table_nodes(float(positive[0]), float(positive[-1]), model, settings)
            if positive.size
            else np.zeros(0)
        )
        if unique_xi.size <= max(nodes.size, 64):
            table = self._strip_table(model, unique_xi, f_unique, width, settings)
            smooth = table[xi_inverse, index_flat]
        else:
            rows = np.concatenate(([0.0], nodes)) if unique_xi[0] == 0.0 else nodes
            offset = int(rows[0] == 0.0)
            first = int(unique_xi[0] == 0.0)  # the distinct positive ξ, known already
            # only the rows the interpolation reads (a track's wavenumbers, the same at every
            # frequency, read about half of a fine table's rows)
            used = offset + stencil_rows(nodes, unique_xi[first:])
            used = np.concatenate(([0], used)) if offset else used
            table = self._strip_table(model, rows, f_unique, width, settings, used)
            smooth = np.empty(xi_flat.shape, dtype=complex)
            zero = xi_flat == 0.0
            if offset:
                smooth[zero] = table[0, index_flat[zero]]
            distinct = (unique_xi[first:], xi_inverse[~zero] - first)
            smooth[~zero] = interpolate_table(
                table[offset:], nodes, xi_flat[~zero], index_flat[~zero], distinct
            )
        sharp = self._chunked(sharp_pole_strip, model, xi_flat, index_flat, width)
        return (smooth + sharp).reshape(xi.shape)

    def _strip_table(self, model, rows, f_unique, width, settings, used=None) -> np.ndarray:
        """:func:`._strip.strip_table` of the model of ``f_unique``, cached."""
        parts = (rows, f_unique) if used is None else (rows, f_unique, np.asarray(used))
        key = cache_key("strip_table", self, settings, width, *parts)
        return transfer_cache.get_or_compute(
            key, lambda: strip_table(model, rows, width, settings, used), copy=False
        )

    @staticmethod
    def _chunked(function, model, xi, index, width) -> np.ndarray:
        result = np.empty(xi.shape, dtype=complex)
        for start in range(0, xi.size, _FLAT_CHUNK):
            part = slice(start, start + _FLAT_CHUNK)
            result[part] = function(model, xi[part], index[part], width)
        return result

    def strip_stiffness(
        self, xi: object, f: object, width: float, *, quadrature: Quadrature | None = None
    ) -> np.ndarray:
        """Soil stiffness under the track k_S(ξ_y, ω) = 1/H_SS(ξ_y, ω) (paper A3).

        Parameters
        ----------
        xi : array_like
            Wavenumber along the track, rad/m, ≥ 0.
        f : array_like
            Frequency, Hz, ≥ 0 (broadcast against ``xi``; not both 0).
        width : float
            Strip width b, m, > 0.
        quadrature : Quadrature, optional
            Numerical settings.

        Returns
        -------
        ndarray of complex
            k_S, N/m² (force per length per displacement).
        """
        return 1.0 / self.strip_compliance(xi, f, width, quadrature=quadrature)

    def _strip_stiffness(
        self, xi: object, f: object, width: float, quadrature: Quadrature | None = None
    ) -> np.ndarray:
        """:meth:`strip_stiffness` without argument checks (the engine's kernel)."""
        return 1.0 / self._strip_compliance(xi, f, width, quadrature)

    def winkler_fit(
        self,
        width: float,
        wavenumber: float,
        f_range: tuple[float, float] = (2.0, 80.0),
        *,
        quadrature: Quadrature | None = None,
    ) -> tuple[float, float]:
        """Winkler approximation k_S*(ω) = k_W + iωc_W of the strip stiffness (paper A3).

        k_W = Re k_S(ξ, 0) (static strip stiffness at the track wavenumber ξ); c_W is the
        least-squares fit of Im k_S(ξ, f) = ω c_W over 40 equally spaced frequencies in
        ``f_range``: c_W = Σ ω_i Im k_S,i / Σ ω_i².

        Parameters
        ----------
        width : float
            Strip width b, m, > 0.
        wavenumber : float
            Track wavenumber ξ, rad/m, > 0.
        f_range : tuple of float
            Frequency band (f_low, f_high) of the damping fit, Hz, 0 < f_low < f_high.
        quadrature : Quadrature, optional
            Numerical settings.

        Returns
        -------
        tuple of float
            (k_W in N/m², c_W in N·s/m²).
        """
        width = check_positive("width", width, unit="m")
        wavenumber = check_positive("wavenumber", wavenumber, unit="rad/m")
        low, high = _frequency_range(f_range)
        return self._winkler_fit(width, wavenumber, (low, high), quadrature)

    def _winkler_fit(
        self,
        width: float,
        wavenumber: float,
        f_range: tuple[float, float] = (2.0, 80.0),
        quadrature: Quadrature | None = None,
    ) -> tuple[float, float]:
        """:meth:`winkler_fit` of checked arguments (the engine's kernel), cached under a string
        key: the scenario tables hold it (every prediction on the soil needs it)."""
        low, high = f_range
        settings = _settings(quadrature)

        def compute() -> np.ndarray:
            static = self._strip_stiffness(wavenumber, 0.0, width, settings)
            f = np.linspace(low, high, _WINKLER_POINTS)
            dynamic = self._strip_stiffness(wavenumber, f, width, settings)
            omega = 2.0 * np.pi * f
            damping = float(np.sum(omega * dynamic.imag) / np.sum(omega**2))
            return np.array([float(static.real), damping])

        key = cache_key("winkler_fit", self, settings, float(width), float(wavenumber), low, high)
        stiffness, damping = transfer_cache.get_or_compute(key, compute)
        return float(stiffness), float(damping)


def _frequency_range(f_range: object) -> tuple[float, float]:
    try:
        low, high = f_range  # type: ignore[misc]
    except (TypeError, ValueError):
        raise ValueError(f"f_range must be a pair (f_low, f_high) in Hz, got {f_range!r}") from None
    low = check_positive("f_range[0]", low, unit="Hz")
    high = check_positive("f_range[1]", high, unit="Hz")
    if not high > low:
        raise ValueError(f"f_range must have f_low < f_high, got ({low!r}, {high!r}) Hz")
    return low, high


# --------------------------------------------------------------------------- classes
@dataclass(frozen=True, kw_only=True)
class HalfSpace(_MaterialProperties, _SoilMethods):
    """Homogeneous visco-elastic half-space.

    Parameters
    ----------
    shear_wave_velocity : float
        v_S, m/s, > 0.
    poisson_ratio : float
        ν, 1, in [0, 0.5) (default 1/3, which gives v_P = 2 v_S).
    density : float
        ρ, kg/m³, > 0 (default 2000).
    damping : float
        Hysteretic damping ratio D, 1, in [0, 0.5) (default 0.025): complex moduli
        G* = G (1 + 2iD) and M* = M (1 + 2iD).
    """

    shear_wave_velocity: float
    poisson_ratio: float = 1.0 / 3.0
    density: float = 2000.0
    damping: float = 0.025

    def __post_init__(self) -> None:
        _validate_medium(self, layer=False)

    def _compliance(self, xi, omega):
        return halfspace_compliance(xi, omega, self._medium())

    def _spectral_model(self, omega: np.ndarray) -> SpectralModel:
        ratio = rayleigh_velocity_ratio(self.poisson_ratio)
        return halfspace_model(self._medium(), omega, ratio, identity=repr(self))


def halfspace_model(
    medium: Medium, omega: np.ndarray, ratio: float, *, identity: str = ""
) -> SpectralModel:
    """Spectral model of a half-space (fields of ``medium`` scalar or per frequency;
    ``identity`` as :class:`SpectralModel`, "" for a medium that varies with frequency)."""
    omega = np.asarray(omega, dtype=float)

    def compliance(xi, index):
        return halfspace_compliance(xi, omega[index][None, :], slice_medium(medium, index))

    velocity = medium.shear_velocity
    k_high = omega / velocity
    k_low = k_high * np.sqrt(medium.gamma)
    return SpectralModel(
        omega=omega,
        compliance=compliance,
        top=medium,
        pole=rayleigh_pole(omega, medium, ratio),
        k_low=np.broadcast_to(k_low, omega.shape),
        k_high=np.broadcast_to(k_high, omega.shape),
        min_damping=float(np.min(medium.damping)),
        slowness=(
            float(np.min(np.sqrt(medium.gamma) / velocity)),
            float(np.max(1.0 / velocity)),
        ),
        identity=identity,
    )


@dataclass(frozen=True, kw_only=True)
class Layer(_MaterialProperties):
    """One horizontal soil layer (see :class:`HalfSpace` for the material parameters).

    Parameters
    ----------
    thickness : float
        h, m, > 0.
    shear_wave_velocity, poisson_ratio, density, damping : float
        As for :class:`HalfSpace`.
    """

    thickness: float
    shear_wave_velocity: float
    poisson_ratio: float = 1.0 / 3.0
    density: float = 2000.0
    damping: float = 0.025

    def __post_init__(self) -> None:
        _validate_medium(self, layer=True)


@dataclass(frozen=True, kw_only=True)
class LayeredSoil(_SoilMethods):
    """Horizontal layers (top first) over a homogeneous half-space.

    Parameters
    ----------
    layers : sequence of Layer
        The layers from the surface down (stored as a tuple; may be empty).
    halfspace : HalfSpace
        The half-space under the last layer.
    """

    layers: tuple[Layer, ...]
    halfspace: HalfSpace

    def __post_init__(self) -> None:
        if isinstance(self.layers, Layer) or not hasattr(self.layers, "__iter__"):
            raise ArgumentError(
                f"layers must be a sequence of Layer, got {self.layers!r}",
                argument="layers",
                value=self.layers,
            )
        layers = tuple(self.layers)
        for number, layer in enumerate(layers):
            if not isinstance(layer, Layer):
                raise ArgumentError(
                    f"layers[{number}] must be a Layer, got {type(layer).__name__}",
                    argument=f"layers[{number}]",
                    value=layer,
                )
        if not isinstance(self.halfspace, HalfSpace):
            raise ArgumentError(
                f"halfspace must be a HalfSpace, got {type(self.halfspace).__name__}",
                argument="halfspace",
                value=self.halfspace,
            )
        object.__setattr__(self, "layers", layers)

    @cached_property
    def _media(self) -> tuple[tuple[Medium, ...], Medium]:
        return tuple(layer._medium(layer.thickness) for layer in self.layers), (
            self.halfspace._medium()
        )

    @property
    def _materials(self) -> tuple:
        return (*self.layers, self.halfspace)

    @property
    def total_thickness(self) -> float:
        """Sum of the layer thicknesses, m."""
        return float(sum(layer.thickness for layer in self.layers))

    def _check_quadrature_damping(self, method: str) -> None:
        for number, material in enumerate(self._materials):
            if material.damping < _MIN_QUADRATURE_DAMPING:
                where = f"layers[{number}]" if number < len(self.layers) else "halfspace"
                raise ValueError(
                    f"{method} of a LayeredSoil needs damping >= {_MIN_QUADRATURE_DAMPING:g} in "
                    f"every layer and the half-space (the real-axis quadrature must resolve the "
                    f"mode poles), got damping={shown(material.damping)} in {where}"
                )

    def _compliance(self, xi, omega):
        layers, halfspace = self._media
        return layered_compliance(xi, omega, layers, halfspace)

    def _spectral_model(self, omega: np.ndarray) -> SpectralModel:
        omega = np.asarray(omega, dtype=float)
        layers, halfspace = self._media

        def compliance(xi, index):
            return layered_compliance(xi, omega[index][None, :], layers, halfspace)

        materials = self._materials
        v_p = max(m.compressional_wave_velocity for m in materials)
        v_s = min(m.shear_wave_velocity for m in materials)
        return SpectralModel(
            omega=omega,
            compliance=compliance,
            top=layers[0] if layers else halfspace,
            pole=None,
            k_low=omega / v_p,
            k_high=omega / v_s,
            min_damping=min(m.damping for m in materials),
            slowness=(1.0 / v_p, 1.0 / v_s),
            top_thickness=self.layers[0].thickness if self.layers else math.inf,
            identity=repr(self),
        )

    # ---- dispersion approximation (Fig. A1)
    def fundamental_mode_velocity(self, f: object) -> np.ndarray:
        """Phase velocity c₁(ω) of the fundamental Rayleigh mode (undamped soil), m/s.

        Parameters
        ----------
        f : array_like
            Frequency, Hz, > 0.

        Returns
        -------
        ndarray of float
            c₁, m/s; NaN where the soil has no trapped fundamental mode.
        """
        f = as_frequencies(f, allow_zero=False)
        f_unique, f_index = _unique(f)
        key = cache_key("fundamental_mode", self, f_unique)
        velocity = transfer_cache.get_or_compute(key, lambda: self._mode_velocity(f_unique))
        return velocity[f_index]

    def _mode_velocity(self, f: np.ndarray) -> np.ndarray:
        undamped = replace(
            self,
            layers=tuple(replace(layer, damping=0.0) for layer in self.layers),
            halfspace=replace(self.halfspace, damping=0.0),
        )
        omega = 2.0 * np.pi * f
        slowest = min(m.shear_wave_velocity for m in self._materials)
        lowest = omega / self.halfspace.shear_wave_velocity
        highest = omega / (0.8 * slowest)
        xi = fundamental_wavenumber(undamped._compliance, omega, lowest, highest)
        return omega / xi

    def equivalent_velocity(self, f: object) -> np.ndarray:
        """v_S(ω) of the dispersion approximation: c₁(ω) / (v_R/v_S of the top layer), m/s.

        Where no trapped fundamental mode exists, the half-space's shear-wave velocity.

        Parameters
        ----------
        f : array_like
            Frequency, Hz, > 0.

        Returns
        -------
        ndarray of float
            m/s.
        """
        top = self.layers[0] if self.layers else self.halfspace
        velocity = self.fundamental_mode_velocity(f) / rayleigh_velocity_ratio(top.poisson_ratio)
        return np.where(np.isfinite(velocity), velocity, self.halfspace.shear_wave_velocity)

    def dispersion_approximation(
        self, r: object, f: object, *, quadrature: Quadrature | None = None
    ) -> np.ndarray:
        """H_S of a homogeneous half-space with the frequency-dependent v_S(ω) (paper Fig. A1).

        The half-space has the top layer's density, Poisson ratio and damping and the
        velocity :meth:`equivalent_velocity` (from the fundamental Rayleigh mode).

        Parameters
        ----------
        r : array_like
            Distance, m, > 0.
        f : array_like
            Frequency, Hz, > 0 (broadcast against ``r``).
        quadrature : Quadrature, optional
            Numerical settings.

        Returns
        -------
        ndarray of complex
            Approximate H_S, m/N.
        """
        r = as_real_array("r", r, unit="m", low=0.0, low_open=True)
        f = as_frequencies(f, allow_zero=False)
        settings = _settings(quadrature)
        shape = _broadcast("r", r, "f", f)
        r_unique, r_index = _unique(r)
        f_unique, f_index = _unique(f)
        key = cache_key("dispersion", self, settings, r_unique, f_unique)
        table = transfer_cache.get_or_compute(
            key, lambda: self._dispersion_table(r_unique, f_unique, settings), copy=False
        )
        return table[np.broadcast_to(r_index, shape), np.broadcast_to(f_index, shape)]

    def _dispersion_table(self, r, f, settings) -> np.ndarray:
        top = self.layers[0] if self.layers else self.halfspace
        velocity = self.equivalent_velocity(f)
        medium = Medium(
            top.density * velocity**2,
            gamma_from_poisson(top.poisson_ratio),
            top.density,
            top.damping,
        )
        model = halfspace_model(medium, 2.0 * np.pi * f, rayleigh_velocity_ratio(top.poisson_ratio))
        return point_load_table(model, r, settings)
