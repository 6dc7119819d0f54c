r"""The passage of a train as a time signal: vertical ground velocity at the receiver.

:func:`passage_signal` turns the frequency-domain model of :func:`railvib.predict` into one
realisation of the ground velocity v(t) at distance x from the track while the whole train
passes, so that a system simulation (a building, a machine foundation) can be driven by it. Its
one-third-octave analysis (:func:`railvib.physics.bands.band_values_from_signal`) reproduces the
band spectra of :func:`railvib.predict`; ``tests/test_signal.py`` states the tolerances (the
quasi-static part to 3 %, the dynamic part of every realisation to 1 % from 1.6 Hz on, the seed
average of the total within 25 % of predict's expectation in every band, v_rms to 2 %).

Synthesis
---------
The signal is built for one axle and then for the train:

1. **Moving static loads** of one axle, one support realisation (seeded): the quasi-static part
   ``iω F_0 μ(ω) Ĥ_S(x, ω/v_T, ω)/v_T`` (:func:`railvib.physics.pulses.moving_load_transfer`) on the
   lines f_n = n/T_1 of the single-axle window, plus the scattered axle pulses of ONE random
   support (:func:`railvib.physics.pulses.scattered_realisations` with ``realisations=1`` and
   ``numpy.random.default_rng(seed)``: the support that ``predict(method="monte-carlo",
   realisations=1, seed=seed)`` draws) on the lines of the shorter source window T_S inside it
   (below; the point transfer functions H_S(x, y_j, f) are the costly part, one wavenumber
   integral per frequency: on the lines themselves for fast trains, on the soil's own step
   1/(16 tau_max) and spline-interpolated for slow trains, whose long windows have fine
   lines, :func:`source_transfer`; their lines are taken in blocks and the filter H_F comes
   from a spline in log f, :mod:`.source_lines`, so that neither time nor memory grows much
   with the window).
2. **Dynamic loads** of one axle: a random-phase realisation of their spectrum. The energy
   density that :func:`railvib.predict` integrates against |X|² — per irregularity type, the
   band amplitude s_b² times |H H_T|² G on the band grid, linear between its nodes (the
   band-smooth shape), over the bandwidth (:func:`dynamic_density`) — averaged over each line's
   cell sets the modulus of the lines inside the bands; the phases are uniform random from the
   same generator (after the support). The noise of band b is localised in time by that band's
   envelope: the axle at y = v_T t brings the energy h(y)² |ω H_S(x, y, ω)|² dt (the terms of
   predict's G, summed over the band's lines), delayed by the group delay of H_S; the amplitude
   sqrt(envelope) is smoothed to a bandwidth of 1/8 of the band (Gaussian) and normalised to
   mean square 1. All axles see the same irregularities (predict's assumption), so they share
   this realisation, delayed.
3. **The train**: the single-axle signal v_1 (static + dynamic) is zero-padded to the whole
   passage and multiplied in the frequency domain by the exact complex axle-sequence spectrum
   X(f) = Σ_k exp(−iω T_k) (T_k = offset_k / v_T), on the fine grid of the whole passage (step
   1 / passage window, so the train's lines, v_T / 250 m wide, are resolved):
   v(t) = Σ_k v_1(t − T_k) exactly, with fractional delays.
4. **Spectrum matching of the dynamic loads.** Localisation spreads each line over its
   neighbours, and a band of the train spectrum holds only a few strong lines of |X|²: one
   realisation's band energies scatter around predict's (by a factor 0.1–3). As in
   spectrum-compatible ground-motion synthesis, the train's dynamic spectrum is multiplied by a
   gain that is constant inside each band (smooth steps at the edges, :mod:`.matching`),
   iterated until the band analysis of the faded signal gives predict's dynamic band energies
   (zero-padded 8 times for a record shorter than about 40 s, less for a longer one; the gains
   are in ``settings["dynamic_band_gains"]``, limited to 1/10 … 10). Before, the lines'
   density is scaled per band so that the train's expected band energies are predict's
   (:func:`.matching.balanced_density`); a band narrower than 1.5 source lines has its
   single-axle part scaled as a whole first, its gain only then (:func:`.matching.match_bands`):
   a gain step there would leak its strong neighbour into it. A band more
   than some 20 dB below a neighbour's strong train line can stay above its target: the
   analysis of a record a few seconds long leaks that line into it (seen at 100 m/s on the
   site-W soil, 2.5 Hz band; at 160 km/h every band from 1.6 Hz on is matched to 1 %). The
   static part is not matched: it is one support realisation, and its seed average converges
   to predict's expectation.

The static loads keep their lines below the lowest band (the quasi-static bump); no line
above the upper edge of the highest band (281.8 Hz) is synthesised.

Normalisation
-------------
As in :mod:`railvib.physics.bands`, V(f) = ∫ v(t) e^{−i2πft} dt. A window of length T = N/f_s
sampled at f_s holds the lines f_n = n/T; with V_n = V(f_n) the samples of the continuous transform,

    v(t_0 + k/f_s) = (1/T) Σ_n V_n e^{i2πf_n (t_0 + k/f_s)} = f_s · irfft(V_n e^{i2πf_n t_0})_k,

i.e. v = IFFT · N·df with df = 1/T, the inverse of ``bands.fourier_transform`` (V = dt·rfft(v)).
So Σ_b v_b² T_ref = ∫ v² dt (Parseval) and the band values of the signal are sqrt(E_b/T_ref)
with the energies E_b = 2∫_band |V|² df of predict. The acceleration is the spectral derivative
a = irfft(iω · rfft(v)) of the final (faded) velocity, so a = dv/dt exactly for the sampled,
band-limited signal.

Time axis and passage window
----------------------------
t = 0 is the moment the FIRST axle passes the receiver's cross-section (y = 0); axle k passes at
T_k, the last at T_N = (first-to-last axle distance) / v_T. The model's scattered and dynamic
sources act on the track section |y| ≤ L/2 (the excitation points, Hanning window); the
quasi-static part comes from the infinite track. The passage window is

    start = −L/(2 v_T) − t_m,     end ≈ T_N + L/(2 v_T) + r_max / c + t_m

(``end`` rounded up to whole samples): from the first axle t_m before entering the section to
the last axle having left it and its waves having travelled r_max = sqrt(x² + (L/2)²) at
c = 0.9 times the slowest shear-wave velocity of the soil. The margin t_m = max(0.25 s,
50 m / v_T) holds the quasi-static tails. One axle's source window (scattered and dynamic
loads) runs from −L/(2 v_T) − 0.25 s to L/(2 v_T) + r_S/c + 0.25 s (the filter's and the
soil's ringing; r_S = r_max snapped up to 2^(k/2) m, the soil's point-load radii,
:func:`railvib.physics.soil.snapped_radius`, at most 41 % more: passages at nearby distances,
10 and 30 m with r_max = 51 and 58 m, share their lines and the soil's cached integrands on
them), its single-axle window (quasi-static) from ``start`` over L/v_T + r_max/c +
2 t_m, at least to the source window's end. Over the first and last t_m of the passage
window the signal is faded in and out with a raised cosine (it carries only the
quasi-static tails of axles more than L/2 + 50 m away there), so the velocity is continuous,
and it is EXACTLY zero before ``start`` and after ``end`` (and at both); with ``duration``
longer than the window the samples after ``end`` are zero.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..base.finite import check_finite
from ..base.memo import cached
from ..base.validate import check_choice
from ..physics.bands import BandGrid
from ..physics.building._time import LEVEL_FLOOR, TIME_CONSTANTS, time_weighted_level
from ..physics.irregularity import IrregularitySpectra
from ..physics.pulses import ExcitationPoints
from ..physics.soil import snapped_radius
from ..physics.track import Track
from ..physics.vehicle import Vehicle
from .building import building_records
from .case import (
    MAX_SAMPLING_RATE,  # noqa: F401 - the bound of sampling_rate, named here as before
    ArgumentError,
    Case,
    SignalCase,
    signal_case,
    slowest_shear_wave_velocity,
    with_sampling,
)
from .matching import balanced_density, fast_length, few_line_bands, match_bands
from .resources import check_signal, signal_bytes
from .source_lines import (  # noqa: F401 - soil_line_step and source_transfer: named here as before
    SOURCE_LINE_QUADRATURE,
    Arrivals,
    dynamic_density,
    line_statistics,
    soil_frequencies,
    soil_line_step,
    source_lines,
    source_transfer,
)
from .sources import dynamic_sources, grid_transfer, quasi_static

__all__ = [
    "PassageSignal",
    "check_signal_memory",
    "passage_memory",
    "passage_samples",
    "passage_signal",
    "passage_signal_case",
]

#: Ringing time of the track filter and the soil after a source acts, s: the smallest margin
#: t_m of the passage window, and the margin of the source window.
RINGING_TIME = 0.25
#: Zeros after a passage through a building, s: its floors ring down (a mode of ζ = 1 % at
#: 10 Hz decays by e^{−2.5} in 4 s) without wrapping round the filter's FFT.
BUILDING_RINGING = 4.0
#: Distance the train covers in the margin t_m of the passage window, m (quasi-static tails).
MARGIN_DISTANCE = 50.0
#: Wave speed of the travel time r_max / c, as a fraction of the slowest shear-wave velocity.
TRAVEL_SPEED_FRACTION = 0.9
#: Shear-wave velocity assumed when the soil does not say (m/s): a soft soil, a long window.
FALLBACK_SHEAR_WAVE_VELOCITY = 100.0
#: The modulation of a band's dynamic loads is smoothed to a bandwidth of (band width) / this.
ENVELOPE_RESOLUTION = 8.0


@dataclass(frozen=True, kw_only=True)
class PassageSignal:
    """Result of :func:`passage_signal`: one realisation of the ground velocity of a passage.

    All arrays are sampled at ``sampling_rate`` on ``time``; they are read-only.

    Attributes
    ----------
    time : ndarray
        Sample times, s; t = 0 when the first axle passes the receiver, ``time[0] == start``.
    velocity : ndarray
        Vertical ground velocity v(t), m/s (``static + dynamic``).
    acceleration : ndarray
        Vertical ground acceleration dv/dt, m/s² (spectral derivative).
    static, dynamic : ndarray
        The parts of ``velocity`` from the moving static loads (quasi-static and scattered
        pulses) and from the dynamic loads, m/s.
    start, end : float
        Passage window, s: the signal is zero before ``start`` and after ``end``.
    first_axle, last_axle : float
        When the first axle (0 s) and the last axle pass the receiver, s.
    sampling_rate : float
        Samples per second, Hz.
    distance : float
        Receiver distance from the track, m.
    speed : float
        Train speed, m/s.
    settings : dict
        How the signal was made (seed, scatter, filter, window lengths, grid steps, ...).
    floor_velocity : ndarray or None
        With a building: the vertical velocity of the floor centre of ``settings["storey"]``,
        m/s (the ground velocity through the building; the building's ringing after ``end``
        is cut off with the record); None without one.
    floor_acceleration : ndarray or None
        With a building: its time derivative, m/s² (spectral derivative).
    room_pressure_A : ndarray or None
        With a building: the room's A-weighted sound pressure, Pa (a zero-phase signal whose
        spectrum is the diffuse-field estimate of :mod:`railvib.physics.building`).
    room_level_A : ndarray or None
        With a building: L_pA,F(t), the room's A-weighted level with the Fast time weighting,
        dB re 20 µPa (:meth:`room_level` for Slow).
    """

    time: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    static: np.ndarray
    dynamic: np.ndarray
    start: float
    end: float
    first_axle: float
    last_axle: float
    sampling_rate: float
    distance: float
    speed: float
    settings: dict = field(default_factory=dict)
    floor_velocity: np.ndarray | None = None
    floor_acceleration: np.ndarray | None = None
    room_pressure_A: np.ndarray | None = None  # noqa: N815 (the quantity's name, p_A)
    room_level_A: np.ndarray | None = None  # noqa: N815 (the quantity's name, L_pA)

    def room_level(self, weighting: str = "fast") -> np.ndarray:
        """L_pA(t) with the ``"fast"`` (τ = 0.125 s) or ``"slow"`` (τ = 1 s) time weighting,
        dB re 20 µPa (a building's signal only)."""
        if self.room_pressure_A is None:
            raise ValueError("room_level needs a passage signal computed with a building")
        check_choice("weighting", weighting, tuple(TIME_CONSTANTS))
        return time_weighted_level(self.room_pressure_A, self.sampling_rate, weighting)

    @property
    def duration(self) -> float:
        """Length of the passage window ``end - start``, s."""
        return self.end - self.start

    def at(self, t: object) -> tuple[np.ndarray, np.ndarray]:
        """Velocity (m/s) and acceleration (m/s²) at times ``t`` (s), linear between samples.

        Zero before ``start`` and after ``end``; the same value for a time whichever way it was
        reached (no state), so a host's step size cannot change it.
        """
        t = np.asarray(t, dtype=float)
        v = np.interp(t, self.time, self.velocity, left=0.0, right=0.0)
        a = np.interp(t, self.time, self.acceleration, left=0.0, right=0.0)
        outside = (t < self.start) | (t > self.end)
        return np.where(outside, 0.0, v), np.where(outside, 0.0, a)


def passage_signal(
    *,
    speed: float,
    sampling_rate: float = 1024.0,
    duration: float | None = None,
    stiffness_scatter: float | None = None,
    distance: float = 10.0,
    scenario: object | None = None,
    track: Track | None = None,
    soil: object | None = None,
    vehicle: Vehicle | None = None,
    irregularities: IrregularitySpectra | None = None,
    points: ExcitationPoints | None = None,
    wheelset_mass: float | None = None,
    axle_load: float | None = None,
    seed: int | None = 1,
    pulse_filter: str = "track",
    support: str = "continuous",
    grid: BandGrid | None = None,
    unevenness: object = "paper",
    axle_box_acceleration: object = None,
    refinement: float = 1.0,
    building: object = None,
    storey: int = 1,
) -> PassageSignal:
    """Synthesise the vertical ground velocity of one train passage at one receiver.

    The arguments shared with :func:`railvib.predict` mean the same and are checked the same
    way; the module docstring describes the synthesis, its normalisation and the time axis.

    Parameters
    ----------
    speed : float
        Train speed v_T, m/s, at least 1 and subsonic (below 0.85 of the slowest shear-wave
        velocity).
    sampling_rate : float
        Samples per second f_s, Hz, above twice the upper edge of the highest band (563.7 Hz
        for 250 Hz) and at most 100 kHz.
    duration : float, optional
        Length of the returned signal from ``start``, s, at least the passage window (zeros
        after ``end``); default the passage window.
    stiffness_scatter : float or None
        q of formula 24, in [0, 0.95] (None: the track's own, else 0.5, as for
        :func:`railvib.predict`).
    distance : float
        Receiver distance from the track centre line, m, > 0 (one receiver).
    scenario, track, soil, vehicle, irregularities, points, wheelset_mass, axle_load :
        The model, as for :func:`railvib.predict`.
    seed : int or None
        Seed of ``numpy.random.default_rng``: the support realisation, then the phases of the
        dynamic loads. The same seed gives the same signal.
    pulse_filter : {"track", "paper"}
        Axle-pulse filter, as for :func:`railvib.predict`.
    support : {"continuous", "winkler"} or support
        Soil support of the track model, as for :func:`railvib.predict`.
    grid : BandGrid, optional
        The band grid of the dynamic loads' band-smooth shape and of the band range (default
        16 points per band, 1–250 Hz).
    unevenness, axle_box_acceleration :
        The excitation input of the dynamic loads, as for :func:`railvib.predict`.
    refinement : float
        Factor on every quadrature and grid of the numerics, in [0.25, 4], as for
        :func:`railvib.predict`.
    building, storey :
        A building at ``distance`` and its storey, as for :func:`railvib.predict`: adds the
        floor's velocity and the room's A-weighted level.

    Returns
    -------
    PassageSignal
    """
    case = signal_case(locals())  # the parameters above, by name: one value for the case layer
    return passage_signal_case(case)


def passage_signal_case(
    case: SignalCase | Case, *, sampling_rate: float = 1024.0, duration: float | None = None
) -> PassageSignal:
    """The :class:`PassageSignal` of a resolved case (no checks beyond the sampling and the
    estimated memory, :func:`check_signal_memory`).

    Parameters
    ----------
    case : SignalCase or Case
        A :class:`~railvib.engine.case.SignalCase`, or a one-receiver
        :class:`~railvib.engine.case.Case` (e.g. of :func:`railvib.engine.case.fmu_case`) to be
        sampled at ``sampling_rate`` (Hz, checked as by :func:`passage_signal`) over
        ``duration`` (s, default the passage window); its prediction-only options are set to
        their defaults (a signal is one realisation).

    Cached in the one cache (:func:`railvib.clear_caches`) when the seed is an integer.
    """
    if isinstance(case, Case):
        case = with_sampling(case, sampling_rate, duration)
    check_signal_memory(case)
    if not case.reproducible:
        return _passage(case)
    return cached("passage_signal", case, lambda: _passage(case))


def check_signal_memory(signal: SignalCase) -> None:
    """Refuse, before any work, a passage whose estimated memory exceeds the limit
    (:func:`railvib.engine.resources.check_signal`: its record, its source lines)."""
    check_signal(signal.case, sampling_rate=signal.sampling_rate, **_memory_sizes(signal))


def passage_memory(signal: SignalCase) -> float:
    """The a-priori bound of the peak memory of the passage ``signal``, bytes
    (:func:`railvib.engine.resources.signal_bytes`)."""
    return signal_bytes(signal.case, **_memory_sizes(signal))


def passage_samples(signal: SignalCase) -> int:
    """The number of samples of the passage ``signal`` (of its ``velocity``)."""
    return _windows(signal).n_out


def _memory_sizes(signal: SignalCase) -> dict:
    """What a passage's memory grows with: its record and output lengths (samples), the
    frequencies of the soil's work on its source lines and that work's quadrature."""
    w = _windows(signal)
    f_source = _lines(w.n_source, w.fs, w.f_top)
    case = signal.case
    return {
        "record": w.n_window,
        "output": w.n_out,
        "source_frequencies": soil_frequencies(
            case.soil, case.distances, f_source, case.points, case.numerics
        ),
        "quadrature": case.numerics.source_lines,
    }


@dataclass(frozen=True)
class _Windows:
    """The windows of a passage signal (module docstring, "Time axis and passage window")."""

    fs: float
    f_top: float
    start: float
    end: float
    margin: float
    travel: float
    arrivals: np.ndarray
    n_source: int
    n_axle: int
    n_window: int
    n_out: int
    offset: int

    @property
    def source_start(self) -> float:
        return self.start + self.offset / self.fs


def _check_signal(case: Case, w: _Windows, time: np.ndarray, **parts: np.ndarray) -> None:
    """Raise :class:`railvib.base.finite.NonFiniteResult` naming the part, the case and the
    times (s) where a part of the signal is NaN or inf."""
    for name, values in parts.items():
        check_finite(
            f"PassageSignal.{name}",
            values,
            case=case.description,
            axes=(("time", time[: w.n_window], "s"),),
        )


def _windows(signal: SignalCase) -> _Windows:
    case, fs = signal.case, signal.sampling_rate
    speed, x = case.speed, case.distance[0]
    slowest = slowest_shear_wave_velocity(case.soil) or FALLBACK_SHEAR_WAVE_VELOCITY
    half = 0.5 * case.points.length
    r_max = float(np.hypot(x, half))
    travel = r_max / (TRAVEL_SPEED_FRACTION * slowest)
    source_travel = snapped_radius(r_max) / (TRAVEL_SPEED_FRACTION * slowest)
    margin = max(RINGING_TIME, MARGIN_DISTANCE / speed)
    start = -half / speed - margin
    arrivals = case.vehicle.axle_offsets / speed
    n_source = fast_length(
        int(np.ceil((2.0 * half / speed + source_travel + 2 * RINGING_TIME) * fs))
    )
    offset = int(round((margin - RINGING_TIME) * fs))
    n_axle = int(np.ceil((2.0 * half / speed + travel + 2.0 * margin) * fs))
    n_axle = fast_length(max(n_axle, offset + n_source))
    n_window = n_axle + int(np.ceil(arrivals[-1] * fs))
    n_out = n_window
    if signal.duration is not None:
        if signal.duration * fs < n_window - 1e-9:
            raise ArgumentError(
                f"duration must be at least the passage window {n_window / fs:.6g} s, "
                f"got {signal.duration!r}",
                argument="duration",
                value=signal.duration,
                allowed=f"[{n_window / fs:.6g}, inf) s",
            )
        n_out = int(round(signal.duration * fs))
    return _Windows(
        fs=fs,
        f_top=float(case.grid.edges[1][-1]),
        start=start,
        end=start + (n_window - 1) / fs,
        margin=margin,
        travel=travel,
        arrivals=arrivals,
        n_source=n_source,
        n_axle=n_axle,
        n_window=n_window,
        n_out=n_out,
        offset=offset,
    )


def _passage(signal: SignalCase) -> PassageSignal:
    """Synthesise the passage (module docstring, "Synthesis", steps 1–4)."""
    case = signal.case
    w = _windows(signal)
    rng = np.random.default_rng(case.seed)
    # the dynamic loads' tables on the band grid first: no array of the lines exists meanwhile
    dynamic = dynamic_sources(case, grid_transfer(case))
    target = dynamic.band_energy(case.grid, case.vehicle, case.speed)[0]
    check_finite(
        "PassageSignal: the dynamic loads' band energy",
        target,
        case=case.description,
        axes=(("band centre", case.grid.centres, "Hz"),),
    )
    v_static_1, f_source, arrivals = _single_axle_static(case, w, dynamic, rng)
    fine = _fine_grid(w)
    source_window = w.n_source / w.fs
    arrivals.density = balanced_density(
        arrivals.density, f_source, source_window, fine[1], fine[2], case.grid, target
    )
    few = few_line_bands(case.grid, source_window)
    segment, parts = _single_axle_dynamic(arrivals, case, f_source, rng, w, keep=few)
    v_dynamic_1 = np.zeros(w.n_axle)
    v_dynamic_1[w.offset : w.offset + w.n_source] = segment
    static, dynamic_part, gains, n_fft = _train(
        w, v_static_1, v_dynamic_1, case.grid, target, fine, parts
    )
    velocity = static + dynamic_part
    n_diff = fast_length(w.n_window + 1)
    spectrum = np.fft.rfft(velocity, n=n_diff)
    omega = 2.0 * np.pi * np.fft.rfftfreq(n_diff, 1.0 / w.fs)
    acceleration = np.fft.irfft(1j * omega * spectrum, n=n_diff)[: w.n_window]

    def padded(values: np.ndarray, silence: float) -> np.ndarray:
        out = np.full(w.n_out, silence)
        out[: w.n_window] = values
        out.setflags(write=False)
        return out

    time = w.start + np.arange(w.n_out) / w.fs
    time.setflags(write=False)
    parts = {"velocity": velocity, "acceleration": acceleration, "static": static}
    parts["dynamic"] = dynamic_part
    if case.building is not None:  # the floor's and the room's records
        parts.update(building_records(case, velocity, w.fs, int(np.ceil(BUILDING_RINGING * w.fs))))
    _check_signal(case, w, time, **parts)
    silence = {"room_level_A": LEVEL_FLOOR}  # a level's silence is not 0 dB
    records = {name: padded(values, silence.get(name, 0.0)) for name, values in parts.items()}
    return PassageSignal(
        time=time,
        start=w.start,
        end=w.end,
        first_axle=0.0,
        last_axle=float(w.arrivals[-1]),
        sampling_rate=w.fs,
        distance=case.distance[0],
        speed=case.speed,
        settings=_settings(case, w, f_source, n_fft, gains),
        **records,
    )


def _settings(case: Case, w: _Windows, f_source: np.ndarray, n_fft: int, gains) -> dict:
    return {
        "seed": case.seed,
        "stiffness_scatter": case.stiffness_scatter,
        "pulse_filter": case.pulse_filter,
        "support": case.support_label,
        "track": case.track.name,
        "axle_load": case.vehicle.axle_load,
        "wheelset_mass": case.vehicle.wheelset_mass,
        "axle_count": case.vehicle.axle_count,
        "margin": w.margin,
        "travel_time": w.travel,
        "single_axle_window": w.n_axle / w.fs,
        "source_window": w.n_source / w.fs,
        "source_start": w.source_start,
        "source_lines": int(f_source.size),
        "line_spacing": w.fs / w.n_source,
        "fine_line_spacing": w.fs / n_fft,
        "f_max": w.f_top,
        "points_per_band": case.grid.points_per_band,
        "refinement": case.refinement,
        "dynamic_band_gains": tuple(float(g) for g in gains),
    }


def _single_axle_static(case: Case, w: _Windows, dynamic, rng: np.random.Generator):
    """One axle's static loads over the single-axle window: the quasi-static part on its lines,
    the scattered pulses of one random support on the shorter source window inside it (they
    need H_S on every line: :func:`.source_lines.source_lines`, which also collects the dynamic
    loads' arrivals). Returns the samples, the source lines and the arrivals."""
    fs, x = w.fs, case.distances
    f_axle = _lines(w.n_axle, fs, w.f_top)
    spectrum = quasi_static(case, x, f_axle, statistics=line_statistics(case, f_axle))[0][0]
    v_static_1 = _synthesise(spectrum * np.exp(2j * np.pi * f_axle * w.start), w.n_axle, fs)
    f_source = _lines(w.n_source, fs, w.f_top)
    scattered, arrivals = source_lines(case, f_source, dynamic, rng)
    if scattered is not None:
        shifted = scattered * np.exp(2j * np.pi * f_source * w.source_start)
        v_static_1[w.offset : w.offset + w.n_source] += _synthesise(shifted, w.n_source, fs)
    return v_static_1, f_source, arrivals


def _fine_grid(w: _Windows) -> tuple[int, np.ndarray, np.ndarray]:
    """The whole passage's FFT length, its lines (Hz) and the axle sequence X on them."""
    n_fft = fast_length(w.n_window)
    f_fine = np.fft.rfftfreq(n_fft, 1.0 / w.fs)
    return n_fft, f_fine, _axle_sequence(f_fine, w.arrivals)


def _train(w: _Windows, v_static_1, v_dynamic_1, grid: BandGrid, target, fine, band_parts):
    """The train: v(t) = Σ_k v_1(t − T_k), exact fractional delays on the fine grid ``fine``
    (:func:`_fine_grid`), and the dynamic part matched to predict's band energies (the
    single-axle ``band_parts`` of the few-line bands scaled as a whole). Returns
    (static, dynamic, gains, n_fft)."""
    fs = w.fs
    n_fft, f_fine, sequence = fine
    parts = np.stack([v_static_1, v_dynamic_1])
    spectra = np.fft.rfft(parts, n=n_fft, axis=-1) * sequence
    fade = _fade(w.n_window, int(round(w.margin * fs)))
    few = sorted(band_parts)
    placed = np.zeros((len(few), w.offset + w.n_source))
    for row, b in enumerate(few):
        placed[row, w.offset :] = band_parts[b]
    part_spectra = np.fft.rfft(placed, n=n_fft, axis=-1) * sequence
    matched = match_bands(spectra[1], f_fine, grid, target, fade, fs, (few, part_spectra))
    spectra[1], gains = matched
    trains = np.fft.irfft(spectra, n=n_fft, axis=-1)[:, : w.n_window] * fade
    return trains[0], trains[1], gains, n_fft


#: A fine grid of at least this many lines takes the axle-sequence spectrum from blocks of
#: ``SEQUENCE_BLOCK`` lines (:func:`_axle_sequence`; a record of 128 s and more at 1024 Hz).
SEQUENCE_BLOCKED_LINES = 2**16
SEQUENCE_BLOCK = 512


def _axle_sequence(f: np.ndarray, arrivals: np.ndarray) -> np.ndarray:
    """X(f) = Σ_k exp(−i2πf T_k) on the equally spaced lines f = n·df (n = 0, 1, ...).

    Axle by axle, one exponential per line and axle; on a long record's fine grid (at least
    ``SEQUENCE_BLOCKED_LINES`` lines: 228 000 at 1 m/s, 40 axles) instead the phasor of each
    block's first line times that of the line within the block, summed over the axles by one
    matrix product: the same to rounding, within 1e-10 of the largest |X| (the number of axles)
    at 1 m/s, whose largest phase 2πf T_k (8e5 rad) is itself rounded by 1e-10 rad.
    """
    if f.size < SEQUENCE_BLOCKED_LINES:
        sequence = np.zeros(f.size, dtype=complex)
        for arrival in arrivals:  # axle by axle: no (lines x axles) temporary
            sequence += np.exp(-2j * np.pi * f * arrival)
        return sequence
    df = f[1] - f[0]
    blocks = -(-f.size // SEQUENCE_BLOCK)
    first = np.exp(
        -2j * np.pi * (f[0] + df * SEQUENCE_BLOCK * np.arange(blocks))[:, None] * arrivals
    )
    within = np.exp(-2j * np.pi * (df * np.arange(SEQUENCE_BLOCK))[:, None] * arrivals)
    return (first @ within.T).ravel()[: f.size]


def _synthesise(spectrum: np.ndarray, n: int, fs: float) -> np.ndarray:
    """Samples f_s · irfft of the lines 1 … len(spectrum) of a period n / f_s (line 0 zero)."""
    lines = np.zeros(n // 2 + 1, dtype=complex)
    lines[1 : spectrum.size + 1] = spectrum
    return fs * np.fft.irfft(lines, n=n)


def _fade(n: int, m: int) -> np.ndarray:
    """1 inside, raised-cosine ramps over the first and last m samples, 0 at both ends."""
    window = np.ones(n)
    if m > 0:
        m = min(m, n // 2)
        ramp = 0.5 - 0.5 * np.cos(np.pi * np.arange(m) / m)
        window[:m] = ramp
        window[n - m :] = ramp[::-1]
    return window


def _lines(n: int, fs: float, f_top: float) -> np.ndarray:
    """Frequencies n'/T of a window of n samples at f_s, from 1/T up to ``f_top``, Hz."""
    f = np.arange(1, n // 2 + 1) * (fs / n)
    return f[f <= f_top]


def _single_axle_dynamic(arrivals: Arrivals, case: Case, f, rng, w: _Windows, keep=()):
    """One axle's dynamic-load velocity over its source window (w.n_source samples from
    w.source_start), and the parts of the bands ``keep`` (a dict band -> samples, included in
    the velocity). ``arrivals`` holds the density of the window's lines ``f`` and its bands'
    arrivals.
    """
    points, speed, grid = case.points, case.speed, case.grid
    n, fs, start = w.n_source, w.fs, w.source_start
    parts = {}
    density, band = arrivals.density, arrivals.band
    phases = np.exp(2j * np.pi * rng.uniform(0.0, 1.0, size=f.size))
    lines = np.sqrt(density) * phases * np.exp(2j * np.pi * f * start)

    # envelope of each band: when the energy arrives (predict's G, term by term)
    t = start + np.arange(n) / fs
    passing = points.positions / speed
    nu = np.fft.rfftfreq(n, 1.0 / fs)
    signal = np.zeros(n)
    inside = density > 0.0
    for b in np.unique(band[inside]):
        members = inside & (band == b)
        energy = arrivals.energy[b]
        if not np.any(energy > 0.0):
            continue
        group = arrivals.moment[b] / np.where(energy > 0.0, energy, 1.0)
        order = np.argsort(passing + group)
        envelope = np.interp(t, (passing + group)[order], energy[order], left=0.0, right=0.0)
        # the modulation, smoothed to a bandwidth well inside the band (Gaussian, sigma =
        # width / ENVELOPE_RESOLUTION): a modulation as sharp as the sleeper passage would carry
        # the strong high bands' energy into the weak low ones
        sigma = grid.widths[b] / ENVELOPE_RESOLUTION
        spectrum = np.fft.rfft(np.sqrt(envelope)) * np.exp(-0.5 * (nu / sigma) ** 2)
        modulation = np.maximum(np.fft.irfft(spectrum, n=n), 0.0)
        mean_square = np.mean(modulation**2)
        if mean_square <= 0.0:
            continue
        noise = _synthesise(np.where(members, lines, 0.0), n, fs)
        part = noise * modulation / np.sqrt(mean_square)
        if b in keep:
            parts[int(b)] = part
        signal += part
    return signal, parts
