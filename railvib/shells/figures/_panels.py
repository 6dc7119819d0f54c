"""Panel data of the reproduced figures, the run's settings and the panel builders."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ...physics.bands import BandGrid

KMH = 1.0 / 3.6
#: Train speeds of the paper, km/h, in the order of the paper's legends (□ ○ △ + ×).
SPEEDS_KMH = (160.0, 125.0, 100.0, 80.0, 63.0)
SPEED_MARKERS = ("□", "○", "△", "+", "×")
#: Distances of the site-W figures (□ ○ △ + ×), m.
SITE_W_DISTANCES = (3.0, 5.0, 10.0, 20.0, 30.0)
#: Distances of the section-4 figures (□ ○ △), m.
NEAR_DISTANCES = (3.0, 5.0, 10.0)
#: Under-sleeper pad stiffnesses of Figs. 4b and 5, MN/m, with the paper's markers.
PADS_MN = (10, 20, 40, 80, 160)
PAD_MARKERS = ("×", "+", "△", "○", "□")
#: Frequency span of the plots, Hz (outer edges of the 1 Hz and 250 Hz bands).
F_LOW, F_HIGH = 0.8913, 281.8


# --------------------------------------------------------------------------- panel data
@dataclass
class Curve:
    """One curve of a panel: SI values, a legend entry and a CSV column named with its unit."""

    label: str
    column: str
    values: np.ndarray
    marker: str | None = None
    style: dict = field(default_factory=dict)


@dataclass
class Panel:
    """One panel: curves over frequency, how to draw them, and extra CSV-only columns.

    ``kind`` is ``"bands"`` (band values at the band centres, markers on every band) or
    ``"lines"`` (a fine frequency grid, markers on every few points). Values are SI; ``scale``
    converts them to the plotted ``unit``.
    """

    letter: str
    title: str
    kind: str
    frequency: np.ndarray
    quantity: str
    unit: str
    scale: float
    curves: list[Curve]
    nominal: np.ndarray | None = None
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    ylim: tuple[float, float] | None = None
    decades: float = 4.0


@dataclass
class Figure:
    """The computed panels of one figure and their layout."""

    name: str
    caption: str
    panels: list[Panel]
    nrows: int
    ncols: int
    share_y: bool = False


# --------------------------------------------------------------------------- settings
@dataclass(frozen=True)
class _Settings:
    realisations: int
    method: str
    seed: int
    quick: bool

    @property
    def grid(self) -> BandGrid:
        """Band grid of the band spectra (railvib's default, or 2 points per band for quick)."""
        return BandGrid(points_per_band=2) if self.quick else BandGrid()

    @property
    def support(self) -> str:
        """Track support: the continuous soil; the fitted Winkler support for quick runs."""
        return "winkler" if self.quick else "continuous"

    def line_grid(self, count: int) -> np.ndarray:
        """Logarithmic frequency grid of the transfer-function panels, Hz."""
        return np.geomspace(F_LOW, F_HIGH, max(12, count // 8) if self.quick else count)


# --------------------------------------------------------------------------- helpers
def _label_speed(v: float) -> str:
    return f"{v:g} km/h"


def _band_panel(letter, title, prediction, quantity, unit, scale, curves, **kwargs) -> Panel:
    return _bands(
        letter,
        title,
        prediction.band_centres,
        prediction.nominal_centres,
        quantity,
        unit,
        scale,
        curves,
        **kwargs,
    )


def _grid_panel(letter, title, grid: BandGrid, quantity, unit, scale, curves, **kwargs) -> Panel:
    return _bands(
        letter, title, grid.centres, grid.nominal, quantity, unit, scale, curves, **kwargs
    )


def _bands(letter, title, centres, nominal, quantity, unit, scale, curves, **kwargs) -> Panel:
    """A band-spectrum panel at the given exact and nominal band centres (Hz)."""
    return Panel(
        letter=letter,
        title=title,
        kind="bands",
        frequency=np.asarray(centres),
        nominal=np.asarray(nominal),
        quantity=quantity,
        unit=unit,
        scale=scale,
        curves=curves,
        **kwargs,
    )


def _distance_column(prefix: str, x: float, unit: str) -> str:
    return f"{prefix}_x{x:g}m_{unit}"


def _speed_column(prefix: str, v: float, unit: str) -> str:
    return f"{prefix}_{v:g}kmh_{unit}"


def _static_panel(letter: str, title: str, prediction, distances: Sequence[float]) -> Panel:
    """Band spectra of the static loads (quasi-static + scattered pulses) per distance."""
    static = np.atleast_2d(prediction.static)
    quasi = np.atleast_2d(prediction.quasi_static)
    scattered = np.atleast_2d(prediction.scattered)
    curves, extra = [], {}
    for i, (x, marker) in enumerate(zip(distances, ("□", "○", "△", "+", "×"), strict=False)):
        curves.append(
            Curve(f"x = {x:g} m", _distance_column("v_static", x, "m_per_s"), static[i], marker)
        )
        extra[_distance_column("v_quasi_static", x, "m_per_s")] = quasi[i]
        extra[_distance_column("v_scattered", x, "m_per_s")] = scattered[i]
    return _band_panel(letter, title, prediction, "Velocity", "mm/s", 1e3, curves, extra=extra)


def _band_rms(grid: BandGrid, values: np.ndarray) -> np.ndarray:
    """Band rms average sqrt(<|g|²>_band) of values on ``grid.frequencies`` (last axis)."""
    return np.sqrt(grid.band_means(np.abs(values) ** 2))
