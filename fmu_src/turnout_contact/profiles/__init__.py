"""Wheel and rail profiles: the :class:`Profile` type, readers and built-ins.

``load_profile(source)`` is the one entry point the solver, the CLI and the
FMU use: ``source`` is a built-in name (``s1002``, ``lma``, ``chn60``,
``60e1``; any case) or a file path. Files are read by extension (``.prr`` /
``.prw`` Simpack, ``.csv`` CSV, anything else two-column text) and then put
on the project's side convention (gauge face / flange at -y, mirrored with a
:class:`ProfileOrientationWarning` if needed).
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Callable

from ..errors import InputError, ProfileFileError
from .orientation import (ProfileOrientationWarning, flange_side, gauge_side, guess_kind, looks_upside_down,
                          oriented, rail_inclination, upside_down_reason)
from .profile import KINDS, Profile
from .lma import lma as lma_wheel
from .rail_heads import canted, chn60, rail_60e1
from .s1002 import s1002 as s1002_wheel
from .simpack import read_simpack
from .text import ProfileUnitWarning, read_csv, read_text

__all__ = [
    "Profile", "load_profile", "BUILTIN_PROFILES", "read_simpack", "read_text", "read_csv",
    "oriented", "gauge_side", "flange_side", "rail_inclination", "looks_upside_down",
    "ProfileOrientationWarning", "ProfileUnitWarning",
    "chn60", "rail_60e1", "canted", "s1002_wheel", "lma_wheel",
]


#: built-in profile name -> factory (no arguments)
BUILTIN_PROFILES: dict[str, Callable[[], Profile]] = {
    "s1002": s1002_wheel,
    "lma": lma_wheel,
    "chn60": chn60,
    "60e1": rail_60e1,
}

SIMPACK_SUFFIXES = (".prr", ".prw")


def load_profile(source, kind: str | None = None, unit: str | None = None) -> Profile:
    """A built-in profile by name, or a profile file, in the project convention.

    ``kind`` ('rail'/'wheel'): for Simpack files it must agree with the header;
    for text/CSV files it defaults to a guess from the shape (a wheel's lowest
    point is its flange tip, inside the profile; a rail is deepest at its
    cut ends). ``unit`` ('mm'/'m') applies to text and CSV files (default mm,
    with a :class:`ProfileUnitWarning` if the extent looks wrong).
    """
    if kind is not None and kind not in KINDS:
        raise InputError("kind", kind, "unknown profile kind", "'rail', 'wheel' or None")
    if isinstance(source, Profile):
        return source
    if not isinstance(source, (str, os.PathLike)):
        raise InputError("source", source, "expected a built-in profile name or a file path",
                         ", ".join(BUILTIN_PROFILES))
    if not str(source).strip():
        raise InputError("source", str(source), "empty profile name",
                         ", ".join(BUILTIN_PROFILES) + " or a profile file")
    builtin = BUILTIN_PROFILES.get(str(source).strip().lower())
    if builtin is not None and not Path(source).is_file():
        profile = builtin()
        if kind is not None and kind != profile.kind:
            raise InputError("kind", kind, f"built-in profile {source!r} is a {profile.kind}")
        return profile
    path = Path(source)
    if not path.exists():
        raise ProfileFileError(path, "no such file, and not a built-in profile name "
                                     f"({', '.join(BUILTIN_PROFILES)})")
    suffix = path.suffix.lower()
    if suffix in SIMPACK_SUFFIXES:
        profile = read_simpack(path, kind=kind)
    else:
        reader = read_csv if suffix == ".csv" else read_text
        profile = reader(path, unit=unit, kind=kind or "rail")
        if kind is None:
            guessed = guess_kind(profile)
            if guessed != profile.kind:
                profile = Profile(profile.y, profile.z, kind=guessed, name=profile.name)
    if looks_upside_down(profile):
        raise ProfileFileError(path, upside_down_reason(profile))
    return oriented(profile)
