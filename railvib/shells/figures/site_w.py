"""Figures of site W and the soil: Figs. 8, 9, 10 (calculated panels) and A1."""

from __future__ import annotations

import numpy as np

from ...io.models import load_soil
from ...physics.bands import REFERENCE_TIME
from ...physics.pulses import point_transfer_table
from ...physics.track_response import stiffness_variation_filter, support_filter
from ._panels import (
    KMH,
    SITE_W_DISTANCES,
    SPEED_MARKERS,
    SPEEDS_KMH,
    Curve,
    Figure,
    _band_panel,
    _band_rms,
    _distance_column,
    _grid_panel,
    _label_speed,
    _speed_column,
)
from ._run import _Run


def _effective_irregularity(run: _Run, speed: float) -> dict[str, np.ndarray]:
    """Band amplitudes of the effective irregularities at the rail at site W, m."""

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


def fig8(run: _Run) -> Figure:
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


def fig9(run: _Run) -> Figure:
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


def fig10(run: _Run) -> Figure:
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


def figA1(run: _Run) -> Figure:  # noqa: N802 - the paper's name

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
