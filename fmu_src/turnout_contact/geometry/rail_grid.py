"""Rails sampled on a uniform lateral grid, for fast batched interpolation.

The rigid-contact search evaluates rail heights at thousands of wheel points
per roll iteration and per case. Sampling each rail once on a fine uniform grid
and interpolating linearly by index arithmetic is an order of magnitude faster
than re-evaluating the spline, and it vectorises over a batch of cases whose
rails differ (switch rail sections at different ``s``).
"""
from __future__ import annotations

import numpy as np

from .. import accel
from ..errors import InputError
from ..profiles.profile import Profile

#: height given to grid points where a rail is absent (mm, far below anything)
ABSENT = 1.0e6
#: anything above this is "no rail here"
ABSENT_LIMIT = 1.0e5
#: most points of a rail grid (200 mm at 0.05 mm is 4001)
MAX_RAIL_GRID_POINTS = 1_000_000


class RailGridSpec:
    """A uniform lateral grid in a rail frame: ``y0 + dy * arange(n)`` (mm)."""

    __slots__ = ("y0", "dy", "n", "_y")

    def __init__(self, y0: float = -130.0, y1: float = 70.0, dy: float = 0.05):
        self.y0 = float(y0)
        self.dy = float(dy)
        if not (dy > 0.0 and y1 > y0):
            raise InputError("rail grid", (y0, y1, dy), "needs y1 > y0 and a positive step")
        self.n = int(round((y1 - y0) / dy)) + 1
        if self.n > MAX_RAIL_GRID_POINTS:
            raise InputError("rail grid", (y0, y1, dy), f"{self.n} points, more than {MAX_RAIL_GRID_POINTS}")
        self._y = self.y    # what sample() evaluates profiles at (private: y hands out copies)

    @property
    def y(self) -> np.ndarray:
        return self.y0 + self.dy * np.arange(self.n)

    def sample(self, profile: Profile | None) -> np.ndarray:
        """Heights of ``profile`` on the grid; ``ABSENT`` outside its domain (or for None)."""
        if profile is None:
            return np.full(self.n, ABSENT)
        # only the grid points inside the profile's domain (outside it the height is NaN)
        y = self._y
        y0, y1 = profile.domain
        a, b = int(np.searchsorted(y, y0, "left")), int(np.searchsorted(y, y1, "right"))
        if accel.enabled():     # the heights and the absent marker in one pass
            return _kernels().grid_heights(y, a, b, *profile.pieces)
        out = np.full(self.n, ABSENT)
        z = profile.height(y[a:b])
        out[a:b] = np.where(np.isfinite(z), z, ABSENT)
        return out

    def interpolate(self, cells: "RailCells", yq: np.ndarray, rows=None) -> np.ndarray:
        """Linear interpolation of grid heights at ``yq``.

        ``cells`` holds one rail ((m,) or (B, m) queries) or a stack of rails, one per
        row of ``yq`` ((B, m)); ``rows`` (B,) picks the stack's rails instead.
        Points outside the grid, or in a cell touching an absent point, get
        ``ABSENT``-sized values, so they never win a minimum.
        """
        return self.interpolate_each((cells,), yq, rows)[0]

    def interpolate_each(self, cells_list, yq: np.ndarray, rows=None) -> list:
        """``[interpolate(c, yq, rows) for c in cells_list]``, sharing the index arithmetic."""
        u = yq - self.y0
        u /= self.dy
        # truncation equals floor wherever the clip below does not decide the cell
        i = u.astype(np.intp)
        np.maximum(i, 0, out=i)
        np.minimum(i, self.n - 2, out=i)
        f = u - i
        off = None
        outs = []
        for cells in cells_list:
            k = cells.flat_index(i, rows)
            out = cells.rise.ravel()[k]
            out *= f
            out += cells.base.ravel()[k]
            if cells.open_ends:
                if off is None:
                    off = (u < 0.0) | (u > self.n - 1)
                out[off] = ABSENT
            outs.append(out)
        return outs


class RailCells:
    """Grid heights as linear pieces ``base + f * rise`` per cell, for ``RailGridSpec.interpolate``.

    A cell touching an absent point is absent: ``base = ABSENT`` and no rise, so
    interpolation needs no test (a blend would be a fake, steep rail). Heights of
    one rail (n,) or a stack of rails (B, n).
    """

    __slots__ = ("base", "rise", "open_ends")

    def __init__(self, z_grid: np.ndarray):
        if z_grid.ndim == 1 and accel.enabled():     # one rail: one pass (a new section's rails)
            self.base, self.rise, self.open_ends = _kernels().rail_cells(np.ascontiguousarray(z_grid, dtype=float))
            return
        z0, z1 = z_grid[..., :-1], z_grid[..., 1:]
        absent = np.maximum(z0, z1) >= ABSENT_LIMIT
        self.base = np.ascontiguousarray(np.where(absent, ABSENT, z0))
        self.rise = np.ascontiguousarray(np.where(absent, 0.0, z1 - z0))
        # points off the grid fall in an end cell: absent end cells make them absent too
        self.open_ends = not (absent[..., 0].all() and absent[..., -1].all())

    @classmethod
    def envelope(cls, z_a: np.ndarray, z_b: np.ndarray) -> "RailCells":
        """The cells of the upper envelope of two rails' heights (n,): ``RailCells(np.minimum(z_a, z_b))``."""
        if accel.enabled():     # in the same pass as the cells
            out = object.__new__(cls)
            out.base, out.rise, out.open_ends = _kernels().envelope_cells(
                np.ascontiguousarray(z_a, dtype=float), np.ascontiguousarray(z_b, dtype=float))
            return out
        return cls(np.minimum(z_a, z_b))

    @classmethod
    def stack(cls, cells_list) -> "RailCells":
        if len(cells_list) == 1:
            # a stack of one rail is the rail itself (no copy): ``flat_index`` of a
            # single rail reads it for every row
            return cells_list[0]
        out = object.__new__(cls)
        out.base = np.stack([c.base for c in cells_list])
        out.rise = np.stack([c.rise for c in cells_list])
        out.open_ends = any(c.open_ends for c in cells_list)
        return out

    def flat_index(self, i: np.ndarray, rows=None) -> np.ndarray:
        """Flat index into ``base``/``rise`` of cells ``i``: row ``b`` of ``i`` reads rail
        ``rows[b]`` of a stack (rail ``b`` without ``rows``)."""
        if self.base.ndim == 1:
            return i
        if rows is None:
            rows = np.arange(i.shape[0])
        return i + (self.base.shape[-1] * np.asarray(rows))[:, None]


#: the numba form of RailCells (``geometry._rail_kernels``), imported on first use
_kernels = accel.lazy_module("._rail_kernels", __package__)
