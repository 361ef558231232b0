"""A contact table's step between nodes from the cell's rails, each a function of its closure:
the law path's solution without building its per-candidate load sharing.

All candidates of one rail at a node close together: by the rail's closure ``c`` (mm,
measured at its nearest candidate) less their gap above it. So what the table's law path
(``ContactTable._between``) evaluates per candidate at every step (each node's force laws,
scaled by its weight, shifted to the interpolated gap of their rail, then each node's
contacts at the common solution, blended) is, per node and rail, a function of ``c``
alone, read at the grid closures ``CLOSURE_GRID_MM`` (the same for every node) and linear
between them: the rail's vertical force and the row the table blends (forces, highest
pressure, area, whether it touches and the dominant contact's position; :func:`rail_row`).
A step (:class:`TableCell`, compiled: :mod:`.table_cell_kernels`) adds the corner nodes'
weighted vertical forces of each rail, solves the one-unknown load sharing of
``share_load`` (stock closure ``x``, the stock rail's deflection ``w = P_stock / K``, switch
closure ``x + w``) on those two sums, and blends the nodes' rows at the rails' closures.
Nothing is tabulated ahead: a grid closure's forces are evaluated from the candidates' laws
when the root find reaches it, the rows only at the two grid closures around the root, so a
new cell costs only gathering its candidates' arrays. Same laws, same load sharing, same
blend as the law path: the two agree to the grid's interpolation (tests/test_table_rails.py),
and so the law path's accuracy against the exact solve holds.

A lazy table's candidates have their patch summaries (ANALYN) tabulated only over the
approaches steps reach: a step whose rows need one beyond is told (``cell_row``'s NEED), the
rail's candidates touching there are covered (``TabulatedLaw.cover_patch``) and the rows
read again.
"""
from __future__ import annotations

import math

import numpy as np

from . import accel
from .solution import ContactResult

#: the compiled step (imported on first use: it imports this module's constants)
_kernels = accel.lazy_module(".table_cell_kernels", __package__)

#: rail closures (mm) at which each node's rails are tabulated: 0, then geometric from 1e-6 mm
#: (consecutive closures 4 % apart: a Hertzian force interpolated linearly is then within
#: about 2e-4 of itself, a second contact starting inside a step within about 1e-3 of the
#: load) to 3 mm (well past any load the solver takes on a wheel: MAX_LOAD_N)
CLOSURE_GRID_MM = np.concatenate(([0.0], np.geomspace(1e-6, 3.0, 380)))
_GRID = CLOSURE_GRID_MM.tolist()
#: dominant-contact values blended between nodes (over the nodes where the rail touches)
POINT_FIELDS = ("y_rail_mm", "z_rail_mm", "y_wheel_mm", "rolling_radius_mm", "contact_angle_rad",
                "penetration_mm", "x_offset_mm")
#: a rail's row: force sums, highest pressure, total area, whether it touches (1 or 0) and
#: its dominant contact's POINT_FIELDS times that
RAIL_ROW = ("normal_N", "vertical_N", "lateral_N", "max_pressure_MPa", "area_mm2", "touch") + POINT_FIELDS
_TOUCH = RAIL_ROW.index("touch")
#: the load sharing's residual (fraction of the load) to which a step's closure is refined (share_load: 1e-6)
ROOT_REL_TOL = 1e-9
ROOT_MAX_ITER = 30
#: a step reaching a candidate's approaches beyond its tabulated patch summary has it
#: tabulated at least this fraction of its approach beyond (cover_patch)
_PATCH_MARGIN = 1e-6


def rail_row(contacts) -> list[float]:
    """A rail's RAIL_ROW from its contacts at one node (all zero if it has none): the
    dominant contact is the one with the largest normal force."""
    if not contacts:
        return [0.0] * len(RAIL_ROW)
    dom = max(contacts, key=lambda c: c.normal_force_N)
    return ([sum(c.normal_force_N for c in contacts), sum(c.vertical_force_N for c in contacts),
             sum(c.lateral_force_N for c in contacts), max(c.max_pressure_MPa for c in contacts),
             sum(c.area_mm2 for c in contacts), 1.0] + [getattr(dom, f) for f in POINT_FIELDS])


def rail_result(rail: str, row) -> ContactResult | None:
    """One contact for ``rail`` from a blend of RAIL_ROWs (weights summing to 1); None where
    the rail touches at none of the blended nodes."""
    touch = row[_TOUCH]
    if touch <= 0.0:
        return None
    y_rail, z_rail, y_wheel, radius, angle, penetration, x_offset = (v / touch for v in row[_TOUCH + 1:])
    return ContactResult(rail=rail, y_rail_mm=y_rail, z_rail_mm=z_rail, y_wheel_mm=y_wheel,
                         rolling_radius_mm=radius, contact_angle_rad=angle, normal_force_N=row[0],
                         vertical_force_N=row[1], lateral_force_N=row[2], penetration_mm=penetration,
                         max_pressure_MPa=row[3], area_mm2=row[4], x_offset_mm=x_offset)


class TableCell:
    """The corner nodes of one table cell, gathered for its steps: their candidates' laws, gaps,
    points and held patch summaries as the compiled step's arrays (:mod:`.table_cell_kernels`),
    and the nodes' rigid values. ``nodes`` have ``laws`` (``TabulatedLaw``: ``held_patch`` and
    ``cover_patch``), ``rail_gap`` (rail -> nearest candidate's gap) and ``values``; ``rails``
    the stock rail (sinking with its deflection) first."""

    __slots__ = ("nodes", "rails", "_laws", "_cand", "_a", "_f", "_patch", "_gaps", "_values", "_inf", "_hint",
                 "_out")

    def __init__(self, nodes, rails=("stock", "switch"), hint: int | None = None):
        K = _kernels()
        self.nodes, self.rails = tuple(nodes), tuple(rails)
        laws, rows, a_parts, f_parts = [], [], [], []
        start = 0
        for n, node in enumerate(self.nodes):
            for lw in node.laws:
                c = lw.candidate
                if c.rail not in self.rails:
                    continue
                size = len(lw.approach_mm)
                rows.append((n, self.rails.index(c.rail), float(c.gap_mm) - node.rail_gap[c.rail], lw.cos_gamma,
                             math.sin(c.contact_angle_rad), start, size, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                             c.y_rail_mm, c.z_rail_mm, c.y_wheel_mm, c.rolling_radius_mm, c.contact_angle_rad,
                             c.x_offset_mm))
                laws.append(lw)
                a_parts.append(lw.approach_mm)
                f_parts.append(lw.force23)
                start += size
        self._laws = laws
        self._cand = np.array(rows, dtype=float).reshape(-1, K.N_COLUMNS)
        # float64 C arrays whatever the laws hold (a table file's may be float32): the compiled
        # step has one form
        self._a, self._f = (np.ascontiguousarray(np.concatenate(p) if p else np.zeros(0), dtype=float)
                            for p in (a_parts, f_parts))
        self._gather_patches()
        self._gaps = [[node.rail_gap.get(r) for node in self.nodes] for r in self.rails]
        self._values = list(zip(*(node.values for node in self.nodes)))     # per value, the nodes'
        self._inf = [any(math.isinf(v) for v in vs) for vs in self._values]
        # grid step of the last root (the next is near): a new cell starts from its neighbour's
        self._hint = len(_GRID) // 2 if hint is None else int(hint)
        self._out = np.zeros(len(RAIL_ROW))

    def _gather_patches(self) -> None:
        """The candidates' patch summaries as tabulated now, and where they hold (closures)."""
        K = _kernels()
        cand, parts, start = self._cand, [], 0
        for i, lw in enumerate(self._laws):
            lo, hi, table = lw.held_patch()
            onset, cos = cand[i, K.ONSET], cand[i, K.COS]
            size = 0 if table is None else table.shape[1]
            if table is not None:
                parts.append(table)
            cand[i, K.PSTART:K.C_TO + 1] = (start, size, lo, hi, onset + lo / cos * (1.0 + 1e-12) if lo > 0.0 else 0.0,
                                            onset + hi / cos * (1.0 - 1e-12))
            start += size
        self._patch = np.ascontiguousarray(np.concatenate(parts, axis=1) if parts else np.zeros((3, 0)), dtype=float)

    def _cover(self, rail: int, j: int) -> None:
        """Tabulate the patch summaries of the rail's candidates touching in grid step j a little
        past their approaches there (the margin keeps those closures inside; one that starts to
        touch in between from no approach)."""
        K = _kernels()
        c_lo, c_hi = _GRID[j - 1], _GRID[j]
        for lw, row in zip(self._laws, self._cand):
            onset, cos = row[K.ONSET], row[K.COS]
            if row[K.RAIL] == rail and onset < c_hi:
                lw.cover_patch(max(c_lo - onset, 0.0) * cos * (1.0 - _PATCH_MARGIN),
                               (c_hi - onset) * cos * (1.0 + _PATCH_MARGIN))
        self._gather_patches()

    @property
    def hint(self) -> int:
        return self._hint

    def values(self, weights) -> list[float]:
        """The nodes' rigid values blended (a value infinite at any node stays infinite)."""
        total = sum(weights)
        return [math.inf if inf else sum(w * v for w, v in zip(weights, vs)) / total
                for vs, inf in zip(self._values, self._inf)]

    def solve(self, weights, load_N: float, K: float | None):
        """The law path's load sharing at ``load_N`` > 0 with the corner ``weights`` (summing
        to 1; ``K`` the stock rail's point stiffness, None: relative motion ignored):
        ``(approach_mm, stock_deflection_mm, contacts)``, one contact per touching rail; None
        for a load beyond the tables."""
        S = _kernels()
        gaps = [interpolated_gap(weights, gs) for gs in self._gaps]
        g0 = min(gaps)
        g_st, g_sw = (g - g0 for g in gaps)
        w = np.array(weights, dtype=float)
        cand, a, f, out = self._cand, self._a, self._f, self._out
        found, x, d, j = S.cell_share(float(load_N), float(K) if K else 0.0, self._hint, g_st, g_sw, w, cand, a, f,
                                      CLOSURE_GRID_MM)
        if not found:
            return None
        self._hint = j
        contacts = []
        for r, (rail, c) in enumerate(zip(self.rails, (x - g_st, d - g_sw))):
            if c <= 0.0:
                continue
            status, j = S.cell_row(w, cand, a, f, self._patch, CLOSURE_GRID_MM, r, c, True, out)
            if status == S.NEED:          # patch summaries reached now (a lazy table's)
                self._cover(r, j)
                S.cell_row(w, cand, a, f, self._patch, CLOSURE_GRID_MM, r, c, False, out)
            if (res := rail_result(rail, out.tolist())) is not None:
                contacts.append(res)
        return d, d - x, tuple(contacts)


def interpolated_gap(weights, gaps) -> float:
    """A rail's nearest-candidate gap between nodes: blended over the nodes where the rail has
    candidates (``gaps`` None elsewhere); infinite where it has none."""
    present = [(w, g) for w, g in zip(weights, gaps) if g is not None]
    return sum(w * g for w, g in present) / sum(w for w, _ in present) if present else math.inf
