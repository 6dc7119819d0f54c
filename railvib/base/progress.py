"""Progress reporting: the one progress bar of railvib (predict, the CLI, the figures).

A progress function is ``report(fraction, message)`` with ``fraction`` in [0, 1].
:func:`progress_function` turns predict's ``progress`` argument into one; :class:`ProgressBar`
draws the bar of a long run made of weighted steps (one redrawn line on a terminal, else one line
per step), and gives each step a progress function for its part.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

Progress = Callable[[float, str], None]

#: Characters of the bar.
WIDTH = 30


def stderr_progress(fraction: float, message: str) -> None:
    """A progress function that redraws one bar line on stderr (a newline at 100 %)."""
    print(
        f"\r[{'#' * int(WIDTH * fraction):<{WIDTH}}] {100 * fraction:5.1f} % {message:<40}",
        end="\n" if fraction >= 1.0 else "",
        file=sys.stderr,
        flush=True,
    )


def silent(fraction: float, message: str) -> None:
    """A progress function that reports nothing."""


def progress_function(progress: bool | Progress) -> Progress:
    """``True``: the stderr bar; a callable: itself; anything else: silence."""
    if progress is True:
        return stderr_progress
    if callable(progress):
        return progress
    return silent


class ProgressBar:
    """A progress bar over named steps of given weights, on ``stream`` (default stderr).

    On a terminal one line is redrawn; otherwise a line is printed per step (not per update).
    """

    def __init__(self, weights: dict[str, float], enabled: bool, stream=None) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        self.tty = enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.total = float(sum(weights.values())) or 1.0
        self.weights = weights
        self.done = 0.0
        self.name = ""
        self.start_time = time.monotonic()
        self._last_step = ""

    def begin(self, name: str) -> None:
        """Start the step ``name``."""
        self.name = name
        self.show(0.0, "start")

    def end(self, name: str) -> None:
        """Finish the step ``name``."""
        self.done += self.weights[name]
        self.show(0.0, "done", step=True)

    def callback(self, start: float, stop: float, label: str) -> Progress:
        """A predict-style progress function for the part [start, stop] of the current step."""

        def report(fraction: float, message: str) -> None:
            self.show(start + (stop - start) * fraction, f"{label}: {message}")

        self.show(start, label, step=True)
        return report

    def show(self, fraction: float, message: str, *, step: bool = False) -> None:
        """Draw the bar at ``fraction`` of the current step."""
        if not self.enabled:
            return
        weight = self.weights.get(self.name, 0.0)
        overall = min(1.0, (self.done + weight * min(max(fraction, 0.0), 1.0)) / self.total)
        elapsed = time.monotonic() - self.start_time
        bar = "#" * int(round(WIDTH * overall))
        line = f"[{bar:<{WIDTH}}] {100 * overall:5.1f} % {elapsed:6.0f} s  {self.name} {message}"
        if self.tty:
            print(f"\r{line[:110]:<110}", end="", file=self.stream, flush=True)
        elif step and line != self._last_step:
            self._last_step = line
            print(line, file=self.stream, flush=True)

    def close(self) -> None:
        """End the bar's line on a terminal."""
        if self.tty:
            print(file=self.stream, flush=True)
