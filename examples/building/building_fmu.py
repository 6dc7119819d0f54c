"""Building.fmu: a single-degree-of-freedom receiver on a moving base (pythonfmu 0.7).

Not a model of a building: one rigid mass m on a spring k with viscous damping c, whose base
moves with the velocity ``v_base`` (an input, e.g. RailVib's ``v_ground``), the simplest
second FMU to couple RailVib.fmu with in a system simulation (a machine on its mounts, a
sensor's housing, one floor mode). RailVib.fmu's own building (parameters ``building`` and
``storey``: a foundation on the soil, walls, plate floors, the room's noise; outputs
``v_floor``, ``Lp``, ``LpA_max``, ``KB_Fmax_floor``) is the model of a building.

With the
natural frequency f_n = sqrt(k/m) / 2π and the damping ratio ζ = c / (2 sqrt(k m)), the
storey drift r = z − u_g (floor displacement z minus base displacement u_g) and the absolute
floor velocity w = ż obey

    ṙ = w − v_base,      ẇ = −ω_n² r − 2ζω_n (w − v_base),      ω_n = 2π f_n,

so only the base velocity is needed, not its derivative. Each communication step holds
``v_base`` constant (the value the master set at the step's start) and advances the state
EXACTLY by the step's transition matrix (matrix exponential, cached per step size and
parameters): the step size changes only how the input is sampled, never the integration error.

Outputs: ``v_floor`` (m/s), ``a_floor`` = ẇ (m/s², at the step's end with the held input) and
``drift`` (m). The absolute velocity transmissibility |W/V_base| = sqrt((1 + (2ζη)²) /
((1 − η²)² + (2ζη)²)), η = f / f_n, peaks at f_n (for small ζ) with about 1 / (2ζ).

Parameters ``natural_frequency`` (Hz) and ``damping_ratio`` (1) are fixed: they are set before
initialisation. Bad values are refused like RailVib's: the value is not taken, an error is
logged and every step returns fmi2Discard until a valid value is set (nothing raises into
pythonfmu, whose exceptions are fmi2Fatal).
"""

from __future__ import annotations

import math

import numpy as np
from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status
from railvib_fmu_host import finalise_before_unloading
from scipy.linalg import expm

#: name: (start, low, high, unit, description) of the parameters
PARAMETERS = {
    "natural_frequency": (
        10.0,
        0.1,
        200.0,
        "Hz",
        "Natural frequency f_n of the floor on its columns (fixed base)",
    ),
    "damping_ratio": (0.05, 0.0, 0.9, "1", "Damping ratio zeta of the columns"),
}


class Building(Fmi2Slave):
    author = "railvib examples"
    description = (
        "Single-degree-of-freedom receiver (mass, spring, damper) excited at its base by a "
        "ground velocity"
    )
    license = "MIT"
    version = "0.1.0"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # pythonfmu 0.7.0's wrapper frees its interpreter state twice at exit unless this runs
        # (fmu_src/railvib_fmu_host.py, bundled beside this script)
        finalise_before_unloading(self.resources, "Building")
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)
        self.v_base = 0.0
        self.v_floor = 0.0
        self.a_floor = 0.0
        self.drift = 0.0
        self._values = {name: spec[0] for name, spec in PARAMETERS.items()}
        self._refused: dict[str, str] = {}
        self._initialised = False
        self._steps: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        self.register_variable(
            Real(
                "v_base",
                causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous,
                description="Vertical velocity of the base under the receiver, m/s",
            )
        )
        for name, (_, low, high, unit, text) in PARAMETERS.items():
            self.register_variable(
                Real(
                    name,
                    causality=Fmi2Causality.parameter,
                    variability=Fmi2Variability.fixed,
                    description=f"{text}, {unit}, in [{low:g}, {high:g}]",
                    getter=lambda name=name: self._values[name],
                    setter=lambda value, name=name: self._set(name, value),
                )
            )
        for name, text in (
            ("v_floor", "Vertical velocity of the floor (absolute), m/s"),
            ("a_floor", "Vertical acceleration of the floor (absolute), m/s2"),
            ("drift", "Storey drift: floor minus base displacement, m"),
        ):
            self.register_variable(
                Real(
                    name,
                    causality=Fmi2Causality.output,
                    variability=Fmi2Variability.continuous,
                    description=text,
                )
            )

    def to_xml(self, model_options=None):
        root = super().to_xml(model_options or {})
        # FMI 2 wants every calculated output among the initial unknowns (pythonfmu issue 193)
        variables = list(root.find("ModelVariables"))
        structure = root.find("ModelStructure")
        children = list(structure)
        outputs = structure.find("Outputs")
        unknowns = structure.makeelement("InitialUnknowns", {})
        for index, variable in enumerate(variables, start=1):
            if variable.get("causality") == "output":
                unknowns.append(unknowns.makeelement("Unknown", {"index": str(index)}))
        structure.insert(children.index(outputs) + 1, unknowns)
        return root

    # ------------------------------------------------------------------------------------------

    def _set(self, name: str, value: float) -> None:
        _, low, high, unit, _ = PARAMETERS[name]
        problem = None
        if self._initialised and value != self._values[name]:
            problem = f"{name} is a fixed parameter, it can only be set before initialisation"
        elif not isinstance(value, int | float) or not math.isfinite(value):
            problem = f"not a finite number; must lie in [{low:g}, {high:g}] {unit}"
        elif not low <= value <= high:
            problem = f"outside its range [{low:g}, {high:g}] {unit}"
        if problem is not None:
            message = f"{name} = {value!r} refused: {problem}; {name} keeps {self._values[name]!r}"
            self._refused[name] = message
            self.log(f"{self.instance_name}: {message}", Fmi2Status.error)
            return
        self._refused.pop(name, None)
        self._values[name] = float(value)

    def exit_initialization_mode(self):
        self._initialised = True
        self.a_floor = self._acceleration(self.v_base)

    def do_step(self, current_time, step_size):
        if self._refused:
            for message in self._refused.values():
                self.log(f"{self.instance_name}: step refused: {message}", Fmi2Status.error)
            return False
        transition, forcing = self._step_matrices(step_size)
        state = transition @ np.array([self.drift, self.v_floor]) + forcing * self.v_base
        self.drift, self.v_floor = float(state[0]), float(state[1])
        self.a_floor = self._acceleration(self.v_base)
        return True

    def _acceleration(self, v_base: float) -> float:
        omega = 2.0 * math.pi * self._values["natural_frequency"]
        zeta = self._values["damping_ratio"]
        return -(omega**2) * self.drift - 2.0 * zeta * omega * (self.v_floor - v_base)

    def _step_matrices(self, h: float) -> tuple[np.ndarray, np.ndarray]:
        """Exact step of x = (r, w) over h with v_base held: x' = Φ x + Γ v_base."""
        omega = 2.0 * math.pi * self._values["natural_frequency"]
        zeta = self._values["damping_ratio"]
        key = (h, omega, zeta)
        matrices = self._steps.get(key)
        if matrices is None:
            a = np.array([[0.0, 1.0], [-(omega**2), -2.0 * zeta * omega]])
            b = np.array([-1.0, 2.0 * zeta * omega])
            # one exponential of the augmented matrix [[A, b], [0, 0]] gives Φ and Γ
            augmented = np.zeros((3, 3))
            augmented[:2, :2] = a
            augmented[:2, 2] = b
            exponential = expm(augmented * h)
            matrices = (exponential[:2, :2], exponential[:2, 2])
            if len(self._steps) > 16:
                self._steps.clear()
            self._steps[key] = matrices
        return matrices
