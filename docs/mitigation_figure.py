"""Make docs/mitigation_site_w.png and the CSVs behind the README's "Mitigation" section.

    python docs/mitigation_figure.py            # a few minutes (cold caches)

Site W, 160 km/h, q = 0.5, the reference ballast track against the shipped measures (under-
sleeper pads of 20 MN/m, the two under-ballast mats, the slab track, the three floating slabs)
at 10 and 30 m, each through the whole chain (:func:`railvib.insertion_loss`):

- ``mitigation_site_w.png``: the insertion loss of the total per band, one panel per distance;
- ``mitigation_site_w.csv``: per measure and distance the tuned frequency, KB_Fmax and VdB_max
  on both tracks (one passage, seed 1), the largest amplification and its band, and the IL of
  the total averaged (energy) over 8-80 Hz and 80-250 Hz;
- ``mitigation_bands_site_w.csv``: the IL of total, dynamic and static per band;
- ``mitigation_load_spread.csv``: how much the dynamic loads' moving-point weight changes at the
  band centres when the load spreads along the track as the track's deflection gives instead of
  acting as the resultant at the load point (:mod:`railvib.analyses.load_spread`), dB.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

import railvib
from railvib.analyses.load_spread import load_spread_effect
from railvib.physics.bands import BandGrid

HERE = Path(__file__).resolve().parent
SPEED = 160 / 3.6
DISTANCES = (10.0, 30.0)
REFERENCE = "ballast"
MEASURES = (
    "ballast_usp_20",
    "ballast_mat_soft",
    "ballast_mat_stiff",
    "slab_track",
    "floating_slab_8hz",
    "floating_slab_12hz",
    "floating_slab_16hz",
)
SPREAD_TRACKS = ("ballast", "slab_track", "floating_slab_12hz")


def _energy_mean(il: np.ndarray, keep: np.ndarray) -> float:
    """The IL of the energy sum of the bands ``keep`` (each band's reference and measure)."""
    return float(-10 * np.log10(np.mean(10 ** (-il[keep] / 10))))


def results() -> dict:
    found = {}
    for measure in MEASURES:
        found[measure] = railvib.insertion_loss(
            REFERENCE, measure, scenario="site_w", speed=SPEED, distance=list(DISTANCES)
        )
        print(f"{measure}: done", file=sys.stderr)
    return found


def summary_rows(found: dict) -> list[dict]:
    rows = []
    for measure, r in found.items():
        mid = (r.nominal_centres >= 8) & (r.nominal_centres <= 80)
        high = r.nominal_centres > 80
        for i, x in enumerate(r.distance):
            f0 = r.tuned_frequency
            rows.append(
                {
                    "measure": measure,
                    "tuned_frequency_Hz": "" if f0 is None else round(f0, 1),
                    "distance_m": float(x),
                    "KB_Fmax_reference": round(float(r.kb_fmax_reference[i]), 3),
                    "KB_Fmax": round(float(r.kb_fmax[i]), 3),
                    "KB_Fmax_change_dB": round(float(r.kb_fmax_change[i]), 1),
                    "VdB_max_reference": round(float(r.vdb_max_reference[i]), 1),
                    "VdB_max": round(float(r.vdb_max[i]), 1),
                    "VdB_max_change_dB": round(float(r.vdb_max_change[i]), 1),
                    "max_amplification_dB": round(float(r.max_amplification[i]), 1),
                    "amplification_band_Hz": float(r.amplification_band[i]),
                    "IL_8_80_Hz_dB": round(_energy_mean(r.total[i], mid), 1),
                    "IL_100_250_Hz_dB": round(_energy_mean(r.total[i], high), 1),
                }
            )
    return rows


def band_rows(found: dict) -> list[dict]:
    rows = []
    for measure, r in found.items():
        for i, x in enumerate(r.distance):
            for j, fc in enumerate(r.nominal_centres):
                rows.append(
                    {
                        "measure": measure,
                        "distance_m": float(x),
                        "band_centre_Hz": float(fc),
                        "IL_total_dB": round(float(r.total[i, j]), 2),
                        "IL_dynamic_dB": round(float(r.dynamic[i, j]), 2),
                        "IL_static_dB": round(float(r.static[i, j]), 2),
                    }
                )
    return rows


def spread_rows(soil) -> list[dict]:
    grid = BandGrid()
    keep = grid.nominal >= 4
    rows = []
    for name in SPREAD_TRACKS:
        effect = load_spread_effect(railvib.load_track(name), soil, DISTANCES, grid.centres[keep])
        for i, x in enumerate(DISTANCES):
            for fc, value in zip(grid.nominal[keep], effect[i], strict=True):
                rows.append(
                    {
                        "track": name,
                        "distance_m": x,
                        "band_centre_Hz": float(fc),
                        "distributed_over_resultant_dB": round(float(value), 2),
                    }
                )
        print(f"load spread of {name}: done", file=sys.stderr)
    return rows


def figure(found: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot

    fig, axes = pyplot.subplots(1, len(DISTANCES), figsize=(13, 5.2), sharey=True)
    styles = ["-", "--", "-.", "-", "-", "--", ":"]
    for column, x in enumerate(DISTANCES):
        ax = axes[column]
        for k, (measure, r) in enumerate(found.items()):
            f0 = r.tuned_frequency
            label = measure + ("" if f0 is None else f" (f0 = {f0:.3g} Hz)")
            ax.semilogx(r.nominal_centres, r.total[column], styles[k], marker="o", ms=3,
                        lw=1.2, label=label)  # fmt: skip
        ax.axhline(0.0, color="black", lw=0.8)
        ax.set_xticks([1, 2, 4, 8, 16, 31.5, 63, 125, 250])
        ax.set_xticklabels(["1", "2", "4", "8", "16", "31.5", "63", "125", "250"])
        ax.set_xlim(0.9, 280)
        ax.set_ylim(-15, 80)
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlabel("frequency / Hz (one-third-octave bands)")
        ax.set_title(f"{x:g} m from the track", fontsize=10)
    axes[0].set_ylabel("insertion loss IL = 20 lg(v_ballast / v_measure) / dB")
    axes[0].legend(fontsize=8, loc="upper left")
    fig.suptitle(
        "site W, 160 km/h, q = 0.5: the measures against the ballast track (total, band rms)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _write(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def main() -> int:
    found = results()
    figure(found, HERE / "mitigation_site_w.png")
    _write(HERE / "mitigation_site_w.csv", summary_rows(found))
    _write(HERE / "mitigation_bands_site_w.csv", band_rows(found))
    _write(HERE / "mitigation_load_spread.csv", spread_rows(railvib.load_soil("site_w")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
