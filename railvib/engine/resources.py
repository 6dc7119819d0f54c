"""What one prediction or one passage signal costs in memory, bounded before any work.

:func:`prediction_bytes` and :func:`signal_bytes` are cheap a-priori bounds of the peak resident
memory of a fresh process that computes one case (Python, numpy, scipy and railvib included;
a process whose cache already holds other results adds at most the cache's bound,
:attr:`railvib.base.memo.Cache.max_bytes`). The case layer refuses a prediction whose bound
exceeds :data:`MEMORY_LIMIT` (:func:`check_prediction`, from
:func:`railvib.engine.case.prediction_case`), and :func:`railvib.engine.signal.passage_signal_case`
a passage signal (:func:`check_signal`): an :class:`ArgumentError` that names the inputs and the
limit, before anything is computed.

The bound is a sum over the arrays that grow with the inputs, each counted from the case:

- the soil's point-load integral (:mod:`railvib.physics.soil._hankel`): its N_ξ wavenumber
  nodes (up to 12 ω_max / v_S,min in steps of 2π / (4 r) for receivers up to r, and the
  relative step D / 3 at small ξ), the Bessel table J₀(r ξ) and its argument (2 × n_r × N_ξ
  floats, n_r the distinct distances of the excitation points from the receivers), and the
  integrands (N_ξ(f) complex values at each frequency);
- the point transfer table (n_x × n_j × n_f complex values and its per-radius tables);
- the track's strip tables (:mod:`railvib.physics.soil._strip`: the strip's wavenumber nodes
  times the frequencies);
- a passage's samples (the record and its spectra) and the soil's work on its source lines.

Each term's factor (how many arrays of that size exist at once) is measured
(``benchmarks/bench_resources.py``, which prints the bound beside the measured peak of a fresh
process for every input at the edge of its range); tests/test_resources.py checks that the bound
is above the measured peak. Memory of a soil that is not railvib's own (anything with
``point_load_transfer``) is not counted.
"""

from __future__ import annotations

import math

import numpy as np

from ..base.numerics import NUMERICS
from ..base.validate import ArgumentError
from ..physics.soil._hankel import relative_step, snapped_radius, wavenumber_map
from ..physics.soil._strip import strip_nodes, table_nodes

__all__ = [
    "MEMORY_LIMIT",
    "check_passages",
    "check_prediction",
    "check_signal",
    "passages_bytes",
    "prediction_bytes",
    "signal_bytes",
]

#: Largest estimated peak memory of one prediction or one passage signal, bytes (issue 29).
MEMORY_LIMIT = 4e9
#: A fresh process with numpy, scipy and railvib imported, and the tables every case has (the
#: track's stiffness on its own grid, the vehicle, the filters), bytes.
BASELINE = 200e6
#: Arrays of the size of the Bessel table J₀(r ξ) alive at once (the table and its argument).
BESSEL_COPIES = 2.0
#: Complex (n_radii × n_f) arrays of the point-load table alive at once (the product, the
#: closed-form parts and their temporaries), and complex (n_x × n_j × n_f) arrays of the point
#: transfer table (the table and the sums over the points).
RADIUS_TABLE_COPIES = 8.0
POINT_TABLE_COPIES = 4.0
#: Complex (strip nodes × n_f) arrays of the track's strip tables alive at once.
STRIP_COPIES = 4.0
#: Float arrays of a passage's record length alive at once (the single-axle and train records,
#: their spectra, the match's analysis, the outputs), and of its output length.
RECORD_COPIES = 14.0
OUTPUT_COPIES = 5.0
#: Float arrays of the stacked records of an assessment's passages alive at once (the records,
#: KB_F and the weighting filter's output and squares, the FTA and NS 8176 running values).
ASSESSMENT_COPIES = 14.0
#: Complex (n_j × lines) arrays of a passage's source lines alive at once (the table on the
#: soil's step, its spline's coefficients, a block of lines).
LINE_TABLE_COPIES = 7.0
#: Complex (table rows × n_f) arrays of the strip's table over the track's wavenumbers, and
#: float (table rows × strip nodes) arrays of its quadrature weights.
TABLE_COPIES = 2.0
WEIGHT_COPIES = 2.3
#: Wavenumber rows of the strip tables and the range of a track's wavenumbers, rad/m (the node
#: counts barely depend on them: the pole band, the damping and the cut-off set them).
_STRIP_ROWS = np.array([0.0, 1e-2, 10.0])
_TABLE_RANGE = (1e-2, 1e2)
_COMPLEX, _FLOAT = 16, 8


def _quadrature(case):
    """The soil quadrature of ``case``: its numerics' (:mod:`railvib.base.numerics`, scaled by
    its ``refinement``)."""
    numerics = getattr(case, "numerics", None)
    return NUMERICS.soil if numerics is None else numerics.soil


def _radii(x: np.ndarray, points) -> int:
    """The distinct distances from the receivers to the excitation points (as the point
    transfer table takes them)."""
    y = points.positions
    return int(np.unique(np.round(np.hypot(x[:, None], y[None, :]), 9)).size)


def point_load_bytes(soil, x: np.ndarray, points, f: np.ndarray, quadrature) -> float:
    """The point transfer table of ``soil`` at the distances ``x`` (m), the excitation
    ``points`` and the frequencies ``f`` (Hz) with ``quadrature``: Bessel table, integrands,
    tables, bytes (0 for a soil that is not railvib's)."""
    model_of = getattr(soil, "_spectral_model", None)
    if model_of is None or f.size == 0:
        return 0.0
    f = np.sort(np.asarray(f, dtype=float))
    model = model_of(2.0 * np.pi * np.array([f[0], f[-1]]))
    step = relative_step(model, quadrature)
    centre = 0.25 * float(np.min(model.k_low))
    r_max = float(np.max(np.hypot(np.max(x), points.positions)))
    period = 2.0 * np.pi / (quadrature.points_per_period * snapped_radius(r_max))
    slowness = float(model.k_high[-1]) / (2.0 * np.pi * f[-1])  # 1 / v_S,min
    layered = 20.0 / model.top_thickness if math.isfinite(model.top_thickness) else 0.0
    limits = np.maximum(quadrature.truncation * slowness * 2.0 * np.pi * f, layered)
    live = np.ceil(wavenumber_map(limits, centre, step, period)) + 1.0
    radii = _radii(np.asarray(x, dtype=float), points)
    bessel = BESSEL_COPIES * _FLOAT * radii * float(live[-1])
    integrands = _COMPLEX * float(np.sum(live))
    tables = (
        _COMPLEX
        * f.size
        * (RADIUS_TABLE_COPIES * radii + POINT_TABLE_COPIES * x.size * points.count)
    )
    return bessel + integrands + tables


def strip_bytes(soil, f: np.ndarray, quadrature) -> float:
    """The track's strip tables on ``soil`` at the frequencies ``f`` (Hz): the remainder on the
    strip's wavenumber nodes and the table over the track's wavenumbers, bytes."""
    model_of = getattr(soil, "_spectral_model", None)
    if model_of is None or f.size == 0:
        return 0.0
    model = model_of(2.0 * np.pi * np.array([np.min(f), np.max(f)]))
    nodes = strip_nodes(model, _STRIP_ROWS, quadrature).size
    rows = table_nodes(*_TABLE_RANGE, model, quadrature).size
    weights = WEIGHT_COPIES * _FLOAT * rows * nodes  # W(ξ_y, ξ_n), dense, cached
    return weights + _COMPLEX * f.size * (STRIP_COPIES * nodes + TABLE_COPIES * rows)


def prediction_bytes(case) -> float:
    """A bound of the peak memory of ``predict`` of ``case`` in a fresh process, bytes."""
    f = case.grid.frequencies
    quadrature = _quadrature(case)
    return (
        BASELINE
        + point_load_bytes(case.soil, case.distances, case.points, f, quadrature)
        + strip_bytes(case.soil, f, quadrature)
    )


def signal_bytes(case, *, record: int, output: int, source_frequencies, quadrature) -> float:
    """A bound of the peak memory of a passage signal of ``case`` (one distance) in a fresh
    process, bytes: the band grid's tables (as a prediction at that distance), the soil's
    work on the source lines (the point transfer table at ``source_frequencies``, Hz, with
    ``quadrature``) and the record of ``record`` samples (``output`` in the result)."""
    f = np.asarray(source_frequencies, dtype=float)
    lines = LINE_TABLE_COPIES * _COMPLEX * case.points.count * f.size
    samples = _FLOAT * (RECORD_COPIES * record + OUTPUT_COPIES * output)
    soil = point_load_bytes(case.soil, case.distances, case.points, f, quadrature)
    return prediction_bytes(case) + soil + lines + samples


def _gigabytes(value: float) -> str:
    return f"{value / 1e9:.3g} GB"


def _refuse(what: str, needed: float, inputs: str, remedy: str, argument: str, value) -> None:
    if needed <= MEMORY_LIMIT:
        return
    raise ArgumentError(
        f"{what} would need about {_gigabytes(needed)} of memory, more than railvib's limit of "
        f"{_gigabytes(MEMORY_LIMIT)} (docs/resources.md): {inputs}; {remedy} need less",
        argument=argument,
        value=value,
        allowed=f"an estimated peak of at most {_gigabytes(MEMORY_LIMIT)}",
    )


def _soil_inputs(case) -> str:
    grid = case.grid
    media = [*getattr(case.soil, "layers", ()), getattr(case.soil, "halfspace", case.soil)]
    damping = [m.damping for m in media if hasattr(m, "damping")]
    velocity = [m.shear_wave_velocity for m in media if hasattr(m, "shear_wave_velocity")]
    soil = (
        f", a soil with damping down to {min(damping):g} and v_S down to {min(velocity):g} m/s"
        if damping and velocity
        else ""
    )
    return (
        f"{grid.frequencies.size} frequencies ({grid.points_per_band} points per band), "
        f"{case.points.count} excitation points over {case.points.length:g} m{soil}"
    )


def check_prediction(case) -> None:
    """Refuse (:class:`ArgumentError`) a prediction whose :func:`prediction_bytes` exceeds
    :data:`MEMORY_LIMIT`, naming the inputs that drive it."""
    x = case.distances
    inputs = f"{x.size} distance(s) up to {np.max(x):g} m, {_soil_inputs(case)}"
    remedy = (
        "fewer or nearer distances, fewer points per band, fewer excitation points or a more "
        "damped soil"
    )
    needed = prediction_bytes(case)
    _refuse("predict", needed, inputs, remedy, "distance", case.distance)


def check_signal(case, *, sampling_rate: float, record: int, output: int, **sizes) -> None:
    """Refuse (:class:`ArgumentError`) a passage signal whose :func:`signal_bytes` (``sizes``:
    its ``source_frequencies`` and ``quadrature``) exceeds :data:`MEMORY_LIMIT`, naming the
    inputs that drive it."""
    needed = signal_bytes(case, record=record, output=output, **sizes)
    inputs = (
        f"{output} samples at {sampling_rate:g} Hz ({output / sampling_rate:g} s; train speed "
        f"{case.speed:g} m/s), distance {case.distances[0]:g} m, {_soil_inputs(case)}"
    )
    remedy = (
        "a lower sampling_rate, a shorter duration, a faster train, a nearer receiver or a more "
        "damped soil"
    )
    _refuse("passage_signal", needed, inputs, remedy, "sampling_rate", sampling_rate)


def passages_bytes(count: int, samples: int) -> float:
    """A bound of the memory of ``count`` passage records of ``samples`` samples each, kept
    together with their evaluation (an assessment's seeds), bytes."""
    return BASELINE + ASSESSMENT_COPIES * _FLOAT * count * samples


def check_passages(count: int, samples: int, *, what: str = "the assessment") -> None:
    """Refuse (:class:`ArgumentError`) ``count`` passage records of ``samples`` samples each,
    kept together (an assessment's seeds), whose arrays would exceed :data:`MEMORY_LIMIT`."""
    needed = passages_bytes(count, samples)
    inputs = f"{count} passages (seeds) of {samples} samples each"
    remedy = "fewer seeds, a lower sampling_rate or a faster train"
    _refuse(what, needed, inputs, remedy, "seeds", count)
