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
approaches steps reach: a step whose rows need one beyond is told (``cell_step``'s NEED), the
rail's candidates touching there are covered (``TabulatedLaw.cover_patch``) and the step
read again (the root find's path does not depend on patch summaries).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import accel
from .solution import ContactResult, dominant

#: the compiled step (imported on first use: it imports this module's constants)
_kernels = accel.lazy_module(".table_cell_kernels", __package__)

#: rail closures (mm) at which each node's rails are read: 0, then geometric from 1e-6 mm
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
    """A rail's RAIL_ROW from its contacts at one node (all zero if it has none), its points
    those of its dominant contact (``solution.dominant``)."""
    if not contacts:
        return [0.0] * len(RAIL_ROW)
    dom = dominant(contacts)
    return ([sum(c.normal_force_N for c in contacts), sum(c.vertical_force_N for c in contacts),
             sum(c.lateral_force_N for c in contacts), max(c.max_pressure_MPa for c in contacts),
             sum(c.area_mm2 for c in contacts), 1.0] + [getattr(dom, f) for f in POINT_FIELDS])


def rail_result(rail: str, row) -> ContactResult | None:
    """One contact for ``rail`` from a blend of RAIL_ROWs (weights summing to 1); None where
    the rail touches at none of the blended nodes."""
    touch = row[_TOUCH]
    if touch <= 0.0:
        return None
    y_rail, z_rail, y_wheel, radius, angle, penetration, x_offset = [v / touch for v in row[_TOUCH + 1:]]
    return ContactResult(rail=rail, y_rail_mm=y_rail, z_rail_mm=z_rail, y_wheel_mm=y_wheel,
                         rolling_radius_mm=radius, contact_angle_rad=angle, normal_force_N=row[0],
                         vertical_force_N=row[1], lateral_force_N=row[2], penetration_mm=penetration,
                         max_pressure_MPa=row[3], area_mm2=row[4], x_offset_mm=x_offset)


#: a candidate's values as a table keeps them (rail as an index: a table file's 0 stock / 1 switch,
#: :class:`NodeColumns`' into its ``rail_names``)
CANDIDATE_FIELDS = ("rail", "gap_mm", "contact_angle_rad", "y_rail_mm", "z_rail_mm", "y_wheel_mm",
                    "rolling_radius_mm", "x_offset_mm")


class NodeColumns(NamedTuple):
    """A node's candidates as :class:`NodeArrays` packs them (in the node's law order): a lazy
    table's nodes give them from their laws (:func:`columns_of_laws`), a loaded table's straight
    from its file's arrays (slices, no per-candidate objects)."""

    rail_names: tuple               # the rails the rows' rail indices name
    rows: list                      # per candidate its CANDIDATE_FIELDS values
    approach_mm: np.ndarray         # (m,) the laws' common approach grid
    force23: np.ndarray             # (n, m) their N^(2/3)
    patch: np.ndarray               # (3, sum of patch_size) their held log patch tables, one after the other
    patch_size: list                # per candidate its patch table's points
    patch_held: list                # per candidate the approaches between which it holds (TabulatedLaw.held_patch)


def columns_of_laws(laws) -> NodeColumns:
    """A node's :class:`NodeColumns` from its laws (``TabulatedLaw``: candidate, approach_mm,
    force23, held_patch), their patch summaries as tabulated now."""
    names = tuple(dict.fromkeys(lw.candidate.rail for lw in laws))
    approach = laws[0].approach_mm if laws else np.zeros(0)
    if any(lw.approach_mm is not approach and not np.array_equal(lw.approach_mm, approach) for lw in laws):
        raise ValueError("candidate force laws tabulated on different approach grids")
    held = [lw.held_patch() for lw in laws]
    tables = [t for _, _, t in held if t is not None]
    return NodeColumns(
        rail_names=names,
        rows=[[names.index(lw.candidate.rail)] + [getattr(lw.candidate, f) for f in CANDIDATE_FIELDS[1:]]
              for lw in laws],
        approach_mm=np.asarray(approach, dtype=float),
        force23=np.array([lw.force23 for lw in laws], dtype=float).reshape(len(laws), -1),
        patch=np.concatenate(tables, axis=1) if tables else np.zeros((3, 0)),
        patch_size=[0 if t is None else t.shape[1] for _, _, t in held],
        patch_held=[(lo, hi) for lo, hi, _ in held])


class NodeArrays:
    """One node's candidates on the rails as the cell step reads them (``table_cell_kernels``'
    layout: ``blob`` its part of a cell's, ``data`` its row there, BASE left 0), packed once
    per node (``node.gathered``) from its :class:`NodeColumns` (``node.columns()``); ``laws``
    (the node's laws on the rails, made on first use) and ``cand`` (their candidate rows) for
    covering their patch summaries."""

    __slots__ = ("_node", "rails", "cand", "blob", "data")

    def __init__(self, node, rails):
        K = _kernels()
        self._node, self.rails = node, rails
        col = node.columns()
        in_cell = [rails.index(r) if r in rails else -1 for r in col.rail_names]
        gaps = [node.rail_gap.get(r, math.nan) for r in rails]
        m = col.approach_mm.size
        rows, kept, patch_cols = [], [], []
        at = 0                          # the candidate's first column in col.patch
        for k, (r, gap, angle, y_rail, z_rail, y_wheel, radius, x_offset) in enumerate(col.rows):
            rail, size = in_cell[int(r)], col.patch_size[k]
            if rail >= 0:
                lo, hi = col.patch_held[k]
                onset, cos = gap - gaps[rail], math.cos(angle)
                row = [0.0] * K.N_COLUMNS
                row[K.RAIL], row[K.ONSET], row[K.COS], row[K.SIN] = rail, onset, cos, math.sin(angle)
                row[K.START], row[K.SIZE] = len(kept) * m, m
                row[K.PSTART], row[K.PSIZE], row[K.LO_COV], row[K.HI_COV] = len(patch_cols), size, lo, hi
                row[K.C_FROM] = onset + lo / cos * (1.0 + 1e-12) if lo > 0.0 else 0.0
                row[K.C_TO] = onset + hi / cos * (1.0 - 1e-12)
                row[K.Y_RAIL:K.X_OFFSET + 1] = (y_rail, z_rail, y_wheel, radius, angle, x_offset)
                rows.append(row)
                kept.append(k)
                patch_cols.extend(range(at, at + size))
            at += size
        force23, patch = col.force23, col.patch
        if len(kept) < len(col.rows):   # (candidates on rails not in the cell: left out)
            force23, patch = force23[kept], patch[:, patch_cols]
        n = len(kept)
        # float64 whatever the node holds (a table file's laws are float32): the compiled step has one form
        self.blob = np.concatenate((np.array(rows, dtype=float).ravel(), *([col.approach_mm] * n),
                                    force23.ravel(), patch.ravel())).astype(float, copy=False)
        self.cand = self.blob[:n * K.N_COLUMNS].reshape(n, K.N_COLUMNS)
        self.data = np.array(gaps + [0.0, n, n * m, patch.shape[1]] + [float(v) for v in node.values], dtype=float)

    @property
    def laws(self) -> list:
        """The node's laws on the cell's rails, in the order of ``cand`` (a loaded table's made now)."""
        return [lw for lw in self._node.laws if lw.candidate.rail in self.rails]

    @classmethod
    def of(cls, node, rails) -> "NodeArrays":
        got = node.gathered.get(rails)
        if got is None:
            got = node.gathered[rails] = cls(node, rails)
        return got


class TableCell:
    """The corner nodes of one table cell, gathered for its steps: their candidates' laws, gaps,
    points and held patch summaries and the nodes' rigid values as the compiled step's arrays
    (:mod:`.table_cell_kernels`; each node's part gathered once, :class:`NodeArrays`). ``nodes``
    have ``columns()`` (:class:`NodeColumns`), ``laws`` (``TabulatedLaw``: ``cover_patch``, for a
    lazy table's), ``rail_gap`` (rail -> nearest candidate's gap), ``values`` and ``gathered`` (a
    dict); ``rails`` the stock rail (sinking with its deflection) first."""

    __slots__ = ("nodes", "rails", "_parts", "_blob", "_data", "_memo", "_out", "_hint")

    def __init__(self, nodes, rails=("stock", "switch"), hint: int | None = None):
        K = _kernels()
        self.nodes, self.rails = tuple(nodes), tuple(rails)
        self._gather()
        self._memo = np.empty((2, len(_GRID)))
        self._out = np.empty(K.ROWS + 2 * K.ROW_SIZE + len(self.nodes[0].values))
        # grid step of the last root (the next is near): a new cell starts from its neighbour's
        self._hint = len(_GRID) // 2 if hint is None else int(hint)

    def _gather(self) -> None:
        """The cell's arrays: its nodes' parts one after the other."""
        K = _kernels()
        parts = self._parts = [NodeArrays.of(node, self.rails) for node in self.nodes]
        blobs = [p.blob for p in parts]
        self._blob = np.concatenate(blobs)
        data = self._data = np.concatenate([p.data for p in parts]).reshape(len(parts), -1)
        at = 0
        for k in range(1, len(parts)):  # each part's start in the blob
            at += blobs[k - 1].size
            data[k, K.BASE] = at

    def _cover(self, rail: int, j: int) -> None:
        """Tabulate the patch summaries of the rail's candidates touching in grid step j a little
        past their approaches there (the margin keeps those closures inside; one that starts to
        touch in between from no approach)."""
        K = _kernels()
        c_lo, c_hi = _GRID[j - 1], _GRID[j]
        for p in self._parts:
            for lw, row in zip(p.laws, p.cand):
                onset, cos = row[K.ONSET], row[K.COS]
                if row[K.RAIL] == rail and onset < c_hi:
                    lw.cover_patch(max(c_lo - onset, 0.0) * cos * (1.0 - _PATCH_MARGIN),
                                   (c_hi - onset) * cos * (1.0 + _PATCH_MARGIN))
        for node in self.nodes:         # the patch summaries as they are now, here and in their next cells
            node.gathered.pop(self.rails, None)
        self._gather()

    @property
    def hint(self) -> int:
        return self._hint

    def solve(self, weights, load_N: float, K: float | None):
        """The law path's load sharing at ``load_N`` > 0 with the corner ``weights`` (summing
        to 1; ``K`` the stock rail's point stiffness, None: relative motion ignored):
        ``(approach_mm, stock_deflection_mm, contacts, values, vertical_N)``, one contact per
        touching rail, the nodes' rigid values blended (a value infinite at any node stays
        infinite) and each rail's vertical force; None for a load beyond the tables."""
        S = _kernels()
        w = np.array(weights, dtype=float)
        check = 3                       # both rails' patch summaries checked
        while True:
            status, j, rail = S.cell_step(float(load_N), float(K) if K else 0.0, self._hint, w, self._blob, self._data,
                                          CLOSURE_GRID_MM, self._memo, check, self._out)
            if status != S.NEED:
                break
            self._cover(rail, j)        # patch summaries reached now (a lazy table's): tabulated, read again
            check &= ~(1 << rail)
        if status == S.BEYOND:
            return None
        self._hint = j
        out = self._out.tolist()
        x, d = out[S.X], out[S.D]
        at, size = S.ROWS, S.ROW_SIZE
        rows = (out[at:at + size], out[at + size:at + 2 * size])     # the two rails' RAIL_ROWs
        contacts = tuple(res for rail, row in zip(self.rails, rows) if (res := rail_result(rail, row)) is not None)
        return d, d - x, contacts, out[at + 2 * size:], [row[1] for row in rows]


def interpolated_gap(weights, gaps) -> float:
    """A rail's nearest-candidate gap between nodes: blended over the nodes where the rail has
    candidates (``gaps`` None elsewhere); infinite where it has none
    (``table_cell_kernels.interpolated_gap``, the cell steps' rule)."""
    return _kernels().interpolated_gap(np.array(weights, dtype=float),
                                       np.array([math.nan if g is None else g for g in gaps], dtype=float))
