"""railvib: frequency-domain model of train-induced ground vibration (Auersch 2022).

The public API is re-exported here (``__all__``: what a user calls). Behind it the code is in
packages by layer, each importing only the ones below it (docs/architecture.md draws them)::

    shells     railvib.shells     the command line, the paper's figures, plotting
    analyses   railvib.analyses   assessment (DIN 4150-2, FTA, NS 8176), sweeps, uncertainty (Dask)
    engine     railvib.engine     the case layer (options declared once), sources, predict, signal
    io         railvib.io         model files (TOML) -> Scenario, measured data, scenario tables
    physics    railvib.physics    a module per physical part: track, vehicle, soil/, building/, ...
    base       railvib.base       checks, THE cache, atomic files, progress, quadrature

All quantities are SI (m, s, N, kg, Hz for frequencies); complex results use exp(+iωt).
"""

from .analyses import assess
from .analyses.fit import fit_soil
from .analyses.mitigation import InsertionLoss, insertion_loss
from .analyses.sweep import SweepResult, sweep
from .analyses.uncertainty import uncertainty
from .base.finite import NonFiniteResult
from .base.memo import cache_info, clear_caches
from .base.validate import ArgumentError

# Importable as attributes too (they were public before; examples and scripts use them), but
# not the public face: the engine's entries live in railvib.engine, the parts in railvib.physics.
from .engine.case import Case as Case
from .engine.case import SignalCase as SignalCase
from .engine.case import fmu_case as fmu_case
from .engine.predict import Prediction, predict
from .engine.predict import predict_case as predict_case
from .engine.signal import PassageSignal, passage_signal
from .engine.signal import passage_signal_case as passage_signal_case
from .io.buildings import load_building
from .io.models import Scenario, list_models, load_scenario, load_soil, load_track, load_vehicle
from .physics import bands as bands
from .physics.bands import BandGrid
from .physics.building import Building, building_transfer, foundation_stiffness
from .physics.interaction import force_transfer
from .physics.interaction import stiffness_transfer as stiffness_transfer
from .physics.interaction import vehicle_track_transfer as vehicle_track_transfer
from .physics.irregularity import IrregularitySpectra
from .physics.pulses import ExcitationPoints as ExcitationPoints
from .physics.soil import HalfSpace, Layer, LayeredSoil
from .physics.support import CallableSupport as CallableSupport
from .physics.support import ContinuousSupport as ContinuousSupport
from .physics.support import WinklerSupport
from .physics.track import Beam as Beam
from .physics.track import Coupling as Coupling
from .physics.track import Track, ballast_track
from .physics.track import single_beam_track as single_beam_track
from .physics.track_response import static_track_stiffness as static_track_stiffness
from .physics.track_response import stiffness_variation_filter as stiffness_variation_filter
from .physics.track_response import support_filter, track_stiffness
from .physics.track_response import track_compliance as track_compliance
from .physics.track_response import track_force_transfer as track_force_transfer
from .physics.vehicle import Vehicle

__all__ = [
    "ArgumentError",
    "NonFiniteResult",
    "BandGrid",
    "Building",
    "HalfSpace",
    "InsertionLoss",
    "IrregularitySpectra",
    "Layer",
    "LayeredSoil",
    "PassageSignal",
    "Prediction",
    "Scenario",
    "SweepResult",
    "Track",
    "Vehicle",
    "WinklerSupport",
    "assess",
    "ballast_track",
    "building_transfer",
    "cache_info",
    "clear_caches",
    "fit_soil",
    "force_transfer",
    "foundation_stiffness",
    "insertion_loss",
    "list_models",
    "load_building",
    "load_scenario",
    "load_soil",
    "load_track",
    "load_vehicle",
    "passage_signal",
    "predict",
    "support_filter",
    "sweep",
    "track_stiffness",
    "uncertainty",
]
__version__ = "0.1.0"
