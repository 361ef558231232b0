"""Numba forms of the planed section's hot loops (used when ``accel.enabled()``).

* ``opened``: ``planing._opened``, the disc opening of a surface at samples ``lo:hi``;
* ``opened_min``: ``planing._opened_min``, the top of the opened surface;
* ``width_samples``: what ``SectionShape._sampled`` takes from a width (head, crown, flanks);
* ``section_heights`` / ``section_top``: what ``SectionShape.samples`` and ``top_z`` make
  of the unrounded surface.

The formulas (``planing.crown_height``, ``flank_bound``, ``unrounded_surface``, the head's
``profiles._kernels.ppoly_values``) have their one home in the numpy modules and are
compiled here as they stand, per sample.

The numpy code is the reference; these are its loop form. Every height is a sum or
difference of the same two numbers as in numpy and the rest is choosing the largest or
smallest (the first one on ties, as ``argmax``/``argmin``), so the results are numpy's
bit for bit (tests/test_planing_kernels.py).

Arguments are float64 arrays and Python floats and ints only (the disc is passed as its
heights ``cap``, ``2 m + 1`` of them): what an ahead-of-time compilation records.
"""
from __future__ import annotations

import math

import numpy as np

from .. import accel
from ..profiles._kernels import ppoly_values
from .planing import VOID_MM, crown_height, flank_bound, unrounded_surface

_surface_at = accel.kernel(unrounded_surface)
_crown_at = accel.kernel(crown_height)
_flank_at = accel.kernel(flank_bound)
#: room for the pending ranges of ``_erode`` (one per halving, and one)
_STACK = 66


@accel.kernel
def _erode(z, cap, ca, cb, centres, touched, lo):
    """Disc centres over samples ``ca..cb-1`` into ``centres``; ``touched[i - lo]`` set for
    each sample ``i`` (within ``touched``) that sets its disc's height.

    A centre's height is the largest of ``z[p] + cap[p - c + m]`` over the samples ``p``
    under its disc, the first largest setting it (numpy's ``argmax``). The disc's heights
    are concave in the offset, so that sample never moves back as the centre moves on: the
    centres are taken halves first (the middle one over its whole disc), each half then
    searching only between the samples of the centres bounding it, about ``m log n`` sums
    instead of ``2 m n``. (With rounded sums the order can only flip between sums equal to
    the last bit: the height is then the same to the last bit.)
    """
    n = z.size
    m = (cap.size - 1) // 2
    nt = touched.size
    # pending ranges of centres [c0, c1) whose samples lie within [p0, p1]
    stack = np.empty((_STACK, 4), dtype=np.int64)
    stack[0, 0], stack[0, 1], stack[0, 2], stack[0, 3] = ca, cb, ca - m, cb - 1 + m
    top = 1
    while top:
        top -= 1
        c0, c1, p0, p1 = stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3]
        if c0 >= c1:
            continue
        c = (c0 + c1) // 2
        best = -math.inf
        arg = 0
        for p in range(max(p0, c - m), min(p1, c + m) + 1):
            v = (z[p] if 0 <= p < n else VOID_MM) + cap[p - c + m]
            if v > best:
                best = v
                arg = p
        centres[c - ca] = best
        if 0 <= arg - lo < nt:
            touched[arg - lo] = True
        stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3] = c + 1, c1, arg, p1
        stack[top + 1, 0], stack[top + 1, 1], stack[top + 1, 2], stack[top + 1, 3] = c0, c, p0, arg
        top += 2


@accel.kernel
def opened(z, cap, lo, hi):
    """``planing._opened(z, step, radius, lo, hi)`` with the disc's heights ``cap``."""
    n = z.size
    k = cap.size
    m = (k - 1) // 2
    ca, cb = max(lo - m, 0), min(hi + m, n)
    centres = np.empty(cb - ca)
    touched = np.zeros(hi - lo, dtype=np.bool_)
    _erode(z, cap, ca, cb, centres, touched, lo)
    out = np.empty(hi - lo)
    for i in range(lo, hi):
        if touched[i - lo]:
            out[i - lo] = z[i]
            continue
        best = math.inf
        for j in range(k):
            p = i - m + j
            v = (centres[p - ca] if ca <= p < cb else VOID_MM) - cap[j]
            if v < best:
                best = v
        out[i - lo] = best
    return out


@accel.kernel
def opened_min(z, cap):
    """``planing._opened_min``: the opened surface's minimum, rounding only the samples
    that can hold it."""
    n = z.size
    m = (cap.size - 1) // 2
    k = 0
    for i in range(1, n):
        if z[i] < z[k]:
            k = i
    a, b = max(k - m, 0), min(k + m + 1, n)
    best = opened(z, cap, a, b).min()
    first, last = -1, -1
    for i in range(n):
        if z[i] < best:
            if first < 0:
                first = i
            last = i
    if first >= 0:
        if first < a:
            best = min(best, opened(z, cap, first, a).min())
        if b < last + 1:
            best = min(best, opened(z, cap, b, last + 1).min())
    return best


@accel.kernel
def width_samples(y, head_x, head_c, y_top, z_top, crown_radius, gauge_y, gauge_z, flank_slope,
                  machined_y, machined_slope):
    """``SectionShape._sampled``'s head (infinite where there is none), crown and flanks at
    the samples ``y``, the head given by its pieces."""
    z_head = ppoly_values(head_x, head_c, y)
    crown = np.empty(y.size)
    sides = np.empty(y.size)
    for i in range(y.size):
        if math.isnan(z_head[i]):
            z_head[i] = math.inf
        crown[i] = _crown_at(y[i], y_top, z_top, crown_radius)
        sides[i] = _flank_at(y[i], gauge_y, gauge_z, flank_slope, machined_y, machined_slope)
    return z_head, crown, sides


@accel.kernel
def _surface(z_head, crown, sides, delta, corner_share, joint_z, bottom_z):
    out = np.empty(z_head.size)
    for i in range(z_head.size):
        out[i] = _surface_at(z_head[i], crown[i], sides[i], delta, corner_share, joint_z, bottom_z)
    return out


@accel.kernel
def section_heights(z_head, crown, sides, delta, corner_share, joint_z, bottom_z, cap):
    """``SectionShape.samples``' heights (edges rounded by the disc ``cap``)."""
    z = opened(_surface(z_head, crown, sides, delta, corner_share, joint_z, bottom_z), cap, 0, z_head.size)
    for i in range(z.size):
        z[i] = min(z[i], bottom_z)
    return z


@accel.kernel
def section_top(z_head, crown, sides, delta, corner_share, joint_z, bottom_z, cap):
    """``SectionShape.top_z`` (edges rounded by the disc ``cap``)."""
    surface = _surface(z_head, crown, sides, delta, corner_share, joint_z, bottom_z)
    return min(opened_min(surface, cap), bottom_z)
