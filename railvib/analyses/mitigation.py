"""Insertion loss of a measure at the track, computed through the whole chain (issue 32).

:func:`insertion_loss` predicts the same passage twice, on a reference track and on the
mitigated one (an under-sleeper pad, an under-ballast mat, a slab track, a floating slab: any
:class:`~railvib.physics.track.Track`), and compares them at the receivers:

- per one-third-octave band and distance the insertion loss ``IL = 20 lg(v_reference /
  v_mitigated)`` (positive: a reduction) of the total, of its dynamic part and of its static part
  (the quasi-static response and the scattered axle pulses), from :func:`railvib.predict`;
- the overall effect on DIN 4150-2's KB_Fmax and on the FTA's VdB_max, from one passage signal
  (:func:`railvib.passage_signal`, the same seed) per track and distance;
- the measure's tuned frequency f0 (:attr:`railvib.physics.track.Track.tuned_frequency`) and its
  largest amplification ``max(0, −min IL)`` with its band;
- with a ``building``: the IL on the floor of ``storey`` per band and the change of the room's
  L_pA,max (Fast).

Nothing is looked up: each track's whole chain is computed anew, the vehicle–track interaction
(its dynamic loads), the track's force transfer to the soil and its filters of the static loads
and of the scattered pulses, with the excitation points and irregularities the track brings
(:func:`railvib.physics.track_types.track_excitation`). The soil's tables are shared by tracks of
the same width (railvib's one cache), and a second call is served from the cache.

A band whose velocity lies below 1e-12 of the reference's largest band (240 dB down) counts at
that floor, so that a part a measure removes entirely gives a large, finite IL.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from ..base.memo import CACHE, cached
from ..base.progress import Progress, progress_function
from ..base.validate import ArgumentError
from ..engine.predict import Prediction, predict
from ..engine.signal import passage_signal
from ..io.models import Scenario, load_scenario, load_soil, load_track, track_path
from ..physics.track import Track
from .assess import kb_fmax, vdb_max

__all__ = ["LEVEL_FLOOR", "InsertionLoss", "insertion_loss", "resolve_track"]

#: A band below this fraction of the reference's largest band counts at it (240 dB down).
LEVEL_FLOOR = 1e-12


@dataclass(frozen=True, kw_only=True)
class InsertionLoss:
    """Result of :func:`insertion_loss`: a measure against its reference, SI units, dB.

    Arrays over distances have shape (n_x, n_bands) or (n_x,).

    Attributes
    ----------
    reference, measure : str
        The two tracks' names.
    band_centres, nominal_centres : ndarray
        Exact and nominal band centres, Hz, (n_bands,).
    distance : ndarray
        Receiver distances, m, (n_x,).
    speed : float
        Train speed, m/s.
    total, dynamic, static : ndarray
        IL = 20 lg(v_reference / v_mitigated) per band, dB (positive: a reduction).
    tuned_frequency : float or None
        The measure's tuned frequency f0 = sqrt(k'/m')/2π over a rigid base, Hz (None for a
        measure without an isolator).
    max_amplification : ndarray
        The largest amplification max(0, −min IL) of the total over the bands, dB, (n_x,).
    amplification_band : ndarray
        The nominal centre of the band of the smallest IL, Hz, (n_x,).
    kb_fmax_reference, kb_fmax : ndarray
        DIN 4150-2 KB_Fmax of one passage (the same seed) on each track, 1, (n_x,).
    vdb_max_reference, vdb_max : ndarray
        FTA VdB_max of those passages, dB re 1 µin/s, (n_x,).
    floor : ndarray or None
        With a building: the IL on the floor of the storey per band, dB.
    kb_fmax_floor_reference, kb_fmax_floor : ndarray or None
        With a building: KB_Fmax on that floor, 1.
    lpa_max_reference, lpa_max : ndarray or None
        With a building: the room's L_pA,max (Fast), dB(A).
    settings : dict
        Scenario, soil, seed, scatter q of each track, building and storey.
    """

    reference: str
    measure: str
    band_centres: np.ndarray
    nominal_centres: np.ndarray
    distance: np.ndarray
    speed: float
    total: np.ndarray
    dynamic: np.ndarray
    static: np.ndarray
    tuned_frequency: float | None
    max_amplification: np.ndarray
    amplification_band: np.ndarray
    kb_fmax_reference: np.ndarray
    kb_fmax: np.ndarray
    vdb_max_reference: np.ndarray
    vdb_max: np.ndarray
    floor: np.ndarray | None = None
    kb_fmax_floor_reference: np.ndarray | None = None
    kb_fmax_floor: np.ndarray | None = None
    lpa_max_reference: np.ndarray | None = None
    lpa_max: np.ndarray | None = None
    settings: dict = field(default_factory=dict)

    @property
    def kb_fmax_change(self) -> np.ndarray:
        """20 lg(KB_Fmax,reference / KB_Fmax), dB (positive: a reduction), (n_x,)."""
        return _level_difference(self.kb_fmax_reference, self.kb_fmax)

    @property
    def vdb_max_change(self) -> np.ndarray:
        """VdB_max,reference − VdB_max, dB (positive: a reduction), (n_x,)."""
        return self.vdb_max_reference - self.vdb_max

    @property
    def lpa_max_change(self) -> np.ndarray | None:
        """L_pA,max,reference − L_pA,max, dB (positive: a reduction), (n_x,); None without a
        building."""
        if self.lpa_max is None:
            return None
        return self.lpa_max_reference - self.lpa_max


def resolve_track(track: object, *, name: str = "track") -> Track:
    """A :class:`Track`: a Track itself, a name in ``models/tracks``, or a track file's path."""
    if isinstance(track, Track):
        return track
    if isinstance(track, str | os.PathLike):
        path = track_path(track)  # read once per contents of the file (railvib's one cache)
        key = ("track file", str(path.resolve()), path.read_bytes())
        return CACHE.get_or_compute(key, lambda: load_track(path))
    raise ArgumentError(
        f"{name} must be a Track, a name in models/tracks or the path of a track file, "
        f"got {type(track).__name__}",
        argument=name,
        value=track,
        allowed="a Track, a track name or a track file",
    )


def insertion_loss(
    reference: object,
    mitigated: object,
    *,
    scenario: object = "standard",
    soil: object = None,
    speed: float | None = None,
    distance: object = None,
    stiffness_scatter: float | None = None,
    seed: int = 1,
    building: object = None,
    storey: int = 1,
    sampling_rate: float = 1024.0,
    progress: bool | Progress = False,
) -> InsertionLoss:
    """The insertion loss of the track ``mitigated`` against ``reference`` at the receivers.

    Parameters
    ----------
    reference, mitigated : Track, str or os.PathLike
        The two tracks: Track objects, names in ``models/tracks``
        (``railvib.list_models()["tracks"]``) or paths of track files.
    scenario : str or Scenario
        The scenario (soil, train, irregularities, speeds, distances), a name in
        ``models/scenarios`` or a Scenario; default ``"standard"``.
    soil : str, os.PathLike or soil, optional
        A soil instead of the scenario's (a name in ``models/soils``, a soil file, a soil).
    speed : float, optional
        Train speed, m/s (default: the scenario's highest), subsonic for the soil.
    distance : float or array_like, optional
        Receiver distances, m, > 0 (default: the scenario's).
    stiffness_scatter : float, optional
        q of formula 24 for both tracks; None (default): each track's own, else 0.5.
    seed : int
        Seed of the passage signals behind KB_Fmax and VdB_max (the same for both tracks).
    building : str, os.PathLike or Building, optional
        A building at each distance: adds the floor's IL per band, KB_Fmax on the floor and the
        room's L_pA,max.
    storey : int
        The building's storey.
    sampling_rate : float
        Samples per second of the passage signals, Hz.
    progress : bool or callable
        Report progress (True: a bar on stderr).

    Returns
    -------
    InsertionLoss

    Raises
    ------
    ArgumentError
        For a refused argument (named, with its value and range), as by :func:`railvib.predict`.
    """
    report = progress_function(progress)
    tracks = (resolve_track(reference, name="reference"), resolve_track(mitigated, name="track"))
    common = _common_arguments(scenario, soil, speed, distance)
    common.update(stiffness_scatter=stiffness_scatter, building=building, storey=storey)

    def compute() -> InsertionLoss:
        predictions = []
        for i, track in enumerate(tracks):
            report(0.25 * i, f"prediction on {track.name}")
            predictions.append(predict(track=track, **common))
        signals = _passage_values(tracks, common, seed, sampling_rate, report)
        return _result(tracks, predictions, signals, common, seed)

    key = tuple((name, _plain(value)) for name, value in common.items())
    result = cached("insertion_loss", (tracks, key, seed, sampling_rate), compute)
    report(1.0, "done")
    return result


def _plain(value: object) -> object:
    """An argument as a key of the cache: an array as a tuple (anything unhashable: the
    result is computed and not cached, railvib.base.memo.cached)."""
    return tuple(value.tolist()) if isinstance(value, np.ndarray) else value


def _common_arguments(scenario, soil, speed, distance) -> dict:
    """predict's scenario, soil, speed and distances (the scenario's where not given)."""
    loaded = load_scenario(scenario) if isinstance(scenario, str) else scenario
    if not isinstance(loaded, Scenario):
        raise ArgumentError(
            f"scenario must be a scenario name or a Scenario, got {type(scenario).__name__}",
            argument="scenario",
            value=scenario,
            allowed="a name in models/scenarios or a Scenario",
        )
    if isinstance(soil, str | os.PathLike):
        soil = load_soil(soil)
    speed = max(loaded.speeds) if speed is None else speed
    x = np.array(loaded.distances if distance is None else distance, dtype=float).ravel()
    return {"scenario": loaded, "soil": soil, "speed": speed, "distance": x}


def _passage_values(tracks, common: dict, seed, sampling_rate, report) -> dict:
    """KB_Fmax and VdB_max (and on the floor: KB_Fmax, L_pA,max) of one passage per track and
    distance, arrays (2, n_x) under their names."""
    values: dict[str, list] = {}
    distances = common["distance"]
    for i, track in enumerate(tracks):
        rows: dict[str, list] = {}
        for j, x in enumerate(distances):
            report(0.5 + 0.25 * (i + j / distances.size), f"passage on {track.name} at {x:g} m")
            arguments = {**common, "distance": float(x)}
            signal = passage_signal(
                track=track, seed=seed, sampling_rate=sampling_rate, **arguments
            )
            for name, value in _signal_values(signal).items():
                rows.setdefault(name, []).append(value)
        for name, row in rows.items():
            values.setdefault(name, []).append(row)
    return {name: np.array(rows, dtype=float) for name, rows in values.items()}


def _signal_values(signal) -> dict[str, float]:
    rate = signal.sampling_rate
    values = {
        "kb_fmax": float(kb_fmax(signal.velocity, rate)),
        "vdb_max": float(vdb_max(signal.velocity, rate)),
    }
    if signal.floor_velocity is not None:
        values["kb_fmax_floor"] = float(kb_fmax(signal.floor_velocity, rate))
        values["lpa_max"] = float(np.max(signal.room_level_A))
    return values


def band_insertion_loss(reference: np.ndarray, mitigated: np.ndarray, floor: np.ndarray):
    """20 lg(reference / mitigated) per band, each counted at least at ``floor`` (m/s,
    broadcast against them), dB."""
    return 20.0 * np.log10(np.maximum(reference, floor) / np.maximum(mitigated, floor))


def _level_difference(reference: np.ndarray, mitigated: np.ndarray) -> np.ndarray:
    """20 lg(reference / mitigated) of positive values (a zero counted at 1e-12 of the other)."""
    floor = LEVEL_FLOOR * np.maximum(reference, mitigated)
    return band_insertion_loss(reference, mitigated, np.maximum(floor, np.finfo(float).tiny))


def _result(tracks, predictions: list[Prediction], signals: dict, common: dict, seed):
    ref, mit = predictions
    totals = np.atleast_2d(ref.total)
    floor = LEVEL_FLOOR * np.max(totals, axis=-1, keepdims=True)
    floor = np.maximum(floor, np.finfo(float).tiny)

    def il(attribute: str) -> np.ndarray:
        values = (np.atleast_2d(getattr(p, attribute)) for p in predictions)
        return band_insertion_loss(*values, floor)

    total = il("total")
    lowest = np.argmin(total, axis=-1)
    building = {}
    if ref.floor is not None:
        building = {
            "floor": band_insertion_loss(np.atleast_2d(ref.floor), np.atleast_2d(mit.floor), floor),
            "kb_fmax_floor_reference": signals["kb_fmax_floor"][0],
            "kb_fmax_floor": signals["kb_fmax_floor"][1],
            "lpa_max_reference": signals["lpa_max"][0],
            "lpa_max": signals["lpa_max"][1],
        }
    return InsertionLoss(
        reference=tracks[0].name,
        measure=tracks[1].name,
        band_centres=ref.band_centres,
        nominal_centres=ref.nominal_centres,
        distance=common["distance"],
        speed=ref.speed,
        total=total,
        dynamic=il("dynamic"),
        static=il("static"),
        tuned_frequency=tracks[1].tuned_frequency,
        max_amplification=np.maximum(0.0, -np.min(total, axis=-1)),
        amplification_band=ref.nominal_centres[lowest],
        kb_fmax_reference=signals["kb_fmax"][0],
        kb_fmax=signals["kb_fmax"][1],
        vdb_max_reference=signals["vdb_max"][0],
        vdb_max=signals["vdb_max"][1],
        settings=_settings(tracks, predictions, common, seed),
        **building,
    )


def _settings(tracks, predictions, common: dict, seed) -> dict:
    scenario = common["scenario"]
    settings = {
        "scenario": scenario.name,
        "soil": "the scenario's" if common["soil"] is None else repr(common["soil"]),
        "seed": seed,
        "stiffness_scatter": {
            "reference": predictions[0].settings["stiffness_scatter"],
            "measure": predictions[1].settings["stiffness_scatter"],
        },
        "support_spacing": {
            "reference": tracks[0].sleeper_spacing,
            "measure": tracks[1].sleeper_spacing,
        },
        "width": {"reference": tracks[0].width, "measure": tracks[1].width},
    }
    if "building" in predictions[0].settings:
        settings["building"] = predictions[0].settings["building"]
        settings["storey"] = predictions[0].settings["storey"]
    return settings
