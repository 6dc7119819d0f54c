"""Measured excitation data from files: named roughness spectra (``models/roughness/``) and CSV
files of roughness spectra and axle-box band accelerations (what they mean for the dynamic axle
loads: :mod:`railvib.physics.excitation`).
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np

from ..physics.excitation import AXLE_BOX_ACCELERATION_RANGE, LEVEL_RANGE, RoughnessSpectrum
from ._csv import data_lines
from .models import models_directory

__all__ = ["load_roughness", "read_axle_box_csv", "read_roughness_csv", "roughness_names"]

#: Folder of models/ that holds the named roughness spectra.
ROUGHNESS_FOLDER = "roughness"
_TOML_KEYS = ("description", "source", "wavelength", "level")


def _models_roughness() -> Path:
    return models_directory() / ROUGHNESS_FOLDER


def roughness_names() -> list[str]:
    """Names of the roughness spectra in ``models/roughness/`` (``*.toml``), sorted."""
    folder = _models_roughness()
    return sorted(path.stem for path in folder.glob("*.toml")) if folder.is_dir() else []


def load_roughness(name: str) -> RoughnessSpectrum:
    """The roughness spectrum ``models/roughness/<name>.toml`` (e.g. ``"iso3095"``).

    The file holds ``wavelength`` (m) and ``level`` (dB re 1 µm) arrays of one length, a
    ``description`` and the ``source`` of the values.

    Raises
    ------
    ValueError
        Naming the file and the key, if the name is unknown or the file is malformed.
    """
    names = roughness_names()
    if name not in names:
        raise ValueError(
            f"unknown roughness spectrum {name!r}; models/{ROUGHNESS_FOLDER} holds "
            f"{', '.join(names) or 'none'}"
        )
    path = _models_roughness() / f"{name}.toml"
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as error:
        raise ValueError(f"{path}: cannot be read as TOML: {error}") from None
    unknown = sorted(set(data) - set(_TOML_KEYS))
    if unknown:
        raise ValueError(f"{path}: unknown key {unknown[0]!r}; allowed: {', '.join(_TOML_KEYS)}")
    arrays = {}
    for key in ("wavelength", "level"):
        value = data.get(key)
        if not isinstance(value, list) or not all(
            isinstance(item, int | float) and not isinstance(item, bool) for item in value
        ):
            raise ValueError(f"{path}: {key}: must be an array of numbers")
        arrays[key] = value
    for key in ("description", "source"):
        if not isinstance(data.get(key, ""), str):
            raise ValueError(f"{path}: {key}: must be a string")
    try:
        return RoughnessSpectrum(
            wavelength=arrays["wavelength"],
            level=arrays["level"],
            name=name,
            source=data.get("source", ""),
        )
    except ValueError as error:
        raise ValueError(f"{path}: {error}") from None


def _csv_rows(path: Path, what: str):
    """Numeric rows of a two-column CSV: yields (line number, [value, value]).

    Blank lines and lines starting with ``#`` are skipped, and so is one header line before the
    first data line if its first field is not a number. Every error names file, line, column.
    """
    seen_data = header_done = False
    for number, fields in data_lines(path, what):
        if not seen_data and not header_done and _number(fields[0]) is None:
            header_done = True
            continue
        if len(fields) != 2:
            column = min(len(fields), 3)
            raise ValueError(
                f"{path}, line {number}, column {column}: expected 2 columns, got {len(fields)}"
            )
        values = []
        for column, item in enumerate(fields, start=1):
            value = _number(item)
            if value is None or not math.isfinite(value):
                raise ValueError(
                    f"{path}, line {number}, column {column}: {item!r} is not a finite number"
                )
            values.append(value)
        seen_data = True
        yield number, values


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def read_roughness_csv(path: object) -> RoughnessSpectrum:
    """A user's roughness spectrum from a CSV file: wavelength in m, level in dB re 1 µm.

    Two columns per line (``wavelength_m,level_dB``); an optional header line, blank lines and
    ``#`` comments are allowed; at least two rows, distinct wavelengths.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    RoughnessSpectrum

    Raises
    ------
    ValueError
        Naming the file, the line and the column of the first bad value (a missing file,
        a wrong column count, a value that is not a finite number, a wavelength <= 0, a level
        outside [-60, 80] dB, a wavelength given twice) or the file (fewer than two rows).
    """
    path = Path(path)
    wavelengths, levels, lines = [], [], {}
    low, high = LEVEL_RANGE
    for number, (wavelength, level) in _csv_rows(path, "roughness"):
        if not wavelength > 0.0:
            raise ValueError(
                f"{path}, line {number}, column 1: wavelength must lie in (0, inf) m, "
                f"got {wavelength!r}"
            )
        if not low <= level <= high:
            raise ValueError(
                f"{path}, line {number}, column 2: level must lie in [{low:g}, {high:g}] dB re "
                f"1 µm, got {level!r}"
            )
        if wavelength in lines:
            raise ValueError(
                f"{path}, line {number}, column 1: wavelength {wavelength!r} m was already "
                f"given on line {lines[wavelength]}"
            )
        lines[wavelength] = number
        wavelengths.append(wavelength)
        levels.append(level)
    if len(wavelengths) < 2:
        raise ValueError(
            f"{path}: needs at least 2 rows of wavelength (m), level (dB re 1 µm), got "
            f"{len(wavelengths)}"
        )
    return RoughnessSpectrum(wavelength=wavelengths, level=levels, name=path.name, source=str(path))


def read_axle_box_csv(path: object, band_centres: object) -> np.ndarray:
    """Axle-box band accelerations from a CSV file: band centre in Hz, rms acceleration in m/s².

    One row per band of ``band_centres`` (nominal or exact centres, in order); an optional
    header line, blank lines and ``#`` comments are allowed.

    Returns
    -------
    numpy.ndarray
        a_b, m/s², shape of ``band_centres``.

    Raises
    ------
    ValueError
        Naming the file, the line and the column of the first bad value (a frequency that is
        not the expected band centre within 2 %, an acceleration outside [0, 1e4] m/s²), or the
        file (a wrong number of rows).
    """
    path = Path(path)
    centres = np.asarray(band_centres, dtype=float)
    low, high = AXLE_BOX_ACCELERATION_RANGE
    values = []
    for number, (frequency, acceleration) in _csv_rows(path, "axle-box acceleration"):
        index = len(values)
        if index < centres.size and abs(frequency / centres[index] - 1.0) > 0.02:
            raise ValueError(
                f"{path}, line {number}, column 1: band centre must be {centres[index]:.4g} Hz "
                f"(row {index + 1} of the {centres.size} bands), got {frequency!r}"
            )
        if not low <= acceleration <= high:
            raise ValueError(
                f"{path}, line {number}, column 2: acceleration must lie in [{low:g}, {high:g}] "
                f"m/s², got {acceleration!r}"
            )
        values.append(acceleration)
    if len(values) != centres.size:
        raise ValueError(
            f"{path}: needs {centres.size} rows (one per band, {centres[0]:g}–{centres[-1]:g} "
            f"Hz), got {len(values)}"
        )
    return np.array(values)
