"""A switch rail section made from a rail head: planed top, machined side, flanks.

The section is built in the switch rail's own frame, the one the 07(009)
section drawings use: its running edge (gauge face at the gauge height) lies at
the stock rail's gauge face ``(gauge_y, gauge_z)``. It is the upper surface
``z(y)`` of the material that is

* below the head, whose top is planed down: the surface is the deeper of the
  head sunk by ``corner_share * delta`` and the head's crown circle (radius
  ``crown_radius_mm`` through its top point) lowered by ``delta``. The crown
  takes the full lowering, the gauge corner only a share of it, as on the real
  lowered sections (they keep most of their gauge corner);
* inside a straight gauge-side flank of ``flank_slope`` (dy/dz, 1:4) through
  the running edge. Below ``joint_z``, where that flank leaves the head's gauge
  face, the body (web and foot) is wider than the head and only the flanks
  bound it;
* inside the machined side: a straight flank of ``machined_slope`` (dy/dz)
  through ``(gauge_y + width, gauge_z)``, so that the width at the gauge height
  is ``width``;
* with every convex edge sharper than ``edge_radius_mm`` rounded to that
  radius (a morphological opening with a disc): the machined top edge and the
  narrow tip are rounded as on the real rail, and the contact code never sees
  a knife edge.

The bottom at ``bottom_z`` closes the section; the contact never reaches it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from .. import accel
from ..profiles.profile import Profile

#: lateral spacing of the section samples (mm)
GRID_STEP_MM = 0.025
#: how close the planing depth search puts a section's top to its target (mm)
DEPTH_TOL_MM = 1e-5
#: first and most steps away from a depth guess stuck on a plateau (delta_near, mm)
_BRACKET_STEP_MM, _BRACKET_STEPS = 0.01, 4
#: stands for "no material" outside the section while rounding (mm below the top)
VOID_MM = 1.0e3


@dataclass(frozen=True)
class SectionShape:
    """Everything of a planed section except its width and planing depth."""
    head: Profile            # the unplaned head, in the switch rail's own frame
    gauge_y: float           # running edge: the stock gauge face at the gauge height
    gauge_z: float           # the gauge height (stock top + 16 mm)
    joint_z: float           # where the gauge flank leaves the head's gauge face
    bottom_z: float          # depth where the drawn section ends
    crown_radius_mm: float = 300.0
    corner_share: float = 0.5
    flank_slope: float = 0.25
    machined_slope: float = 0.25
    edge_radius_mm: float = 1.5

    def samples(self, width: float, delta: float) -> tuple[np.ndarray, np.ndarray]:
        """``(y, z)`` of the section of ``width`` planed by ``delta`` (mm)."""
        sampled = self._sampled(width)
        y = sampled[0]
        if self.edge_radius_mm > 0:
            cap = _disc(y[1] - y[0], self.edge_radius_mm)[1]
            if accel.enabled():
                return y, _kernels().section_heights(*sampled[1:], *self._surface_args(delta), cap)
            surface = _opened(self._unrounded(sampled, delta), y[1] - y[0], self.edge_radius_mm)
            return y, np.minimum(surface, self.bottom_z)
        return y, self._unrounded(sampled, delta)

    @lru_cache(maxsize=4)   # the depth search and the section of one s share it
    def _sampled(self, width: float) -> tuple:
        """What a section of ``width`` takes from its width alone (read-only arrays): lateral
        samples, head, crown, and the flanks' bound (the deeper of the two flanks)."""
        y_left = self.gauge_y - (self.bottom_z - self.gauge_z) * self.flank_slope
        machined_y = self.gauge_y + width
        y_right = machined_y + (self.bottom_z - self.gauge_z) * self.machined_slope
        n = max(int(math.ceil((y_right - y_left) / GRID_STEP_MM)), 8) + 1
        y = _linspace(y_left, y_right, n)
        y_top, z_top = self.head.top()
        args = (self.crown_radius_mm, self.gauge_y, self.gauge_z, self.flank_slope, machined_y,
                self.machined_slope)
        if accel.enabled():
            z_head, crown, sides = _kernels().width_samples(y, *self.head.pieces, y_top, z_top,
                                                            *map(float, args))
        else:
            z_head = self.head.height(y)
            z_head[np.isnan(z_head)] = np.inf
            crown = crown_height(y, y_top, z_top, args[0])
            sides = flank_bound(y, *args[1:])
        for a in (y, z_head, crown, sides):
            a.flags.writeable = False
        return y, z_head, crown, sides

    def _surface_args(self, delta: float) -> tuple:
        """The scalars of :func:`unrounded_surface` after its arrays."""
        return float(delta), float(self.corner_share), float(self.joint_z), float(self.bottom_z)

    def _unrounded(self, sampled: tuple, delta: float) -> np.ndarray:
        """The section's surface before its edges are rounded."""
        return unrounded_surface(*sampled[1:], *self._surface_args(delta))

    def top_z(self, width: float, delta: float) -> float:
        """The top of :meth:`samples` (``min z``), rounding only the samples that can hold it."""
        sampled = self._sampled(width)
        y = sampled[0]
        if self.edge_radius_mm > 0:
            if accel.enabled():
                cap = _disc(y[1] - y[0], self.edge_radius_mm)[1]
                return float(_kernels().section_top(*sampled[1:], *self._surface_args(delta), cap))
            surface = self._unrounded(sampled, delta)
            return min(_opened_min(surface, y[1] - y[0], self.edge_radius_mm), self.bottom_z)
        return float(self._unrounded(sampled, delta).min())

    def delta_for_top(self, width: float, target_top_z: float) -> float:
        """Planing depth that puts the section's top at ``target_top_z``.

        The top falls monotonically with ``delta``. If even ``delta = 0``
        leaves the top below the target (a narrow section's top is its field
        edge, already below the head's top) the answer is 0; if the deepest
        planing cannot reach it (a tip wedge whose flanks meet above it), the
        deepest is.
        """
        deepest = self.bottom_z - self.head.top()[1]
        ends = {0.0: self.top_z(width, 0.0) - target_top_z}
        if ends[0.0] >= 0.0:
            return 0.0
        ends[deepest] = self.top_z(width, deepest) - target_top_z
        if ends[deepest] <= 0.0:
            return deepest
        # brentq asks for both ends again: they are known
        return brentq(lambda d: ends[d] if d in ends else self.top_z(width, d) - target_top_z,
                      0.0, deepest, xtol=DEPTH_TOL_MM)

    def delta_near(self, width: float, target_top_z: float, guess: float) -> float | None:
        """:meth:`delta_for_top` from a close ``guess`` (an interpolated depth): the guess,
        a unit step and a secant step, each rounding only the samples that can hold the top;
        if these bracket the target but miss it, the root search of :meth:`delta_for_top`
        within that bracket. None unless the top comes within :data:`DEPTH_TOL_MM` of the
        target (then :meth:`delta_for_top` is the answer).

        The top falls at rate 1 (crown) or ``corner_share`` (gauge corner) with the
        depth, piecewise linearly, so from a guess on the right piece the secant is
        exact; the unit first step is the crown's rate. Where the top rests on one
        sample over a range of depths (a plateau: rate 0) the secant misses, and the
        bracket, a few hundredths of a mm wide, is searched instead of the whole depth range.
        """
        deepest = self.bottom_z - self.head.top()[1]
        tries = {}

        def residual(d):
            if d not in tries:
                tries[d] = self.top_z(width, d) - target_top_z
            return tries[d]

        d0 = min(max(guess, 0.0), deepest)
        r0 = residual(d0)
        if abs(r0) <= DEPTH_TOL_MM or (d0 == 0.0 and r0 >= 0.0) or (d0 == deepest and r0 <= 0.0):
            return d0                          # on the target, or held where delta_for_top holds it
        d1 = min(max(d0 - r0, 0.0), deepest)
        r1 = residual(d1)
        if abs(r1) <= DEPTH_TOL_MM:
            return d1
        if r1 != r0:
            d2 = d1 - r1 * (d1 - d0) / (r1 - r0)
            if 0.0 <= d2 <= deepest and abs(residual(d2)) <= DEPTH_TOL_MM:
                return d2
        # the top falls monotonically with the depth: the closest tries on either side bracket
        # it; with all on one side (a plateau), steps doubling away from the guess find the other
        step = max(abs(r0), abs(r1), _BRACKET_STEP_MM)
        for _ in range(_BRACKET_STEPS):
            lo = max((d for d, r in tries.items() if r < 0.0), default=None)
            hi = min((d for d, r in tries.items() if r > 0.0), default=None)
            if lo is not None and hi is not None:
                return brentq(residual, lo, hi, xtol=DEPTH_TOL_MM)
            if lo is None and hi == 0.0 or hi is None and lo == deepest:
                return None                    # held at an end: delta_for_top says which
            d = min(lo + step, deepest) if hi is None else max(hi - step, 0.0)
            residual(d)
            step *= 2.0
        return None


def crown_height(y, y_top, z_top, radius):
    """The head's crown circle of ``radius`` through its top ``(y_top, z_top)``, held at its
    centre height beyond (arrays or floats)."""
    off = np.minimum(np.abs(y - y_top), radius)
    return z_top + radius - np.sqrt(radius * radius - off * off)


def flank_bound(y, gauge_y, gauge_z, flank_slope, machined_y, machined_slope):
    """The deeper of the section's two straight sides at ``y`` (arrays or floats): the gauge
    flank through the running edge ``(gauge_y, gauge_z)``, the machined one through
    ``(machined_y, gauge_z)``; a vertical machined cut (slope 0) leaves nothing beyond it."""
    gauge = gauge_z + (gauge_y - y) / flank_slope
    if machined_slope > 0:
        return np.maximum(gauge, gauge_z + (y - machined_y) / machined_slope)
    return np.maximum(gauge, -np.copysign(np.inf, machined_y - y))   # inf where y > machined_y


def unrounded_surface(z_head, crown, sides, delta, corner_share, joint_z, bottom_z):
    """The unrounded section's surface from its width's samples (:meth:`SectionShape._sampled`):
    the deeper of the head sunk by ``corner_share * delta`` (down to ``joint_z``, where only
    the flanks bound the body) and the crown lowered by ``delta``, inside the flanks, closed
    at ``bottom_z``. Arrays or floats (the numba kernels call it per sample)."""
    head_part = np.minimum(z_head + corner_share * delta, joint_z)
    return np.minimum(np.maximum(np.maximum(head_part, crown + delta), sides), bottom_z)


def _opened(z: np.ndarray, step: float, radius: float, lo: int = 0, hi: int | None = None) -> np.ndarray:
    """Morphological opening of the material ``{z' >= z(y)}`` (z down) by a disc, at the
    samples ``lo:hi`` (all by default; each computed from the same neighbours either way).

    Erosion keeps the disc centres whose disc fits in the material; dilation
    sweeps the disc over them. Convex corners sharper than the disc come out
    as arcs of its radius; everything else is unchanged.

    The dilation is computed only at the samples no eroded disc touches. A touched
    sample (the one setting its disc's height) is under that disc's surface, and no
    disc rises above it (each lies in the material), so the opening there is the
    sample itself: the full dilation would give it back to within two roundings
    (a few 1e-15 mm). Most samples are touched; the rest lie at rounded corners and,
    alone, between the touch points of neighbouring discs on a curve.
    """
    m, cap = _disc(step, radius)
    n = z.size
    hi = n if hi is None else hi
    # disc centres over lo - m .. hi + m (within the section), from the samples m further out
    ca, cb = max(lo - m, 0), min(hi + m, n)
    heights = _windows(_window(z, ca - m, cb + m), cap.size) + cap    # row: a centre; column: a sample
    reach = heights.argmax(axis=1)
    rows = np.arange(cb - ca)
    centres = heights[rows, reach]                    # the max (argmax and a gather are faster)
    touched = np.zeros(hi - lo, dtype=bool)
    at = rows + (ca - m - lo) + reach                 # the sample each disc touches, from lo
    touched[at[(at >= 0) & (at < hi - lo)]] = True
    out = z[lo:hi].copy()
    free = np.flatnonzero(~touched)
    if free.size:
        swept = _windows(_window(centres, lo - m - ca, hi + m - ca), cap.size)[free] - cap
        out[free] = swept[np.arange(free.size), swept.argmin(axis=1)]   # argmin: faster than min here
    return out


def _linspace(a: float, b: float, n: int) -> np.ndarray:
    """``np.linspace(a, b, n)``, its arithmetic (``arange * step + a``, the end exact) without
    its dispatch."""
    y = np.arange(n, dtype=float)
    y *= (b - a) / (n - 1)
    y += a
    y[-1] = b
    return y


@lru_cache(maxsize=8)
def _disc(step: float, radius: float) -> tuple[int, np.ndarray]:
    """Half-width in samples and the disc's heights above its centre at each sample offset."""
    m = int(radius // step)
    t = np.arange(-m, m + 1) * step
    cap = np.sqrt(np.maximum(radius * radius - t * t, 0.0))
    cap.flags.writeable = False
    return m, cap


def _windows(v: np.ndarray, k: int) -> np.ndarray:
    """Read-only view of every run of ``k`` consecutive values of ``v`` (contiguous), one a row
    (``as_strided``'s view, made directly on the buffer: its checks cost more than the view)."""
    out = np.ndarray((v.size - k + 1, k), dtype=v.dtype, buffer=v, strides=(v.itemsize, v.itemsize))
    out.flags.writeable = False
    return out


def _window(v: np.ndarray, a: int, b: int) -> np.ndarray:
    """``v[a:b]`` with "no material" where the range runs past the ends."""
    n = v.size
    return np.concatenate((np.full(max(-a, 0), VOID_MM), v[max(a, 0):min(b, n)], np.full(max(b - n, 0), VOID_MM)))


def _opened_min(z: np.ndarray, step: float, radius: float) -> float:
    """``_opened(z, ...).min()``, rounding only the samples that can hold the minimum.

    Opening never lowers z (it only takes material away), so a sample whose unrounded
    height is already above the rounded height of another cannot be the top.
    """
    m = int(radius // step)
    k = int(np.argmin(z))
    a, b = max(k - m, 0), min(k + m + 1, z.size)
    best = float(_opened(z, step, radius, a, b).min())
    idx = np.flatnonzero(z < best)
    # the samples that can still be lower, outside the window already rounded
    for lo, hi in ((int(idx[0]), a), (b, int(idx[-1]) + 1)) if idx.size else ():
        if lo < hi:
            best = min(best, float(_opened(z, step, radius, lo, hi).min()))
    return best


#: the numba forms (``panel._kernels``), imported on first use: they import this module
_kernels = accel.lazy_module("._kernels", __package__)
