"""The state one :func:`~railvib.shells.figures.reproduce` call shares between its figures."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...base.progress import ProgressBar
from ...engine.predict import predict
from ...io.models import load_scenario
from ._panels import KMH, SITE_W_DISTANCES, SPEEDS_KMH, _Settings


class _Run:
    """Shared state of one :func:`reproduce` call: settings, models, the progress bar."""

    def __init__(self, settings: _Settings, progress: ProgressBar) -> None:

        self.settings = settings
        self.progress = progress
        self.standard = load_scenario("standard")
        self.site_w = load_scenario("site_w")

    def predict(self, report: Callable[[float, str], None], **kwargs) -> object:
        """``railvib.predict`` with the run's method, grid and support (a figure that needs a
        prediction another figure made gets it from railvib's cache)."""

        s = self.settings
        return predict(
            method=s.method,
            realisations=s.realisations,
            seed=s.seed,
            grid=s.grid,
            support=s.support,
            progress=report,
            **kwargs,
        )

    def site_w_prediction(self, speed_kmh: float, report: Callable[[float, str], None]):
        """Site W at one speed: q = 50 %, receivers at 3–30 m (Figs. 8–10)."""
        return self.predict(
            report,
            scenario=self.site_w,
            speed=speed_kmh * KMH,
            stiffness_scatter=0.5,
            distance=np.array(SITE_W_DISTANCES),
        )

    def site_w_predictions(self, start: float, stop: float) -> dict[float, object]:
        """Site-W predictions for the five speeds, progress over [start, stop] of the figure."""
        step = (stop - start) / len(SPEEDS_KMH)
        result = {}
        for i, v in enumerate(SPEEDS_KMH):
            report = self.progress.callback(
                start + i * step, start + (i + 1) * step, f"site W {v:g} km/h"
            )
            result[v] = self.site_w_prediction(v, report)
        return result
