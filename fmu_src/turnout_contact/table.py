"""Precomputed contact tables: rigid geometry and force laws over an (s, y) grid.

Everything that does not depend on the load is tabulated once: at each grid
node, each rail's minimum gap and its **aggregated** vertical, normal and
lateral force laws against the rail's own closure (all its candidate points
summed: they share that rail's motion, and the sum does not care whether the
candidate search split two nearby minima or kept them as one), plus the
position, angle and a reference patch of its lowest-gap point (max pressure and
area, scaled with the Hertzian exponents ``N^(1/3)`` and ``N^(2/3)``). A step interpolates the node data
bilinearly and solves only the scalar load sharing, which is what makes the
FMU's table mode fast.

Contact positions and angles are interpolated between nodes, so where the
contact point jumps (tread to flange) the table smooths the jump over one cell;
forces and the switch share stay close to the exact solve (see the tests).
"""
from __future__ import annotations

import bisect
import json
import math
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from .errors import InputError, NoContactError, ProfileFileError
from .load_sharing import ForceLaw, share_load
from .solution import contact_state

TABLE_FORMAT = "turnout-contact-table/3"
RAILS = ("stock", "switch")
#: closures (mm, from the rail's own minimum gap) at which the aggregated laws are kept
CLOSURE_MM = np.concatenate(([0.0], np.geomspace(1e-5, 3.0, 140)))
#: point quantities kept per slot: y_rail, z_rail, y_wheel, rolling radius, contact angle
#: most nodes of a built table (about 3.5 kB each: 250,000 is near 0.9 GB; a whole panel at
#: 0.05 m by 0.1 mm is about 62,000)
MAX_TABLE_NODES = 250_000
POINT_FIELDS = ("y_rail_mm", "z_rail_mm", "y_wheel_mm", "rolling_radius_mm", "contact_angle_rad")
_ANGLE = POINT_FIELDS.index("contact_angle_rad")
#: reference normal force of the stored patch (N)
_N_REF = 4.0e4


@dataclass(frozen=True)
class TableSolution:
    """What a table step gives (the FMU's outputs); units mm, N, MPa, rad."""

    state: str
    switch_share: float
    roll_rad: float
    approach_mm: float
    stock_deflection_mm: float
    vertical_N: dict
    normal_N: dict
    lateral_N: dict
    point: dict            # rail -> {field: value} of its dominant point (None without contact)
    max_pressure_MPa: dict
    area_mm2: dict


class ContactTable:
    """Tabulated geometry and force laws of one ContactModel over an (s, y) grid."""

    def __init__(self, s_grid, y_grid, data: dict | None, meta: dict, model=None):
        self.s_grid = np.asarray(s_grid, dtype=float)
        self.y_grid = np.asarray(y_grid, dtype=float)
        # plain-float copies for the per-step cell search (numpy calls cost more than the search)
        self._s_list, self._y_list = self.s_grid.tolist(), self.y_grid.tolist()
        self.meta = meta
        self.absent_gap_mm = float(meta.get("absent_gap_mm", 6.0))
        # a lazy table (data None) keeps its model and builds nodes on first use
        self._model = model
        self._nodes: dict = {}
        self._slices = _layout(_allocate_like(meta, 1, 1))
        self.data = data
        self._packed = None if data is None else _pack(data, self._slices)

    # Everything a lookup interpolates, packed into one vector per node so that a
    # step blends the four corner nodes in a single vector operation.
    _PACKED = ("gap", "v23", "n23", "lat", "point", "p_ref", "a_ref", "roll")

    @property
    def is_lazy(self) -> bool:
        return self._packed is None

    @property
    def nodes_built(self) -> int:
        return self.s_grid.size * self.y_grid.size if not self.is_lazy else len(self._nodes)

    def _node(self, i: int, j: int):
        """(ok, packed vector) of node (i, j), built now for a lazy table."""
        if not self.is_lazy:
            return bool(self.data["ok"][i, j]), self._packed[i, j]
        hit = self._nodes.get((i, j))
        if hit is None:
            try:
                rc = self._model.geometry.solve(self.s_grid[i], self.y_grid[j], 0.0)
            except (NoContactError, InputError):
                rc = None
            one = _allocate_like(self.meta, 1, 1)
            _fill_node(self._model, rc, 0, 0, one)
            hit = (bool(one["ok"][0, 0]), _pack(one, self._slices)[0, 0])
            self._nodes[(i, j)] = hit
        return hit

    def _blend(self, i, j, w) -> dict:
        corners = [self._node(a, b) for a in (i, i + 1) for b in (j, j + 1)]
        weights = (w[0, 0], w[0, 1], w[1, 0], w[1, 1])
        if not all(ok for (ok, _), wk in zip(corners, weights) if wk > 0):
            return None
        v = sum(wk * vec for (_, vec), wk in zip(corners, weights))
        return {name: v[sl].reshape(shape) for name, (sl, shape) in self._slices.items()}

    def completed(self) -> "ContactTable":
        """A dense copy of a lazy table, every node built (for saving)."""
        if not self.is_lazy:
            return self
        ns, ny = self.s_grid.size, self.y_grid.size
        data = _allocate_like(self.meta, ns, ny)
        for i in range(ns):
            for j in range(ny):
                ok, vec = self._node(i, j)
                data["ok"][i, j] = ok
                for name, (sl, shape) in self._slices.items():
                    data[name][i, j] = vec[sl].reshape(shape)
        return ContactTable(self.s_grid, self.y_grid, data, self.meta)

    # ------------------------------------------------------------- build
    @classmethod
    def build(cls, model, s_grid, y_grid, progress=None) -> "ContactTable":
        """Tabulate ``model`` over the grid (m, mm). Nodes without equilibrium are flagged."""
        s_grid = np.unique(np.asarray(s_grid, dtype=float))
        y_grid = np.unique(np.asarray(y_grid, dtype=float))
        if s_grid.size < 2 or y_grid.size < 2:
            raise InputError("grid", f"{s_grid.size} x {y_grid.size}", "a table needs at least 2 values of s and of y")
        if s_grid.size * y_grid.size > MAX_TABLE_NODES:
            raise InputError("grid", f"{s_grid.size} x {y_grid.size}", f"{s_grid.size * y_grid.size} nodes, more "
                             f"than {MAX_TABLE_NODES} (a coarser s or y step, or a smaller range)")
        data, meta = _allocate(model, s_grid.size, y_grid.size)
        S, Y = np.meshgrid(s_grid, y_grid, indexing="ij")
        for flat, rc in enumerate(_rigid_all(model, S.ravel(), Y.ravel())):
            i, j = divmod(flat, y_grid.size)
            _fill_node(model, rc, i, j, data)
            if progress is not None:
                progress(1)
        return cls(s_grid, y_grid, data, meta)

    @classmethod
    def lazy(cls, model, s_grid, y_grid) -> "ContactTable":
        """A table over the grid whose nodes are computed on first use (no start-up cost).

        A run along the panel visits few cells, so only their corners are ever
        built; each costs one exact rigid solve and its force laws.
        """
        s_grid = np.unique(np.asarray(s_grid, dtype=float))
        y_grid = np.unique(np.asarray(y_grid, dtype=float))
        if s_grid.size < 2 or y_grid.size < 2:
            raise InputError("grid", f"{s_grid.size} x {y_grid.size}", "a table needs at least 2 values of s and of y")
        _, meta = _allocate(model, 1, 1)
        return cls(s_grid, y_grid, None, meta, model=model)

    # -------------------------------------------------------------- file
    def save(self, path) -> Path:
        """Write the table as a compressed ``.npz`` (numpy adds the suffix if missing).

        A lazy table is completed first."""
        dense = self.completed()
        path = Path(path)
        np.savez_compressed(path, s_grid=self.s_grid, y_grid=self.y_grid, closure=CLOSURE_MM,
                            meta=np.array(json.dumps(self.meta)), **dense.data)
        return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")

    @classmethod
    def load(cls, path) -> "ContactTable":
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as f:
                meta = json.loads(str(f["meta"]))
                if meta.get("format") != TABLE_FORMAT:
                    raise ProfileFileError(path, f"not a {TABLE_FORMAT} table (format {meta.get('format')!r}); rebuild it")
                if not np.allclose(f["closure"], CLOSURE_MM):
                    raise ProfileFileError(path, "table written with another closure grid; rebuild it")
                data = {k: f[k] for k in f.files if k not in ("s_grid", "y_grid", "closure", "meta")}
                return cls(f["s_grid"], f["y_grid"], data, meta)
        except ProfileFileError:
            raise
        except (OSError, ValueError, KeyError) as exc:
            raise ProfileFileError(path, f"cannot read contact table: {exc}") from None

    # ------------------------------------------------------------ lookup
    def covers(self, s_m: float, y_mm: float) -> bool:
        return bool(self.s_grid[0] <= s_m <= self.s_grid[-1] and self.y_grid[0] <= y_mm <= self.y_grid[-1])

    def solve(self, s_m: float, y_mm: float, load_N: float,
              stock_stiffness_N_per_mm: float | None) -> TableSolution:
        """Interpolate the node data at (s, y) and solve the load sharing (mm, N)."""
        if not self.covers(s_m, y_mm):
            raise InputError("(s_m, y_mm)", (s_m, y_mm), "outside the contact table",
                             f"s in [{self.s_grid[0]:g}, {self.s_grid[-1]:g}] m, "
                             f"y in [{self.y_grid[0]:g}, {self.y_grid[-1]:g}] mm")
        i, fs = _cell(self._s_list, s_m)
        j, fy = _cell(self._y_list, y_mm)
        w = np.array([[(1 - fs) * (1 - fy), (1 - fs) * fy], [fs * (1 - fy), fs * fy]])
        b = self._blend(i, j, w)
        if b is None:
            raise NoContactError(f"no static equilibrium near s = {s_m:g} m, y = {y_mm:g} mm (table node flagged)")
        gap = b["gap"]
        gap = gap - gap.min()  # the primary gap is zero; interpolation may leave it slightly off
        v23, n23, lat = b["v23"], b["n23"], b["lat"]
        # each rail as one vertical law against its own closure (angle 0: it is vertical already)
        laws = [_law(rail, gap[r], v23[r]) for r, rail in enumerate(RAILS) if gap[r] < self.absent_gap_mm - 1e-9]
        share = share_load(laws, load_N, stock_stiffness_N_per_mm)
        vert = {rail: 0.0 for rail in RAILS}
        normal, lateral = dict(vert), dict(vert)
        point, p_ref, a_ref = b["point"], b["p_ref"], b["a_ref"]
        pts, pmax, area = {}, {}, {}
        closure = {c.rail: c.closure_v_mm for c in share.contacts}
        for r, rail in enumerate(RAILS):
            c = closure.get(rail, -1.0)
            if c > 0.0:
                # the aggregated law is vertical already: its force is the rail's vertical force
                vert[rail] = share.vertical_on(rail)
                normal[rail] = _at(c, n23[r]) ** 1.5
                lateral[rail] = _at(c, lat[r])
            if normal[rail] > 0.0:
                pts[rail] = dict(zip(POINT_FIELDS, (float(v) for v in point[r])))
                ratio = normal[rail] / _N_REF
                pmax[rail] = float(p_ref[r]) * ratio ** (1.0 / 3.0)
                area[rail] = float(a_ref[r]) * ratio ** (2.0 / 3.0)
            else:
                pts[rail], pmax[rail], area[rail] = None, 0.0, 0.0
        state, share_sw = contact_state(vert["stock"], vert["switch"], load_N, gap[0] <= gap[1])
        return TableSolution(state=state, switch_share=float(share_sw),
                             roll_rad=float(b["roll"][()]), approach_mm=share.approach_mm,
                             stock_deflection_mm=share.stock_deflection_mm, vertical_N=vert,
                             normal_N=normal, lateral_N=lateral, point=pts, max_pressure_MPa=pmax,
                             area_mm2=area)


# ------------------------------------------------------------------ helpers
def _allocate(model, ns: int, ny: int):
    """Empty node arrays for an ns x ny table, and its metadata."""
    # a rail without candidates sits just beyond the candidate search's reach,
    # so that interpolating toward it fades the rail out instead of jumping
    meta = {"format": TABLE_FORMAT, "model": model.describe(),
            "absent_gap_mm": float(model.geometry.settings.max_gap_mm) + 1.0}
    return _allocate_like(meta, ns, ny), meta


def _allocate_like(meta: dict, ns: int, ny: int) -> dict:
    nc = CLOSURE_MM.size
    absent = meta["absent_gap_mm"]
    shape = (ns, ny, len(RAILS))
    data = dict(gap=np.full(shape, absent), point=np.zeros(shape + (len(POINT_FIELDS),)),
                p_ref=np.zeros(shape), a_ref=np.zeros(shape), roll=np.zeros((ns, ny)),
                ok=np.ones((ns, ny), dtype=bool),
                **{k: np.zeros(shape + (nc,), dtype=np.float32) for k in ("v23", "n23", "lat")})
    return data


def _layout(data: dict) -> dict:
    """name -> (slice in the packed node vector, per-node shape)."""
    out, start = {}, 0
    for name in ContactTable._PACKED:
        a = np.asarray(data[name])
        per = int(np.prod(a.shape[2:], dtype=int))
        out[name] = (slice(start, start + per), a.shape[2:])
        start += per
    return out


def _pack(data: dict, slices: dict) -> np.ndarray:
    """The (ns, ny, F) array of packed node vectors."""
    ns, ny = np.asarray(data["roll"]).shape[:2]
    return np.ascontiguousarray(np.concatenate(
        [np.asarray(data[name], dtype=float).reshape(ns, ny, -1) for name in slices], axis=2))


def _fill_node(model, rc, i: int, j: int, data: dict) -> None:
    """Node (i, j) from its rigid contact ``rc`` (None: no equilibrium there)."""
    if rc is None:
        data["ok"][i, j] = False
        return
    data["roll"][i, j] = rc.roll_rad
    _, node_laws, _ = model._rigid_and_laws(rc.s_m, rc.y_mm, 0.0, rigid=rc)
    nc = CLOSURE_MM.size
    for r, rail in enumerate(RAILS):
        mine = [lw for lw in node_laws if lw.candidate.rail == rail]
        if not mine:
            continue
        g_rail = min(lw.candidate.gap_mm for lw in mine)
        data["gap"][i, j, r] = g_rail
        v, n, lat = np.zeros(nc), np.zeros(nc), np.zeros(nc)
        for lw in mine:
            pv = lw.vertical_force(CLOSURE_MM - (lw.candidate.gap_mm - g_rail))
            nn = pv / lw.cos_gamma
            v += pv
            n += nn
            lat += nn * math.sin(lw.candidate.contact_angle_rad)
        data["v23"][i, j, r] = v ** (2.0 / 3.0)
        data["n23"][i, j, r] = n ** (2.0 / 3.0)
        data["lat"][i, j, r] = lat
        dom = min(mine, key=lambda lw: lw.candidate.gap_mm)
        data["point"][i, j, r] = [getattr(dom.candidate, f) for f in POINT_FIELDS]
        data["p_ref"][i, j, r], data["a_ref"][i, j, r] = _reference_patch(dom)


def _law(rail: str, gap: float, v23: np.ndarray) -> ForceLaw:
    """A rail's aggregated vertical law from interpolated table data (no contact model behind it)."""
    cand = SimpleNamespace(rail=rail, gap_mm=float(gap), contact_angle_rad=0.0)
    v23 = np.asarray(v23, dtype=float)
    return ForceLaw(cand, approach_mm=CLOSURE_MM, force23=v23)



def _at(c: float, table: np.ndarray) -> float:
    """Linear lookup on the closure grid, the last segment extended."""
    if c <= CLOSURE_MM[-1]:
        return float(np.interp(c, CLOSURE_MM, table))
    slope = (table[-1] - table[-2]) / (CLOSURE_MM[-1] - CLOSURE_MM[-2])
    return float(table[-1] + slope * (c - CLOSURE_MM[-1]))


def _reference_patch(lw: ForceLaw) -> tuple[float, float]:
    """Max pressure and area of a candidate at the reference normal force."""
    # inverted from the tabulated law rather than root-found: the build's hot path
    d_ref = max(float(np.interp(_N_REF ** (2.0 / 3.0), lw.force23, lw.approach_mm)), 1e-4)
    force, p_max, area = lw.contact.peak_and_area(d_ref)
    ratio = _N_REF / max(force, 1e-300)
    return p_max * ratio ** (1.0 / 3.0), area * ratio ** (2.0 / 3.0)


def _rigid_all(model, s, y):
    """Rigid geometry of every node, vectorised; nodes without equilibrium give None."""
    try:
        return model.geometry.solve_many(s, y, 0.0)
    except (NoContactError, InputError):
        out = []
        for a, b in zip(s, y):
            try:
                out.append(model.geometry.solve(a, b, 0.0))
            except (NoContactError, InputError):
                out.append(None)
        return out


def _cell(grid: list, v: float):
    """Cell index k of ``v`` in the increasing ``grid`` and its fraction in [0, 1]."""
    k = min(max(bisect.bisect_right(grid, v) - 1, 0), len(grid) - 2)
    f = (v - grid[k]) / (grid[k + 1] - grid[k])
    return k, min(max(f, 0.0), 1.0)
