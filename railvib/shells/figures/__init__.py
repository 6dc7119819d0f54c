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

Conventions. Band values are railvib's band rms values over T_ref = 2 s
(:mod:`railvib.physics.bands`);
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

Layout: one module per figure family (:mod:`.track`: Figs. 3–5, A2; :mod:`.static`: Figs. 6, 7;
:mod:`.site_w`: Figs. 8–10, A1), the panel data and builders in ``_panels``, the drawing in
``_render`` and the shared runner (:func:`reproduce`, the run's models and progress bar) in
``_runner``. A new figure is a function ``figN(run) -> Figure`` in its family's module and one
line in :data:`FIGURES` and :data:`PANELS`.
"""

from ...base.files import write_text_atomically
from ._panels import Curve, Figure, Panel
from ._runner import FIGURES, PANELS, expected_files, figure_names, reproduce
from .site_w import MID_BANDS

__all__ = [
    "FIGURES",
    "MID_BANDS",
    "PANELS",
    "Curve",
    "Figure",
    "Panel",
    "expected_files",
    "figure_names",
    "reproduce",
    "write_text_atomically",
]
