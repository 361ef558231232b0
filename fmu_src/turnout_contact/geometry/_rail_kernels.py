"""Numba form of ``rail_grid.RailCells`` for one rail (used when ``accel.enabled()``).

A new section's rails become cells at every new ``s``: in numpy that is half a dozen
passes over the grid (4,000 points) and as many temporary arrays, in the middle of a
step whose other work has pushed them out of the caches; here it is one pass. The same
numbers: the cell rule is ``RailCells``' (absent where either end is, ``np.maximum``
of the two compared with ``ABSENT_LIMIT``), the rise the same difference.
"""
from __future__ import annotations

import numpy as np

from .. import accel
from .rail_grid import ABSENT, ABSENT_LIMIT


@accel.kernel
def rail_cells(z):
    """``(base, rise, open_ends)`` of ``RailCells`` for the heights ``z`` (n,) of one rail."""
    n = z.size
    base = np.empty(n - 1)
    rise = np.empty(n - 1)
    for i in range(n - 1):
        if np.maximum(z[i], z[i + 1]) >= ABSENT_LIMIT:
            base[i] = ABSENT
            rise[i] = 0.0
        else:
            base[i] = z[i]
            rise[i] = z[i + 1] - z[i]
    open_ends = not (np.maximum(z[0], z[1]) >= ABSENT_LIMIT and np.maximum(z[n - 2], z[n - 1]) >= ABSENT_LIMIT)
    return base, rise, open_ends
