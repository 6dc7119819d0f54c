"""The RailVib FMU's interface: variables, units, descriptions and the XML they need.

One table (:data:`PARAMETERS`, :data:`OUTPUTS`) drives the slave's variable registration and
the attributes that pythonfmu 0.7 cannot write itself (``unit``, ``min``, ``max``,
``displayUnit``, ``<UnitDefinitions>``, ``<InitialUnknowns>``). It holds FMI metadata: each
parameter names the case argument it maps to, and its range (min/max) and the check of its
values, with their messages, are the case layer's (``railvib.engine.case.FMU_LIMITS``,
``check_fmu_argument``), the same that :func:`railvib.fmu_case` applies; :func:`check_start_values`
applies them to a host's start values before it starts (``build_fmu.py --run``, the examples).

Kept apart from ``railvib_fmu.py`` so that the build script, the tests and the docs' table can
read the interface without importing pythonfmu's slave machinery; the module name is unique so
that it cannot collide with another FMU's modules in one process.
"""

from __future__ import annotations

from dataclasses import dataclass
from xml.etree.ElementTree import Element, SubElement

from railvib.engine.options import FMU_LIMITS, OPTION

#: Model name and FMI model identifier (the shared library is binaries/<platform>/RailVib.so).
MODEL_NAME = "RailVib"

#: Number of one-third-octave bands, 1 ... 250 Hz.
N_BANDS = 25

#: Default train speed: 160 km/h.
DEFAULT_SPEED = 160.0 / 3.6
#: Start value of ``distance``, m.
DEFAULT_DISTANCE = 10.0

#: Longest String parameter value accepted, characters (a scenario name).
STRING_LIMIT = 256

#: Sampling rate of the ground-velocity signal behind v_ground and a_ground, Hz (interpolated
#: linearly between samples: at the highest band, 282 Hz, that costs at most 2.3 % amplitude).
SIGNAL_SAMPLING_RATE = 4096.0

#: SI base-unit exponents of every unit used, and display units (name, factor) of some.
UNITS: dict[str, dict[str, int]] = {
    "m/s": {"m": 1, "s": -1},
    "m": {"m": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "kg": {"kg": 1},
    "Hz": {"s": -1},
    "s": {"s": 1},
    "m/s2": {"m": 1, "s": -2},
    "1": {},
    "dB": {},
}
DISPLAY_UNITS: dict[str, tuple[tuple[str, float], ...]] = {
    "m/s": (("km/h", 3.6),),
    "N": (("kN", 1e-3),),
}


@dataclass(frozen=True)
class Parameter:
    """One parameter of the FMU, declared once for both FMI versions.

    ``kind`` is the FMI 2 type (``Real``, ``Integer`` or ``String``; FMI 3: Float64, Int32,
    String); ``argument`` the case option the parameter maps to
    (``railvib.engine.options.OPTIONS``: its SI unit is the parameter's unit unless one is
    given; its FMU range, ``FMU_LIMITS``, the parameter's min/max; String parameters have no
    range). ``tunable`` parameters may change between steps; the others only before
    initialisation. ``size`` > 1 makes an array parameter (one band per element): an FMI 3
    array variable, FMI 2 scalars ``name[1..size]`` (:meth:`names`); its value is a tuple, its
    ``start`` that of every element.
    """

    name: str
    kind: str
    start: object
    description: str
    argument: str
    unit: str | None = None
    tunable: bool = False
    display_unit: str | None = None
    size: int = 1

    @property
    def start_value(self) -> object:
        """The start value as the model holds it (a tuple for an array parameter)."""
        return self.start if self.size == 1 else (self.start,) * self.size

    def names(self) -> list[str]:
        """The FMI 2 variable names: ``[name]``, or ``name[1] ... name[size]``."""
        if self.size == 1:
            return [self.name]
        return [f"{self.name}[{i}]" for i in range(1, self.size + 1)]

    def __post_init__(self) -> None:
        option = OPTION.get(self.argument)
        if self.unit is None and option is not None and self.kind == "Real":
            object.__setattr__(self, "unit", option.unit or "1")  # the declaration's SI unit

    @property
    def limits(self):
        """The range of the values (``railvib.engine.case.Limits``), or None (a String)."""
        return FMU_LIMITS.get(self.argument) if self.kind != "String" else None

    def format(self, value: object) -> str:
        """``value`` as the messages show it (with the unit)."""
        unit = f" {self.unit}" if self.unit and self.unit != "1" else ""
        if self.kind == "String":
            return repr(value)
        if isinstance(value, tuple | list):  # an array parameter
            if len(set(value)) == 1:
                return f"{self.format(value[0])} in every element"
            return "[" + ", ".join(f"{v:.6g}" for v in value) + f"]{unit}"
        if self.kind == "Real" and isinstance(value, float):
            return f"{value:.6g}{unit}"
        return f"{value!r}{unit}"


PARAMETERS: tuple[Parameter, ...] = (
    Parameter(
        "train_speed",
        "Real",
        DEFAULT_SPEED,
        "Train speed v_T (160 km/h = 44.44 m/s); must also stay below 0.85 of the slowest "
        "shear-wave velocity of the scenario's soil",
        argument="speed",
        tunable=True,
        display_unit="km/h",
    ),
    Parameter(
        "stiffness_scatter",
        "Real",
        0.5,
        "Scatter q of the track-support stiffness: k_0 (1 + q rand), rand uniform in (-1, 1)",
        argument="stiffness_scatter",
        tunable=True,
    ),
    Parameter(
        "distance",
        "Real",
        DEFAULT_DISTANCE,
        "Distance x of the receiver from the track centre line",
        argument="distance",
        tunable=True,
    ),
    Parameter(
        "scenario",
        "String",
        "standard",
        "Name of the model set in models/scenarios/ (track, soil, train): 'standard' = ballast "
        "track on a homogeneous soil, 'site_w' = the layered soil of site W",
        argument="scenario",
    ),
    Parameter(
        "wheelset_mass",
        "Real",
        0.0,
        "Unsprung mass per axle m_W; 0 = the scenario's vehicle",
        argument="wheelset_mass",
    ),
    Parameter(
        "axle_load",
        "Real",
        0.0,
        "Static axle load F_0; 0 = the scenario's vehicle",
        argument="axle_load",
        display_unit="kN",
    ),
    Parameter(
        "realisations",
        "Integer",
        0,
        "Scattered axle pulses: 0 = closed-form expectation over random supports (exact, "
        "no noise); n >= 1 = Monte-Carlo mean of n random supports (the paper's method)",
        argument="realisations",
    ),
    Parameter(
        "seed",
        "Integer",
        1,
        "Seed of the random generator: the Monte-Carlo supports, and the support and phases "
        "of the realisation behind v_ground and a_ground (same seed, same result)",
        argument="seed",
    ),
    Parameter(
        "passage_start",
        "Real",
        0.0,
        "Simulation time at which the passage of v_ground and a_ground begins: the first axle "
        "is then L/(2 v_T) + t_m before the receiver (L = 100 m excitation section, margin "
        "t_m = max(0.25 s, 50 m / v_T)); both are zero before it and after the passage",
        argument="passage_start",
        unit="s",
        tunable=True,
    ),
)

#: Measured excitation (issue 15): a roughness spectrum instead of formula 26's unevenness, or
#: axle-box accelerations per band (all 0 = not used), which bypass the irregularity model.
PARAMETERS += (
    Parameter(
        "unevenness",
        "String",
        "paper",
        "Combined wheel/rail unevenness: 'paper' (formula 26), a spectrum of the FMU's "
        "models/roughness ('iso3095'), or the absolute path of a CSV file (wavelength in m, "
        "level in dB re 1 um)",
        argument="unevenness",
    ),
    Parameter(
        "axle_box_acceleration",
        "Real",
        0.0,
        "Measured axle-box acceleration, rms in each one-third-octave band (element i: band i, "
        "centre f_centre[i]); all 0 = not used, else the dynamic load of each band is m_W a and "
        "unevenness must be 'paper'",
        argument="axle_box_acceleration",
        size=N_BANDS,
    ),
)

#: The site's soil (issue 21): a soil of models/soils or a soil file, e.g. one fitted to measured
#: transfer functions by ``railvib fit-soil``; "" = the scenario's own soil.
PARAMETERS += (
    Parameter(
        "soil",
        "String",
        "",
        "Soil instead of the scenario's: a name in the FMU's models/soils ('site_w'), or the "
        "absolute path of a soil TOML file (e.g. the site.toml of railvib fit-soil); empty = "
        "the scenario's soil",
        argument="soil",
    ),
)

#: The building the vibration reaches (issue 31): a building of models/buildings or a building
#: file, and the storey whose floor and room the floor outputs report; "" = the free field.
PARAMETERS += (
    Parameter(
        "building",
        "String",
        "",
        "Building at distance (its foundation's edge nearest the track): a name in the FMU's "
        "models/buildings ('house_masonry_2storey', 'flats_masonry_4storey', "
        "'rc_frame_6storey') or the absolute path of a building TOML file; empty = none (the "
        "free field; the floor outputs then read 0)",
        argument="building",
    ),
    Parameter(
        "storey",
        "Integer",
        1,
        "Storey of the building whose floor centre and room the floor outputs report (1 = the "
        "first suspended floor above the foundation); checked against the building when "
        "initialisation ends",
        argument="storey",
    ),
)

#: The track (issue 32): a track of models/tracks or a track file, so that a system simulation can
#: switch a measure at the track on (an under-ballast mat, a floating slab); "" = the scenario's.
PARAMETERS += (
    Parameter(
        "track",
        "String",
        "",
        "Track instead of the scenario's: a name in the FMU's models/tracks ('ballast_usp_20', "
        "'ballast_mat_soft', 'slab_track', 'floating_slab_12hz', ...) or the absolute path of a "
        "track TOML file; the excitation points and irregularities follow the track; "
        "stiffness_scatter applies to every track; empty = the scenario's track",
        argument="track",
    ),
)

PARAMETER = {parameter.name: parameter for parameter in PARAMETERS}
#: The numeric parameters that are arguments of the case layer's ``fmu_case`` one to one.
CASE_NUMBERS = tuple(
    parameter
    for parameter in PARAMETERS
    if parameter.kind != "String"
    and parameter.argument not in ("passage_start", "axle_box_acceleration")
)

#: The parameters of the band prediction (all but passage_start), and of the ground signal
#: (also not the Monte-Carlo realisations: the signal is one realisation of the support).
PREDICTION_PARAMETERS = tuple(p.name for p in PARAMETERS if p.name != "passage_start")
SIGNAL_PARAMETERS = tuple(name for name in PREDICTION_PARAMETERS if name != "realisations")


@dataclass(frozen=True)
class Output:
    """One output of the FMU; ``banded`` outputs exist once per band, as ``name[1..25]``.

    ``continuous`` outputs follow simulation time (the others change only with a parameter);
    ``signed`` ones may be negative (the others get ``min = 0``).
    """

    name: str
    unit: str
    description: str
    banded: bool = True
    constant: bool = False
    continuous: bool = False
    signed: bool = False

    def names(self) -> list[str]:
        if not self.banded:
            return [self.name]
        return [f"{self.name}[{i}]" for i in range(1, N_BANDS + 1)]


OUTPUTS: tuple[Output, ...] = (
    Output("f_centre", "Hz", "Exact centre frequency of one-third-octave band {i}", constant=True),
    Output(
        "v_total",
        "m/s",
        "Ground velocity in band {i} (rms over T_ref = 2 s), all sources (energy sum of "
        "v_static and v_dynamic)",
    ),
    Output("v_dynamic", "m/s", "Ground velocity in band {i} from the dynamic axle loads"),
    Output(
        "v_static",
        "m/s",
        "Ground velocity in band {i} from the static axle loads (quasi-static and scattered "
        "axle pulses)",
    ),
    Output("F_dynamic", "N", "Dynamic axle load in band {i} (all irregularities together)"),
    Output("v_rms", "m/s", "Ground velocity, all bands together", banded=False),
    Output(
        "v_ground",
        "m/s",
        "Vertical ground velocity at the receiver during the passage: one realisation (seeded "
        "by seed) whose third-octave bands reproduce v_total (the dynamic part in every "
        "realisation, the static part on average over seeds); zero before passage_start and "
        "after the passage",
        banded=False,
        continuous=True,
        signed=True,
    ),
    Output(
        "a_ground",
        "m/s2",
        "Vertical ground acceleration at the receiver, the time derivative of v_ground "
        "(spectral derivative)",
        banded=False,
        continuous=True,
        signed=True,
    ),
    Output(
        "KB_F",
        "1",
        "DIN 4150-2 / DIN 45669-1 weighted vibration strength KB_F(t) of v_ground: KB-weighted "
        "velocity over 1 mm/s, exponential running rms with tau = 0.125 s "
        "(railvib.analyses.assess.kb_f)",
        banded=False,
        continuous=True,
    ),
    Output(
        "KB_Fmax",
        "1",
        "Maximum of KB_F over the passage that v_ground plays (DIN 4150-2 KB_Fmax)",
        banded=False,
    ),
    Output(
        "VdB_max",
        "dB",
        "FTA velocity level of v_ground, maximum over the passage: 20 log10(v_rms / 1 uin/s), "
        "v_rms over a running 1 s window (railvib.analyses.assess.vdb_max)",
        banded=False,
    ),
    Output(
        "v_floor",
        "m/s",
        "Velocity of the building's floor centre (storey `storey`) in band {i} (rms over "
        "T_ref = 2 s, all sources); 0 without a building",
    ),
    Output(
        "Lp",
        "dB",
        "Ground-borne noise in the room of storey `storey` in band {i}: L_p in dB re 20 uPa "
        "(diffuse-field estimate from the floor's mean-square velocity); 0 without a building",
        signed=True,
    ),
    Output(
        "LpA_max",
        "dB",
        "Maximum over the passage of the room's A-weighted level with the Fast time weighting, "
        "L_pA,Fmax in dB re 20 uPa, of the signal behind v_ground through the building; 0 "
        "without a building",
        banded=False,
        signed=True,
    ),
    Output(
        "KB_Fmax_floor",
        "1",
        "DIN 4150-2 KB_Fmax on the building's floor centre (storey `storey`) during the passage "
        "that v_ground plays; 0 without a building (KB_Fmax stays the free field's)",
        banded=False,
    ),
    Output(
        "VdB_max_floor",
        "dB",
        "FTA velocity level on the building's floor centre, maximum over the passage; 0 "
        "without a building (VdB_max stays the free field's)",
        banded=False,
    ),
)


def output_description(output: Output, band: int | None) -> str:
    """The description of ``output``: of band ``band`` (1-based) of a banded output, or with
    ``band`` None, of the whole output (the FMI 3 array: element i is band i)."""
    if not output.banded:
        return output.description
    if band is None:
        return output.description.format(i="i") + f" (element i = band i, i = 1 ... {N_BANDS})"
    return output.description.format(i=band)


def parameter_description(parameter: Parameter, element: int | None = None) -> str:
    """The description of ``parameter``, or of its element ``element`` (1-based, FMI 2)."""
    if element is None:
        return parameter.description
    return f"{parameter.description} (this variable: element {element}, band {element})"


# ----------------------------------------------------------------------------------------------
# XML: what pythonfmu 0.7 does not write
# ----------------------------------------------------------------------------------------------


def _number(value: float) -> str:
    return f"{value:.16g}"


def unit_definitions() -> Element:
    """``<UnitDefinitions>`` for every unit in :data:`UNITS`."""
    element = Element("UnitDefinitions")
    for name, exponents in UNITS.items():
        unit = SubElement(element, "Unit", {"name": name})
        SubElement(unit, "BaseUnit", {key: str(value) for key, value in exponents.items()})
        for display, factor in DISPLAY_UNITS.get(name, ()):
            SubElement(unit, "DisplayUnit", {"name": display, "factor": _number(factor)})
    return element


def type_attributes() -> dict[str, dict[str, str]]:
    """Extra attributes of the type element (``<Real>``, ``<Integer>``) per variable name."""
    attributes: dict[str, dict[str, str]] = {}
    for parameter in PARAMETERS:
        extra: dict[str, str] = {}
        if parameter.unit is not None:
            extra["unit"] = parameter.unit
        if parameter.display_unit is not None:
            extra["displayUnit"] = parameter.display_unit
        limits = parameter.limits
        if limits is not None:
            text = _number if parameter.kind == "Real" else str
            extra["min"] = text(limits.low)
            extra["max"] = text(limits.high)
        for name in [parameter.name, *parameter.names()]:
            attributes[name] = extra
    for output in OUTPUTS:
        extra = {"unit": output.unit}
        if output.unit != "Hz" and not output.signed:
            extra["min"] = "0"
        for name in [output.name, *output.names()]:
            attributes[name] = extra
    return attributes


def decorate(root: Element) -> Element:
    """Add units, ranges, ``<UnitDefinitions>`` and ``<InitialUnknowns>`` to pythonfmu's XML.

    ``root`` is the ``<fmiModelDescription>`` element of ``Fmi2Slave.to_xml``; it is changed in
    place and returned. The element order of FMI 2.0 is kept: ``<UnitDefinitions>`` follows
    ``<CoSimulation>``, ``<InitialUnknowns>`` follows ``<Outputs>``.
    """
    children = list(root)
    cosimulation = root.find("CoSimulation")
    root.insert(children.index(cosimulation) + 1, unit_definitions())

    extra = type_attributes()
    variables = root.find("ModelVariables")
    calculated = []
    for index, variable in enumerate(variables, start=1):
        name = variable.get("name")
        type_element = variable[0]
        for key, value in extra.get(name, {}).items():
            type_element.set(key, value)
        if variable.get("causality") == "output" and variable.get("variability") != "constant":
            calculated.append(index)

    structure = root.find("ModelStructure")
    outputs = structure.find("Outputs")
    unknowns = Element("InitialUnknowns")
    for index in calculated:
        SubElement(unknowns, "Unknown", {"index": str(index)})
    position = list(structure).index(outputs) + 1 if outputs is not None else 0
    structure.insert(position, unknowns)
    return root


def variable_table() -> list[tuple[str, str, str, str, str, str]]:
    """(name, causality, variability, unit, range, description) rows, for the docs' FMU
    variable table (``docs/tables.py``)."""
    rows = []
    for parameter in PARAMETERS:
        rows.append(
            (
                f"{parameter.name}[1..{parameter.size}]" if parameter.size > 1 else parameter.name,
                "parameter",
                "tunable" if parameter.tunable else "fixed",
                parameter.unit or "",
                parameter.limits.allowed if parameter.limits is not None else "names",
                parameter.description,
            )
        )
    for output in OUTPUTS:
        name = f"{output.name}[1..{N_BANDS}]" if output.banded else output.name
        if output.constant:
            variability = "constant"
        else:
            variability = "continuous" if output.continuous else "discrete"
        rows.append(
            (
                name,
                "output",
                variability,
                output.unit,
                "",
                output_description(output, None),
            )
        )
    return rows


def decorate_fmi3(root: Element) -> Element:
    """Add units, ranges and ``<UnitDefinitions>`` to pythonfmu3's FMI 3.0 XML.

    ``root`` is the ``<fmiModelDescription>`` of ``Fmi3Slave.to_xml``; it is changed in place
    and returned. FMI 3.0 puts ``unit``, ``displayUnit``, ``min`` and ``max`` on the variable
    element itself (FMI 2.0 on its type element); ``<UnitDefinitions>`` follows
    ``<CoSimulation>`` (pythonfmu3's units cannot hold display units, so this table writes
    them). The structural parameter ``n_bands`` gets ``min = max =`` :data:`N_BANDS`.
    """
    children = list(root)
    cosimulation = root.find("CoSimulation")
    root.insert(children.index(cosimulation) + 1, unit_definitions())
    extra = type_attributes()
    extra["n_bands"] = {"min": str(N_BANDS), "max": str(N_BANDS)}
    for variable in root.find("ModelVariables"):
        for key, value in extra.get(variable.get("name"), {}).items():
            variable.set(key, value)
    return root


def check_start_values(given: dict[str, tuple[str, object]]) -> dict[str, object]:
    """A host's start values, checked as the FMU checks its parameters, before any work.

    For ``build_fmu.py --run`` and the examples, which take the FMU's parameters as options:
    a value the FMU would refuse is refused here, before anything is built or simulated,
    naming the option and the value as the user gave them.

    Parameters
    ----------
    given : dict
        FMU variable name -> (the option as the user wrote it, e.g. ``"--speed-kmh"``, and
        its value in the option's unit: km/h for an option ending in ``-kmh``, else the
        variable's SI unit).

    Returns
    -------
    dict
        The start values by variable name, SI (``train_speed`` in m/s).

    Raises
    ------
    railvib.ArgumentError
        Naming the option, the value as given and the allowed range in the option's unit
        (the FMU's range; a train speed also below 0.85 of the scenario's slowest shear-wave
        velocity; a scenario among the bundled ones).
    """
    from railvib.engine.case import Limits, bundled_scenario, check_subsonic

    values: dict[str, object] = {}
    for name, (option, value) in given.items():
        limits = PARAMETER[name].limits
        if limits is None:  # a String parameter: the scenario is checked below
            values[name] = value
        elif option.endswith("-kmh"):  # the FMU's m/s range, in km/h
            shown = Limits(limits.low * 3.6, limits.high * 3.6, "km/h")
            values[name] = shown.check(option, value) / 3.6
        else:
            values[name] = limits.check(option, value)
    if "scenario" in given:
        option, name = given["scenario"]
        scenario = _checked(option, "scenario", lambda: bundled_scenario(name))
    else:
        scenario = bundled_scenario(PARAMETER["scenario"].start)
    if "train_speed" in given:
        option, value = given["train_speed"]
        unit = "km/h" if option.endswith("-kmh") else "m/s"
        check_subsonic(float(value), scenario.soil, name=option, unit=unit)
    if "building" in given:  # the building's name or file, and its storey
        from railvib.engine.building import resolve_building

        option, name = given["building"]
        storey_option, storey = given.get("storey", ("storey", PARAMETER["storey"].start))
        building, _ = _checked(option, "building", lambda: resolve_building(name or None, 1))
        _checked(storey_option, "storey", lambda: resolve_building(building, storey))
    return values


def _checked(option: str, argument: str, check):
    """``check()``, its refusal of ``argument`` restated for the ``option`` the user gave."""
    from railvib.engine.case import ArgumentError

    try:
        return check()
    except ArgumentError as error:
        message = str(error)
        if message.startswith(argument):
            message = option + message[len(argument) :]
        raise ArgumentError(
            message, argument=option, value=error.value, allowed=error.allowed
        ) from None
    except ValueError as error:  # a model file's name or contents (railvib.io)
        raise ArgumentError(f"{option}: {error}", argument=option, value=None) from None
