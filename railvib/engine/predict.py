"""The one call: ground vibration of a train passage as one-third-octave band spectra.

:func:`predict` combines every source of the paper for one train speed, stiffness scatter and a
set of distances:

- **static** loads (§3.5): the quasi-static response of the moving axle loads and the scattered
  axle pulses on a randomly varying support (:mod:`railvib.physics.pulses`);
- **dynamic** loads (§3.2–3.4, §5.1): the irregularity spectra of
:mod:`railvib.physics.irregularity`
  through the track filters H_sT, H_kT and the vehicle–track transfer functions H_V, H_V*, to the
  soil through H_T, and from the moving load points to the receiver;
- the whole train through the exact axle-sequence spectrum |X(f)|² (formula 22).

Band values are rms velocities over the reference time T_ref (2 s, :mod:`railvib.physics.bands`),
and ``total`` is the energy sum of ``static`` and ``dynamic`` (the two are uncorrelated).

Dynamic loads, in the band normalisation of railvib: an irregularity of band amplitude s_b
makes a stationary axle force of band rms F_b = s_b · sqrt(<|H|²>_b); moving at v_T over the
excitation points (spacing dy, Hanning window), it leaves the receiver the energy
``E_b = F_b² <|H_T|² G |X|²>_b`` with ``G(x, f) = (dy / v_T) Σ_j h_j² |ω H_S(x, y_j, ω)|²``.
All axles see the same track irregularities, so their loads are coherent with the delays of the
axle sequence. The paper normalises its train-load transfer function differently (speed
independent, Fig. 9c–d); railvib keeps one normalisation for static and dynamic loads so the two
can be compared (docs/theory/modelling.md, "Modelling choices").
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..base.finite import check_finite
from ..base.memo import cached
from ..base.progress import Progress, progress_function
from ..physics.bands import BandGrid
from ..physics.irregularity import IrregularitySpectra
from ..physics.passage import train_band_integrals
from ..physics.pulses import (
    ExcitationPoints,
    FilterTable,
    scattered_energy_density,
    scattered_realisations,
)
from ..physics.track import Track
from ..physics.vehicle import Vehicle
from .building import building_bands, building_weights
from .case import SUBSONIC_FRACTION, Case, prediction_case, speed_limit
from .sources import (
    TRACK_POINTS_PER_BAND,
    dynamic_sources,
    dynamic_transfers,
    filter_function,
    grid_transfer,
    moving_point_weights,
    quasi_static,
)

__all__ = [
    "SUBSONIC_FRACTION",
    "TRACK_POINTS_PER_BAND",
    "Prediction",
    "dynamic_transfers",
    "moving_point_weights",
    "predict",
    "predict_case",
    "speed_limit",
]


@dataclass(frozen=True, kw_only=True)
class Prediction:
    """Result of :func:`predict`: one-third-octave band spectra, SI units.

    Arrays over distances have shape (n_x, n_bands), or (n_bands,) when ``distance`` was a
    scalar.

    Attributes
    ----------
    band_centres : ndarray
        Exact band centre frequencies, Hz.
    nominal_centres : ndarray
        Nominal band labels, Hz (1, 1.25, …, 250).
    distance : ndarray
        Distances from the track, m.
    speed : float
        Train speed, m/s.
    total, static, dynamic : ndarray
        Band rms velocity, m/s: total = energy sum of static and dynamic.
    quasi_static, scattered : ndarray
        The two parts of ``static``, m/s: the regular-track response with the mean filter, and
        the scattered axle pulses. ``static² = quasi_static² + scattered²`` holds exactly for
        the expectation; for the stochastic simulation ``static`` is the realisation average of
        the whole response (the paper's result) and ``scattered`` that of the scattered part
        alone, so the identity holds up to the simulation's noise in the cross term.
    dynamic_load : ndarray
        Dynamic axle load F_T per band (force on the rail), N, shape (n_bands,).
    dynamic_load_components : dict
        Dynamic axle load per irregularity type, N.
    settings : dict
        What was computed, and how (method, realisations, seed, filter, reference time, ...).
    foundation, floor : ndarray or None
        With a building: the band rms velocity of its foundation and of the floor centre of
        ``settings["storey"]`` (the total: static and dynamic), m/s; None without one.
    noise : ndarray or None
        With a building: the room's ground-borne noise per band, L_p in dB re 20 µPa (the
        diffuse-field estimate from the floor's mean-square velocity).
    noise_A : float or ndarray or None
        With a building: the room's A-weighted level L_pA, dB(A), per distance.
    """

    band_centres: np.ndarray
    nominal_centres: np.ndarray
    distance: np.ndarray
    speed: float
    total: np.ndarray
    static: np.ndarray
    dynamic: np.ndarray
    quasi_static: np.ndarray
    scattered: np.ndarray
    dynamic_load: np.ndarray
    dynamic_load_components: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    foundation: np.ndarray | None = None
    floor: np.ndarray | None = None
    noise: np.ndarray | None = None
    noise_A: object = None  # noqa: N815 (the quantity's name, L_pA)

    @property
    def v_rms(self) -> np.ndarray:
        """rms velocity over all bands (energy sum of ``total``), m/s."""
        return np.sqrt(np.sum(self.total**2, axis=-1))

    def table(self) -> str:
        """A plain-text band table (one block per distance)."""
        totals = np.atleast_2d(self.total)
        statics = np.atleast_2d(self.static)
        dynamics = np.atleast_2d(self.dynamic)
        lines = []
        for i, x in enumerate(np.atleast_1d(self.distance)):
            lines.append(f"distance {x:g} m, train speed {self.speed * 3.6:g} km/h")
            lines.append(
                f"{'f / Hz':>8} {'v_total / (m/s)':>16} {'v_static / (m/s)':>17} "
                f"{'v_dynamic / (m/s)':>18} {'F_dynamic / N':>14}"
            )
            for j, fc in enumerate(self.nominal_centres):
                lines.append(
                    f"{fc:8g} {totals[i, j]:16.4e} {statics[i, j]:17.4e} "
                    f"{dynamics[i, j]:18.4e} {self.dynamic_load[j]:14.4e}"
                )
            lines.append(f"{'rms':>8} {np.sqrt(np.sum(totals[i] ** 2)):16.4e}")
        return "\n".join(lines)


def predict(
    *,
    speed: float,
    stiffness_scatter: float | None = None,
    distance: object = 10.0,
    scenario: object | None = None,
    track: Track | None = None,
    soil: object | None = None,
    vehicle: Vehicle | None = None,
    irregularities: IrregularitySpectra | None = None,
    points: ExcitationPoints | None = None,
    wheelset_mass: float | None = None,
    axle_load: float | None = None,
    method: str = "expectation",
    realisations: int = 100,
    seed: int | None = 1,
    pulse_filter: str = "track",
    support: str = "continuous",
    reference_time: float = 2.0,
    grid: BandGrid | None = None,
    progress: bool | Progress = False,
    unevenness: object = "paper",
    axle_box_acceleration: object = None,
    refinement: float = 1.0,
    building: object = None,
    storey: int = 1,
) -> Prediction:
    """Predict the ground vibration of a train passage in one-third-octave bands.

    Parameters
    ----------
    speed : float
        Train speed v_T, m/s, at least 1 (the FMU's lowest train_speed) and below 0.85 of the
        slowest shear-wave velocity of the soil (the moving loads must be subsonic).
    stiffness_scatter : float or None
        q of formula 24, 1, in [0, 0.95]: support stiffness k_0 (1 + q·rand), rand ~ U(−1, 1);
        None: the track's own (``track.excitation.stiffness_scatter``, a track file's
        ``[excitation]``) if it has one, else 0.5.
    distance : float or array_like
        Distances x of the receivers from the track centre line, m, > 0.
    scenario : Scenario or str, optional
        A named parameter set (``railvib.load_scenario``) supplying track, soil, vehicle,
        irregularities and excitation points; explicit arguments override its parts.
    track, soil, vehicle, irregularities, points : optional
        The parts (see :mod:`railvib.physics.track`, :mod:`railvib.physics.soil`,
        :mod:`railvib.physics.vehicle`,
        :mod:`railvib.physics.irregularity`, :class:`railvib.physics.pulses.ExcitationPoints`).
        Irregularities and points not given explicitly (a scenario's, or the defaults) follow
        the track: its support spacing (``track.sleeper_spacing``) and what its excitation sets
        (:func:`railvib.physics.track_types.track_excitation`).
    wheelset_mass : float, optional
        Overrides the vehicle's unsprung mass per axle, kg.
    axle_load : float, optional
        Overrides the vehicle's static axle load, N.
    method : {"expectation", "monte-carlo"}
        Scattered pulses from the closed-form expectation over random supports (exact, no
        noise) or from ``realisations`` stochastic simulations (the paper's method).
    realisations : int
        Number of random support realisations for ``"monte-carlo"``, in [1, 100000].
    seed : int or None
        Seed of the random generator (``numpy.random.default_rng``); the same seed gives the same
        result.
    pulse_filter : {"track", "paper"}
        Axle-pulse filter H_F: the track model's H_sT (formula 16), or the paper's simplified
        1/(1 + (f/f_0)⁴) with f_0 = 13 Hz at 160 km/h (formulas 17–18).
    support : {"continuous", "winkler"} or support
        How the soil supports the track in the track model: its continuous strip stiffness, its
        fitted Winkler approximation, or an explicit support (``railvib.WinklerSupport``, a
        function k_S(ω, ξ) in N/m²) that replaces the soil under the track only.
    reference_time : float
        T_ref of the band values, s (2 s = 1 / 0.5 Hz, formula 23).
    grid : BandGrid, optional
        Frequency grid (default 16 points per band, 1–250 Hz).
    progress : bool or callable
        Report progress: True prints a bar to stderr; a callable gets (fraction, message).
    unevenness : str, os.PathLike or RoughnessSpectrum
        Combined wheel/rail unevenness: ``"paper"`` (formula 26), a roughness spectrum in
        ``models/roughness/`` (``"iso3095"``), or a CSV path (:mod:`railvib.physics.excitation`).
    axle_box_acceleration : array_like, optional
        Measured band rms axle-box accelerations, m/s², one per band: the dynamic loads are then
        m_W·a (paper §5.1), bypassing the irregularities (:mod:`railvib.physics.excitation`).
    refinement : float
        Factor on every quadrature and grid of the numerics, in [0.25, 4]
        (:mod:`railvib.base.numerics`): steps divided by it, node counts multiplied; the
        default grid gets 16·refinement points per band. 1 keeps the bands within 1e-4 of the
        converged ones (README, "Performance"); the cost grows about like the refinement.
    building : str, os.PathLike or Building, optional
        A building the vibration reaches (a name in ``models/buildings``, a building file, or a
        :class:`railvib.physics.building.Building`) on the soil, with the foundation's edge
        nearest the track at ``distance``: adds the foundation's and the floor's band
        velocities and the room's noise (:mod:`railvib.physics.building`). Default: none.
    storey : int
        The building's storey whose floor and room are reported, in [1, its storeys]
        (1: the first suspended floor above the foundation).

    Returns
    -------
    Prediction
        Read-only arrays; an equal case (same arguments, an integer seed or the expectation)
        returns the cached result (:func:`railvib.clear_caches`).
    """
    arguments = dict(locals())  # the parameters above, by name: one value for the case layer
    progress = arguments.pop("progress")
    return predict_case(prediction_case(arguments), progress=progress)


def predict_case(case: Case, *, progress: bool | Progress = False) -> Prediction:
    """The :class:`Prediction` of a resolved :class:`~railvib.engine.case.Case` (no checks).

    Cached in the one cache (:func:`railvib.clear_caches`) when the case is reproducible (the
    expectation, or an integer seed); a cached result reports only the final progress step.
    """
    report = progress_function(progress)
    if not case.reproducible:
        return _compute(case, report)
    computed = []

    def compute() -> Prediction:
        computed.append(True)
        return _compute(case, report)

    prediction = cached("prediction", case, compute)
    if not computed:
        report(1.0, "cached")
    return prediction


def _compute(case: Case, report: Progress) -> Prediction:
    """The band spectra of the case: static (§3.5), dynamic (§3.2–3.4, §5.1), their sum."""
    grid, vehicle, speed = case.grid, case.vehicle, case.speed
    x = case.distances
    report(0.0, "soil transfer functions")
    transfer = grid_transfer(case, x)
    weights = None if case.building is None else building_weights(case, x, grid.frequencies)
    report(0.3, "quasi-static response")
    h_f = filter_function(case)
    v_quasi, mean, variance = quasi_static(case, x, grid.frequencies, h_f)
    report(0.4, "scattered axle pulses")
    if case.method == "expectation" or case.stiffness_scatter == 0.0:
        quasi_energy, scattered_energy, static_energy, weighted = _expected_energies(
            case, transfer, v_quasi, variance, weights
        )
    else:
        quasi_energy, scattered_energy, static_energy, weighted = _monte_carlo_energies(
            case, transfer, h_f, mean, v_quasi, report, weights
        )
    report(0.8, "dynamic loads")
    dynamic = dynamic_sources(case, transfer)
    dynamic_energy = dynamic.band_energy(grid, vehicle, speed)
    inside = None
    if weights is not None:
        weighted = weighted + dynamic.band_energy(grid, vehicle, speed, weights=weights)
        inside = building_bands(case, weighted, grid.centres)
    report(1.0, "done")

    def band_value(energy: np.ndarray) -> np.ndarray:
        value = np.sqrt(np.maximum(energy, 0.0) / case.reference_time)
        return value[0] if case.scalar else value

    prediction = Prediction(
        band_centres=grid.centres,
        nominal_centres=grid.nominal,
        distance=x[0] if case.scalar else x,
        speed=speed,
        total=band_value(static_energy + dynamic_energy),
        static=band_value(static_energy),
        dynamic=band_value(dynamic_energy),
        quasi_static=band_value(quasi_energy),
        scattered=band_value(scattered_energy),
        dynamic_load=dynamic.total_load,
        dynamic_load_components=dynamic.loads,
        settings=_settings(case),
        **({} if inside is None else _building_fields(inside)),
    )
    check_prediction(prediction, case)
    return prediction


def check_prediction(prediction: Prediction, case: Case) -> None:
    """Raise :class:`railvib.base.finite.NonFiniteResult` if a band value of ``prediction`` is
    NaN or inf, naming the part, the case, the distances and the bands."""
    axes = (("distance", case.distances, "m"), ("band centre", prediction.band_centres, "Hz"))
    parts = {
        name: getattr(prediction, name)
        for name in ("total", "static", "dynamic", "quasi_static", "scattered", "dynamic_load")
    }
    parts.update(
        (f"dynamic_load_components[{name!r}]", value)
        for name, value in prediction.dynamic_load_components.items()
    )
    if prediction.foundation is not None:  # the building's bands and the room's levels
        parts.update((name, getattr(prediction, name)) for name in ("foundation", "floor", "noise"))
    for name, value in parts.items():
        check_finite(f"Prediction.{name}", value, case=case.description, axes=axes)
    if prediction.noise_A is not None:
        check_finite("Prediction.noise_A", prediction.noise_A, case=case.description, axes=axes[:1])


def _building_fields(inside) -> dict:
    return {
        "foundation": inside.foundation,
        "floor": inside.floor,
        "noise": inside.noise,
        "noise_A": inside.noise_a,
    }


def _settings(case: Case) -> dict:
    return {
        "method": case.method,
        "realisations": case.realisations if case.method == "monte-carlo" else None,
        "seed": case.seed,
        "stiffness_scatter": case.stiffness_scatter,
        "pulse_filter": case.pulse_filter,
        "support": case.support_label,
        "reference_time": case.reference_time,
        "points_per_band": case.grid.points_per_band,
        "refinement": case.refinement,
        "track": case.track.name,
        "axle_load": case.vehicle.axle_load,
        "wheelset_mass": case.vehicle.wheelset_mass,
        **({} if case.excitation is None else case.excitation.settings()),
        **(
            {}
            if case.building is None
            else {"building": case.building.label, "storey": case.storey}
        ),
    }


def _expected_energies(case: Case, transfer, v_quasi, variance, weights=None):
    """Band energies of the quasi-static part, the expected scattered pulses, their sum and,
    with a building's ``weights`` (n_w, n_x, n_f), their sum through the building (else None)."""
    grid, vehicle, speed = case.grid, case.vehicle, case.speed
    scattered_density = scattered_energy_density(
        transfer, variance, grid.frequencies, case.points, axle_load=vehicle.axle_load, speed=speed
    )
    quasi_density = np.abs(v_quasi) ** 2
    quasi_energy = 2.0 * train_band_integrals(grid, quasi_density, vehicle, speed)
    scattered_energy = 2.0 * train_band_integrals(grid, scattered_density, vehicle, speed)
    weighted = None
    if weights is not None:
        density = weights * (quasi_density + scattered_density)[None]
        weighted = 2.0 * train_band_integrals(grid, density, vehicle, speed)
    return quasi_energy, scattered_energy, quasi_energy + scattered_energy, weighted


def _monte_carlo_energies(case: Case, transfer, filter_function, mean, v_quasi, report, weights):
    """Band energies of the quasi-static part, and the realisation means of the scattered
    pulses and of the whole static response (the paper's stochastic simulation), and of that
    response through a building's ``weights`` (None without one)."""
    grid, points, vehicle, speed = case.grid, case.points, case.vehicle, case.speed
    scatter, realisations = case.stiffness_scatter, case.realisations
    rng = np.random.default_rng(case.seed)
    f = grid.frequencies
    quasi_energy = 2.0 * train_band_integrals(grid, np.abs(v_quasi) ** 2, vehicle, speed)
    scattered_energy = np.zeros_like(quasi_energy)
    static_energy = np.zeros_like(quasi_energy)
    weighted = None if weights is None else 0.0
    table = FilterTable.build(filter_function, f, scatter, nodes=case.numerics.filter_table_nodes)
    batch = 25
    for start in range(0, realisations, batch):
        count = min(batch, realisations - start)
        v_scattered = scattered_realisations(
            transfer,
            filter_function,
            mean,
            f,
            points,
            scatter=scatter,
            realisations=count,
            rng=rng,
            axle_load=vehicle.axle_load,
            speed=speed,
            table=table,
        )
        total = np.abs(v_quasi[None] + v_scattered) ** 2
        static_energy += np.sum(2.0 * train_band_integrals(grid, total, vehicle, speed), axis=0)
        if weights is not None:
            through = weights[None] * total[:, None]
            weighted = weighted + np.sum(
                2.0 * train_band_integrals(grid, through, vehicle, speed), axis=0
            )
        scattered = np.abs(v_scattered) ** 2
        scattered_energy += np.sum(
            2.0 * train_band_integrals(grid, scattered, vehicle, speed), axis=0
        )
        report(0.4 + 0.4 * (start + count) / realisations, f"realisation {start + count}")
    if weights is not None:
        weighted = weighted / realisations
    return quasi_energy, scattered_energy / realisations, static_energy / realisations, weighted
