"""Numba forms of a profile's interpolant (used when ``accel.enabled()``).

* ``pchip_coefficients``: the pieces of ``profile.pchip_coefficients`` (scipy's PCHIP), from the
  formulas of ``profile.py`` compiled as they stand, one piece at a time;
* ``ppoly_values``: a non-extrapolating piecewise polynomial at many points, scipy's
  ``PPoly.__call__`` (the interval ``x[i] <= y < x[i + 1]``, the last one closed, NaN
  outside; the sum in scipy's order, as ``profile.ppoly_at``); ``ppoly_at_point`` the same at
  one point and ``insertion_index`` its interval search (the geometry kernels use both).

Both give numpy's and scipy's numbers bit for bit (tests/test_profile_pchip.py): the same
operations on the same numbers, only looped. Arguments are float64 arrays.
"""
from __future__ import annotations

import math

import numpy as np

from .. import accel
from .profile import hermite_pieces, pchip_end_slope, pchip_flat, pchip_inner_slope
from .profile import piece_value as _piece_value

_flat = accel.kernel(pchip_flat)
_inner = accel.kernel(pchip_inner_slope)
_end = accel.kernel(pchip_end_slope)
_hermite = accel.kernel(hermite_pieces)
#: a piece's value in scipy's order (``profile.piece_value``): every compiled evaluation of a
#: profile's pieces (here, and the geometry kernels' at one point) goes through it
piece_value = accel.kernel(_piece_value)
#: intervals ppoly_values walks on from the last one before it bisects
_WALK = 8


@accel.kernel
def pchip_coefficients(y, z):
    """``profile.pchip_coefficients``'s coefficients (4, n - 1) of the samples ``y`` (increasing), ``z``."""
    n = y.size
    h = np.empty(n - 1)
    m = np.empty(n - 1)
    for i in range(n - 1):
        h[i] = y[i + 1] - y[i]
        m[i] = (z[i + 1] - z[i]) / h[i]
    d = np.empty(n)
    for i in range(1, n - 1):
        d[i] = 0.0 if _flat(m[i - 1], m[i]) else _inner(h[i - 1], h[i], m[i - 1], m[i])
    d[0] = _end(h[0], h[1], m[0], m[1])
    d[n - 1] = _end(h[n - 2], h[n - 3], m[n - 2], m[n - 3])
    c = np.empty((4, n - 1))
    for i in range(n - 1):
        c[0, i], c[1, i], c[2, i], c[3, i] = _hermite(h[i], m[i], d[i], d[i + 1], z[i])
    return c


@accel.kernel
def ppoly_values(x, c, yq):
    """The piecewise polynomial (breakpoints ``x``, coefficients ``c``, highest power first)
    at each of ``yq``; NaN outside ``[x[0], x[-1]]``."""
    n = x.size
    out = np.empty(yq.size)
    i = 0
    for q in range(yq.size):
        v = yq[q]
        if not (x[0] <= v <= x[n - 1]):     # also NaN
            out[q] = math.nan
            continue
        # the interval: the last one, one a few further on (sorted queries), or bisected
        if not (x[i] <= v < x[i + 1]):
            j = i + 1
            stop = min(i + _WALK, n - 2)
            while j < stop and x[j + 1] <= v:
                j += 1
            if j <= n - 2 and x[j] <= v < x[j + 1]:
                i = j
            else:
                i = min(insertion_index(x, v, True), n - 1) - 1
        out[q] = piece_value(c, i, v - x[i])
    return out


@accel.kernel
def insertion_index(x, v, right):
    """Insertion index of ``v`` in increasing ``x``: ``bisect_right`` (``searchsorted``
    side 'right') when ``right``, else ``bisect_left``."""
    a, b = 0, x.size
    while a < b:
        mid = (a + b) // 2
        if (v < x[mid]) if right else not (x[mid] < v):
            b = mid
        else:
            a = mid + 1
    return a


@accel.kernel
def ppoly_at_point(x, c, y):
    """``profile.ppoly_at``: a non-extrapolating PPoly at one point (scipy's interval and sum)."""
    n = x.size
    if not (x[0] <= y and y <= x[n - 1]):   # also NaN
        return np.nan
    i = min(insertion_index(x, y, True), n - 1) - 1
    return piece_value(c, i, y - x[i])
