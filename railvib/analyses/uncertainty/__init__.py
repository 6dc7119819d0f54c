"""Uncertainty and sensitivity of the prediction and the assessment, sampled on Dask.

``railvib.uncertainty("spec.toml", samples=64, seed=1, workers=2)`` reads the spec (the fixed
case, the assessment, the uncertain inputs and their distributions: :mod:`._spec`), draws the
samples quasi-randomly (scipy.stats.qmc, seeded), computes each sample on a Dask cluster as one
prediction at every distance and one passage per distance (:mod:`._samples`), and reports the
band percentiles, the percentiles of v_rms, KB_Fmax and VdB_max, the exceedance of every verdict
with a bootstrap interval and the RBD-FAST sensitivity of v_rms and KB_Fmax to each input
(:mod:`._summary`).

The same spec, sample count and seed give the same numbers bit for bit, whatever the number of
workers or the cluster: the samples and their passage seeds are fixed before any task is
submitted, and each sample is computed alone. A sample that fails is named with its inputs in
:attr:`UncertaintyResult.failures` and left out of the statistics; the others are kept.
Requires dask's distributed and SALib (``pip install 'railvib[uncertainty]'``).
"""

from __future__ import annotations

import csv
import io
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ...base.finite import check_fields
from ...base.validate import check_int
from ...physics.bands import BandGrid
from ..cluster import check_engine, progress_reporter
from . import _samples, _summary
from ._spec import ENSEMBLE_INPUT, Spec, check_samples, describe, draw, read_spec

__all__ = ["MAX_SAMPLES", "Spec", "UncertaintyResult", "read_spec", "uncertainty"]

MAX_SAMPLES = 100_000


@dataclass(frozen=True, kw_only=True)
class UncertaintyResult:
    """Result of :func:`uncertainty`.

    Attributes
    ----------
    spec : Spec
        The checked spec.
    samples, seed, workers : int
        Samples drawn, the seed, Dask workers that computed them.
    inputs : list of dict
        Per sample every input's value by its spec name (speed in km/h, SI otherwise; the
        ensemble's model as ``soil_model``, its index in the ensemble file).
    passage_seeds : ndarray of int
        Per sample the seed of its passages.
    values : dict of str to ndarray
        Per sample: ``v_total_m_per_s``, ``v_static_m_per_s``, ``v_dynamic_m_per_s``
        (samples × distances × bands) and ``v_rms_m_per_s``, ``kb_fmax``, ``vdb_max``,
        ``v_w_max_m_per_s``, ``vdv_m_per_s1_75`` and the ratings of the periods whose trains
        the spec gives (``kb_ftr_day``, ``v_per_mm_per_s_evening``, ``vdv_night``, ...;
        :attr:`distance_fields`) (samples × distances); NaN only where a sample failed.
    failures : dict of int to str
        Sample index -> message naming the sample's inputs.
    summary : dict
        What ``--format json`` prints (see :meth:`payload`).
    seconds : float
        Wall-clock time of the run, s.
    """

    spec: Spec
    samples: int
    seed: int
    workers: int
    inputs: list
    passage_seeds: np.ndarray
    values: dict
    failures: dict = field(default_factory=dict)
    summary: dict = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def band_centres(self) -> np.ndarray:
        """Nominal band centres, Hz."""
        return BandGrid(points_per_band=self.spec.points_per_band).nominal

    @property
    def distance_fields(self) -> tuple[str, ...]:
        """The per-distance numbers of a sample: the passage's and the ratings of its trains."""
        return distance_fields(self.spec)

    @property
    def succeeded(self) -> np.ndarray:
        """Indices of the samples that succeeded."""
        return np.array([i for i in range(self.samples) if i not in self.failures], dtype=int)

    def payload(self) -> dict:
        """The JSON document of ``railvib uncertainty --format json``."""
        return {**self.summary, "seconds": self.seconds, "workers": self.workers}

    def samples_csv(self) -> str:
        """One row per sample × distance: ``sample``, ``distance_m``, every input, the passage
        seed and the per-distance numbers (``repr``-exact floats); failed samples left out."""
        names = self.spec.names
        columns = ["sample", "distance_m", *names, "passage_seed", *self.distance_fields]
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
        writer.writeheader()
        for i in self.succeeded:
            for j, x in enumerate(self.spec.distances):
                row = {"sample": int(i), "distance_m": x, **self.inputs[i]}
                row["passage_seed"] = int(self.passage_seeds[i])
                row.update({k: float(self.values[k][i, j]) for k in self.distance_fields})
                writer.writerow(row)
        return buffer.getvalue()

    def summary_csv(self) -> str:
        """The band statistics: one row per distance × band (mean, p5, p50, p95 of v_total,
        v_static, v_dynamic)."""
        columns = ["distance_m", "band_centre_Hz"]
        stats = []
        for name in _samples.BAND_FIELDS:
            for key in ("mean", *(f"p{p}" for p in _summary.PERCENTILES)):
                columns.append(f"{name}_{key}")
                stats.append((name, key))
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(columns)
        for j, x in enumerate(self.spec.distances):
            for b, centre in enumerate(self.band_centres):
                row = [x, float(centre)]
                row += [self.summary[name][key][j][b] for name, key in stats]
                writer.writerow(row)
        return buffer.getvalue()

    def dataset(self):
        """The samples and the band statistics as an ``xarray.Dataset`` (needs xarray)."""
        import xarray  # deferred: the sweep extra, only for NetCDF

        ok = self.succeeded
        coordinates = {
            "sample": ("sample", ok),
            "distance": ("distance", np.array(self.spec.distances), {"units": "m"}),
            "band_centre": ("band_centre", np.array(self.band_centres), {"units": "Hz"}),
            "percentile": ("percentile", np.array(_summary.PERCENTILES)),
        }
        variables = {}
        for name in _samples.BAND_FIELDS:
            variables[name] = (("sample", "distance", "band_centre"), self.values[name][ok])
            per = [self.summary[name][f"p{p}"] for p in _summary.PERCENTILES]
            variables[f"{name}_percentile"] = (
                ("percentile", "distance", "band_centre"),
                np.array(per),
            )
        for name in self.distance_fields:
            variables[name] = (("sample", "distance"), self.values[name][ok])
        for name in self.spec.names:
            variables[f"input_{name}"] = (
                ("sample",),
                np.array([self.inputs[i][name] for i in ok], dtype=float),
            )
        attributes = {
            "scenario": self.spec.scenario,
            "samples": self.samples,
            "seed": self.seed,
            "failed_samples": ", ".join(str(i) for i in sorted(self.failures)) or "none",
        }
        return xarray.Dataset(variables, coords=coordinates, attrs=attributes)


def uncertainty(
    spec: object,
    *,
    samples: int = 64,
    seed: int = 1,
    workers: int | None = None,
    scheduler: str | None = None,
    soil_ensemble: object = None,
    progress: bool | Callable[[int, int], None] = False,
) -> UncertaintyResult:
    """Sample the spec's uncertain inputs and report the spread of prediction and assessment.

    Parameters
    ----------
    spec : path, dict or Spec
        The spec TOML file (or its content as a dict; see :mod:`railvib.analyses.uncertainty`).
    samples : int
        Samples, 2 to 100000 (a power of 2 for ``sampling = "sobol"``).
    seed : int
        Seed of the quasi-random points, the passages and the bootstrap, >= 0.
    workers : int, optional
        Worker processes of a local Dask cluster, >= 1 (default the CPU count).
    scheduler : str, optional
        Address of an existing Dask scheduler (then ``workers`` must not be given).
    soil_ensemble : path or dict, optional
        The accepted models that ``railvib fit-soil --ensemble`` writes: the soil is drawn from
        them (equal weights) instead of from soil inputs.
    progress : bool or callable
        True: a progress bar on stderr; a callable gets (samples done, samples in all).

    Returns
    -------
    UncertaintyResult

    Raises
    ------
    ValueError
        For a bad spec (the key and the problem named), a sample outside the case layer's
        ranges (the sample and its inputs named), a bad argument, a missing package.
    """
    started = time.perf_counter()
    if not isinstance(spec, Spec):
        spec = read_spec(spec, soil_ensemble=soil_ensemble)
    elif soil_ensemble is not None:
        raise ValueError("give soil_ensemble to read_spec when spec is a Spec already")
    samples = check_int("samples", samples, 2, MAX_SAMPLES)
    seed = check_int("seed", seed, 0, 2**63 - 1)
    workers, scheduler = check_engine(workers, scheduler)
    _require_packages()
    matrix, rows = draw(spec, samples, seed)
    arguments = check_samples(spec, rows)
    seeds = np.array([_samples.passage_seed(seed, i) for i in range(samples)], dtype=np.int64)
    settings = {
        "distances": spec.distances,
        "sampling_rate": spec.sampling_rate,
        "trains": _summary.trains(spec.assessment),
    }
    items = [(i, arguments[i], int(seeds[i])) for i in range(samples)]
    report = progress_reporter(progress, "uncertainty", "samples")
    ran = _samples.run(items, settings, workers, scheduler, report)
    values, failures = _collect(spec, samples, rows, ran["outcomes"])
    summary = _summarise(spec, samples, seed, matrix, rows, values, failures)
    what = f"the uncertainty run of {spec.scenario!r} ({samples} samples, seed {seed})"
    check_fields("UncertaintyResult.summary", summary, case=what)  # no NaN or inf to a user
    return UncertaintyResult(
        spec=spec,
        samples=samples,
        seed=seed,
        workers=ran["workers"],
        inputs=rows,
        passage_seeds=seeds,
        values=values,
        failures=failures,
        summary=summary,
        seconds=time.perf_counter() - started,
    )


def distance_fields(spec: Spec) -> tuple[str, ...]:
    """A sample's per-distance numbers for ``spec``: the passage's (with a building, the floor's
    and the room's L_pA,Fmax), then the ratings of the periods whose trains the spec gives."""
    room = (_samples.BUILDING_FIELD,) if spec.building is not None else ()
    rated = _samples.rated_fields(_summary.trains(spec.assessment))
    return _samples.DISTANCE_FIELDS + room + rated


def _require_packages() -> None:
    """ValueError naming every missing package at once (the uncertainty extra has them all)."""
    needed = {"distributed": "its Dask cluster", "SALib": "the sensitivity"}
    missing = [f"{name} (for {purpose})" for name, purpose in needed.items() if not _has(name)]
    if missing:
        raise ValueError(
            f"railvib uncertainty needs {' and '.join(missing)}, which "
            f"{'is' if len(missing) == 1 else 'are'} not installed: "
            "pip install 'railvib[uncertainty]'"
        )


def _has(package: str) -> bool:
    try:
        __import__(package)
    except ImportError:
        return False
    return True


def _collect(spec: Spec, samples: int, rows: list, outcomes: dict) -> tuple[dict, dict]:
    bands = BandGrid(points_per_band=spec.points_per_band).nominal.size
    n_x = len(spec.distances)
    values = {name: np.full((samples, n_x, bands), np.nan) for name in _samples.BAND_FIELDS}
    values.update({name: np.full((samples, n_x), np.nan) for name in distance_fields(spec)})
    failures = {}
    for i in range(samples):
        sample, message = outcomes.get(i, (None, "failed: no result was returned"))
        if message is None:
            bad = [k for k in values if not np.all(np.isfinite(sample[k]))]
            message = f"failed: non-finite {', '.join(bad)}" if bad else None
        if message is not None:
            failures[i] = f"sample {i} ({describe(rows[i])}) {message}"
            continue
        for name in values:
            values[name][i] = sample[name]
    for array in values.values():
        array.setflags(write=False)
    return values, failures


def _summarise(spec, samples, seed, matrix, rows, values, failures) -> dict:
    ok = np.array([i for i in range(samples) if i not in failures], dtype=int)
    summary = {
        "samples": samples,
        "seed": seed,
        "scenario": spec.scenario,
        "sampling": spec.sampling,
        "distance_m": list(spec.distances),
        "band_centre_Hz": BandGrid(points_per_band=spec.points_per_band).nominal.tolist(),
        "inputs": {d.name: {"distribution": d.kind, **d.parameters} for d in spec.inputs},
        "assessment": dict(spec.assessment),
        "judged_on": spec.judged_on,
        "failed": {str(i): message for i, message in sorted(failures.items())},
    }
    if spec.ensemble:
        summary["inputs"][ENSEMBLE_INPUT] = {
            "distribution": "ensemble",
            "models": len(spec.ensemble),
        }
    if ok.size == 0:
        return summary
    for name in _samples.BAND_FIELDS:
        summary[name] = _summary.percentiles(values[name][ok])
    for name, key in (
        ("v_rms_m_per_s", "v_rms_m_per_s"),
        ("kb_fmax", "kb_fmax"),
        ("vdb_max", "vdb_max"),
    ):
        summary[key] = _summary.percentiles(values[name][ok])
    if spec.building is not None:
        summary[_samples.BUILDING_FIELD] = _summary.percentiles(values[_samples.BUILDING_FIELD][ok])
    numbers = {k: values[k][ok] for k in distance_fields(spec)}
    limits = _summary.guides(spec.assessment)
    failing, not_judged = _summary.flags(numbers, limits)
    fractions, intervals = _summary.exceedance(failing, seed)
    summary["exceedance"] = fractions
    summary["exceedance_interval"] = intervals
    summary["not_judged"] = not_judged
    summary["trains"] = limits["trains"]
    summary["limits"] = _summary.limits_payload(limits)
    outputs = {"v_rms_m_per_s": numbers["v_rms_m_per_s"], "kb_fmax": numbers["kb_fmax"]}
    summary["sensitivity"] = _summary.sensitivity(spec.varied, matrix[ok], outputs, seed)
    summary["sensitivity_method"] = (
        "RBD-FAST first-order S1 (SALib, given data), S1_conf the 95 % bootstrap half-width "
        "(null where the bootstrap cannot give it)"
    )
    return summary
