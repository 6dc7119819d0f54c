"""The coupled example's system (RailVib.fmu drives Building.fmu) as an SSP 1.0 file.

    python examples/coupled_system_ssp.py                  # -> dist/CoupledSystem.ssp
    python examples/coupled_system_ssp.py --out system.ssp

The archive holds ``SystemStructure.ssd`` and both FMUs under ``resources/``: components
``railvib`` and ``building``, and one connection ``railvib.v_ground -> building.v_base``; the
FMUs keep their default parameters (160 km/h at 10 m, passage from t = 0; a 10 Hz storey), so
every host that reads SSP (``fmpy.ssp.simulate_ssp``, libcosim's
``CosimExecution.from_ssp_file``) runs the same system. (fmpy 0.3.32 applies no parameter
bindings of an SSD, which is why the file has none.)
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import zipfile
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, register_namespace, tostring

HERE = Path(__file__).resolve().parent
DIST = HERE.parent / "dist"
SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"

#: (component, FMU file, connectors as (name, kind)); railvib.v_ground feeds building.v_base.
COMPONENTS = (
    ("railvib", "RailVib.fmu", (("v_ground", "output"),)),
    (
        "building",
        "Building.fmu",
        (("v_base", "input"), ("v_floor", "output"), ("a_floor", "output")),
    ),
)


def system_description() -> bytes:
    """``SystemStructure.ssd``: the two components, their connectors, the connection."""
    register_namespace("ssd", SSD)  # readers such as libcosim's match the usual prefixes
    register_namespace("ssc", SSC)
    root = Element(f"{{{SSD}}}SystemStructureDescription", {"version": "1.0", "name": "Coupled"})
    system = SubElement(root, f"{{{SSD}}}System", {"name": "CoupledSystem"})
    elements = SubElement(system, f"{{{SSD}}}Elements")
    for name, source, connectors in COMPONENTS:
        component = SubElement(
            elements,
            f"{{{SSD}}}Component",
            {
                "name": name,
                "source": f"resources/{source}",
                "type": "application/x-fmu-sharedlibrary",
            },
        )
        listed = SubElement(component, f"{{{SSD}}}Connectors")
        for connector, kind in connectors:
            element = SubElement(listed, f"{{{SSD}}}Connector", {"name": connector, "kind": kind})
            SubElement(element, f"{{{SSC}}}Real")
    connections = SubElement(system, f"{{{SSD}}}Connections")
    ends = {"startElement": "railvib", "startConnector": "v_ground"}
    ends |= {"endElement": "building", "endConnector": "v_base"}
    SubElement(connections, f"{{{SSD}}}Connection", ends)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root)


def write_ssp(path: Path | str, railvib_fmu: Path | str, building_fmu: Path | str) -> Path:
    """Write the system to ``path`` (a ``.ssp`` zip), atomically; return its path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".ssp", dir=path.parent)
    os.close(handle)
    try:
        with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as archive:
            archive.writestr("SystemStructure.ssd", system_description())
            archive.write(railvib_fmu, "resources/RailVib.fmu")
            archive.write(building_fmu, "resources/Building.fmu")
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


def check_arguments(arguments: argparse.Namespace) -> None:
    """Refuse, before anything is written, an FMU file that is missing or not an FMU and an
    output that is not a ``.ssp`` file (ValueError)."""
    for option, fmu in (("--railvib", arguments.railvib), ("--building", arguments.building)):
        if not fmu.is_file():
            raise ValueError(
                f"{option} {str(fmu)!r} is missing: build it first (python build_fmu.py; "
                "python examples/building/build_building_fmu.py)"
            )
        if not _is_fmu(fmu):
            raise ValueError(
                f"{option} must be an FMU (a zip with modelDescription.xml), got {str(fmu)!r}"
            )
    if arguments.out.suffix.lower() != ".ssp":
        raise ValueError(f"--out must end in .ssp, got {str(arguments.out)!r}")


def _is_fmu(path: Path) -> bool:
    if not zipfile.is_zipfile(path):
        return False
    with zipfile.ZipFile(path) as archive:
        return "modelDescription.xml" in archive.namelist()


def main(argv: list[str] | None = None) -> int:
    from railvib.shells.arguments import Parser  # exit 2; an option given twice is refused

    parser = Parser(description=__doc__.splitlines()[0])
    parser.add_argument("--railvib", type=Path, default=DIST / "RailVib.fmu")
    parser.add_argument("--building", type=Path, default=DIST / "Building.fmu")
    parser.add_argument("--out", type=Path, default=DIST / "CoupledSystem.ssp")
    arguments = parser.parse_args(argv)
    try:
        check_arguments(arguments)
    except ValueError as error:
        print(f"{Path(__file__).name}: error: {error}", file=sys.stderr)
        return 2
    print(f"wrote {write_ssp(arguments.out, arguments.railvib, arguments.building)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
