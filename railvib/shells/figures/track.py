"""Figures of the track model: Figs. 3, 4, 5 (filters, transfer functions) and A2 (K_T)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...io.models import load_soil, load_track
from ...physics.interaction import force_transfer, stiffness_transfer, vehicle_track_transfer
from ...physics.pulses import paper_filter
from ...physics.track_response import support_filter, track_stiffness
from ._panels import (
    KMH,
    PAD_MARKERS,
    PADS_MN,
    SPEED_MARKERS,
    SPEEDS_KMH,
    Curve,
    Figure,
    Panel,
    _label_speed,
    _speed_column,
)
from ._run import _Run


def fig3(run: _Run) -> Figure:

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

    return [
        (f"k_P = {k} MN/m", load_track(f"ballast_usp_{k}"), marker)
        for k, marker in zip(PADS_MN, PAD_MARKERS, strict=True)
    ]


_REFERENCE_STYLE = {"color": "0.45", "linestyle": "--", "marker": "none"}


def fig4(run: _Run) -> Figure:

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


def fig5(run: _Run) -> Figure:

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


def figA2(run: _Run) -> Figure:  # noqa: N802 - the paper's name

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
