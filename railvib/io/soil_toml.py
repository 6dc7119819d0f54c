"""Soil model files written by railvib (the ``models/soils`` format, read by ``load_soil``).

:func:`soil_toml` gives the text of a soil file: ``description``, one ``[[layers]]`` table per
layer (top first) and ``[halfspace]``, every value with its unit in a comment, floats written
with ``repr`` (exact, so a file read back gives the very soil written). :func:`write_soil_toml`
writes it atomically.
"""

from __future__ import annotations

import json
from pathlib import Path

_UNITS = {
    "thickness": "m",
    "shear_wave_velocity": "m/s",
    "poisson_ratio": "1",
    "density": "kg/m^3",
    "damping": "1",
}


def _table(material, keys, notes: dict[str, str]) -> list[str]:
    lines = []
    for key in keys:
        note = notes.get(key, "")
        lines.append(f"{key} = {float(getattr(material, key))!r}  # {_UNITS[key]}{note}")
    return lines


def soil_dict(soil) -> dict:
    """``soil`` as the tables of its TOML file: ``{"layers": [...], "halfspace": {...}}`` (no
    ``layers`` for a half-space)."""
    layers = getattr(soil, "layers", ())
    halfspace = getattr(soil, "halfspace", soil)
    table = {}
    if layers:
        table["layers"] = [{key: float(getattr(layer, key)) for key in _UNITS} for layer in layers]
    table["halfspace"] = {key: float(getattr(halfspace, key)) for key in tuple(_UNITS)[1:]}
    return table


def soil_toml(soil, description: str, *, header: str = "", notes: dict | None = None) -> str:
    """The TOML text of ``soil`` (a HalfSpace or LayeredSoil).

    Parameters
    ----------
    soil : HalfSpace or LayeredSoil
        The soil.
    description : str
        The file's ``description``.
    header : str
        Comment lines put first (without the ``#``), e.g. how the soil was obtained.
    notes : dict, optional
        Per TOML-style name (``layers[0].thickness``) a note appended to its comment.
    """
    notes = notes or {}
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    lines += [f"description = {json.dumps(description, ensure_ascii=False)}", ""]
    layers = getattr(soil, "layers", ())
    halfspace = getattr(soil, "halfspace", soil)
    for index, layer in enumerate(layers):
        prefix = f"layers[{index}]."
        local = {k[len(prefix) :]: v for k, v in notes.items() if k.startswith(prefix)}
        lines.append("[[layers]]" + ("  # top layer" if index == 0 else ""))
        lines += _table(layer, tuple(_UNITS), local)
        lines.append("")
    local = {k[len("halfspace.") :]: v for k, v in notes.items() if k.startswith("halfspace.")}
    lines.append("[halfspace]")
    lines += _table(halfspace, tuple(_UNITS)[1:], local)
    return "\n".join(lines) + "\n"


def write_soil_toml(path, soil, description: str, **options) -> Path:
    """Write :func:`soil_toml` to ``path`` atomically; returns the path."""
    from ..base.files import write_text_atomically

    return write_text_atomically(path, soil_toml(soil, description, **options))
