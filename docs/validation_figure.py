"""Make docs/validation.png and docs/validation.csv: railvib beside published numbers (issue 15).

    python docs/validation_figure.py            # about half a minute (cold caches)

The railvib cases are the ones docs/validation.md compares: the standard scenario (ballast
track, homogeneous 200 m/s soil) and site W, at 100 and 160 km/h, with the three excitation
inputs of the dynamic loads. Only published numbers that docs/validation.md cites are drawn as
references; nothing is fitted.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

import railvib

HERE = Path(__file__).resolve().parent
DISTANCES = np.array([3.0, 5.0, 10.0, 15.24, 20.0, 30.0, 50.0])  # m; 15.24 m = 50 ft
#: Dynamic axle loads per band that the paper derives from the site-W axle-box measurements
#: (§5.1: about 0.4 kN at 100 km/h and 1.0 kN at 160 km/h, almost constant with frequency), N.
MEASURED_LOAD = {100: 400.0, 160: 1000.0}
#: FTA "typical levels of ground-borne vibration" at 50 ft, VdB re 1 µin/s (rms), as
#: reproduced in Table 24.7 of a City of Ramsey (MN) environmental document.
FTA_50_FT = {"commuter rail": (75.0, 85.0), "rapid transit": (70.0, 80.0)}
VDB_REFERENCE = 2.54e-8  # m/s (1 µin/s)
TRAIN_LENGTH = 250.0  # m, the standard train (10 cars of 25 m)


def inputs(kmh: int) -> dict[str, dict]:
    """The three excitation inputs, as predict keyword arguments."""
    a = np.full(25, MEASURED_LOAD[kmh] / 1500.0)  # m_W = 1500 kg
    return {
        "paper (formula 26)": {},
        "iso3095 roughness": {"unevenness": "iso3095"},
        f"axle box, {MEASURED_LOAD[kmh] / 1e3:g} kN flat": {"axle_box_acceleration": a},
    }


def passage_level(prediction) -> np.ndarray:
    """Overall rms over the passage time T_p = L_train / v_T, VdB re 1 µin/s, per distance."""
    energy = np.sum(np.atleast_2d(prediction.total) ** 2, axis=-1) * 2.0  # m²/s² · T_ref (2 s)
    duration = TRAIN_LENGTH / prediction.speed
    return 20.0 * np.log10(np.sqrt(energy / duration) / VDB_REFERENCE)


def compute() -> dict:
    results = {}
    for kmh in (100, 160):
        for label, kwargs in inputs(kmh).items():
            p = railvib.predict(scenario="standard", speed=kmh / 3.6, distance=DISTANCES, **kwargs)
            results["standard", kmh, label] = p
            print(f"standard {kmh} km/h {label}: done", file=sys.stderr)
    for label, kwargs in inputs(160).items():
        results["site_w", 160, label] = railvib.predict(
            scenario="site_w", speed=160 / 3.6, distance=[30.0], **kwargs
        )
    return results


def write_csv(results: dict, path: Path) -> None:
    rows = []
    for (scenario, kmh, label), p in results.items():
        for i, x in enumerate(np.atleast_1d(p.distance)):
            level = passage_level(p)[i]
            for j, fc in enumerate(p.nominal_centres):
                rows.append(
                    [scenario, kmh, label, x, fc, np.atleast_2d(p.total)[i, j],
                     np.atleast_2d(p.dynamic)[i, j], np.atleast_2d(p.static)[i, j],
                     p.dynamic_load[j], level]
                )  # fmt: skip
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            ["scenario", "speed_km_per_h", "excitation", "distance_m", "band_centre_Hz",
             "v_total_m_per_s", "v_dynamic_m_per_s", "v_static_m_per_s", "F_dynamic_N",
             "passage_rms_level_VdB"]
        )  # fmt: skip
        writer.writerows(rows)


def plot(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = ["tab:blue", "tab:red", "tab:green"]
    widths = [3.0, 1.2, 1.5]  # paper drawn wide: iso3095 equals it below 0.4 m wavelength
    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    f = railvib.physics.bands.nominal_centres()

    ax = axes[0, 0]
    for kmh, style in ((160, "-"), (100, "--")):
        for colour, width, label in zip(colours, widths, inputs(kmh), strict=True):
            p = results["standard", kmh, label]
            ax.loglog(
                f, p.dynamic_load, style, color=colour, lw=width, label=f"{kmh} km/h, {label}"
            )
        ax.axhline(MEASURED_LOAD[kmh], color="k", ls=style, lw=0.8)
    ax.text(1.1, 1100, "≈1 kN per axle and band, 160 km/h (paper §5.1; Auersch 2010)", fontsize=7)
    ax.text(1.1, 430, "≈0.4 kN, 100 km/h (paper §5.1)", fontsize=7)
    ax.set(xlabel="band centre / Hz", ylabel="dynamic axle load per band / N",
           title="(a) dynamic axle loads, standard scenario")  # fmt: skip
    ax.legend(fontsize=6, loc="upper left", ncols=2)

    ax = axes[0, 1]
    i = int(np.nonzero(DISTANCES == 10.0)[0][0])
    for colour, width, label in zip(colours, widths, inputs(160), strict=True):
        p = results["standard", 160, label]
        ax.loglog(f, p.total[i], color=colour, lw=width, label=f"total, {label}")
    ax.loglog(f, p.static[i], "k:", label="static loads (all inputs)")
    ax.set(xlabel="band centre / Hz", ylabel="band rms velocity (T_ref = 2 s) / (m/s)",
           title="(b) 10 m, 160 km/h, standard scenario", ylim=(1e-7, 1e-2))  # fmt: skip
    ax.legend(fontsize=7)

    ax = axes[1, 0]
    for colour, label in zip(colours, inputs(160), strict=True):
        ax.semilogx(DISTANCES, passage_level(results["standard", 160, label]), "o-",
                    color=colour, label=f"160 km/h, {label}")  # fmt: skip
    for colour, label in zip(colours, inputs(100), strict=True):
        ax.semilogx(DISTANCES, passage_level(results["standard", 100, label]), "s--",
                    color=colour, mfc="none", label=f"100 km/h, {label}")  # fmt: skip
    for shift, (name, (low, high)) in zip((0.97, 1.03), FTA_50_FT.items(), strict=True):
        ax.errorbar(15.24 * shift, 0.5 * (low + high), yerr=0.5 * (high - low), fmt="none",
                    ecolor="k", capsize=4, lw=2)  # fmt: skip
        offset = (-6, -8 - 22 * (shift > 1))
        ax.annotate(f"FTA {name} at 50 ft:\ntypical {low:g}, upper {high:g} VdB",
                    (15.24 * shift, low), fontsize=7, ha="right", xytext=offset,
                    textcoords="offset points")  # fmt: skip
    ax.set(xlabel="distance / m", ylabel="passage rms velocity level / VdB re 1 µin/s",
           title="(c) overall level, standard scenario")  # fmt: skip
    ax.set_xticks([3, 5, 10, 15.24, 20, 30, 50], ["3", "5", "10", "15.2", "20", "30", "50"])
    ax.minorticks_off()
    ax.legend(fontsize=6)

    ax = axes[1, 1]
    for colour, width, label in zip(colours, widths, inputs(160), strict=True):
        p = results["site_w", 160, label]
        ax.loglog(f, p.dynamic[0], color=colour, lw=width, label=f"dynamic, {label}")
    ax.loglog(f, p.static[0], "k:", label="static loads (q = 0.5)")
    ax.set(xlabel="band centre / Hz", ylabel="band rms velocity (T_ref = 2 s) / (m/s)",
           title="(d) site W, 30 m, 160 km/h", ylim=(1e-7, 1e-3))  # fmt: skip
    ax.legend(fontsize=7)
    for ax in axes.flat:
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def summary(results: dict) -> None:
    """Print the numbers docs/validation.md quotes."""
    f = railvib.physics.bands.nominal_centres()
    ranges = {"1-6.3 Hz": (1, 6.3), "8-63 Hz": (8, 63), "80-250 Hz": (80, 250)}
    for kmh in (100, 160):
        for label in inputs(kmh):
            p = results["standard", kmh, label]
            parts = []
            for name, (lo, hi) in ranges.items():
                sel = (f >= lo) & (f <= hi)
                parts.append(
                    f"{name}: {p.dynamic_load[sel].min():.0f}-{p.dynamic_load[sel].max():.0f} N"
                )
            levels = passage_level(p)
            at = {x: f"{lv:.1f}" for x, lv in zip(DISTANCES, levels, strict=True)}
            print(f"{kmh} km/h, {label}: {'; '.join(parts)}; VdB {at}")
    for label in inputs(160):
        p = results["site_w", 160, label]
        mid = (f >= 8) & (f <= 25)
        print(f"site W 30 m {label}: max dynamic 8-25 Hz {p.dynamic[0, mid].max():.3e}, "
              f"max static {p.static[0, mid].max():.3e} m/s")  # fmt: skip


def main() -> None:
    results = compute()
    write_csv(results, HERE / "validation.csv")
    plot(results, HERE / "validation.png")
    summary(results)


if __name__ == "__main__":
    main()
