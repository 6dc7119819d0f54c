"""Quadrature over the track wavenumber ξ for the integrals of formulas 4 and 15.

The integrands are even in ξ, decay like 1/(EI ξ⁴) and have narrow peaks where a bending wave
propagates along the track (peak width about η ξ_p / 4 for a loss factor η). They are integrated
on (0, ∞) in the scaled variable s = ξ / ξ_c, with ξ_c a characteristic wavenumber per frequency:

- s in (0, s_dense): Gauss–Legendre panels of width h (8 nodes each), geometrically graded
  towards s = 0 (the static strip stiffness of a continuous soil vanishes like 1/ln(1/ξ) there);
- s in (s_dense, ∞): the map s = s_dense / u, u in (0, 1], with Gauss–Legendre nodes in u; the
  integrand times ds/du behaves like u² there, so a few dozen nodes are exact to round-off.

Accuracy with the defaults (h = 0.01, 8 nodes, s_dense = 8, 48 tail nodes: about 6500 nodes per
frequency), measured against the residue solution of a beam on a Kelvin foundation
(tests/test_track.py): relative error below 1e-9 where the propagating wave has a loss factor of
0.1 or more, below 1e-4 down to a loss factor of about 0.01 (the narrowest peak then spans about
one panel). Halving h changes the standard ballast track's compliance by less than 1e-7.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .validate import check_int, check_positive, shown


@dataclass(frozen=True, kw_only=True)
class WavenumberQuadrature:
    """Numerical settings of the wavenumber integrals (not physics).

    Parameters
    ----------
    panel_width : float
        Width h of the Gauss–Legendre panels in units of ξ_c, 1.
    dense_extent : float
        End s_dense of the panel region in units of ξ_c, 1.
    nodes_per_panel : int
        Gauss–Legendre nodes per panel.
    tail_nodes : int
        Gauss–Legendre nodes of the mapped tail.
    grading_levels : int
        Number of geometrically graded panels (factor 4) inside the first panel.
    """

    panel_width: float = 0.01
    dense_extent: float = 8.0
    nodes_per_panel: int = 8
    tail_nodes: int = 48
    grading_levels: int = 6

    def __post_init__(self) -> None:
        check_positive("panel_width", self.panel_width)
        check_positive("dense_extent", self.dense_extent)
        check_int("nodes_per_panel", self.nodes_per_panel, 1, 64)
        check_int("tail_nodes", self.tail_nodes, 1, 4096)
        check_int("grading_levels", self.grading_levels, 0, 40)
        if self.panel_width >= self.dense_extent:
            raise ValueError(
                f"panel_width must be below dense_extent = {shown(self.dense_extent)}, "
                f"got {shown(self.panel_width)}"
            )

    def refined(self, factor: int = 2) -> WavenumberQuadrature:
        """This rule with ``factor`` times narrower panels and ``factor`` times more tail nodes."""
        return WavenumberQuadrature(
            panel_width=self.panel_width / factor,
            dense_extent=self.dense_extent,
            nodes_per_panel=self.nodes_per_panel,
            tail_nodes=self.tail_nodes * factor,
            grading_levels=self.grading_levels,
        )

    @cached_property
    def rule(self) -> tuple[np.ndarray, np.ndarray]:
        """Nodes s and weights w with Σ w g(s) ≈ ∫_0^∞ g(s) ds."""
        x, w = np.polynomial.legendre.leggauss(self.nodes_per_panel)
        h = self.panel_width
        graded = h * 4.0 ** -np.arange(self.grading_levels, 0, -1)
        breaks = np.concatenate(([0.0], graded, np.arange(h, self.dense_extent + 0.5 * h, h)))
        breaks[-1] = self.dense_extent
        left, right = breaks[:-1, None], breaks[1:, None]
        nodes = 0.5 * (left + right) + 0.5 * (right - left) * x
        weights = 0.5 * (right - left) * w
        u, wu = np.polynomial.legendre.leggauss(self.tail_nodes)
        u = 0.5 * (u + 1.0)
        wu = 0.5 * wu
        tail_nodes = self.dense_extent / u
        tail_weights = wu * self.dense_extent / u**2
        return (
            np.concatenate((nodes.ravel(), tail_nodes)),
            np.concatenate((weights.ravel(), tail_weights)),
        )


DEFAULT_QUADRATURE = WavenumberQuadrature()
#: for the smooth static integrand of formula 15 (no propagating waves)
STATIC_QUADRATURE = WavenumberQuadrature(panel_width=0.05)

#: frequencies evaluated together, to bound the memory of the (frequency × node) arrays
FREQUENCY_CHUNK = 32
