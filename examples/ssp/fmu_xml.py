"""Finish a pythonfmu 0.7 modelDescription.xml so that `fmpy validate` accepts it.

pythonfmu 0.7 writes no units, no InitialUnknowns and leaves Integer/Boolean without
variability. The units are taken from the variable descriptions ("... [N/m]"), so a
model states each unit once, where it documents the variable.
"""
from __future__ import annotations

import re
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

# SI base-unit exponents (FMI 2.0 BaseUnit attributes) of the units the example uses
BASE_UNITS = {
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "s": {"s": 1},
    "kg": {"kg": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N/m": {"kg": 1, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
    "rad": {"rad": 1},
    "Pa": {"kg": 1, "m": -1, "s": -2},
}
_UNIT_IN_TEXT = re.compile(r"\[([^\]]+)\]\s*$")

# FMI 2.0 order of the children of fmiModelDescription
_ORDER = ["ModelExchange", "CoSimulation", "UnitDefinitions", "TypeDefinitions", "LogCategories", "DefaultExperiment",
          "VendorAnnotations", "ModelVariables", "ModelStructure"]


def unit_of(description: str | None) -> str | None:
    m = _UNIT_IN_TEXT.search(description or "")
    if not m or m.group(1) == "-":
        return None
    if m.group(1) not in BASE_UNITS:
        raise ValueError(f"unit [{m.group(1)}] in {description!r} has no base-unit entry")
    return m.group(1)


def finish_xml(xml: bytes, units: dict[str, str] | None = None) -> bytes:
    """Return the fixed XML; `units` overrides or adds units by variable name."""
    root = ET.fromstring(xml)
    used = set()
    variables = root.find("ModelVariables").findall("ScalarVariable")
    for sv in variables:
        typed = sv[0]
        unit = (units or {}).get(sv.get("name")) or unit_of(sv.get("description"))
        if typed.tag == "Real" and unit:
            typed.set("unit", unit)
            used.add(unit)
        if typed.tag in ("Integer", "Boolean", "String") and sv.get("variability") is None:
            fixed = sv.get("causality") in ("parameter", "calculatedParameter")
            sv.set("variability", "fixed" if fixed else "discrete")
    if used:
        defs = ET.Element("UnitDefinitions")
        for name in sorted(used):
            ET.SubElement(ET.SubElement(defs, "Unit", name=name), "BaseUnit",
                          {k: str(v) for k, v in BASE_UNITS[name].items()})
        old = root.find("UnitDefinitions")
        if old is not None:
            root.remove(old)
        root.append(defs)  # placed by the sort below
    structure = root.find("ModelStructure")
    if structure.find("InitialUnknowns") is None:
        unknowns = [i for i, sv in enumerate(variables, start=1)
                    if (sv.get("causality") == "output" and sv.get("initial") in (None, "calculated", "approx"))
                    or sv.get("causality") == "calculatedParameter"]
        if unknowns:
            init = ET.Element("InitialUnknowns")
            for i in unknowns:
                ET.SubElement(init, "Unknown", index=str(i))
            pos = 1 if structure.find("Outputs") is not None else 0
            if structure.find("Derivatives") is not None:
                pos += 1
            structure.insert(pos, init)
    root[:] = sorted(root, key=lambda e: _ORDER.index(e.tag) if e.tag in _ORDER else len(_ORDER))
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")


def finish_fmu(fmu: Path, units: dict[str, str] | None = None) -> None:
    """Rewrite the FMU's modelDescription.xml in place and fail loudly on validation findings."""
    from fmpy.validation import validate_fmu

    from fmu_support import fmu_archive     # the project's own (build_models.py puts fmu_src on sys.path)

    fmu = Path(fmu)
    with zipfile.ZipFile(fmu) as z:
        xml = z.read("modelDescription.xml")
    fmu_archive.rewrite(fmu, {"modelDescription.xml": finish_xml(xml, units)})
    problems = validate_fmu(str(fmu))
    if problems:
        raise RuntimeError(f"{fmu.name}: fmpy validate found problems:\n" + "\n".join(problems))
