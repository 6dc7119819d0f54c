"""Write examples/data/hammer_site_w.csv: synthetic hammer-impact data of site W's soil.

What a site survey would bring back for ``railvib fit-soil``: the transfer mobility |v/F| of
hammer blows on the ground, measured by geophones at 3, 5, 10, 20 and 30 m, here computed from
site W's layered soil (11 m of 270 m/s over 1000 m/s, D = 2.5 %, the paper's §5.2) with railvib's
exact point-load transfer at a 2x refined quadrature, with 1 dB of Gaussian scatter (seed 1)
standing for the scatter between blows. 24 frequencies, geometric from 2 to 100 Hz (4 an octave),
so that a fit runs in seconds to a minute. Run it again to make the file anew (the same bits).

    python examples/data/make_hammer_site_w.py [OUTPUT.csv]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from railvib import HalfSpace, Layer, LayeredSoil
from railvib.base.files import write_text_atomically
from railvib.physics.soil import DEFAULT_QUADRATURE

OUTPUT = Path(__file__).resolve().parent / "hammer_site_w.csv"
DISTANCES = (3.0, 5.0, 10.0, 20.0, 30.0)  # m
FREQUENCIES = np.geomspace(2.0, 100.0, 24)  # Hz
NOISE_DB = 1.0
SITE_W = LayeredSoil(
    layers=(Layer(thickness=11.0, shear_wave_velocity=270.0),),
    halfspace=HalfSpace(shear_wave_velocity=1000.0),
)


def main(output: Path = OUTPUT) -> None:
    distance = np.array(DISTANCES)[:, None]
    transfer = SITE_W.point_load_transfer(
        distance, FREQUENCIES[None, :], quadrature=DEFAULT_QUADRATURE.refined()
    )
    mobility = np.abs(transfer) * 2.0 * np.pi * FREQUENCIES  # |iω H_S|, m/(s N)
    scatter = NOISE_DB * np.random.default_rng(1).standard_normal(mobility.shape)
    mobility = mobility * 10.0 ** (scatter / 20.0)
    lines = ["distance_m,frequency_Hz,mobility_m_per_s_per_N,std_dB"]
    for i, x in enumerate(DISTANCES):
        for j, f in enumerate(FREQUENCIES):
            lines.append(f"{x:g},{f:.4f},{mobility[i, j]:.6e},{NOISE_DB:g}")
    write_text_atomically(output, "\n".join(lines) + "\n")
    print(f"wrote {output} ({len(lines) - 1} rows)")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else OUTPUT)
