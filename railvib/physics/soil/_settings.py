"""Numerical settings of the soil's wavenumber integrals (not physics)."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

from ...base.validate import check_int, check_positive, check_range


@dataclass(frozen=True, kw_only=True)
class Quadrature:
    """Step sizes and cut-offs of the wavenumber quadratures; the defaults are documented in
    :mod:`railvib.physics.soil`.

    Parameters
    ----------
    points_per_width : float
        Nodes per damping width of a pole in the point-load integral: relative step
        ε = D_min / points_per_width, 1.
    max_relative_step : float
        Upper bound of ε, 1.
    pole_free_damping : float
        For a half-space (Rayleigh pole subtracted) ε is computed with at least this damping, 1.
    points_per_period : float
        Nodes per period of J₀(ξ r_max) in the point-load integral, 1.
    truncation : float
        Cut-off of the remainder ξ_max = truncation · ω / v_S,min, 1.
    strip_points_per_width : float
        Nodes per damping width of a pole in the strip integral (ε_strip = D / this), 1.
    strip_max_relative_step : float
        Upper bound of the strip quadrature's relative step, 1.
    table_points_per_width : float
        Table points per damping width of the strip compliance over ξ_y (ε_table = D / this);
        only where poles can lie, 1.
    smooth_table_points_per_width : float
        The same for a half-space, whose sharp Rayleigh-pole part is evaluated exactly and not
        tabulated, 1.
    table_max_relative_step : float
        Upper bound of the table's relative step (everywhere else), 1.
    gauss_points : int
        Gauss–Legendre points per interval of the strip's product integration near ξ_y (in
        u = sqrt(ξ² − ξ_y²)); further up at most 2, in ξ (:mod:`._strip`).
    """

    points_per_width: float = 3.0
    max_relative_step: float = 0.01
    pole_free_damping: float = 0.0075
    points_per_period: float = 4.0
    truncation: float = 12.0
    strip_points_per_width: float = 6.0
    strip_max_relative_step: float = 0.01
    table_points_per_width: float = 6.0
    smooth_table_points_per_width: float = 2.0
    table_max_relative_step: float = 0.04
    gauss_points: int = 3

    def __post_init__(self) -> None:
        for item in fields(self):
            if item.name == "gauss_points":
                continue
            check_positive(item.name, getattr(self, item.name))
        check_range("max_relative_step", self.max_relative_step, 0.0, 0.1, low_open=True)
        check_int("gauss_points", self.gauss_points, 1, 16)

    def refined(self, factor: float = 2.0) -> Quadrature:
        """All steps divided by ``factor`` and the cut-off multiplied by it."""
        factor = check_positive("factor", factor)
        return replace(
            self,
            points_per_width=self.points_per_width * factor,
            max_relative_step=self.max_relative_step / factor,
            points_per_period=self.points_per_period * factor,
            truncation=self.truncation * factor,
            strip_points_per_width=self.strip_points_per_width * factor,
            strip_max_relative_step=self.strip_max_relative_step / factor,
            table_points_per_width=self.table_points_per_width * factor,
            smooth_table_points_per_width=self.smooth_table_points_per_width * factor,
            table_max_relative_step=self.table_max_relative_step / factor,
        )


DEFAULT_QUADRATURE = Quadrature()
