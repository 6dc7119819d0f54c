"""Drawing a figure: log–log third-octave axes, the paper's markers, shared y limits."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ..plotting import new_figure, plot_band_spectrum, save_figure, third_octave_axes
from ._panels import Figure


def _nice_above(value: float) -> float:
    """The smallest 1, 2 or 5 times a power of ten that is >= ``value``."""
    exponent = np.floor(np.log10(value))
    for mantissa in (1.0, 2.0, 5.0, 10.0):
        if mantissa * 10.0**exponent >= value * (1.0 - 1e-9):
            return float(mantissa * 10.0**exponent)
    return float(10.0 ** (exponent + 1))  # pragma: no cover


def _nice_below(value: float) -> float:
    """The largest 1, 2 or 5 times a power of ten that is <= ``value``."""
    exponent = np.floor(np.log10(value))
    for mantissa in (5.0, 2.0, 1.0):
        if mantissa * 10.0**exponent <= value * (1.0 + 1e-9):
            return float(mantissa * 10.0**exponent)
    return float(10.0**exponent)  # pragma: no cover


def _limits(values: Iterable[np.ndarray], decades: float) -> tuple[float, float]:
    """Log-axis limits: just above the peak, down to the smallest value or ``decades`` below."""
    positive = [np.asarray(v)[np.asarray(v) > 0] for v in values]
    positive = [v for v in positive if v.size]
    if not positive:
        return 1e-3, 1.0
    peak = max(float(np.max(v)) for v in positive)
    lowest = min(float(np.min(v)) for v in positive)
    top = _nice_above(1.1 * peak)
    return max(_nice_below(0.9 * lowest), top / 10.0**decades), top


_RC = {
    "font.size": 8,
    "axes.titlesize": 8.5,
    "axes.labelsize": 8,
    "legend.fontsize": 6.5,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
}


def render(figure: Figure, path: Path, dpi: float) -> None:
    """Draw ``figure`` and write it to ``path`` atomically (``plotting.save_figure``)."""
    import matplotlib  # deferred: the plot extra

    with matplotlib.rc_context(_RC):
        fig, axes = new_figure(
            figure.nrows, figure.ncols, width=3.9 * figure.ncols, height=3.1 * figure.nrows
        )
        axes = np.atleast_1d(axes).ravel()
        limits = {}
        if figure.share_y:
            shared = _limits(
                (c.values * p.scale for p in figure.panels for c in p.curves),
                max(p.decades for p in figure.panels),
            )
        for ax, panel in zip(axes, figure.panels, strict=True):
            third_octave_axes(ax, quantity=panel.quantity, unit=panel.unit)
            count = panel.frequency.size
            step = max(1, count // 12)
            for k, curve in enumerate(panel.curves):
                style = dict(curve.style)
                if panel.kind == "lines":
                    style.setdefault("markevery", ((k * step) // max(1, len(panel.curves)), step))
                    style.setdefault("markersize", 4.5)
                if style.get("marker") == "none":
                    style.pop("markevery", None)
                    ax.plot(
                        panel.frequency,
                        np.ma.masked_less_equal(curve.values * panel.scale, 0.0),
                        label=curve.label,
                        linewidth=1.0,
                        **style,
                    )
                else:
                    plot_band_spectrum(
                        ax,
                        panel.frequency,
                        np.maximum(curve.values * panel.scale, 0.0),
                        label=curve.label,
                        marker=curve.marker,
                        **style,
                    )
            if panel.ylim is not None:
                limits[panel.letter] = panel.ylim
            elif figure.share_y:
                limits[panel.letter] = shared
            else:
                limits[panel.letter] = _limits(
                    (c.values * panel.scale for c in panel.curves), panel.decades
                )
            ax.set_ylim(*limits[panel.letter])
            ax.set_title(f"({panel.letter}) {panel.title}", loc="left")
            ax.legend(loc="best", framealpha=0.85, handlelength=2.2)
        for ax in axes[len(figure.panels) :]:
            ax.set_visible(False)
        save_figure(fig, path, dpi=dpi)
