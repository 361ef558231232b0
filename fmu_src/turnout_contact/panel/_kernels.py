"""Numba forms of the planed section's hot loops (used when ``accel.enabled()``).

* ``opened``: ``planing._opened``, the disc opening of a surface at samples ``lo:hi``;
* ``opened_min``: ``planing._opened_min``, the top of the opened surface;
* ``width_samples``: what ``SectionShape._sampled`` takes from a width (head, crown, flanks);
* ``section_heights`` / ``section_top``: what ``SectionShape.samples`` and ``top_z`` make
  of the unrounded surface.

The formulas (``planing.crown_height``, ``flank_bound``, ``unrounded_surface``, the head's
``profiles.interpolant_kernels.ppoly_values``) have their one home in the numpy modules and are
compiled here as they stand, per sample.

numpy forms every sum of the opening (each disc centre over each sample under it, and
back); here each disc's height and each sample's lowest disc surface is searched only
between the ones of its neighbours (``_erode``, ``_dilate``: the disc's heights are
concave, so the sample setting a disc, and the disc setting a sample, never move back),
about ten sums a sample instead of 121. Both take the largest (smallest) of the same
sums, the first one on ties as ``argmax`` (``argmin``), so the results are numpy's to the
last bit except where sums tie to the last bit (tests/test_planing_kernels.py).

Arguments are float64 arrays and Python floats and ints only (the disc is passed as its
heights ``cap``, ``2 m + 1`` of them): what an ahead-of-time compilation records.
"""
from __future__ import annotations

import math

import numpy as np

from .. import accel
from ..profiles.interpolant_kernels import ppoly_values
from .planing import VOID_MM, crown_height, flank_bound, unrounded_surface

_surface_at = accel.kernel(unrounded_surface)
_crown_at = accel.kernel(crown_height)
_flank_at = accel.kernel(flank_bound)
#: room for the pending ranges of ``_erode`` (one per halving, and one)
_STACK = 66
#: ranges of at most this many centres ``_erode`` takes one after the other
_LEAF = 8


@accel.kernel
def _centre(z, cap, c, a, b):
    """The height of the disc centred over sample ``c`` and the sample that sets it, searched
    over the samples ``a..b`` (the first largest ``z[p] + cap[p - c + m]``, as ``argmax``)."""
    n = z.size
    m = (cap.size - 1) // 2
    best = -math.inf
    arg = a
    for p in range(a, b + 1):
        v = (z[p] if 0 <= p < n else VOID_MM) + cap[p - c + m]
        if v > best:
            best = v
            arg = p
    return best, arg


@accel.kernel
def _erode(z, cap, ca, cb, centres, touched, lo):
    """Disc centres over samples ``ca..cb-1`` into ``centres``; ``touched[i - lo]`` set for
    each sample ``i`` (within ``touched``) that sets its disc's height.

    A centre's height is the largest of ``z[p] + cap[p - c + m]`` over the samples ``p``
    under its disc, the first largest setting it (numpy's ``argmax``). The disc's heights
    are concave in the offset, so that sample never moves back as the centre moves on: the
    centres are taken halves first (the middle one over its whole disc), each half then
    searching only between the samples of the centres bounding it, a short range one
    centre after the other from where the last one touched; about ``m log n`` sums instead
    of ``2 m n``. (With rounded sums the order can only flip between sums equal to the last
    bit: the height is then the same to the last bit.)
    """
    m = (cap.size - 1) // 2
    nt = touched.size
    # pending ranges of centres [c0, c1) whose samples lie within [p0, p1]
    stack = np.empty((_STACK, 4), dtype=np.int64)
    stack[0, 0], stack[0, 1], stack[0, 2], stack[0, 3] = ca, cb, ca - m, cb - 1 + m
    top = 1
    while top:
        top -= 1
        c0, c1, p0, p1 = stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3]
        if c1 - c0 <= _LEAF:
            for c in range(c0, c1):
                best, p0 = _centre(z, cap, c, max(p0, c - m), min(p1, c + m))
                centres[c - ca] = best
                if 0 <= p0 - lo < nt:
                    touched[p0 - lo] = True
            continue
        c = (c0 + c1) // 2
        best, arg = _centre(z, cap, c, max(p0, c - m), min(p1, c + m))
        centres[c - ca] = best
        if 0 <= arg - lo < nt:
            touched[arg - lo] = True
        stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3] = c + 1, c1, arg, p1
        stack[top + 1, 0], stack[top + 1, 1], stack[top + 1, 2], stack[top + 1, 3] = c0, c, p0, arg
        top += 2


@accel.kernel
def _swept(centres, ca, cap, i, a, b):
    """The lowest disc surface over sample ``i`` among the discs centred over ``a..b`` and the
    centre that sets it (the first lowest ``centre - cap``, as ``argmin``); centres outside
    ``ca .. ca + centres.size - 1`` are "no material"."""
    m = (cap.size - 1) // 2
    cb = ca + centres.size
    best = math.inf
    arg = a
    for c in range(a, b + 1):
        v = (centres[c - ca] if ca <= c < cb else VOID_MM) - cap[c - i + m]
        if v < best:
            best = v
            arg = c
    return best, arg


@accel.kernel
def _dilate(centres, ca, cap, free, lo, out):
    """``out[i - lo]`` for each sample ``i`` of ``free`` (increasing): the lowest disc surface
    over it. The centre setting it never moves back as the sample moves on (the disc's
    heights are concave), so the samples are taken halves first as in ``_erode``."""
    m = (cap.size - 1) // 2
    stack = np.empty((_STACK, 4), dtype=np.int64)
    # pending ranges of free[f0:f1] whose centres lie within [q0, q1]
    stack[0, 0], stack[0, 1], stack[0, 2], stack[0, 3] = 0, free.size, -(2 ** 62), 2 ** 62
    top = 1
    while top:
        top -= 1
        f0, f1, q0, q1 = stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3]
        if f1 - f0 <= _LEAF:
            for f in range(f0, f1):
                i = free[f]
                best, q0 = _swept(centres, ca, cap, i, max(q0, i - m), min(q1, i + m))
                out[i - lo] = best
            continue
        f = (f0 + f1) // 2
        i = free[f]
        best, arg = _swept(centres, ca, cap, i, max(q0, i - m), min(q1, i + m))
        out[i - lo] = best
        stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3] = f + 1, f1, arg, q1
        stack[top + 1, 0], stack[top + 1, 1], stack[top + 1, 2], stack[top + 1, 3] = f0, f, q0, arg
        top += 2


@accel.kernel
def opened(z, cap, lo, hi):
    """``planing._opened(z, step, radius, lo, hi)`` with the disc's heights ``cap``."""
    n = z.size
    m = (cap.size - 1) // 2
    ca, cb = max(lo - m, 0), min(hi + m, n)
    centres = np.empty(cb - ca)
    touched = np.zeros(hi - lo, dtype=np.bool_)
    _erode(z, cap, ca, cb, centres, touched, lo)
    out = z[lo:hi].copy()           # a touched sample is its own opening
    free = np.flatnonzero(~touched) + lo
    _dilate(centres, ca, cap, free, lo, out)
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
