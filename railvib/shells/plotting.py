"""Shared matplotlib helpers, so that every railvib figure looks like the paper's.

The paper's figures are one-third-octave band spectra: a logarithmic frequency axis from 1 to
250 Hz labelled at octave steps (1, 2, 4, 8, 16, 31.5, 63, 125, 250 Hz), a logarithmic amplitude
axis, a grid, and one curve per case with the markers □ ○ △ + × ◊ in that order (e.g. the
distances 3, 5, 10, 20, 30 m or the speeds 160, 125, 100, 80, 63 km/h).

matplotlib is imported only inside the functions (it is an optional dependency, ``railvib[plot]``),
so ``import railvib`` works without it. :func:`new_figure` builds figures without pyplot (no GUI
state), and :func:`save_figure` renders raster formats with the Agg backend whatever backend is
active, writing to a temporary file that replaces the target only when complete.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from ..base.validate import as_real_array, check_int, check_positive
from ..physics.bands import band_edges

__all__ = [
    "FREQUENCY_LIMITS",
    "FREQUENCY_TICKS",
    "PAPER_MARKERS",
    "new_figure",
    "plot_band_spectrum",
    "save_figure",
    "third_octave_axes",
]

#: Labelled frequency ticks of the paper's band spectra, Hz.
FREQUENCY_TICKS = (1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 63.0, 125.0, 250.0)
#: Frequency-axis limits, Hz: the outer edges of the 1 Hz and 250 Hz bands, so that the markers
#: at the first and last band centres are drawn whole.
FREQUENCY_LIMITS = tuple(float(edge[i]) for edge, i in zip(band_edges(), (0, -1), strict=True))
#: matplotlib codes of the paper's markers □ ○ △ + × ◊, in the paper's order.
PAPER_MARKERS = ("s", "o", "^", "+", "x", "D")

# The paper's symbols (and close look-alikes) mapped to matplotlib marker codes.
_SYMBOLS = {
    "□": "s",
    "○": "o",
    "△": "^",
    "∆": "^",
    "Δ": "^",
    "+": "+",
    "×": "x",
    "◊": "D",
    "◇": "D",
}
_RASTER_FORMATS = {"png", "jpg", "jpeg", "tif", "tiff", "webp", "raw", "rgba"}
_VECTOR_FORMATS = {"pdf", "svg", "svgz", "eps", "ps"}


def _check_text(name: str, value: object) -> str:
    if not isinstance(value, str) or not value.strip():
        raise ValueError(f"{name} must be a non-empty string, got {value!r}")
    return value


def _check_axes(ax: object) -> Any:
    from matplotlib.axes import Axes

    if not isinstance(ax, Axes):
        raise ValueError(f"ax must be a matplotlib Axes, got {type(ax).__name__}")
    return ax


def new_figure(
    nrows: int = 1, ncols: int = 1, *, width: float = 6.0, height: float = 4.5
) -> tuple[Any, Any]:
    """A figure with a grid of axes, built without pyplot (safe on headless machines).

    Parameters
    ----------
    nrows, ncols : int
        Number of axes rows and columns, each in [1, 10].
    width, height : float, keyword-only
        Figure size, inches, > 0, up to 100.

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : matplotlib.axes.Axes or numpy.ndarray of them
        One Axes for a 1 × 1 grid, else an array of shape (nrows, ncols) squeezed as pyplot does.
    """
    from matplotlib.figure import Figure

    nrows = check_int("nrows", nrows, 1, 10)
    ncols = check_int("ncols", ncols, 1, 10)
    width = check_positive("width", width, unit="in")
    height = check_positive("height", height, unit="in")
    for name, value in (("width", width), ("height", height)):
        if value > 100.0:
            raise ValueError(f"{name} must lie in (0, 100] in, got {value!r}")
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=True)
    return fig, axes


def third_octave_axes(ax: Any, *, quantity: str, unit: str) -> Any:
    """Format ``ax`` as a paper-style one-third-octave band spectrum.

    Logarithmic frequency axis over the bands 1–250 Hz with the ticks 1, 2, 4, 8, 16, 31.5, 63,
    125, 250 Hz labelled, logarithmic amplitude axis, grid, and axis labels with units.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to format.
    quantity : str, keyword-only
        Name of the plotted quantity, e.g. ``"Velocity"`` (non-empty).
    unit : str, keyword-only
        Its unit, e.g. ``"mm/s"`` (non-empty); the label reads ``"Velocity (mm/s)"``.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``.
    """
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    ax = _check_axes(ax)
    quantity = _check_text("quantity", quantity)
    unit = _check_text("unit", unit)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(*FREQUENCY_LIMITS)
    ax.xaxis.set_major_locator(FixedLocator(FREQUENCY_TICKS))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda value, _pos: f"{value:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.grid(True, which="major", linestyle="-", linewidth=0.6, alpha=0.6)
    ax.grid(True, which="minor", axis="y", linestyle=":", linewidth=0.4, alpha=0.4)
    ax.set_xlabel("Frequency (Hz)")
    ax.set_ylabel(f"{quantity} ({unit})")
    return ax


def _marker_code(marker: object, index: int) -> str:
    if marker is None:
        return PAPER_MARKERS[index % len(PAPER_MARKERS)]
    if isinstance(marker, str):
        if marker in _SYMBOLS:
            return _SYMBOLS[marker]
        if marker in PAPER_MARKERS:
            return marker
    allowed = " ".join(PAPER_MARKERS) + " or " + " ".join(_SYMBOLS)
    raise ValueError(f"marker must be one of {allowed} (or None), got {marker!r}")


def plot_band_spectrum(
    ax: Any,
    centres: object,
    values: object,
    *,
    label: str,
    marker: str | None = None,
    **line_kwargs: Any,
) -> Any:
    """Draw one band spectrum as a line with open markers at the band centres.

    Bands with the value 0 cannot be shown on a logarithmic axis and are left as gaps.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes (formatted with :func:`third_octave_axes`, or not).
    centres : array_like of float
        Band centre frequencies, Hz, > 0, one-dimensional.
    values : array_like of float
        Band values, >= 0, the same shape as ``centres`` (any unit; the axis label states it).
    label : str, keyword-only
        Legend entry, e.g. ``"x = 3 m"`` (non-empty).
    marker : str, optional, keyword-only
        One of the paper's markers, as a symbol (□ ○ △ + × ◊) or a matplotlib code
        (s o ^ + x D). Default: the next in the paper's order after the curves already on ``ax``.
    **line_kwargs
        Passed on to :meth:`matplotlib.axes.Axes.plot` (e.g. ``color``, ``linestyle``).

    Returns
    -------
    matplotlib.lines.Line2D
        The drawn line.
    """
    ax = _check_axes(ax)
    centres = as_real_array("centres", centres, unit="Hz", low=0.0, low_open=True)
    values = as_real_array("values", values, low=0.0)
    if centres.ndim != 1:
        raise ValueError(f"centres must be one-dimensional, got shape {centres.shape}")
    if values.shape != centres.shape:
        raise ValueError(
            f"values must have the shape of centres {centres.shape}, got shape {values.shape}"
        )
    label = _check_text("label", label)
    code = _marker_code(marker, len(ax.get_lines()))
    style: dict[str, Any] = {
        "marker": code,
        "markersize": 6.0,
        "linewidth": 1.0,
        "markeredgewidth": 1.0,
    }
    if code not in ("+", "x"):
        style["markerfacecolor"] = "none"
    style.update(line_kwargs)
    shown = np.ma.masked_less_equal(values, 0.0)
    (line,) = ax.plot(centres, shown, label=label, **style)
    return line


def save_figure(fig: Any, path: str | os.PathLike[str], *, dpi: float = 150.0) -> Path:
    """Write ``fig`` to ``path`` atomically: a temporary file in the same folder, then replace.

    A failed write leaves no partial file and keeps an existing target unchanged. Raster formats
    (PNG, JPEG, TIFF, WebP) are rendered with the Agg backend, whatever backend is active.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to save.
    path : str or os.PathLike
        Target file; its suffix chooses the format (png, pdf, svg, jpg, …); its folder must exist.
    dpi : float, keyword-only
        Resolution, dots per inch, in (0, 1200].

    Returns
    -------
    pathlib.Path
        The written path.
    """
    from matplotlib.figure import Figure

    if not isinstance(fig, Figure):
        raise ValueError(f"fig must be a matplotlib Figure, got {type(fig).__name__}")
    if not isinstance(path, str | os.PathLike):
        raise ValueError(f"path must be a file path, got {path!r}")
    target = Path(path)
    fmt = target.suffix.lower().lstrip(".")
    if fmt not in _RASTER_FORMATS | _VECTOR_FORMATS:
        allowed = ", ".join(sorted(_RASTER_FORMATS | _VECTOR_FORMATS))
        raise ValueError(f"path must end in one of .{allowed.replace(', ', ', .')}, got {path!r}")
    folder = target.parent
    if not folder.is_dir():
        raise ValueError(f"path must be in an existing folder, got {path!r}")
    dpi = check_positive("dpi", dpi, unit="dpi")
    if dpi > 1200.0:
        raise ValueError(f"dpi must lie in (0, 1200], got {dpi!r}")
    backend = "agg" if fmt in _RASTER_FORMATS else None
    mode = target.stat().st_mode & 0o777 if target.exists() else 0o644
    descriptor, temporary = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(descriptor, "wb") as handle:
            fig.savefig(handle, format=fmt, dpi=dpi, backend=backend)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temporary, mode)
        os.replace(temporary, target)
    except BaseException:
        try:
            os.unlink(temporary)
        except FileNotFoundError:
            pass
        raise
    return target
