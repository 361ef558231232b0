"""Numba forms of ``rail_grid``: a profile sampled on the grid, the cells of one rail or of
the envelope of two (used when ``accel.enabled()``).

A new section's rails become cells at every new ``s``: in numpy that is half a dozen
passes over the grid (4,000 points) and as many temporary arrays, in the middle of a
step whose other work has pushed them out of the caches; here it is one pass. The same
numbers: the cell rule is ``RailCells``' (absent where either end is, ``np.maximum``
of the two compared with ``ABSENT_LIMIT``), the rise the same difference.
"""
from __future__ import annotations

import numpy as np

from .. import accel
from ..profiles.interpolant_kernels import ppoly_values
from .rail_grid import ABSENT, ABSENT_LIMIT


@accel.kernel
def grid_heights(y, a, b, x, c):
    """``RailGridSpec.sample``: the profile of pieces ``x``, ``c`` at the grid points
    ``y[a:b]`` (its domain), ``ABSENT`` elsewhere and wherever it is not finite."""
    out = np.empty(y.size)
    out[:a] = ABSENT
    out[b:] = ABSENT
    z = ppoly_values(x, c, y[a:b])
    for i in range(b - a):
        out[a + i] = z[i] if np.isfinite(z[i]) else ABSENT
    return out


@accel.kernel
def rail_cells(z):
    """``(base, rise, open_ends)`` of ``RailCells`` for the heights ``z`` (n,) of one rail."""
    return envelope_cells(z, z)


@accel.kernel
def envelope_cells(z_a, z_b):
    """``rail_cells(np.minimum(z_a, z_b))``, the upper envelope of two rails, in the same pass."""
    n = z_a.size
    base = np.empty(n - 1)
    rise = np.empty(n - 1)
    z0 = np.minimum(z_a[0], z_b[0])
    first_absent = last_absent = False
    for i in range(n - 1):
        z1 = np.minimum(z_a[i + 1], z_b[i + 1])
        last_absent = np.maximum(z0, z1) >= ABSENT_LIMIT
        if i == 0:
            first_absent = last_absent
        if last_absent:
            base[i] = ABSENT
            rise[i] = 0.0
        else:
            base[i] = z0
            rise[i] = z1 - z0
        z0 = z1
    return base, rise, not (first_absent and last_absent)
