"""Key-section tables of a switch rail along the panel: top width and lowering.

A table is a list of ``(s, value)`` pairs (s in m from the switch rail tip).
Evaluation holds the end values outside the listed range.

The CN60-1100-1:18 (07(009) No.18) tables are the published ones of
METHOD.md section 9, with two readings of ours:

* width: 0 at the tip (the switch rail grows from a zero-width tip); between
  the listed widths a monotone cubic (PCHIP), so the width never overshoots or
  shrinks between key sections (within 0.08 mm of the 07(009) sections);
* lowering: the real sections' top-to-top lowering where it differs from the
  design table (15.0 at 0.575 m, 3.27 at 2.889 m, 1.55 at 5.280 m, 0.62 at
  6.569 m, 0.10 at 7.304 m, 0 at 8.614 m), because the wheel touches the real
  rail; 23 mm at the tip is the design value. Piecewise linear: the 07(009)
  sections are linear in s between these key sections up to 5.28 m and
  within 0.03 mm of linear beyond, where a cubic sags by up to 2 mm.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..errors import InputError
from ..profiles.profile import ppoly_at


@dataclass(frozen=True)
class KeyTable:
    """Values at key positions ``s`` (m), interpolated by a monotone cubic
    (``'pchip'``) or piecewise linearly (``'linear'``)."""
    name: str
    s: tuple[float, ...]
    values: tuple[float, ...]
    interpolation: str = "pchip"

    def __post_init__(self):
        s = np.asarray(self.s, dtype=float)
        if s.size < 2 or s.size != len(self.values):
            raise InputError(self.name, self.s, "needs at least two (s, value) pairs of equal length")
        steps = np.diff(s)
        if np.any(steps <= 0):
            i = int(np.flatnonzero(steps <= 0)[0]) + 1
            raise InputError(f"{self.name} s", float(s[i]), "key positions must increase strictly")
        if self.interpolation not in ("pchip", "linear"):
            raise InputError(f"{self.name} interpolation", self.interpolation, "unknown", "'pchip' or 'linear'")

    def __call__(self, s_m) -> np.ndarray | float:
        if isinstance(s_m, (float, int)):   # one position (every new section asks for it)
            s = min(max(float(s_m), self.s[0]), self.s[-1])
            if self.interpolation == "linear":
                return float(np.interp(s, self.s, self.values))
            return ppoly_at(*_pchip_pieces(self.s, self.values), s)   # the array call's value
        s = np.clip(np.asarray(s_m, dtype=float), self.s[0], self.s[-1])
        if self.interpolation == "linear":
            out = np.interp(s, self.s, self.values)
        else:
            out = _pchip(self.s, self.values)(s)
        return float(out) if np.ndim(out) == 0 else out


_CACHE: dict = {}


def _pchip(s, v) -> PchipInterpolator:
    return _cached(s, v)[0]


def _pchip_pieces(s, v) -> tuple[np.ndarray, np.ndarray]:
    """Breakpoints and coefficients of :func:`_pchip` (scipy's accessors cost a few us a call)."""
    return _cached(s, v)[1]


def _cached(s, v) -> tuple:
    key = (s, v)
    if key not in _CACHE:
        spline = PchipInterpolator(np.asarray(s, float), np.asarray(v, float))
        _CACHE[key] = spline, (np.asarray(spline.x), np.asarray(spline.c))
    return _CACHE[key]


CN60_18_WIDTH = KeyTable(
    "top width",
    s=(0.0, 0.575, 2.889, 5.161, 5.280, 6.569, 7.304, 8.614, 9.753, 10.269, 10.962),
    values=(0.0, 3.0, 15.0, 26.8, 27.4, 35.0, 40.0, 50.0, 60.0, 65.0, 72.2),
)

CN60_18_LOWERING = KeyTable(
    "lowering",
    s=(0.0, 0.575, 2.889, 5.280, 6.569, 7.304, 8.614, 10.962),
    values=(23.0, 15.0, 3.27, 1.55, 0.62, 0.10, 0.0, 0.0),
    interpolation="linear",
)
