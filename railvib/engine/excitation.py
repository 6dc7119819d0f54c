"""The excitation options of a case: ``unevenness`` and ``axle_box_acceleration`` resolved and
checked once (what they mean: :mod:`railvib.physics.excitation`; files: :mod:`railvib.io.measured`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from ..io.measured import load_roughness, read_roughness_csv, roughness_names
from ..physics.excitation import Excitation, RoughnessSpectrum, check_axle_box_acceleration

__all__ = ["resolve_excitation", "roughness_spectrum"]


def roughness_spectrum(unevenness: object) -> RoughnessSpectrum | None:
    """The roughness spectrum that ``unevenness`` names, or None for ``"paper"``.

    ``unevenness`` is ``"paper"``, a name in ``models/roughness/`` (``"iso3095"``), the path of
    a CSV file (an ``os.PathLike``, or a ``str`` that ends in ``.csv`` or names a file), or a
    RoughnessSpectrum.
    """
    if isinstance(unevenness, RoughnessSpectrum):
        return unevenness
    if isinstance(unevenness, str) and unevenness == "paper":
        return None
    if isinstance(unevenness, str) and unevenness in roughness_names():
        return load_roughness(unevenness)
    if isinstance(unevenness, os.PathLike) or (
        isinstance(unevenness, str)
        and (unevenness.lower().endswith(".csv") or Path(unevenness).is_file())
    ):
        return read_roughness_csv(unevenness)
    allowed = ", ".join(repr(name) for name in ["paper", *roughness_names()])
    raise ValueError(
        f"unevenness must be one of {allowed}, the path of a CSV file (wavelength in m, level "
        f"in dB re 1 µm) or a RoughnessSpectrum, got {unevenness!r}"
    )


def resolve_excitation(options: Mapping[str, object], *, n_bands: int) -> Excitation | None:
    """Check the excitation options of a case once; None for the default (formula 26).

    Parameters
    ----------
    options : mapping
        The case's options; read are ``unevenness`` (``"paper"``, a name in
        ``models/roughness/``, a CSV path, or a :class:`RoughnessSpectrum`; default
        ``"paper"``) and ``axle_box_acceleration`` (``n_bands`` band rms axle-box
        accelerations, m/s², in [0, 1e4]; default None).
    n_bands : int
        Number of bands of predict's grid.

    Raises
    ------
    ValueError
        Naming the value and what is allowed; also if both inputs are given (the axle-box
        route bypasses the unevenness).
    """
    given = options.get("unevenness", "paper")
    roughness = roughness_spectrum(given)
    acceleration = options.get("axle_box_acceleration")
    if acceleration is None:
        return None if roughness is None else Excitation(roughness=roughness)
    if roughness is not None:
        raise ValueError(
            "give unevenness or axle_box_acceleration, not both: measured axle-box "
            f"accelerations bypass the irregularity model (got unevenness={given!r})"
        )
    a = check_axle_box_acceleration(acceleration)
    if a.shape != (n_bands,):
        raise ValueError(
            f"axle_box_acceleration must hold {n_bands} band values (one per band of predict's "
            f"grid), got shape {a.shape}"
        )
    a.setflags(write=False)
    return Excitation(axle_box_acceleration=a)
