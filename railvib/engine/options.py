"""The options of a case, declared once: name, unit, allowed range or values, default, help.

:data:`OPTIONS` is the one declaration of the options of :func:`railvib.predict` and
:func:`railvib.passage_signal` (everything but the model's parts and the frequency grid). From
it are made:

- the case layer's checks and defaults (:mod:`railvib.engine.case`: :func:`Option.check`, in
  the order declared here, which is predict's parameter order);
- the command line's options (``railvib.shells.arguments.add_option``: flag, type, choices,
  default and help text with the range);
- the FMU's parameter metadata (``fmu_src/railvib_fmu_spec.py``: unit, min/max from
  :attr:`Option.fmu`, the check at ``fmi2Set*`` time) and :data:`FMU_LIMITS`;
- the sweep's axes (:data:`SWEEP_AXES`: speed, distance, scatter) and their checks.

``predict`` and ``passage_signal`` keep explicit keyword signatures (for their users, their
documentation and IDEs); a test checks that their defaults are the ones declared here. The
case layer takes their arguments as one mapping (``prediction_case(arguments)``), so an option
is spelt out in those two signatures and here, and nowhere else.

To add an option: declare it here; add it to the signature (and docstring) of ``predict``
and/or ``passage_signal``; give :class:`railvib.engine.case.Case` a field for it and use it
in the computing layer. The command line, the FMU and the checks then follow from the entry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.validate import (
    ArgumentError,
    check_choice,
    check_int,
    check_positive,
    check_range,
)

__all__ = [
    "DEFAULT_STIFFNESS_SCATTER",
    "FMU_LIMITS",
    "MAX_DISTANCE",
    "MAX_DISTANCES",
    "OPTION",
    "OPTIONS",
    "SWEEP_AXES",
    "Limits",
    "Option",
    "defaults",
    "options_of",
]


@dataclass(frozen=True)
class Limits:
    """The closed range [low, high] of one FMU parameter (``unit`` as its messages state it)."""

    low: float
    high: float
    unit: str = ""
    integer: bool = False

    @property
    def allowed(self) -> str:
        """The range as the messages state it, e.g. ``[1, 100] m/s``."""
        if self.integer:
            return f"[{self.low}, {self.high}]"
        return f"[{self.low:g}, {self.high:g}]" + (f" {self.unit}" if self.unit else "")

    def check(self, name: str, value: object) -> float | int:
        """``value`` as a float (an int); :class:`ArgumentError` naming ``name``, the value and
        :attr:`allowed` if it is not a number in the range (NaN included)."""
        if self.integer:
            return check_int(name, value, self.low, self.high)
        if isinstance(value, float | np.floating) and math.isnan(value):
            message = f"{name} must lie in {self.allowed}, got nan"
            raise ArgumentError(message, argument=name, value=value, allowed=self.allowed)
        return check_range(name, value, self.low, self.high, unit=self.unit)


@dataclass(frozen=True, kw_only=True)
class Option:
    """One option of a case.

    Attributes
    ----------
    name : str
        The keyword of ``predict`` / ``passage_signal`` (and the case's field).
    help : str
        One line for help texts (the command line's, the FMU's descriptions).
    default : object
        The default (None: required, or "not given").
    unit : str
        SI unit of a number ("" for none).
    low, high : float or None
        The allowed range of a number (None: unbounded); ``low_open``: low excluded.
    integer : bool
        The number is an int.
    choices : tuple of str
        The allowed names (a choice option), or ().
    scope : {"both", "prediction", "signal"}
        Whose option it is: predict's and passage_signal's, or one of them.
    flag : str or None
        The command-line flag (default ``--`` + name with dashes); None: not a plain flag.
    fmu : Limits or None
        The range of the FMU parameter that maps to this option (None: no FMU parameter).
    checked : bool
        True if :meth:`check` is the whole check (False: the case layer checks the value with
        what it needs besides, e.g. the soil for the speed or the band grid for accelerations).
    """

    name: str
    help: str
    default: object = None
    unit: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    integer: bool = False
    choices: tuple[str, ...] = ()
    scope: str = "both"
    flag: str | None = ""
    fmu: Limits | None = None
    checked: bool = True

    @property
    def option(self) -> str | None:
        """The command-line flag, e.g. ``--pulse-filter``."""
        if self.flag is None:
            return None
        return self.flag or "--" + self.name.replace("_", "-")

    @property
    def allowed(self) -> str:
        """The allowed values as the help texts state them, e.g. ``[0, 0.95]``."""
        if self.choices:
            return ", ".join(self.choices)
        unit = f" {self.unit}" if self.unit else ""
        if self.integer:
            return f"[{self.low}, {self.high}]"
        low = "-inf" if self.low is None else f"{self.low:g}"
        high = "inf" if self.high is None else f"{self.high:g}"
        opening = "(" if self.low_open or self.low is None else "["
        closing = ")" if self.high is None else "]"
        return f"{opening}{low}, {high}{closing}{unit}"

    def check(self, value: object, *, name: str | None = None):
        """``value`` checked and converted; :class:`ArgumentError` naming ``name`` (default
        the option's name), the value and :attr:`allowed`."""
        name = self.name if name is None else name
        if self.choices:
            return check_choice(name, value, self.choices)
        if self.integer:
            return check_int(name, value, self.low, self.high)
        if self.low == 0.0 and self.low_open and self.high is None:
            return check_positive(name, value, unit=self.unit)
        return check_range(
            name,
            value,
            -math.inf if self.low is None else self.low,
            math.inf if self.high is None else self.high,
            unit=self.unit,
            low_open=self.low_open,
        )


#: Support stiffness scatter q (formula 24).
_SCATTER = (0.0, 0.95)
#: q of a case whose track carries none (the paper's 50 %, Figs. 7d-f and 10).
DEFAULT_STIFFNESS_SCATTER = 0.5
#: Monte-Carlo realisations.
_REALISATIONS = (1, 100_000)
#: Largest receiver distance from the track, m, for predict, passage_signal, the command line
#: and the FMU alike (docs/resources.md, "Why 200 m"): the paper's measurements and transfer
#: functions span 3-64 m; at 200 m the predicted overall level is 55-59 dB below that at 10 m
#: (standard and site W, 160 km/h: a few um/s, below perception and the ambient level), the
#: bands above 31.5 Hz 43-97 dB down (material damping and spreading); and at distances near
#: the train's length (250 m) the whole train is one compact source while the scattered and
#: dynamic loads act on a 100 m section only. Cost does not decide it: 200 m costs what 10 m
#: costs (docs/resources.md).
MAX_DISTANCE = 200.0
#: Most receiver distances of one prediction: the soil's Bessel table grows with their number
#: (100 distances up to 200 m: 2.5 GB peak; docs/resources.md).
MAX_DISTANCES = 100

#: The options, in predict's parameter order (the order the case layer checks them in).
OPTIONS: tuple[Option, ...] = (
    Option(
        name="speed",
        help="train speed v_T, at least 1 m/s and subsonic (below 0.85 of the soil's slowest "
        "shear-wave velocity)",
        unit="m/s",
        low=1.0,  # the FMU's lowest train_speed: a passage's cost grows as 1/v (issue 22)
        flag=None,  # --speed (m/s) or --speed-kmh: railvib.shells.arguments.add_speed
        fmu=Limits(1.0, 100.0, "m/s"),
        checked=False,
    ),
    Option(
        name="stiffness_scatter",
        help="support stiffness scatter q of formula 24: k_0 (1 + q rand), rand ~ U(-1, 1) "
        f"(default: the track's own, if its file gives one, else {DEFAULT_STIFFNESS_SCATTER:g})",
        default=None,
        unit="",
        low=_SCATTER[0],
        high=_SCATTER[1],
        flag="--scatter",
        fmu=Limits(*_SCATTER),
    ),
    Option(
        name="distance",
        help="distance of the receiver from the track centre line",
        default=10.0,
        unit="m",
        low=0.0,
        low_open=True,
        high=MAX_DISTANCE,
        fmu=Limits(1.0, MAX_DISTANCE, "m"),
        checked=False,
    ),
    Option(
        name="wheelset_mass",
        help="unsprung mass per axle m_W (overrides the vehicle's)",
        unit="kg",
        flag=None,
        fmu=Limits(0.0, 1e4, "kg"),
        checked=False,
    ),
    Option(
        name="axle_load",
        help="static axle load F_0 (overrides the vehicle's)",
        unit="N",
        flag=None,
        fmu=Limits(0.0, 500e3, "N"),
        checked=False,
    ),
    Option(
        name="method",
        help="scattered axle pulses: the closed-form expectation over random supports or the "
        "paper's stochastic simulation",
        default="expectation",
        choices=("expectation", "monte-carlo"),
        scope="prediction",
    ),
    Option(
        name="realisations",
        help="random support realisations of the stochastic simulation",
        default=100,
        low=_REALISATIONS[0],
        high=_REALISATIONS[1],
        integer=True,
        scope="prediction",
        fmu=Limits(0, _REALISATIONS[1], integer=True),  # 0: the expectation
    ),
    Option(
        name="seed",
        help="seed of the random generator (the same seed gives the same result)",
        default=1,
        low=0,
        high=2**63 - 1,  # numpy takes any non-negative int; the command line's is 64-bit
        integer=True,
        fmu=Limits(0, 2**31 - 1, integer=True),  # an FMI 2 Integer (int32)
        checked=False,
    ),
    Option(
        name="pulse_filter",
        help="axle-pulse filter: the track model's H_sT or the paper's 1/(1+(f/f_0)^4), "
        "f_0 = 13 Hz at 160 km/h",
        default="track",
        choices=("track", "paper"),
    ),
    Option(
        name="support",
        help="track support: the continuous soil or its fitted Winkler approximation",
        default="continuous",
        choices=("continuous", "winkler"),
        checked=False,
    ),
    Option(
        name="reference_time",
        help="T_ref of the band rms values (formula 23)",
        default=2.0,
        unit="s",
        low=0.0,
        low_open=True,
        scope="prediction",
        flag=None,
    ),
    Option(
        name="unevenness",
        help="combined wheel/rail unevenness: paper (formula 26), a roughness spectrum in "
        "models/roughness (iso3095), or a CSV file: wavelength in m, level in dB re 1 um",
        default="paper",
        checked=False,
    ),
    Option(
        name="axle_box_acceleration",
        help="measured axle-box acceleration: band rms values, one per band; the dynamic loads "
        "are then m_W a (paper section 5.1)",
        unit="m/s2",
        low=0.0,
        high=1e4,
        fmu=Limits(0.0, 1e4, "m/s2"),  # one band's rms value
        checked=False,
    ),
    Option(
        name="refinement",
        help="factor on every quadrature and grid of the numerics (railvib.base.numerics): "
        "steps divided, node counts multiplied; 1 is within 1e-4 of the converged bands",
        default=1.0,
        low=0.25,
        high=4.0,
    ),
    Option(
        name="building",
        help="a building the vibration reaches (a name in models/buildings or a building "
        "file): adds its floor's vibration and the room's ground-borne noise (default: none, "
        "the free field)",
        default=None,
        checked=False,
    ),
    Option(
        name="storey",
        help="the building's storey whose floor and room are reported (1: the first suspended "
        "floor above the foundation; at most the building's storeys)",
        default=1,
        low=1,
        high=30,
        integer=True,
        fmu=Limits(1, 30, integer=True),
        checked=False,
    ),
    Option(
        name="sampling_rate",
        help="samples per second of a passage signal, above twice the top band's upper edge",
        default=1024.0,
        unit="Hz",
        high=100e3,
        scope="signal",
        checked=False,
    ),
    Option(
        name="duration",
        help="length of a passage signal (default: the passage window)",
        unit="s",
        low=0.0,
        low_open=True,
        scope="signal",
        flag=None,
    ),
)

#: The options by name.
OPTION: dict[str, Option] = {option.name: option for option in OPTIONS}

#: The ranges of :func:`railvib.engine.case.fmu_case`'s arguments, which an FMU's parameters
#: map to (the FMU states them as min/max and refuses a value outside them when it is set),
#: and of the FMU's own ``passage_start``.
FMU_LIMITS: dict[str, Limits] = {
    **{option.name: option.fmu for option in OPTIONS if option.fmu is not None},
    "passage_start": Limits(-1e6, 1e6, "s"),
}

#: The options a sweep varies (:func:`railvib.sweep`'s axes), in the order of its Cartesian
#: product (the first slowest).
SWEEP_AXES: tuple[str, ...] = ("speed", "distance", "stiffness_scatter")


def options_of(scope: str) -> tuple[Option, ...]:
    """The options of ``predict`` (``"prediction"``) or ``passage_signal`` (``"signal"``)."""
    return tuple(option for option in OPTIONS if option.scope in ("both", scope))


def defaults(scope: str) -> dict[str, object]:
    """The declared defaults of the options of ``scope`` (``"prediction"`` or ``"signal"``)."""
    return {option.name: option.default for option in options_of(scope)}
