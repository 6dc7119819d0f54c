"""The paper's figures, reproduced: one PNG per figure and one CSV per panel.

:func:`reproduce` computes the calculated panels of Auersch (2022), Figs. 3–10, A1 and A2, with
railvib's models and writes them to a folder:

=========  ==================================================================================
figure     panels (as in the paper's captions)
=========  ==================================================================================
fig3       a: track filter H_F = H_sT of the standard ballast track, 63–160 km/h;
           b: axle-sequence spectrum X_A of one bogie for the same speeds
fig4       F_S/s = H_T H_V, a: wheelset masses 1000–3000 kg and 1500 kg with H_T = 1;
           b: under-sleeper pads k_P = 10–160 MN/m
fig5       a: H_sT, b: H_kT (160 km/h) of the tracks with under-sleeper pads
fig6       static loads at 160 km/h, x = 3, 5, 10 m, regular (a, c, e) and q = 50 % (b, d, f)
           support, soils v_S = 150 (a, b), 200 (c, d), 300 m/s (e, f)
fig7       static loads at 160 km/h on 200 m/s, q = 3, 10, 30, 50 % (a–d), and 50 % with
           10 EI (e) and 100 EI (f)
fig8       site W, 63–160 km/h: d wheelset acceleration, e effective irregularity at the rail,
           f dynamic axle load
fig9       site W soil, b: point-load transfer at 3–30 m, c: train-load transfer at 3–30 m,
           d: response at 30 m to the constant dynamic load of each speed
fig10      site W ground vibration, dynamic loads (a: 160 km/h at 3–30 m, b: 30 m at 63–160
           km/h) and static loads on the varying support q = 50 % (e, f: the same cases)
figA1      Fig. A1 soil, point-load transfer at 4–64 m, a: exact, b: dispersion approximation
figA2      dynamic track stiffness on soils v_S = 100–300 m/s, a: continuous soil, b: Winkler
=========  ==================================================================================

The measured panels (Figs. 1, 8a–c, 9a, 10c–d) cannot be reproduced and are skipped.

Files: ``<figure>.png`` (all panels of a figure, the paper's markers, log–log third-octave
axes) and ``<figure><panel>.csv`` per panel, SI values, every column named with its unit
(``frequency_Hz``, ``v_x3m_m_per_s``, ...). Every file is written atomically (a temporary
file in the same folder, then renamed), so an error never leaves a half-written file.

Conventions. Band values are railvib's band rms values over T_ref = 2 s (:mod:`railvib.bands`);
the static-load panels use the paper's stochastic simulation (``method="monte-carlo"``,
``realisations``, seed 1) unless ``method="expectation"`` is asked for. Transfer functions
(Figs. 3–5, A2) are drawn on a fine frequency grid; the soil transfer functions of Figs. 9 and
A1 are band rms averages of the velocity per force, |iω H_S|. The train-load transfer of
Fig. 9c is railvib's dynamic-load normalisation (:mod:`railvib.predict`) with the axle-sequence
spectrum |X|² replaced by its mean, the axle count (axles adding in energy), a flat load of
1 kN per axle and band and H_T = 1; Fig. 10a–b then differ from it by the axle sequence, the
force transfer of the track and the computed dynamic loads, as in the paper. Fig. 9d applies
to it, at each speed, the constant load F(v_T) = energy mean of the computed dynamic axle load
over the bands 8–25 Hz (so its curves shift by F/√v_T: a slower train loads the receiver
longer). Fig. 8e is the energy sum of the effective rail irregularities s_S·|H_sT|,
(k_1/k_0)·|H_kT|, s_W and s_D (band rms of the transfer functions; the components are in the
CSV); Fig. 8d is the dynamic axle load divided by the wheelset mass.

Figs. 4b and 5 add the standard ballast track without pads as a dashed reference line, Fig. 3a
the paper's simplified filter 1/(1 + (f/f_0)⁴) with f_0 = 13 Hz at 160 km/h (formulas 17–18).
Every panel's CSV holds its curves and, where useful, their components (quasi-static and
scattered parts of the static loads, irregularity and load components, real and imaginary
parts of K_T).
"""

from __future__ import annotations

import csv
import io
import os
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .bands import REFERENCE_TIME
from .passage import BandGrid

__all__ = ["FIGURES", "reproduce"]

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


# --------------------------------------------------------------------------- settings, progress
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


class _Progress:
    """A progress bar on stderr: one redrawn line on a terminal, else one line per step."""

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
        self.name = name
        self.show(0.0, "start")

    def end(self, name: str) -> None:
        self.done += self.weights[name]
        self.show(0.0, "done", step=True)

    def callback(self, start: float, stop: float, label: str) -> Callable[[float, str], None]:
        """A predict-style progress function for the part [start, stop] of the current figure."""

        def report(fraction: float, message: str) -> None:
            self.show(start + (stop - start) * fraction, f"{label}: {message}")

        self.show(start, label, step=True)
        return report

    def show(self, fraction: float, message: str, *, step: bool = False) -> None:
        if not self.enabled:
            return
        weight = self.weights.get(self.name, 0.0)
        overall = min(1.0, (self.done + weight * min(max(fraction, 0.0), 1.0)) / self.total)
        elapsed = time.monotonic() - self.start_time
        bar = "#" * int(round(30 * overall))
        line = f"[{bar:<30}] {100 * overall:5.1f} % {elapsed:6.0f} s  {self.name} {message}"
        if self.tty:
            print(f"\r{line[:110]:<110}", end="", file=self.stream, flush=True)
        elif step and line != self._last_step:
            self._last_step = line
            print(line, file=self.stream, flush=True)

    def close(self) -> None:
        if self.tty:
            print(file=self.stream, flush=True)


class _Run:
    """Shared state of one :func:`reproduce` call: settings, models, cached predictions."""

    def __init__(self, settings: _Settings, progress: _Progress) -> None:
        from .models import load_scenario

        self.settings = settings
        self.progress = progress
        self.standard = load_scenario("standard")
        self.site_w = load_scenario("site_w")
        self._predictions: dict[tuple, object] = {}

    def predict(self, key: tuple, report: Callable[[float, str], None], **kwargs) -> object:
        """``railvib.predict`` with the run's method, grid and support, cached under ``key``."""
        from .predict import predict

        if key not in self._predictions:
            s = self.settings
            self._predictions[key] = predict(
                method=s.method,
                realisations=s.realisations,
                seed=s.seed,
                grid=s.grid,
                support=s.support,
                progress=report,
                **kwargs,
            )
        else:
            report(1.0, "cached")
        return self._predictions[key]

    def site_w_prediction(self, speed_kmh: float, report: Callable[[float, str], None]):
        """Site W at one speed: q = 50 %, receivers at 3–30 m (Figs. 8–10)."""
        return self.predict(
            ("site_w", speed_kmh),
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


# --------------------------------------------------------------------------- figures
def _fig3(run: _Run) -> Figure:
    from .pulses import paper_filter
    from .track_response import support_filter

    sc = run.standard
    f = run.settings.line_grid(600)
    speeds = tuple(reversed(SPEEDS_KMH))  # the paper's legend: × 63, + 80, △ 100, ○ 125, □ 160
    markers = tuple(reversed(SPEED_MARKERS))
    run.progress.callback(0.0, 1.0, "track filter and bogie spectra")
    filters, bogies = [], []
    for v, marker in zip(speeds, markers, strict=True):
        h = support_filter(sc.track, sc.soil, f, v * KMH, support=run.settings.support)
        filters.append(Curve(_label_speed(v), _speed_column("H_F", v, "1"), np.abs(h), marker))
        x_a = sc.vehicle.bogie_sequence(f, v * KMH)
        bogies.append(Curve(_label_speed(v), _speed_column("X_A", v, "1"), x_a, marker))
    paper = np.abs(paper_filter(160 * KMH)(f, np.ones(1)))
    filters.append(
        Curve(
            "paper's 1/(1+(f/13 Hz)⁴), 160 km/h",
            "H_F_paper_f0_13Hz_160kmh_1",
            paper,
            None,
            {"color": "0.3", "linestyle": "--", "marker": "none"},
        )
    )
    soil_vs = getattr(sc.soil, "shear_wave_velocity", float("nan"))
    panels = [
        Panel(
            "a",
            f"track filter H_F, ballast track, v_S = {soil_vs:g} m/s",
            "lines",
            f,
            "Track filter |H_F|",
            "1",
            1.0,
            filters,
            ylim=(1e-4, 2.0),
        ),
        Panel(
            "b",
            f"axle-sequence spectrum of one bogie, 2 l_B = {sc.vehicle.bogie_axle_distance:g} m",
            "lines",
            f,
            "Axle sequence X_A",
            "1",
            1.0,
            bogies,
            ylim=(1e-2, 3.0),
        ),
    ]
    return Figure("fig3", "Track filter and bogie spectrum", panels, 1, 2)


def _pad_tracks() -> list[tuple[str, object, str]]:
    from .models import load_track

    return [
        (f"k_P = {k} MN/m", load_track(f"ballast_usp_{k}"), marker)
        for k, marker in zip(PADS_MN, PAD_MARKERS, strict=True)
    ]


_REFERENCE_STYLE = {"color": "0.45", "linestyle": "--", "marker": "none"}


def _fig4(run: _Run) -> Figure:
    from .interaction import force_transfer, vehicle_track_transfer

    sc = run.standard
    support = run.settings.support
    f = run.settings.line_grid(200)
    masses = ((1000.0, "+"), (1500.0, "△"), (2000.0, "○"), (3000.0, "□"))
    report = run.progress.callback(0.0, 0.3, "wheelset masses")
    curves_a = []
    for i, (m, marker) in enumerate(masses):
        vehicle = replace(sc.vehicle, wheelset_mass=m)
        h = force_transfer(vehicle, sc.track, sc.soil, f, support=support)
        curves_a.append(Curve(f"m_W = {m:g} kg", f"F_S_per_s_mW{m:g}kg_N_per_m", np.abs(h), marker))
        report((i + 1) / len(masses), f"m_W = {m:g} kg")
    h_v = vehicle_track_transfer(
        replace(sc.vehicle, wheelset_mass=1500.0), sc.track, sc.soil, f, support=support
    )
    curves_a.append(Curve("1500 kg, H_T = 1", "F_S_per_s_mW1500kg_HT1_N_per_m", np.abs(h_v), "×"))
    curves_b = []
    tracks = _pad_tracks()
    for i, (label, track, marker) in enumerate(tracks):
        report = run.progress.callback(
            0.3 + 0.7 * i / len(tracks), 0.3 + 0.7 * (i + 1) / len(tracks), label
        )
        h = force_transfer(sc.vehicle, track, sc.soil, f, support=support)
        k = label.split("= ")[1].split(" ")[0]
        curves_b.append(Curve(label, f"F_S_per_s_kP{k}MN_per_m_N_per_m", np.abs(h), marker))
        report(1.0, "done")
    curves_b.append(
        Curve(
            "no pads (reference)",
            "F_S_per_s_no_pads_N_per_m",
            np.abs(force_transfer(sc.vehicle, sc.track, sc.soil, f, support=support)),
            None,
            dict(_REFERENCE_STYLE),
        )
    )
    panels = [
        Panel("a", "wheelset masses, ballast track", "lines", f, "F_S/s", "N/m", 1.0, curves_a),
        Panel(
            "b",
            f"under-sleeper pads, m_W = {sc.vehicle.wheelset_mass:g} kg",
            "lines",
            f,
            "F_S/s",
            "N/m",
            1.0,
            curves_b,
        ),
    ]
    for panel in panels:
        panel.decades = 6.0
    return Figure("fig4", "Vehicle–track–soil transfer functions", panels, 1, 2, share_y=True)


def _fig5(run: _Run) -> Figure:
    from .interaction import stiffness_transfer
    from .track_response import support_filter

    sc = run.standard
    support = run.settings.support
    speed = 160 * KMH
    f = run.settings.line_grid(200)
    tracks = _pad_tracks()
    curves_a, curves_b = [], []
    for i, (label, track, marker) in enumerate(tracks):
        report = run.progress.callback(i / len(tracks), (i + 1) / len(tracks), label)
        k = label.split("= ")[1].split(" ")[0]
        h_st = np.abs(support_filter(track, sc.soil, f, speed, support=support))
        curves_a.append(Curve(label, f"H_sT_kP{k}MN_per_m_1", h_st, marker))
        # H_kT on the Winkler fit, as railvib.predict uses it (formula 15: a local support)
        h_kt = np.abs(stiffness_transfer(sc.vehicle, track, sc.soil, f, speed))
        curves_b.append(Curve(label, f"H_kT_kP{k}MN_per_m_m", h_kt, marker))
        report(1.0, "done")
    h_st = np.abs(support_filter(sc.track, sc.soil, f, speed, support=support))
    h_kt = np.abs(stiffness_transfer(sc.vehicle, sc.track, sc.soil, f, speed))
    curves_a.append(
        Curve("no pads (reference)", "H_sT_no_pads_1", h_st, None, dict(_REFERENCE_STYLE))
    )
    curves_b.append(
        Curve("no pads (reference)", "H_kT_no_pads_m", h_kt, None, dict(_REFERENCE_STYLE))
    )
    panels = [
        Panel(
            "a",
            "geometric support irregularity, 160 km/h",
            "lines",
            f,
            "H_sT = s_R/s_S",
            "1",
            1.0,
            curves_a,
            ylim=(1e-4, 2.0),
        ),
        Panel(
            "b",
            f"stiffness variation, F_0 = {sc.vehicle.axle_load / 1e3:g} kN, 160 km/h",
            "lines",
            f,
            "H_kT = s*/(k_1/k_0)",
            "mm",
            1e3,
            curves_b,
        ),
    ]
    return Figure("fig5", "Track filtering of support irregularities", panels, 1, 2)


def _static_figure(
    run: _Run, name: str, caption: str, cases: list[tuple[str, str, dict]], nrows: int
) -> Figure:
    """Static-load band spectra for (letter, title, predict arguments) cases at 3, 5, 10 m."""
    sc = run.standard
    panels = []
    for i, (letter, title, arguments) in enumerate(cases):
        report = run.progress.callback(i / len(cases), (i + 1) / len(cases), f"({letter})")
        key = (
            "section4",
            repr(arguments["track"]),
            repr(arguments["soil"]),
            arguments["stiffness_scatter"],
        )
        prediction = run.predict(
            key,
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


def _fig6(run: _Run) -> Figure:
    from .models import load_soil

    sc = run.standard
    cases = []
    letters = iter("abcdef")
    for vs in (150, 200, 300):
        soil = load_soil(f"homogeneous_{vs}")
        for q, kind in ((0.0, "regular"), (0.5, "irregular, q = 50 %")):
            arguments = {"track": sc.track, "soil": soil, "stiffness_scatter": q}
            cases.append((next(letters), f"{kind}, v_S = {vs} m/s", arguments))
    return _static_figure(run, "fig6", "Static loads on regular and irregular support", cases, 3)


def _fig7(run: _Run) -> Figure:
    from .models import load_track

    sc = run.standard
    cases = []
    for letter, q in zip("abcd", (0.03, 0.1, 0.3, 0.5), strict=True):
        arguments = {"track": sc.track, "soil": sc.soil, "stiffness_scatter": q}
        cases.append((letter, f"q = {100 * q:g} %, EI (ballast track)", arguments))
    for letter, name, label in (("e", "ballast_10ei", "10 EI"), ("f", "ballast_100ei", "100 EI")):
        arguments = {"track": load_track(name), "soil": sc.soil, "stiffness_scatter": 0.5}
        cases.append((letter, f"q = 50 %, {label}", arguments))
    return _static_figure(run, "fig7", "Stiffness variation and track bending stiffness", cases, 3)


def _effective_irregularity(run: _Run, speed: float) -> dict[str, np.ndarray]:
    """Band amplitudes of the effective irregularities at the rail at site W, m."""
    from .track_response import stiffness_variation_filter, support_filter

    sc = run.site_w
    grid = run.settings.grid
    f = grid.frequencies
    support = run.settings.support
    bands = sc.irregularities.bands(grid.centres, speed)
    h_st = support_filter(sc.track, sc.soil, f, speed, support=support)
    h_kt = sc.vehicle.axle_load * stiffness_variation_filter(
        sc.track, sc.soil, f, speed, support="winkler"
    )
    parts = {
        "support": bands.support * _band_rms(grid, h_st),
        "stiffness": bands.stiffness * _band_rms(grid, h_kt),
        "unevenness": np.asarray(bands.unevenness),
        "sleeper": np.asarray(bands.sleeper),
    }
    parts["total"] = np.sqrt(sum(value**2 for value in parts.values()))
    return parts


def _fig8(run: _Run) -> Figure:
    predictions = run.site_w_predictions(0.0, 0.9)
    run.progress.callback(0.9, 1.0, "effective irregularities")
    mass = run.site_w.vehicle.wheelset_mass
    acceleration, irregularity, load = [], [], []
    extra_e, extra_f = {}, {}
    first = predictions[SPEEDS_KMH[0]]
    for v, marker in zip(SPEEDS_KMH, SPEED_MARKERS, strict=True):
        p = predictions[v]
        label = _label_speed(v)
        acceleration.append(
            Curve(label, _speed_column("a_W", v, "m_per_s2"), p.dynamic_load / mass, marker)
        )
        load.append(Curve(label, _speed_column("F_dynamic", v, "N"), p.dynamic_load, marker))
        for name, value in p.dynamic_load_components.items():
            extra_f[_speed_column(f"F_{name}", v, "N")] = value
        parts = _effective_irregularity(run, v * KMH)
        irregularity.append(Curve(label, _speed_column("s_eff", v, "m"), parts["total"], marker))
        for name in ("support", "stiffness", "unevenness", "sleeper"):
            extra_e[_speed_column(f"s_{name}", v, "m")] = parts[name]
    panels = [
        _band_panel(
            "d", f"wheelset acceleration = F / m_W, m_W = {mass:g} kg", first,
            "Acceleration", "m/s²", 1.0, acceleration, decades=3.0,
        ),
        _band_panel(
            "e", "effective irregularity at the rail", first, "Irregularity", "mm", 1e3,
            irregularity, extra=extra_e, decades=5.0,
        ),
        _band_panel(
            "f", "dynamic axle load", first, "Force", "kN", 1e-3, load, extra=extra_f,
            decades=3.0,
        ),
    ]  # fmt: skip
    return Figure("fig8", "Site W vehicle–track interaction (calculated)", panels, 1, 3)


def _train_transfer_energy(run: _Run, speed: float) -> np.ndarray:
    """N_axles · <(dy/v_T) Σ_j h_j² |ω H_S(x, y_j)|²>_band at the site-W distances, m²/(s N²)."""
    from .pulses import point_transfer_table

    sc = run.site_w
    grid = run.settings.grid
    f = grid.frequencies
    transfer = point_transfer_table(sc.soil, np.array(SITE_W_DISTANCES), f, sc.points)
    omega = 2.0 * np.pi * f
    dt = sc.points.spacing / speed
    g = dt * np.einsum("j,xjf->xf", sc.points.window**2, np.abs(transfer) ** 2) * omega**2
    return sc.vehicle.axle_count * grid.band_means(g)


#: Bands over which the constant dynamic load of Fig. 9d is the energy mean, Hz: the paper's
#: mid-frequency range, below the sleeper-passage line v_T/d of the lowest speed (29 Hz).
MID_BANDS = (8.0, 25.0)


def _fig9(run: _Run) -> Figure:
    sc = run.site_w
    grid = run.settings.grid
    f = grid.frequencies
    omega = 2.0 * np.pi * f
    report = run.progress.callback(0.0, 0.2, "point-load transfer")
    x = np.array(SITE_W_DISTANCES)
    point = sc.soil.point_load_transfer(x[:, None], f[None, :])
    mobility = _band_rms(grid, 1j * omega * point)
    report(1.0, "done")
    markers = ("□", "○", "△", "+", "×")
    curves_b = [
        Curve(f"x = {d:g} m", _distance_column("Y", d, "m_per_s_per_N"), mobility[i], m)
        for i, (d, m) in enumerate(zip(SITE_W_DISTANCES, markers, strict=True))
    ]
    report = run.progress.callback(0.2, 0.4, "train-load transfer")
    load = 1e3  # N, 1 kN per axle and band
    energy = _train_transfer_energy(run, 160 * KMH)
    train = load * np.sqrt(energy / REFERENCE_TIME)
    report(1.0, "done")
    curves_c = [
        Curve(f"x = {d:g} m", _distance_column("v", d, "m_per_s"), train[i], m)
        for i, (d, m) in enumerate(zip(SITE_W_DISTANCES, markers, strict=True))
    ]
    predictions = run.site_w_predictions(0.4, 1.0)
    mid = (grid.nominal >= MID_BANDS[0]) & (grid.nominal <= MID_BANDS[1])
    curves_d, extra_d = [], {}
    for v, marker in zip(SPEEDS_KMH, SPEED_MARKERS, strict=True):
        loads = predictions[v].dynamic_load
        constant = float(np.sqrt(np.mean(loads[mid] ** 2)))
        response = constant * np.sqrt(_train_transfer_energy(run, v * KMH)[-1] / REFERENCE_TIME)
        label = f"{v:g} km/h, F = {constant / 1e3:.2f} kN"
        curves_d.append(Curve(label, _speed_column("v_x30m", v, "m_per_s"), response, marker))
        extra_d[_speed_column("F_constant", v, "N")] = np.full(grid.centres.size, constant)
    panels = [
        _grid_panel(
            "b", "point load, site W soil", grid, "Mobility |v/F|", "mm/(s·kN)", 1e6,
            curves_b,
        ),
        _grid_panel(
            "c", "train load, 1 kN per axle and band, 160 km/h", grid, "Velocity", "mm/s",
            1e3, curves_c,
        ),
        _grid_panel(
            "d", f"x = 30 m, constant loads (mean {MID_BANDS[0]:g}–{MID_BANDS[1]:g} Hz)",
            grid, "Velocity", "mm/s", 1e3, curves_d, extra=extra_d,
        ),
    ]  # fmt: skip
    return Figure("fig9", "Site W soil transfer functions (calculated)", panels, 1, 3)


def _fig10(run: _Run) -> Figure:
    predictions = run.site_w_predictions(0.0, 1.0)
    first = predictions[SPEEDS_KMH[0]]
    markers = ("□", "○", "△", "+", "×")

    def by_distance(attribute: str, prefix: str) -> list[Curve]:
        values = np.atleast_2d(getattr(first, attribute))
        return [
            Curve(f"x = {d:g} m", _distance_column(prefix, d, "m_per_s"), values[i], m)
            for i, (d, m) in enumerate(zip(SITE_W_DISTANCES, markers, strict=True))
        ]

    def by_speed(attribute: str, prefix: str) -> list[Curve]:
        return [
            Curve(
                _label_speed(v),
                _speed_column(prefix, v, "m_per_s"),
                np.atleast_2d(getattr(predictions[v], attribute))[-1],
                m,
            )
            for v, m in zip(SPEEDS_KMH, SPEED_MARKERS, strict=True)
        ]

    panels = [
        _band_panel(
            "a", "dynamic loads, 160 km/h", first, "Velocity", "mm/s", 1e3,
            by_distance("dynamic", "v_dynamic"),
        ),
        _band_panel(
            "b", "dynamic loads, x = 30 m", first, "Velocity", "mm/s", 1e3,
            by_speed("dynamic", "v_dynamic_x30m"),
        ),
        _band_panel(
            "e", "static loads, q = 50 %, 160 km/h", first, "Velocity", "mm/s", 1e3,
            by_distance("static", "v_static"),
        ),
        _band_panel(
            "f", "static loads, q = 50 %, x = 30 m", first, "Velocity", "mm/s", 1e3,
            by_speed("static", "v_static_x30m"),
        ),
    ]  # fmt: skip
    for panel in panels:
        panel.decades = 5.0
    return Figure("fig10", "Site W ground vibration (calculated)", panels, 2, 2, share_y=True)


def _figA1(run: _Run) -> Figure:  # noqa: N802 - the paper's name
    from .models import load_soil

    soil = load_soil("appendix_a1")
    grid = run.settings.grid
    f = grid.frequencies
    omega = 2.0 * np.pi * f
    r = np.array([4.0, 8.0, 16.0, 32.0, 64.0])
    markers = ("□", "○", "△", "+", "×")
    report = run.progress.callback(0.0, 0.5, "exact")
    exact = _band_rms(grid, 1j * omega * soil.point_load_transfer(r[:, None], f[None, :]))
    report = run.progress.callback(0.5, 1.0, "dispersion approximation")
    approx = _band_rms(grid, 1j * omega * soil.dispersion_approximation(r[:, None], f[None, :]))
    report(1.0, "done")
    panels = []
    for letter, title, values in (("a", "exact", exact), ("b", "dispersion approximation", approx)):
        curves = [
            Curve(f"x = {d:g} m", _distance_column("Y", d, "m_per_s_per_N"), values[i], m)
            for i, (d, m) in enumerate(zip(r, markers, strict=True))
        ]
        panels.append(_grid_panel(letter, title, grid, "Mobility |v/F|", "mm/(s·kN)", 1e6, curves))
    return Figure("figA1", "Layered soil: exact and dispersion approximation", panels, 1, 2, True)


def _figA2(run: _Run) -> Figure:  # noqa: N802 - the paper's name
    from .models import load_soil
    from .track_response import track_stiffness

    sc = run.standard
    base = load_soil("homogeneous_200")
    f = run.settings.line_grid(160)
    soils = ((100, "□"), (150, "○"), (200, "△"), (300, "+"))
    panels = []
    for j, (letter, support, title) in enumerate(
        (("a", "continuous", "continuous soil"), ("b", "winkler", "Winkler soil"))
    ):
        curves, extra = [], {}
        for i, (vs, marker) in enumerate(soils):
            report = run.progress.callback(
                (j * len(soils) + i) / (2 * len(soils)),
                (j * len(soils) + i + 1) / (2 * len(soils)),
                f"{title}, v_S = {vs} m/s",
            )
            soil = replace(base, shear_wave_velocity=float(vs))
            k = track_stiffness(sc.track, soil, f, support=support)
            curves.append(Curve(f"v_S = {vs} m/s", f"K_T_abs_vS{vs}_N_per_m", np.abs(k), marker))
            extra[f"K_T_real_vS{vs}_N_per_m"] = k.real
            extra[f"K_T_imag_vS{vs}_N_per_m"] = k.imag
            report(1.0, "done")
        panels.append(
            Panel(
                letter,
                f"ballast track, {title}",
                "lines",
                f,
                "Track stiffness |K_T|",
                "MN/m",
                1e-6,
                curves,
                extra=extra,
                decades=2.0,
            )
        )
    return Figure("figA2", "Dynamic stiffness of the ballast track", panels, 1, 2, share_y=True)


#: Figure name -> (function, relative cost of a full run for the progress bar).
FIGURES: dict[str, tuple[Callable[[_Run], Figure], float]] = {
    "fig3": (_fig3, 1.0),
    "fig4": (_fig4, 13.0),
    "fig5": (_fig5, 19.0),
    "fig6": (_fig6, 36.0),
    "fig7": (_fig7, 21.0),
    "fig8": (_fig8, 33.0),
    "fig9": (_fig9, 3.0),
    "fig10": (_fig10, 2.0),
    "figA1": (_figA1, 6.0),
    "figA2": (_figA2, 16.0),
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


def write_text_atomically(path: Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` via a temporary file in the same folder and a rename.

    On any error the temporary file is removed and an existing ``path`` is left unchanged.

    Parameters
    ----------
    path : pathlib.Path
        Target file; its folder must exist.
    text : str
        The content.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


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


def _render(figure: Figure, path: Path, dpi: float) -> None:
    import matplotlib

    from .plotting import new_figure, plot_band_spectrum, save_figure, third_octave_axes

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
    from ._validate import check_int, check_positive

    names = figure_names(only)
    realisations = check_int("realisations", realisations, 1, 100_000)
    seed = check_int("seed", seed, 0, 2**63 - 1)
    dpi = check_positive("dpi", dpi, unit="dpi")
    if method not in ("monte-carlo", "expectation"):
        raise ValueError(f"method must be 'monte-carlo' or 'expectation', got {method!r}")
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
    bar = _Progress({name: FIGURES[name][1] for name in names}, bool(progress))
    run = _Run(settings, bar)
    written: list[Path] = []
    try:
        for name in names:
            bar.begin(name)
            figure = FIGURES[name][0](run)
            png = out / f"{name}.png"
            _render(figure, png, dpi)
            written.append(png)
            for panel in figure.panels:
                path = out / f"{name}{panel.letter}.csv"
                written.append(write_text_atomically(path, _csv_text(panel)))
            bar.end(name)
    finally:
        bar.close()
    return written
