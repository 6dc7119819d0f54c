"""The shared runner of the figures: one :func:`reproduce` call, its models and predictions."""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np

from ...base.files import write_text_atomically
from ...base.progress import ProgressBar
from ...base.validate import check_choice, check_int, check_positive
from . import site_w, static, track
from ._panels import Figure, Panel, _Settings
from ._render import render
from ._run import _Run

#: Figure name -> (function, relative cost of a full run for the progress bar).
FIGURES: dict[str, tuple[Callable[[_Run], Figure], float]] = {
    "fig3": (track.fig3, 1.0),
    "fig4": (track.fig4, 13.0),
    "fig5": (track.fig5, 19.0),
    "fig6": (static.fig6, 36.0),
    "fig7": (static.fig7, 21.0),
    "fig8": (site_w.fig8, 33.0),
    "fig9": (site_w.fig9, 3.0),
    "fig10": (site_w.fig10, 2.0),
    "figA1": (site_w.figA1, 6.0),
    "figA2": (track.figA2, 16.0),
}

#: Files each figure writes: the PNG and one CSV per panel.
PANELS = {
    "fig3": "ab",
    "fig4": "ab",
    "fig5": "ab",
    "fig6": "abcdef",
    "fig7": "abcdef",
    "fig8": "def",
    "fig9": "bcd",
    "fig10": "abef",
    "figA1": "ab",
    "figA2": "ab",
}


def expected_files(only: Iterable[str] | None = None) -> list[str]:
    """File names :func:`reproduce` writes for the figures ``only``.

    Parameters
    ----------
    only : iterable of str, optional
        Figure names as for :func:`reproduce` (default: all).

    Returns
    -------
    list of str
        ``<figure>.png`` and ``<figure><panel>.csv`` for every selected figure.
    """
    names = figure_names(only)
    files = []
    for name in names:
        files.append(f"{name}.png")
        files.extend(f"{name}{letter}.csv" for letter in PANELS[name])
    return files


def figure_names(only: Iterable[str] | None) -> list[str]:
    """The figure names selected by ``only``, in the paper's order, without repetitions.

    Parameters
    ----------
    only : str, iterable of str or None
        Names of :data:`FIGURES`, case-insensitive (``"fig6"``, ``"FIGA2"``); None: all.

    Returns
    -------
    list of str

    Raises
    ------
    ValueError
        For an unknown name or an empty selection; the message lists the valid names.
    """
    if only is None:
        return list(FIGURES)
    if isinstance(only, str):
        only = [only]
    lookup = {name.lower(): name for name in FIGURES}
    chosen = []
    for item in only:
        if not isinstance(item, str) or item.lower() not in lookup:
            raise ValueError(f"only must name figures among {', '.join(FIGURES)}, got {item!r}")
        name = lookup[item.lower()]
        if name not in chosen:
            chosen.append(name)
    if not chosen:
        raise ValueError(f"only must name at least one figure among {', '.join(FIGURES)}")
    return [name for name in FIGURES if name in chosen]


# --------------------------------------------------------------------------- output
def _csv_text(panel: Panel) -> str:
    """The panel as CSV: frequency column(s), one column per curve, then the extra columns."""
    if panel.kind == "bands":
        columns = [("nominal_band_centre_Hz", panel.nominal), ("band_centre_Hz", panel.frequency)]
    else:
        columns = [("frequency_Hz", panel.frequency)]
    columns += [(curve.column, curve.values) for curve in panel.curves]
    columns += list(panel.extra.items())
    names = [name for name, _ in columns]
    if len(set(names)) != len(names):  # pragma: no cover - a programming error
        raise RuntimeError(f"duplicate CSV columns in panel {panel.letter}: {names}")
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names)
    values = [np.asarray(v, dtype=float) for _, v in columns]
    for row in zip(*values, strict=True):
        writer.writerow(f"{value:.7g}" for value in row)
    return buffer.getvalue()


# --------------------------------------------------------------------------- entry point
def reproduce(
    out_dir: str | os.PathLike[str],
    *,
    realisations: int = 100,
    only: Iterable[str] | None = None,
    progress: bool = True,
    quick: bool = False,
    method: str = "monte-carlo",
    seed: int = 1,
    dpi: float = 110.0,
) -> list[Path]:
    """Reproduce the paper's calculated figures as PNG files and one CSV file per panel.

    Parameters
    ----------
    out_dir : str or os.PathLike
        Output folder; created (with its parents) if missing. Existing files of the same names
        are replaced.
    realisations : int, keyword-only
        Random-support realisations of the stochastic simulation (static loads, Figs. 6, 7,
        10e–f), in [1, 100000] (the paper: 100).
    only : iterable of str, optional, keyword-only
        Figure names to make, e.g. ``["fig6", "figA2"]`` (case-insensitive; default: all of
        :data:`FIGURES`).
    progress : bool, keyword-only
        Show a progress bar on stderr (a redrawn line on a terminal, one line per step
        otherwise).
    quick : bool, keyword-only
        A smoke-test setting, seconds instead of minutes: 2 frequency points per band, 8 times
        fewer points on the transfer-function grids, and the fitted Winkler track support
        instead of the continuous soil (except Fig. A2a, which is the continuous soil by
        definition). The files are the same; the numbers are not the paper's.
    method : {"monte-carlo", "expectation"}, keyword-only
        Scattered axle pulses from the paper's stochastic simulation or railvib's closed-form
        expectation (see :func:`railvib.predict`).
    seed : int, keyword-only
        Seed of the stochastic simulation.
    dpi : float, keyword-only
        Resolution of the PNG files, dots per inch, in (0, 1200].

    Returns
    -------
    list of pathlib.Path
        The files written, in order.

    Raises
    ------
    ValueError
        For an unknown figure name, a bad argument, or an output folder that cannot be made.
    """

    names = figure_names(only)
    realisations = check_int("realisations", realisations, 1, 100_000)
    seed = check_int("seed", seed, 0, 2**63 - 1)
    dpi = check_positive("dpi", dpi, unit="dpi")
    check_choice("method", method, ("monte-carlo", "expectation"))
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"out_dir must be a folder, got the file {str(out)!r}")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ValueError(f"out_dir {str(out)!r} cannot be created: {error.strerror}") from None
    if not os.access(out, os.W_OK):
        raise ValueError(f"out_dir {str(out)!r} is not writable")
    import matplotlib  # noqa: F401 - fail early, before the long computations

    settings = _Settings(realisations=realisations, method=method, seed=seed, quick=bool(quick))
    bar = ProgressBar({name: FIGURES[name][1] for name in names}, bool(progress))
    run = _Run(settings, bar)
    written: list[Path] = []
    try:
        for name in names:
            bar.begin(name)
            figure = FIGURES[name][0](run)
            png = out / f"{name}.png"
            render(figure, png, dpi)
            written.append(png)
            for panel in figure.panels:
                path = out / f"{name}{panel.letter}.csv"
                written.append(write_text_atomically(path, _csv_text(panel)))
            bar.end(name)
    finally:
        bar.close()
    return written
