"""Make docs/building_site_w.png and docs/building_site_w.csv: the shipped buildings on site W.

    python docs/building_figure.py            # a minute or two (cold caches)

For each building of ``models/buildings`` on the site-W soil at 10 m from the track (160 km/h,
q = 0.5): the transfer from the free field to the foundation and to every storey's floor centre
(top row, dB re the free-field velocity), and the band spectra of the free field, the
foundation and the reported storey's floor (bottom row). The CSV holds the README's table:
KB_Fmax (DIN 4150-2), VdB_max (FTA) in the free field and on the floor, and the room's
L_pA,Fmax, from one passage (seed 1) at 10 and 30 m, and the coupling loss and floor
amplifications that docs/validation.md compares with FTA 2018 and E DIN 45672-3.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

import railvib
from railvib.analyses.assess import kb_fmax, vdb_max
from railvib.io.buildings import load_building
from railvib.physics.bands import BandGrid
from railvib.physics.building import building_transfer, floor_modes

HERE = Path(__file__).resolve().parent
SPEED = 160 / 3.6
#: The buildings and the storey reported for each (the first suspended floor, and the top one
#: of the tall ones).
CASES = (
    ("house_masonry_2storey", 1),
    ("flats_masonry_4storey", 1),
    ("flats_masonry_4storey", 3),
    ("rc_frame_6storey", 1),
    ("rc_frame_6storey", 5),
)
DISTANCES = (10.0, 30.0)


def _db(values: np.ndarray) -> np.ndarray:
    return 20.0 * np.log10(np.maximum(np.abs(values), 1e-12))


def table_rows() -> list[dict]:
    """The README's table: one passage (seed 1) at each distance, free field and floor."""
    rows = []
    for distance in DISTANCES:
        free = railvib.passage_signal(scenario="site_w", speed=SPEED, distance=distance)
        rate = free.sampling_rate
        for name, storey in CASES:
            signal = railvib.passage_signal(
                scenario="site_w", speed=SPEED, distance=distance, building=name, storey=storey
            )
            rows.append(
                {
                    "building": name,
                    "storey": storey,
                    "distance_m": distance,
                    "KB_Fmax_free_field": round(float(kb_fmax(free.velocity, rate)), 3),
                    "KB_Fmax_floor": round(float(kb_fmax(signal.floor_velocity, rate)), 3),
                    "VdB_max_free_field": round(float(vdb_max(free.velocity, rate)), 1),
                    "VdB_max_floor": round(float(vdb_max(signal.floor_velocity, rate)), 1),
                    "LpA_Fmax_dBA": round(float(np.max(signal.room_level_A)), 1),
                }
            )
            print(f"{name} storey {storey} at {distance:g} m: done", file=sys.stderr)
    return rows


def coupling_rows(soil) -> list[dict]:
    """Band levels of |H|² (10 lg of band means): the foundation's coupling loss averaged over
    the 8-80 Hz bands (energy mean), each storey's floor over its walls at the band of the
    floor's fundamental and at four times it."""
    grid = BandGrid()
    rows = []
    for name in sorted({name for name, _ in CASES}):
        building = load_building(name)
        t = building_transfer(building, soil, grid.frequencies, distance=10.0)
        band = 10 * np.log10(grid.band_means(np.abs(t.foundation) ** 2))
        keep = (grid.nominal >= 8) & (grid.nominal <= 80)
        mean = 10 * np.log10(np.mean(10 ** (band[keep] / 10)))
        for storey in range(1, building.storeys + 1):
            ratio = grid.band_means(np.abs(t.floor[storey - 1] / t.wall[storey - 1]) ** 2)
            f1 = floor_modes(building.floors[storey - 1]).omega[0] / (2 * np.pi)
            at = int(np.argmin(np.abs(np.log(grid.centres / f1))))
            above = int(np.argmin(np.abs(np.log(grid.centres / (4 * f1)))))
            wall = 10 * np.log10(grid.band_means(np.abs(t.wall[storey - 1]) ** 2))
            rows.append(
                {
                    "building": name,
                    "storey": storey,
                    "coupling_loss_8_80_Hz_dB": round(float(-mean), 1),
                    "wall_over_foundation_8_80_Hz_dB": round(
                        float(10 * np.log10(np.mean(10 ** (wall[keep] / 10))) - mean), 1
                    ),
                    "floor_natural_frequency_Hz": round(float(f1), 1),
                    "floor_over_wall_at_f1_dB": round(float(10 * np.log10(ratio[at])), 1),
                    "floor_over_wall_at_4f1_dB": round(float(10 * np.log10(ratio[above])), 1),
                }
            )
    return rows


def figure(soil, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot

    names = sorted({name for name, _ in CASES})
    f = np.geomspace(1.0, 250.0, 800)
    grid = BandGrid()
    fig, axes = pyplot.subplots(2, len(names), figsize=(13, 7.5), sharex="row", sharey="row")
    for column, name in enumerate(names):
        building = load_building(name)
        t = building_transfer(building, soil, f, distance=10.0)
        top = axes[0, column]
        top.semilogx(f, _db(t.foundation), color="black", lw=1.6, label="foundation")
        for storey in range(building.storeys):
            top.semilogx(f, _db(t.floor[storey]), lw=0.9, label=f"floor, storey {storey + 1}")
        top.axhline(0.0, color="grey", lw=0.6)
        top.set_title(name, fontsize=10)
        top.set_ylim(-50, 35)
        top.grid(True, which="both", alpha=0.3)
        top.legend(fontsize=7, loc="lower left")
        storey = max(s for n, s in CASES if n == name)
        p = railvib.predict(
            scenario="site_w", speed=SPEED, distance=10.0, building=name, storey=storey
        )
        bottom = axes[1, column]
        for values, label, style in (
            (p.total, "free field", "-"),
            (p.foundation, "foundation", "--"),
            (p.floor, f"floor, storey {storey}", "-"),
        ):
            bottom.step(grid.nominal, 1e3 * values, where="mid", ls=style, label=label)
        bottom.set_xscale("log")
        bottom.set_yscale("log")
        bottom.set_ylim(1e-5, 5)
        bottom.grid(True, which="both", alpha=0.3)
        bottom.legend(fontsize=7, loc="lower left")
        bottom.set_xlabel("frequency / Hz")
    axes[0, 0].set_ylabel("velocity over the free field / dB")
    axes[1, 0].set_ylabel("band rms velocity / (mm/s)")
    fig.suptitle(
        "site W, 160 km/h, q = 0.5, foundation edge 10 m from the track: the building's "
        "transfers (top) and band spectra (bottom)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> int:
    soil = railvib.load_soil("site_w")
    figure(soil, HERE / "building_site_w.png")
    rows = table_rows()
    with open(HERE / "building_site_w.csv", "w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    with open(HERE / "building_coupling.csv", "w", newline="", encoding="utf-8") as stream:
        coupling = coupling_rows(soil)
        writer = csv.DictWriter(stream, fieldnames=list(coupling[0]))
        writer.writeheader()
        writer.writerows(coupling)
    return 0


if __name__ == "__main__":
    sys.exit(main())
