"""CONTACT's slices files (``.slcs``): a rail profile varying along the track.

The format, as CONTACT (Vollebregt, Vtech CMCC) reads it: ``%`` or ``!`` start a
comment; blank lines are skipped; each header line holds its numbers first and
may go on with free text (the names of its values)::

    % switch rail sections
    0.0    1.0        S_OFFSET, S_SCALE
    3                 NSLC: number of slices
    0  0  0           NFEAT, NKINK, NACCEL (features of the slices' parts)
    1                 S_METHOD: 1 interpolating, 2 approximating spline along s
    1000.0  'w10.prr' S_SLC and profile file, one line per slice (NSLC lines)
    3000.0  'w20.prr'
    6000.0  'w35.prr'

A slice lies at ``S_SCALE * (S_OFFSET + S_SLC)`` mm along the track. What
follows the slice lines (kink and acceleration part numbers, feature positions
per slice) shapes CONTACT's own spline surface; this project interpolates its
sections by arc length and does not use it. File names are relative to the
slices file.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import ProfileFileError
from ..profiles._points import read_lines

#: file name endings of a slices file (CONTACT: rail ``.slcs``, wheel ``.slcw``)
SLICES_SUFFIX = ".slcs"
#: CONTACT's spline methods along s
S_METHODS = (1, 2)
#: slices closer than this (mm, after scaling) do not increase (CONTACT's own limit)
TINY_DS_MM = 1e-3
#: at most this many slices (far beyond any drawn or measured panel)
MAX_SLICES = 100_000

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][+-]?\d+)?")
_SLICE = re.compile(r"""^\s*(\S+)\s+(['"])(.*?)\2""")


@dataclass(frozen=True)
class Slice:
    """One slice line: where it is (file line), its position in mm, its profile file
    (absolute) and that file's name as written."""

    line: int
    s_mm: float
    file: Path
    name: str


def read_slices(path) -> list[Slice]:
    """The slices of a CONTACT slices file, positions scaled to mm, files made absolute.

    Raises :class:`ProfileFileError` naming the file and line of what cannot be read.
    """
    path = Path(path)
    lines = _content_lines(path)
    header = ("S_OFFSET S_SCALE", "NSLC", "NFEAT NKINK NACCEL", "S_METHOD")
    if len(lines) < len(header):
        raise ProfileFileError(path, f"a slices file starts with {len(header)} header lines "
                                     f"({'; '.join(header)}); found {len(lines)} lines")
    (l1, t1), (l2, t2), (l3, t3), (l4, t4) = lines[:4]
    s_offset, s_scale = _numbers(path, l1, t1, 2, "S_OFFSET and S_SCALE")
    nslc = _count(path, l2, t2, "NSLC (the number of slices)")
    _numbers(path, l3, t3, 1, "NFEAT (the number of features)")
    s_method = _count(path, l4, t4, "S_METHOD")
    if s_method not in S_METHODS:
        raise ProfileFileError(path, f"S_METHOD = {s_method}: expected 1 (interpolating) or 2 (approximating)", l4)
    if not 1 <= nslc <= MAX_SLICES:
        raise ProfileFileError(path, f"NSLC = {nslc}: expected 1 to {MAX_SLICES} slices", l2)
    if s_scale <= 0.0:
        raise ProfileFileError(path, f"S_SCALE = {s_scale:g}: must be positive", l1)
    body = lines[4:4 + nslc]
    if len(body) < nslc:
        raise ProfileFileError(path, f"NSLC = {nslc} slices announced (line {l2}), {len(body)} slice lines found")
    slices = []
    for k, (lineno, text) in enumerate(body, start=1):
        m = _SLICE.match(text)
        if m is None:
            raise ProfileFileError(path, f"expected slice {k} of NSLC = {nslc} (line {l2}) as S_SLC "
                                         f"'profile file', found {text[:40]!r}", lineno)
        s_text, name = m.group(1), m.group(3).strip()
        if not _NUMBER.fullmatch(s_text):
            raise ProfileFileError(path, f"slice position {s_text!r} is not a number", lineno)
        if not name:
            raise ProfileFileError(path, "empty profile file name", lineno)
        s_mm = s_scale * (s_offset + _float(s_text))
        if slices and s_mm - slices[-1].s_mm <= TINY_DS_MM:
            raise ProfileFileError(path, f"slice positions must increase: s = {s_mm:g} mm after "
                                         f"{slices[-1].s_mm:g} mm (line {slices[-1].line})", lineno)
        file = Path(name)
        slices.append(Slice(lineno, s_mm, file if file.is_absolute() else path.parent / file, name))
    return slices


def looks_like_slices_file(path) -> bool:
    """True for a ``.slcs`` file name (CONTACT tells its file types by their ending)."""
    return Path(path).suffix.lower() == SLICES_SUFFIX


def _content_lines(path: Path) -> list[tuple[int, str]]:
    """(line number, text) of the lines left once comments (``%``, ``!``; not inside quotes) are cut."""
    out = []
    for lineno, raw in enumerate(read_lines(path, encoding="utf-8-sig"), start=1):
        text = _strip_comment(raw).strip()
        if text:
            out.append((lineno, text))
    return out


def _strip_comment(line: str) -> str:
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch in "%!":
            return line[:i]
    return line


def _float(text: str) -> float:
    return float(text.replace("d", "e").replace("D", "e"))   # Fortran writes 1d3 too


def _numbers(path: Path, lineno: int, text: str, n: int, what: str) -> list[float]:
    """The first ``n`` numbers of a header line (the rest of the line is free text)."""
    words = text.replace(",", " ").split()
    values = []
    for w in words[:n]:
        if not _NUMBER.fullmatch(w):
            break
        values.append(_float(w))
    if len(values) < n:
        raise ProfileFileError(path, f"expected {what} ({n} number{'s' if n > 1 else ''}), "
                                     f"found {text[:40]!r}", lineno)
    return values


def _count(path: Path, lineno: int, text: str, what: str) -> int:
    value = _numbers(path, lineno, text, 1, what)[0]
    if value != int(value):
        raise ProfileFileError(path, f"{what} = {value:g}: expected a whole number", lineno)
    return int(value)
