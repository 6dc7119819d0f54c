"""Measured soil transfer functions and Rayleigh dispersion from CSV files (paper §5.2).

A transfer-function file has a header line naming its columns (any order, blank lines and
``#`` comments allowed) and one row per distance and frequency:

- ``distance_m`` (> 0) and ``frequency_Hz`` (> 0): where and at which frequency (for band
  values the band's centre);
- exactly one value column: ``compliance_m_per_N`` (|u/F|), ``mobility_m_per_s_per_N``
  (|v/F|) or ``accelerance_m_per_s2_per_N`` (|a/F|), each > 0; or a level in dB, any finite
  number: ``compliance_dB_re_1m_per_N``, ``mobility_dB_re_1m_per_s_per_N``,
  ``accelerance_dB_re_1m_per_s2_per_N`` or FTA's point-source transfer mobility
  ``transfer_mobility_dB_re_1uin_s_lbf`` (dB re 1 µin/s per lbf);
- optionally ``std_dB`` (> 0, the scatter between blows: the row's weight) and ``band``
  (``narrow`` or ``third-octave``: a narrow-band value at the frequency, or the value of the
  one-third-octave band centred there).

Every bad input is refused with a :class:`ValueError` naming the file, the line and the
column: a missing file, a missing or unknown column (an unknown unit is an unknown column), a
field that is not a finite number, a non-positive distance, frequency, magnitude or std_dB, an
unknown band kind, a row given twice, and data at one distance only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._csv import data_lines

#: 1 µin/s per lbf in (m/s)/N: the reference of FTA's transfer mobility level.
FTA_MOBILITY_REFERENCE = 25.4e-9 / 4.4482216152605

#: Value columns: name → (quantity, linear, reference of a level in SI units).
VALUE_COLUMNS = {
    "compliance_m_per_N": ("compliance", True, 1.0),
    "mobility_m_per_s_per_N": ("mobility", True, 1.0),
    "accelerance_m_per_s2_per_N": ("accelerance", True, 1.0),
    "compliance_dB_re_1m_per_N": ("compliance", False, 1.0),
    "mobility_dB_re_1m_per_s_per_N": ("mobility", False, 1.0),
    "accelerance_dB_re_1m_per_s2_per_N": ("accelerance", False, 1.0),
    "transfer_mobility_dB_re_1uin_s_lbf": ("mobility", False, FTA_MOBILITY_REFERENCE),
}
#: Power of iω that turns a compliance into the quantity.
QUANTITY_ORDER = {"compliance": 0, "mobility": 1, "accelerance": 2}
BAND_KINDS = ("narrow", "third-octave")
_REQUIRED = ("distance_m", "frequency_Hz")
_OPTIONAL = ("std_dB", "band")


@dataclass(frozen=True, eq=False)
class TransferData:
    """Measured transfer-function magnitudes, one entry per row of the file.

    Attributes
    ----------
    distance : ndarray
        Distance of each row, m.
    frequency : ndarray
        Frequency (or band centre) of each row, Hz.
    level : ndarray
        20 log10 of the magnitude in SI units (dB re 1 m/N, 1 (m/s)/N or 1 (m/s²)/N).
    std : ndarray or None
        Scatter of each row's level, dB (None: the file has none).
    band : ndarray of bool
        True where the row is a one-third-octave band value.
    quantity : str
        ``compliance``, ``mobility`` or ``accelerance``.
    source : str
        The file's name, for messages.
    """

    distance: np.ndarray
    frequency: np.ndarray
    level: np.ndarray
    std: np.ndarray | None
    band: np.ndarray
    quantity: str
    source: str = ""

    @property
    def distances(self) -> np.ndarray:
        """The distinct distances, m, ascending."""
        return np.unique(self.distance)


@dataclass(frozen=True, eq=False)
class DispersionData:
    """Measured Rayleigh phase velocities: ``frequency`` (Hz), ``velocity`` (m/s) and
    ``std`` (m/s, or None)."""

    frequency: np.ndarray
    velocity: np.ndarray
    std: np.ndarray | None
    source: str = ""


def _header(path: Path, rows, allowed: tuple[str, ...], what: str) -> tuple[int, list[str]]:
    try:
        number, names = next(rows)
    except StopIteration:
        raise ValueError(f"{path}: the {what} file has no header line and no data") from None
    seen = {}
    for column, name in enumerate(names, start=1):
        if name not in allowed:
            raise ValueError(
                f"{path}, line {number}, column {column}: unknown column {name!r} (an unknown "
                f"name or unit); allowed: {', '.join(allowed)}"
            )
        if name in seen:
            raise ValueError(
                f"{path}, line {number}, column {column}: column {name!r} was already given "
                f"in column {seen[name]}"
            )
        seen[name] = column
    return number, names


def _number(path: Path, number: int, column: int, name: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise ValueError(
            f"{path}, line {number}, column {column} ({name}): {text!r} is not a finite number"
        )
    return value


def _positive(path: Path, number: int, column: int, name: str, value: float, unit: str) -> None:
    if not value > 0.0:
        raise ValueError(
            f"{path}, line {number}, column {column} ({name}): must lie in (0, inf) {unit}, "
            f"got {value!r}"
        )


def read_transfer_csv(path: object, *, bands: bool = False) -> TransferData:
    """Read measured transfer functions (see the module's description of the file).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.
    bands : bool
        Take every row as a one-third-octave band value (a ``band`` column, if any, must then
        say ``third-octave`` throughout).

    Returns
    -------
    TransferData

    Raises
    ------
    ValueError
        Naming the file, the line and the column of the first bad value.
    """
    path = Path(path)
    rows = data_lines(path, "transfer-function")
    header_line, names = _header(
        path, rows, (*_REQUIRED, *VALUE_COLUMNS, *_OPTIONAL), "transfer-function"
    )
    values = [name for name in names if name in VALUE_COLUMNS]
    for required in _REQUIRED:
        if required not in names:
            raise ValueError(
                f"{path}, line {header_line}: missing column {required!r} (columns: "
                f"{', '.join(names)})"
            )
    if len(values) != 1:
        found = ", ".join(values) or "none"
        raise ValueError(
            f"{path}, line {header_line}: needs exactly one value column of "
            f"{', '.join(VALUE_COLUMNS)}; found {found}"
        )
    quantity, linear, reference = VALUE_COLUMNS[values[0]]
    columns = {name: column for column, name in enumerate(names)}
    table: dict[str, list] = {"distance_m": [], "frequency_Hz": [], "value": [], "std_dB": []}
    band: list[bool] = []
    seen: dict[tuple[float, float], int] = {}
    for number, fields in rows:
        if len(fields) != len(names):
            raise ValueError(
                f"{path}, line {number}, column {min(len(fields), len(names)) + 1}: expected "
                f"{len(names)} columns ({', '.join(names)}), got {len(fields)}"
            )
        row = _transfer_row(path, number, fields, columns, values[0], linear, bands)
        key = (row["distance_m"], row["frequency_Hz"])
        if key in seen:
            raise ValueError(
                f"{path}, line {number}, column {columns['frequency_Hz'] + 1} (frequency_Hz): "
                f"distance {key[0]!r} m and frequency {key[1]!r} Hz were already given on "
                f"line {seen[key]}"
            )
        seen[key] = number
        for name in table:
            table[name].append(row.get(name))
        band.append(row["band"])
    return _transfer_data(path, table, band, quantity, linear, reference, "std_dB" in names)


def _transfer_row(path, number, fields, columns, value_name, linear, bands) -> dict:
    row = {}
    for name in ("distance_m", "frequency_Hz", value_name, "std_dB"):
        if name not in columns:
            continue
        column = columns[name]
        value = _number(path, number, column + 1, name, fields[column])
        if name == value_name:
            if linear:
                _positive(path, number, column + 1, name, value, "(a magnitude)")
            row["value"] = value
        else:
            unit = {"distance_m": "m", "frequency_Hz": "Hz", "std_dB": "dB"}[name]
            _positive(path, number, column + 1, name, value, unit)
            row[name] = value
    is_band = bands
    if "band" in columns:
        text = fields[columns["band"]].lower().replace("_", "-").replace(" ", "-")
        if text in ("1/3-octave", "third-octave-band", "one-third-octave"):
            text = "third-octave"
        if text not in BAND_KINDS or (bands and text != "third-octave"):
            allowed = "third-octave (with --bands)" if bands else " or ".join(BAND_KINDS)
            raise ValueError(
                f"{path}, line {number}, column {columns['band'] + 1} (band): must be "
                f"{allowed}, got {fields[columns['band']]!r}"
            )
        is_band = text == "third-octave"
    row["band"] = is_band
    return row


def _transfer_data(path, table, band, quantity, linear, reference, has_std) -> TransferData:
    distance = np.array(table["distance_m"], dtype=float)
    if distance.size == 0:
        raise ValueError(f"{path}: has a header but no data rows")
    if np.unique(distance).size < 2:
        raise ValueError(
            f"{path}: needs rows at two distances at least (a soil's layering shows in how the "
            f"transfer changes with distance), got only {float(distance[0])!r} m"
        )
    value = np.array(table["value"], dtype=float)
    level = 20.0 * np.log10(value) if linear else value + 20.0 * math.log10(reference)
    return TransferData(
        distance=distance,
        frequency=np.array(table["frequency_Hz"], dtype=float),
        level=level,
        std=np.array(table["std_dB"], dtype=float) if has_std else None,
        band=np.array(band, dtype=bool),
        quantity=quantity,
        source=path.name,
    )


def read_dispersion_csv(path: object) -> DispersionData:
    """Read a measured Rayleigh dispersion curve: columns ``frequency_Hz``,
    ``phase_velocity_m_per_s`` and optionally ``std_m_per_s`` (all > 0), one row per frequency.

    Raises
    ------
    ValueError
        Naming the file, the line and the column of the first bad value, or the file (fewer
        than two rows).
    """
    path = Path(path)
    rows = data_lines(path, "dispersion")
    allowed = ("frequency_Hz", "phase_velocity_m_per_s", "std_m_per_s")
    header_line, names = _header(path, rows, allowed, "dispersion")
    for required in allowed[:2]:
        if required not in names:
            raise ValueError(f"{path}, line {header_line}: missing column {required!r}")
    units = {"frequency_Hz": "Hz", "phase_velocity_m_per_s": "m/s", "std_m_per_s": "m/s"}
    table: dict[str, list[float]] = {name: [] for name in names}
    lines: dict[float, int] = {}
    for number, fields in rows:
        if len(fields) != len(names):
            raise ValueError(
                f"{path}, line {number}, column {min(len(fields), len(names)) + 1}: expected "
                f"{len(names)} columns ({', '.join(names)}), got {len(fields)}"
            )
        for column, (name, text) in enumerate(zip(names, fields, strict=True), start=1):
            value = _number(path, number, column, name, text)
            _positive(path, number, column, name, value, units[name])
            if name == "frequency_Hz" and value in lines:
                raise ValueError(
                    f"{path}, line {number}, column {column} (frequency_Hz): {value!r} Hz was "
                    f"already given on line {lines[value]}"
                )
            if name == "frequency_Hz":
                lines[value] = number
            table[name].append(value)
    if len(table["frequency_Hz"]) < 2:
        raise ValueError(f"{path}: needs at least 2 rows, got {len(table['frequency_Hz'])}")
    return DispersionData(
        frequency=np.array(table["frequency_Hz"]),
        velocity=np.array(table["phase_velocity_m_per_s"]),
        std=np.array(table["std_m_per_s"]) if "std_m_per_s" in table else None,
        source=path.name,
    )
