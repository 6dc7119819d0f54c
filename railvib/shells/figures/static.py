"""Figures of the static loads (section 4): Figs. 6 and 7."""

from __future__ import annotations

import numpy as np

from ...io.models import load_soil, load_track
from ._panels import KMH, NEAR_DISTANCES, Figure, _static_panel
from ._run import _Run


def _static_figure(
    run: _Run, name: str, caption: str, cases: list[tuple[str, str, dict]], nrows: int
) -> Figure:
    """Static-load band spectra for (letter, title, predict arguments) cases at 3, 5, 10 m."""
    sc = run.standard
    panels = []
    for i, (letter, title, arguments) in enumerate(cases):
        report = run.progress.callback(i / len(cases), (i + 1) / len(cases), f"({letter})")
        prediction = run.predict(
            report,
            vehicle=sc.vehicle,
            points=sc.points,
            irregularities=sc.irregularities,
            speed=160 * KMH,
            distance=np.array(NEAR_DISTANCES),
            **arguments,
        )
        panels.append(_static_panel(letter, title, prediction, NEAR_DISTANCES))
    return Figure(name, caption, panels, nrows, 2, share_y=True)


def fig6(run: _Run) -> Figure:

    sc = run.standard
    cases = []
    letters = iter("abcdef")
    for vs in (150, 200, 300):
        soil = load_soil(f"homogeneous_{vs}")
        for q, kind in ((0.0, "regular"), (0.5, "irregular, q = 50 %")):
            arguments = {"track": sc.track, "soil": soil, "stiffness_scatter": q}
            cases.append((next(letters), f"{kind}, v_S = {vs} m/s", arguments))
    return _static_figure(run, "fig6", "Static loads on regular and irregular support", cases, 3)


def fig7(run: _Run) -> Figure:

    sc = run.standard
    cases = []
    for letter, q in zip("abcd", (0.03, 0.1, 0.3, 0.5), strict=True):
        arguments = {"track": sc.track, "soil": sc.soil, "stiffness_scatter": q}
        cases.append((letter, f"q = {100 * q:g} %, EI (ballast track)", arguments))
    for letter, name, label in (("e", "ballast_10ei", "10 EI"), ("f", "ballast_100ei", "100 EI")):
        arguments = {"track": load_track(name), "soil": sc.soil, "stiffness_scatter": 0.5}
        cases.append((letter, f"q = 50 %, {label}", arguments))
    return _static_figure(run, "fig7", "Stiffness variation and track bending stiffness", cases, 3)
