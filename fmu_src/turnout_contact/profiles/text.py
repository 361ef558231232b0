"""Readers of plain two-column text and CSV profile files.

Text: one ``y z`` pair a line, whitespace separated; blank lines and lines
starting with ``#``, ``%`` or ``!`` are skipped. CSV: a header row naming the
columns (``y`` or ``x`` for the lateral, ``z`` for the vertical coordinate,
any case, optionally with a unit such as ``y_mm`` or ``z [m]``), then one
row per point; ``,``, ``;`` or tab separated.

Both take z positive downward (the project convention). Points may come in
any order and repeat: the profile sorts them and merges duplicates. The
length unit is ``'mm'`` or ``'m'``; with none given, mm is assumed and an
implausible extent (under 1 mm or over 1 m across) draws a
:class:`ProfileUnitWarning`.
"""
from __future__ import annotations

import csv
import re
import warnings
from pathlib import Path

import numpy as np

from ..errors import InputError, ProfileFileError
from ._points import read_lines, to_profile
from .profile import Profile

UNIT_TO_MM = {"mm": 1.0, "m": 1000.0}
#: a rail head or wheel tread spans tens of mm; outside this span (mm) the unit is suspect
PLAUSIBLE_SPAN_MM = (1.0, 1000.0)
COMMENT_PREFIXES = ("#", "%", "!")


class ProfileUnitWarning(UserWarning):
    """The size of a profile suggests the wrong length unit."""


def read_text(path, unit: str | None = None, kind: str = "rail") -> Profile:
    """Two-column ``y z`` text file in ``unit`` ('mm' or 'm'; default mm)."""
    path = Path(path)
    scale = _scale(unit)
    rows = []
    for lineno, line in enumerate(read_lines(path, encoding="utf-8-sig"), start=1):
        text = line.strip()
        if not text or text.startswith(COMMENT_PREFIXES):
            continue
        fields = text.split()
        if len(fields) != 2:
            raise ProfileFileError(path, f"expected two numbers 'y z', found {len(fields)} fields: "
                                         f"{text[:40]!r}", lineno)
        rows.append(_numbers(path, fields, lineno, text))
    return _finish(path, rows, scale, unit, kind)


def read_csv(path, unit: str | None = None, kind: str = "rail") -> Profile:
    """CSV with a header row naming a lateral (y/x) and a vertical (z) column."""
    path = Path(path)
    lines = read_lines(path, encoding="utf-8-sig")
    first = next((i for i, l in enumerate(lines) if l.strip() and not l.lstrip().startswith(COMMENT_PREFIXES)),
                 None)
    if first is None:
        raise ProfileFileError(path, "empty file: no header row")
    header_line = lines[first]
    delimiter = max(",;\t", key=header_line.count)
    reader = csv.reader(lines[first:], delimiter=delimiter)
    header = next(reader)
    iy, iz, header_unit = _columns(path, header, first + 1)
    if unit is None:
        unit = header_unit
    scale = _scale(unit)
    rows = []
    for offset, fields in enumerate(reader, start=first + 2):
        if not any(f.strip() for f in fields) or fields[0].lstrip().startswith(COMMENT_PREFIXES):
            continue
        if len(fields) <= max(iy, iz):
            raise ProfileFileError(path, f"row has {len(fields)} fields, the header {len(header)}", offset)
        rows.append(_numbers(path, [fields[iy], fields[iz]], offset, delimiter.join(fields)))
    return _finish(path, rows, scale, unit, kind)


# ------------------------------------------------------------------ helpers
def _scale(unit: str | None) -> float:
    if unit is None:
        return 1.0
    try:
        return UNIT_TO_MM[str(unit).lower()]
    except KeyError:
        raise InputError("unit", unit, "unknown length unit", "'mm' or 'm'") from None


def _numbers(path: Path, fields: list[str], lineno: int, text: str) -> tuple[float, float]:
    try:
        y, z = (float(f) for f in fields)
    except ValueError:
        raise ProfileFileError(path, f"non-numeric value in {text[:40]!r}", lineno) from None
    if not (np.isfinite(y) and np.isfinite(z)):
        raise ProfileFileError(path, f"NaN or infinite value in {text[:40]!r}", lineno)
    return y, z


_COLUMN = re.compile(r"^\s*([a-z]+)\s*(?:[_\s(\[]\s*(mm|m)\s*[)\]]?)?\s*$", re.IGNORECASE)


def _columns(path: Path, header: list[str], lineno: int):
    """Indices of the lateral and vertical columns and the unit the header names (or None)."""
    iy = iz = None
    units = set()
    for i, name in enumerate(header):
        m = _COLUMN.match(name)
        if not m:
            continue
        axis = m.group(1).lower()
        if axis in ("y", "x") and iy is None:
            iy = i
        elif axis == "z" and iz is None:
            iz = i
        else:
            continue
        if m.group(2):
            units.add(m.group(2).lower())
    if iy is None or iz is None:
        raise ProfileFileError(path, f"the header {header!r} must name a lateral column (y or x) "
                                     f"and a vertical column (z)", lineno)
    if len(units) > 1:
        raise ProfileFileError(path, f"the header mixes units {sorted(units)}", lineno)
    return iy, iz, (units.pop() if units else None)


def _finish(path: Path, rows, scale: float, unit: str | None, kind: str) -> Profile:
    if not rows:
        raise ProfileFileError(path, "no profile points found (empty file?)")
    pts = np.array(rows, dtype=float) * scale
    check_plausible_span(path, pts[:, 0], unit)
    return to_profile(path, pts[:, 0], pts[:, 1], kind=kind, name=path.stem)


def check_plausible_span(path, y_mm: np.ndarray, unit: str | None) -> None:
    """Warn if the lateral extent (mm) is implausible for a rail or wheel profile."""
    span = float(np.ptp(y_mm)) if y_mm.size else 0.0
    lo, hi = PLAUSIBLE_SPAN_MM
    given = f"unit={unit!r}" if unit else "no unit given, so mm assumed"
    if span < lo:
        warnings.warn(f"{path}: the profile spans only {span:.4g} mm laterally ({given}); "
                      f"if the file is in metres, {how_to_give_unit('m')}", ProfileUnitWarning, stacklevel=4)
    elif span > hi:
        warnings.warn(f"{path}: the profile spans {span:.4g} mm laterally ({given}); "
                      f"if the file is in mm, {how_to_give_unit('mm')}", ProfileUnitWarning, stacklevel=4)


def how_to_give_unit(unit: str) -> str:
    """How each front end sets a profile file's unit (the warning reaches Python, CLI and FMU users)."""
    return (f"give the unit: unit={unit!r} in Python, --unit {unit} on the command line, "
            f"profile_unit = \"{unit}\" in the FMU, or 'unit {unit}' in a panel file")
