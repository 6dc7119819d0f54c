r"""Spectrum matching of a passage's dynamic loads (:mod:`railvib.engine.signal`, step 4).

The train's dynamic spectrum is multiplied by a gain that is constant inside each band, with
smooth steps at the edges (:func:`band_gain`), iterated until the band analysis of the faded
signal gives predict's dynamic band energies (:func:`match_bands`). Before, the source lines'
density is scaled per band so that the train's expected band energies are predict's
(:func:`balanced_density`), and a band narrower than ``FEW_LINES`` source lines has its
single-axle part scaled as a whole before its gain moves (:func:`match_bands`).

The analysis integrates |V|² of the faded signal over each band on a zero-padded FFT grid. A
short window (a fast train) is padded 8 times, so that its narrowest band (0.23 Hz wide at
1 Hz) holds enough analysis lines; a long window (a slow train) has enough lines of its own and
is padded less (:func:`analysis_padding`: at least 64 lines in the narrowest band), down to
none: at 1 m/s the padded FFT would have 3.7 million points in each of the 12 iterations.
"""

from __future__ import annotations

import numpy as np

from ..physics.bands import BandGrid, _band_energies

__all__ = [
    "analysis_padding",
    "balanced_density",
    "band_gain",
    "few_line_bands",
    "gain_steps",
    "match_bands",
]

#: Largest correction of a band's amplitude by the match: a factor 10 up or down.
MAX_LOG_GAIN = float(np.log(10.0))
#: Half-width of the smooth step of the matching gain at a band edge, in bands.
GAIN_TRANSITION = 0.1
#: Largest zero-padding factor of the band analysis that the dynamic loads are matched on, and
#: the fixed-point iterations of the match.
ANALYSIS_PADDING = 8
#: The analysis is padded (up to ``ANALYSIS_PADDING`` times) until the narrowest band holds at
#: least this many of its lines.
ANALYSIS_LINES_PER_BAND = 64
#: The match analyses the signal at a rate of at least this times twice the top band edge.
DECIMATION_HEADROOM = 1.1
MATCH_ITERATIONS = 12


def analysis_padding(duration: float, grid: BandGrid) -> int:
    """The zero-padding factor of the match's analysis of a record ``duration`` s long.

    The smallest factor in 1 … ``ANALYSIS_PADDING`` that puts at least
    ``ANALYSIS_LINES_PER_BAND`` analysis lines (spacing 1 / (factor · duration)) into the
    narrowest band of ``grid``: 8 for every record shorter than about 40 s (a train faster than
    about 11 m/s on the 100 m track section), 1 for a record of 280 s and more.
    """
    needed = ANALYSIS_LINES_PER_BAND / (duration * float(np.min(grid.widths)))
    return int(np.clip(np.ceil(needed), 1, ANALYSIS_PADDING))


def gain_steps(f: np.ndarray, grid: BandGrid) -> tuple[np.ndarray, np.ndarray]:
    """Where each frequency ``f`` lies for :func:`band_gain`: its nearest band edge and the step.

    In the band coordinate p = 10·log10(f / f_lo,0) (band b is p in [b, b + 1)), the log gain
    steps from band to band by a raised cosine over |p − edge| < ``GAIN_TRANSITION``. Returns
    the index e (1 … n_bands − 1) of the edge nearest to each frequency and the step
    s = 0.5 − 0.5 cos(π z) in [0, 1] across it, z = (p − e + GAIN_TRANSITION) / (2
    GAIN_TRANSITION) clipped to [0, 1]: every other edge is either fully below (step 1) or
    fully above (step 0), as the transitions do not overlap.
    """
    lower, _ = grid.edges
    p = 10.0 * np.log10(np.maximum(f, f[f > 0][0]) / lower[0])
    edge = np.clip(np.rint(p), 1, max(1, grid.centres.size - 1)).astype(int)
    z = np.clip((p - edge + GAIN_TRANSITION) / (2 * GAIN_TRANSITION), 0, 1)
    return edge, 0.5 - 0.5 * np.cos(np.pi * z)


def band_gain(steps: tuple[np.ndarray, np.ndarray], log_gains: np.ndarray) -> np.ndarray:
    """A gain that is ``exp(log_gains[b])`` inside band b, with smooth steps at the edges.

    ``steps`` are :func:`gain_steps` of the frequencies: between the bands e − 1 and e the log
    gain is log_gains[e − 1] + s (log_gains[e] − log_gains[e − 1]). A gain that jumps at the
    edges would spread the signal in time like 1/t. Beyond the first and last band the gain of
    that band holds.
    """
    edge, s = steps
    if log_gains.size == 1:
        return np.full(edge.shape, np.exp(log_gains[0]))
    below = log_gains[edge - 1]
    return np.exp(below + s * (log_gains[edge] - below))


def fast_length(n: int, *, real: bool = False) -> int:
    """The smallest FFT length >= ``n`` of small prime factors (scipy.fft.next_fast_len; with
    ``real`` for a real transform)."""
    from scipy import fft  # deferred: a prediction needs no scipy.fft

    return fft.next_fast_len(n, real=real)


def match_bands(spectrum, f, grid, target, fade, fs, parts=None):
    """Filter ``spectrum`` (rfft lines at ``f``) so that its band energies become ``target``.

    The band energies are those the analysis sees: E_b = 2 ∫_band |V|² df of the continuous
    spectrum of the faded signal (its first ``fade.size`` samples times ``fade``), on a
    zero-padded grid (:func:`analysis_padding`; :func:`railvib.physics.bands.band_energies`).
    The gain is constant inside each band with smooth steps at the edges (:func:`band_gain`);
    its values are found by fixed-point iteration (a line near an edge also feeds the
    neighbouring band). Returns the filtered spectrum and the gain per band.

    ``parts`` = (bands, spectra): the train spectra of the single-axle parts of the bands only
    a few source lines wide (:func:`few_line_bands`; included in ``spectrum``). Such a band
    holds one or two random-phase lines, its energy scatters far from ``target``, and a gain
    stepping on the fine grid would then jump by a factor 20-40 at its edge: a step sharper
    than the record's resolution (0.1 Hz at 10 s) that leaks the strong band into the weak one
    (the 1.25 Hz band 3x its target beside the 1.6 Hz band, standard scenario, 160 km/h,
    seed 4). There the part itself is scaled, a_b ← a_b sqrt(target_b / E_b) in the same
    iteration (limited like the gains): its lines keep their own smooth spectral shapes (the
    source window's sinc tails and the envelope), so the overlap of neighbouring parts is
    the physical one. The parts alone cannot give every band to 1 % (neighbouring parts
    overlap), so after ``MATCH_ITERATIONS`` the gains of all bands take over, from a residual
    near 1, i.e. without a large step. The reported gain is a_b times the gain.

    An unpadded analysis of a long record integrates the continuous spectrum from its own
    lines: at 1 m/s (site W, 30 m, seeds 1 and 2; 100 lines in the narrowest band) the matched
    signal differs from that of the 8 times padded analysis by 3e-5 rms, its band levels by at
    most 0.02 dB and those of its dynamic part by at most 0.05 dB.
    """
    n_window = fade.size
    n_fft = 2 * (f.size - 1)
    # the analysis at a lower rate f_s/k (every k-th sample): the spectrum ends at the top band
    # edge (plus the fade's fraction of a hertz), so nothing aliases, and the padded FFT is small
    _, upper = grid.edges
    k = max(1, int(fs // (2.0 * DECIMATION_HEADROOM * upper[-1])))
    n_decimated = len(range(0, n_window, k))
    padding = analysis_padding(n_decimated * k / fs, grid)
    n_pad = padding * n_decimated
    if padding < ANALYSIS_PADDING:  # a long record: an FFT length of small prime factors
        n_pad = fast_length(n_pad, real=True)
    f_pad = np.fft.rfftfreq(n_pad, k / fs)
    steps = gain_steps(f, grid)
    log_gains = np.zeros(grid.centres.size)
    few, part_spectra = parts if parts is not None else ([], np.zeros((0, f.size)))
    few = np.asarray(few, dtype=int)
    scale = np.ones(few.size)
    for iteration in range(2 * MATCH_ITERATIONS if few.size else MATCH_ITERATIONS):
        gain = band_gain(steps, log_gains)
        scaled = spectrum + (scale - 1.0) @ part_spectra
        signal = np.fft.irfft(scaled * gain, n=n_fft)[:n_window] * fade
        padded = np.fft.rfft(signal[::k], n=n_pad) * (k / fs)
        energy = _band_energies(f_pad, np.abs(padded) ** 2, grid._numbers)
        if not np.all(energy > 0.0):
            raise ValueError("the dynamic loads leave no energy in a band: cannot match it")
        log_gains = log_gains + 0.5 * np.log(target / energy)
        # a band far below its neighbours may hold more of their leakage (the finite record's
        # spectral window) than its target: the gain stops at 1/10 rather than erase the band
        log_gains = np.clip(log_gains, -MAX_LOG_GAIN, MAX_LOG_GAIN)
        if iteration < MATCH_ITERATIONS:  # first the parts, then the gains on what is left
            scale = np.exp(np.clip(np.log(scale) + log_gains[few], -MAX_LOG_GAIN, MAX_LOG_GAIN))
            log_gains[few] = 0.0
    gains = np.exp(log_gains)
    gains[few] *= scale
    scaled = spectrum + (scale - 1.0) @ part_spectra
    return scaled * band_gain(steps, log_gains), gains


#: The expected spectrum of a source line on the train's fine grid is its source window's
#: sinc², cut this many source-line spacings on either side (:func:`balanced_density`).
LINE_KERNEL_SPACINGS = 8


def balanced_density(density, f_lines, source_window, f_fine, sequence, grid, target):
    """Scale the source lines' ``density`` band by band so that the train's expected band
    energies are ``target`` (predict's dynamic band energies).

    A source line f_l of the single-axle window T_S reaches the train's fine grid as
    T_S sinc²((f − f_l) T_S) times |X(f)|² (the axle sequence): its energy falls partly into the
    neighbouring bands, and a band only one or two source lines wide (1–1.6 Hz at 3 s) gets the
    energy of its one line only where |X|² peaks under that line's sinc². The expected band
    energies are linear in the per-band factors α_j of the density:

        E_b = Σ_j α_j M_bj,   M_bj = 2 Σ_{l in band j} d_l ∫_band b sinc²((f − f_l) T_S) |X|² df

    (random phases: no cross terms), solved jointly, α ≥ 0, for E_b / target_b = 1 in the least
    squares sense (scipy.optimize.nnls); the factors are limited to 1/100 … 100 like the
    match's gains. The match then corrects the realisation's own scatter, from gains near 1.
    Returns the scaled density (a copy).
    """
    lower, upper = grid.edges
    n_bands = lower.size
    band_line = np.searchsorted(upper, f_lines, side="right")
    band_fine = np.searchsorted(upper, f_fine, side="right")
    band_fine = np.where(f_fine >= lower[0], band_fine, n_bands)
    df = f_fine[1] - f_fine[0]
    radius = int(np.ceil(LINE_KERNEL_SPACINGS / (source_window * df)))
    live = np.flatnonzero((density > 0.0) & (band_line < n_bands))
    power = np.abs(sequence) ** 2
    overlap = np.zeros(n_bands * (n_bands + 1))
    offsets = np.arange(-radius, radius + 1)
    for part in np.array_split(live, max(1, live.size // 256)):
        index = np.rint(f_lines[part] / df).astype(int)[:, None] + offsets
        inside = (index >= 0) & (index < f_fine.size)
        index = np.clip(index, 0, f_fine.size - 1)
        kernel = np.sinc((f_fine[index] - f_lines[part][:, None]) * source_window) ** 2
        weight = 2.0 * df * density[part][:, None] * kernel * power[index]
        pair = band_fine[index] * n_bands + band_line[part][:, None]
        overlap += np.bincount(pair[inside], weight[inside], minlength=overlap.size)
    matrix = overlap.reshape(n_bands + 1, n_bands)[:n_bands] / target[:, None]
    from scipy.optimize import nnls  # deferred: a prediction needs no scipy.optimize

    alpha = nnls(matrix, np.ones(n_bands))[0]
    alpha = np.clip(alpha, np.exp(-2 * MAX_LOG_GAIN), np.exp(2 * MAX_LOG_GAIN))
    scaled = density.copy()
    inside = band_line < n_bands
    scaled[inside] *= alpha[band_line[inside]]
    return scaled


#: A band narrower than this many source-line spacings has its single-axle part scaled as a
#: whole by the match instead of a gain (:func:`match_bands`).
FEW_LINES = 1.5


def few_line_bands(grid: BandGrid, source_window: float) -> set[int]:
    """The bands narrower than ``FEW_LINES`` lines of a source window ``source_window`` s long."""
    return {int(b) for b in np.flatnonzero(grid.widths * source_window < FEW_LINES)}
