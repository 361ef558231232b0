"""Precomputed contact tables: each node's candidate force laws and patch summaries.

Everything that does not depend on the load is tabulated once per node of an
(s, y) grid (zero yaw): the rigid summary (roll, drop, both rails' gaps) and, for
each candidate point of the panel side, its position, contact angle and gap, its
force-approach law (the very table the exact solve interpolates) and its maximum
pressure and patch area as functions of its approach (ANALYN, tabulated once on an
adaptive grid that finds the kinks and jumps of ANALYN's pressure).

A step at (s, y) takes the (up to four) nodes of its cell with their bilinear
weights. Each node's laws enter one load sharing (``share_load``, the exact
solve's) with their forces scaled by the node's weight and their gaps moved with
the interpolated gap of their rail: the rails' force laws are interpolated, not
the results, so the load is always carried in full. Each node's contacts are then
evaluated at that common solution as the exact solve does (``loaded_contacts``)
and the outputs blended with the weights: a rail's forces, maximum pressure and
area, and its dominant contact's position, rolling radius and angle (the
contact with the largest normal force at each node; blended over the nodes where
the rail touches). The step returns a :class:`~turnout_contact.solution.Solution`
with one contact per rail; at a node it is that node's exact solution, with all
its contacts.

This "law path" (:meth:`ContactTable._between`) serves creep steps, zero loads and
loads beyond the tables. A static step reads the same from the cell's rails, each a
function of its closure read on a grid (:mod:`.table_rails`, compiled), and solves that
load sharing on their weighted sums: within 5e-4 of the law path (3e-5 measured;
tests/test_table_rails.py), without building every candidate's scaled law.

Accuracy (tested in tests/test_table.py, loads 30 to 130 kN, both modes):

* at the nodes, the state, share, forces, approach, deflection, roll and every
  contact's position, rolling radius and angle equal the exact solve's (same laws,
  same load sharing: to rounding); maximum pressure (typically within 0.5 %) and
  area are interpolated log-log in the approach from their tabulated values, within
  5 % of the exact solve's (ANALYN's area grows in steps as strips enter the patch).
* between nodes (cells of 0.05 m x 0.1 mm, the paper's grid): switch share within
  0.01, forces within 1 % of the load, approach and deflection within 0.01 mm (plus
  the step of the exact solve itself where it jumps inside the cell: the rigid geometry
  splitting a candidate off, 0.016 mm at s = 5.62 m, y = 1.85 mm), the same state; dominant position and angle within 0.05 mm (rad), max pressure and
  area within 5 % for 95 % of the points. The rest are cells where the dominant
  contact jumps (tread to flange) or a second contact appears: there its position,
  pressure and area are blended across the cell (up to the size of the jump).
* over the whole panel, tip to end, loads 20 to 250 kN (tests/test_table_rails.py): the same
  share, vertical force and state bounds; normal and lateral forces within 1 % of the load
  on the tread, within 3 % on a flange contact (contact angle above 0.6 rad, where it
  changes fastest with y; 2.3 % the largest measured) - but in the cells across which the
  contact jumps: where the flange climbs the switch rail (y about 9.2 to 10 mm) the contact
  angle goes from 0.6 to 1.1-1.3 rad, or a second flange contact appears, inside one cell,
  and the normal and lateral forces (the vertical one over the cosine of that angle) are
  blended across the jump: off by up to 1.3 times the load there, the share by up to 0.034
  near the tip (s 0.3 m), at 2 % of 300 off-node points of the shipped table
  (tests/test_fmu_table.py); there the table's share and forces stay within the range of
  the exact solutions at the cell's corners.
* no yaw: the FMU solves a step with yaw exactly.
* creep forces (a lazy table only: its candidates keep their ANALYN laws and draw patch
  strips at fixed approaches; a table file holds none, its creep steps are the exact
  solve's): FASTSIM per node contact, blended (:mod:`.table_creep`), within 1.6 % of mu N.

A lazily filled table (:meth:`ContactTable.lazy`, the FMU's default) computes a
node on first use and keeps at most ``node_cache_size`` of them (least recently
used first out), so a long run stays within a fixed memory. A table knows the
model it was built for (:func:`~turnout_contact.model_identity.model_identity`);
:meth:`ContactTable.check_model` refuses another, and :meth:`ContactTable.load`
calls it.

A table file (``save``, format ``TABLE_FORMAT``) is an ``.npz`` of the node arrays
(:class:`_Accumulator`): each node's candidates are a run of rows, each candidate's patch
summary a run of columns of ``patch_log`` (ragged: no padding). Positions, gaps and node
values are kept as float64; the force laws and patch logs as float32 (``FILE_DTYPES``: their
rounding, 6e-8 of a value, is far below the table's accuracy; tests/test_table_file.py
measures it). ``ContactTable.load`` keeps the arrays and decodes a node on first use into
its node cache: its part of them (a node's candidates are consecutive rows, their patch
summaries consecutive columns: slices), packed for the cell step straight from them
(``table_rails.NodeArrays``, the packer of a lazy table's nodes too), its per-candidate
TabulatedLaws made only when a step takes the law path (at a node, zero load, a load beyond
the cell step's grid); ``shared=True`` (the FMU's shipped table, :data:`SHIPPED_TABLE_NAME`, written
uncompressed) maps the file's large arrays into memory instead of reading them and keeps
them per process (at most ``SHARED_FILES`` files), so that several instances share one copy.
"""
from __future__ import annotations

import bisect
import heapq
import json
import math
import os
import struct
import zipfile
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import accel
from .errors import InputError, NoContactError, TableFileError, TableMismatchError
from .geometry import RigidContact
from .load_sharing import ForceLaw, LoadShare, share_load, shared_contact
from .model import MAX_LOAD_N, loaded_contacts
from .model_identity import identity_differences, model_identity
from .records import frozen
from .solution import ContactResult, Solution, contact_state
from .rolling.creepage import motion_of
from .table_creep import CreepPatches, blended_rolling
from .table_rails import (CANDIDATE_FIELDS, NodeColumns, TableCell, columns_of_laws, interpolated_gap, rail_result,
                          rail_row)
from .validation import check_real

#: the compiled table step, also the rule of a candidate's patch summary (imported on first use)
_cell_kernels = accel.lazy_module(".table_cell_kernels", __package__)
TABLE_FORMAT = "turnout-contact-table/6"   # 6: ragged patch summaries, float32 laws and patch logs
RAILS = ("stock", "switch")
#: most nodes of a built table (a few kB each: 250,000 is near 1 GB; a whole panel at
#: 0.05 m by 0.1 mm is about 62,000)
MAX_TABLE_NODES = 250_000
#: nodes a table keeps ready (a lazy table: computed; a loaded one: decoded), least
#: recently used first out: measured about 150 kB a node filled along a run, about 220 kB
#: with its creep patches (its candidates keep their ANALYN model, the opposite wheel's laws
#: and the patch strips), so up to about 110 MB; a run's cells need a few nodes each
NODE_CACHE_SIZE = 512
#: cells a table keeps gathered for its steps (table_rails.TableCell: their nodes' candidates' arrays, about 30 kB)
CELL_CACHE_SIZE = 16
#: normal approaches (mm) from which each candidate's max pressure and area are tabulated
#: (ANALYN costs about 1 ms each without numba); below the first the patch is a Hertz
#: ellipse, whose pressure and area the table scales as ``delta^1/2`` and ``delta``
PATCH_APPROACH_MM = np.geomspace(1e-4, 2.0, 13)
_LOG_PATCH_APPROACH = np.log(PATCH_APPROACH_MM).tolist()
#: a tabulation step is halved (in log approach) while the log-log interpolation at its
#: middle is further than this from ANALYN's max pressure or area (log): ANALYN's pressure has
#: kinks and jumps (where a region changes from its Hertz ellipse to strips), which are so located
PATCH_TOLERANCE = 0.02
#: ... down to this width in log approach (a jump is smoothed over 1 % of the approach) ...
PATCH_MIN_STEP = 0.01
#: a step at that width still further off than this holds a jump of ANALYN's pressure or
#: area (a region changing from its Hertz ellipse to strips), located by this many more
#: halvings (to 1e-5 of the approach)
PATCH_JUMP = 0.05
PATCH_JUMP_HALVINGS = 10
#: ... and at most this many points per candidate
PATCH_MAX_POINTS = 96
#: how a table file stores its arrays where not float64 (positions, gaps, node values stay
#: float64: they set the closures, where 1e-7 mm would be a visible force). A force law's
#: F^(2/3) and a patch summary's logs rounded to float32 are off by at most 6e-8 of their value:
#: forces by 1e-7 of themselves, pressure and area by 6e-7 of theirs, against a table accuracy
#: of 1 % of the load and 5 %
FILE_DTYPES = {"cand_force23": np.float32, "patch_log": np.float32}
#: table files kept per process by ``ContactTable.load(shared=True)`` (each maps its arrays)
SHARED_FILES = 2
#: arrays at least this large (bytes) are mapped, not read, from a shared table file stored uncompressed
_MAP_BYTES = 1 << 20
#: the default panel's table as build_fmu.py ships it in the FMU's resources (uncompressed)
SHIPPED_TABLE_NAME = "cn60_18_contact_table.npz"
#: ... over the lateral displacements (mm) of a wheelset running through the panel (the
#: lazy table, -12 to 16 mm, serves the others); s over the whole panel, both at the lazy
#: table's nodes
SHIPPED_Y_RANGE_MM = (-2.0, 14.0)
#: per-node rigid values kept
NODE_FIELDS = ("roll_rad", "drop_mm", "g_stock_mm", "g_switch_mm", "opposite_rolling_radius_mm")


@dataclass(frozen=True)
class TableCandidate:
    """A candidate point as a table keeps it (what the load sharing and the results read)."""

    rail: str
    gap_mm: float
    contact_angle_rad: float
    y_rail_mm: float
    z_rail_mm: float
    y_wheel_mm: float
    rolling_radius_mm: float
    x_offset_mm: float = 0.0


class TabulatedLaw(ForceLaw):
    """A candidate's force law and patch summary from table data (no ANALYN model behind it,
    or one kept only until its patch summary is tabulated far enough)."""

    __slots__ = ("_log_patch", "_source", "_patch_build", "creep_patches", "_patch_rows")

    def __init__(self, candidate, approach_mm, force23, log_patch=None, source: ForceLaw | None = None):
        super().__init__(candidate, approach_mm=approach_mm, force23=force23)
        self._log_patch, self._source = log_patch, source
        self._patch_rows = None     # _log_patch as the compiled patch_at reads it
        self._patch_build = None if log_patch is not None else _PatchTable(source)
        #: the patch strips for the creep forces (a lazy table's candidates: drawn from the
        #: source law on first use); None for a loaded table's (its file holds no patches)
        self.creep_patches = None if source is None else CreepPatches(source)

    @property
    def log_patch(self):
        """(log approach, log max pressure, log area) lists, increasing approach, over all of
        PATCH_APPROACH_MM (tabulated from the source law on first use)."""
        self.cover_patch(0.0, math.inf)
        return self._log_patch

    def cover_patch(self, lo_mm: float, hi_mm: float) -> tuple[float, float]:
        """Tabulate the patch summary (from the source law) at least over the approaches
        ``lo_mm`` to ``hi_mm``: a lazy table's candidates pay ANALYN only for the approaches
        their steps reach. Returns the approaches between which it now holds the whole
        table's values (0 and inf: all of it)."""
        build = self._patch_build
        if build is None:
            return 0.0, math.inf
        covered = build.cover(lo_mm, hi_mm)
        self._log_patch, self._patch_rows = build.table(), None
        if covered == (0.0, math.inf):
            self._patch_build = None    # complete: the source law's ANALYN model is no longer needed here
        return covered

    def held_patch(self):
        """``(lo_mm, hi_mm, table)``: the approaches between which the patch summary is tabulated
        now (0 and inf: all of it; 0 and 0: nowhere yet; nothing is tabulated here) and that
        table, a (3, n) float64 array (log approach, log max pressure, log area; None before any)."""
        build = self._patch_build
        lo, hi = (0.0, math.inf) if build is None else build.covered()
        if self._log_patch is None:
            return 0.0, 0.0, None
        if self._patch_rows is None:
            self._patch_rows = np.ascontiguousarray(np.asarray(self._log_patch, dtype=float))
        return lo, hi, self._patch_rows

    def patch_summary(self, delta_n: float) -> tuple[float, float]:
        """``(max_pressure_MPa, area_mm2)`` interpolated log-log in the approach; below the
        first tabulated approach scaled as ``delta^1/2`` and ``delta``, above the last the
        last segment extended (``table_cell_kernels.patch_at``, the rule the table's steps use)."""
        self.cover_patch(delta_n, delta_n)
        _, _, rows = self.held_patch()
        return _cell_kernels().patch_at(rows, 0, rows.shape[1], float(delta_n))

    def patch(self, delta_n: float):
        """A table keeps no patches (None); the exact solve draws them."""
        return None


class _Shifted:
    """A candidate as one node's weighted share of an interpolated rail law sees it."""

    __slots__ = ("rail", "gap_mm", "contact_angle_rad")

    def __init__(self, cand, gap_mm: float):
        self.rail, self.gap_mm, self.contact_angle_rad = cand.rail, gap_mm, cand.contact_angle_rad


class _Node:
    """A table node: whether it has an equilibrium, its candidates' laws, rigid values
    (NODE_FIELDS), rail -> smallest candidate gap, a lazy table's opposite wheel's laws and
    their CreepPatches (creep steps), and ``gathered``: its candidates as the table's cell
    steps read them (table_rails.NodeArrays), made on first use. A loaded table's node holds
    its part of the file's arrays (``_file``: its candidate rows and patch columns, plain
    array slices) and makes its TabulatedLaws only when a step reads them (the law path)."""

    __slots__ = ("ok", "_laws", "values", "rail_gap", "opposite", "opposite_patches", "gathered", "_file")

    def __init__(self, ok: bool, laws=(), values=(0.0, 0.0, math.inf, math.inf, math.nan), rail_gap=None,
                 opposite=(), opposite_patches=(), file=None):
        self.ok, self._laws, self.values, self.rail_gap = ok, laws, values, rail_gap
        self.opposite, self.opposite_patches, self._file = opposite, opposite_patches, file
        self.gathered = {}

    @property
    def laws(self) -> tuple:
        """Its candidates' TabulatedLaws (a loaded node's made now, on first use)."""
        if self._laws is None:
            self._laws = _file_laws(*self._file)
        return self._laws

    def columns(self):
        """Its candidates as table_rails.NodeColumns (a loaded node's from the file's arrays)."""
        if self._file is None:
            return columns_of_laws(self.laws)
        return _file_columns(*self._file)


class ContactTable:
    """Tabulated candidate laws of one ContactModel over an (s, y) grid (zero yaw)."""

    def __init__(self, s_grid, y_grid, arrays: dict | None, meta: dict, model=None,
                 node_cache_size: int = NODE_CACHE_SIZE, path=None):
        self.s_grid = np.asarray(s_grid, dtype=float)
        self.y_grid = np.asarray(y_grid, dtype=float)
        # plain-float copies for the per-step cell search (numpy calls cost more than the search)
        self._s_list, self._y_list = self.s_grid.tolist(), self.y_grid.tolist()
        self.meta = meta
        self.built_for = meta["built_for"]
        self.path = path
        self.arrays = arrays                 # a dense table's node arrays (see _Accumulator)
        self._model = model                  # a lazy table builds its nodes with it
        self.node_cache_size = int(check_real("node_cache_size", node_cache_size, lo=4))
        self._nodes: OrderedDict = OrderedDict()
        self._cells: OrderedDict = OrderedDict()     # corner keys -> TableCell, the last few used
        self._computed = 0
        # (a copy: the kernels take the laws' arrays writeable, a mapped file's are not)
        self._law_approach = None if arrays is None else np.array(arrays["law_approach"], dtype=float)
        # a mapped file's arrays as plain arrays over the same memory: slicing a np.memmap
        # costs a Python-level __getitem__ and __array_finalize__ per slice
        self._plain = None if arrays is None else {
            k: v.view(np.ndarray) if isinstance(v, np.memmap) else v for k, v in arrays.items()}

    @property
    def is_lazy(self) -> bool:
        return self.arrays is None

    @property
    def nodes_built(self) -> int:
        """Nodes tabulated: all of a dense table; those computed so far by a lazy one."""
        return self.s_grid.size * self.y_grid.size if not self.is_lazy else self._computed

    @property
    def nodes_kept(self) -> int:
        """Nodes held ready in memory (at most ``node_cache_size``)."""
        return len(self._nodes)

    @property
    def nodes_without_equilibrium(self) -> int:
        return int((~np.asarray(self.arrays["ok"])).sum()) if not self.is_lazy else 0

    # ------------------------------------------------------------- model
    def check_model(self, model) -> None:
        """Raise :class:`TableMismatchError` unless ``model`` is the one this table was built
        for (every option that changes the rigid geometry or the force laws); its message
        names each differing option with both values."""
        diffs = identity_differences(self.built_for, model_identity(model))
        if diffs:
            raise TableMismatchError(diffs, source=f"contact table {self.path}" if self.path else "the contact table")

    # ------------------------------------------------------------- build
    @classmethod
    def build(cls, model, s_grid, y_grid, progress=None) -> "ContactTable":
        """Tabulate ``model`` over the grid (m, mm). Nodes without equilibrium are flagged."""
        s_grid, y_grid = _bounded(*_grids(s_grid, y_grid))     # refused before any node is built
        return cls.from_rows(model, s_grid, y_grid, [node_rows(model, s_grid, y_grid, progress)])

    @classmethod
    def from_rows(cls, model, s_grid, y_grid, blocks) -> "ContactTable":
        """The table of ``model`` over the grid from its :func:`node_rows` blocks, in the order
        of ``s_grid`` (a build split over worker processes: build_fmu.py)."""
        s_grid, y_grid = _bounded(*_grids(s_grid, y_grid))
        return cls(s_grid, y_grid, _Accumulator.joined(list(blocks), s_grid.size, y_grid.size), _meta(model))

    @classmethod
    def lazy(cls, model, s_grid, y_grid, node_cache_size: int = NODE_CACHE_SIZE) -> "ContactTable":
        """A table over the grid whose nodes are computed on first use (no start-up cost).

        A run along the panel visits few cells, so only their corners are ever
        built; each costs one exact rigid solve, its force laws and patch summaries.
        At most ``node_cache_size`` nodes are kept (a node left is recomputed if needed again).
        """
        s_grid, y_grid = _grids(s_grid, y_grid)
        return cls(s_grid, y_grid, None, _meta(model), model=model, node_cache_size=node_cache_size)

    def completed(self) -> "ContactTable":
        """A dense copy of a lazy table, every node built (for saving)."""
        if not self.is_lazy:
            return self
        acc = _Accumulator()
        for i in range(self.s_grid.size):
            for j in range(self.y_grid.size):
                acc.add(self._node(i, j))
        return ContactTable(self.s_grid, self.y_grid, acc.arrays(self.s_grid.size, self.y_grid.size), self.meta)

    # -------------------------------------------------------------- file
    def save(self, path, compressed: bool = True) -> Path:
        """Write the table as an ``.npz`` (numpy adds the suffix if missing), compressed or
        not (the FMU's shipped table: the FMU archive compresses it, and uncompressed its arrays
        can be mapped, ``load(shared=True)``). Arrays of FILE_DTYPES are stored so.

        A lazy table is completed first."""
        dense = self.completed()
        path = Path(path)
        arrays = {k: np.asarray(v, dtype=FILE_DTYPES.get(k, v.dtype)) for k, v in dense.arrays.items()}
        (np.savez_compressed if compressed else np.savez)(
            path, s_grid=self.s_grid, y_grid=self.y_grid, patch_approach=PATCH_APPROACH_MM,
            meta=np.array(json.dumps(self.meta)), **arrays)
        return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")

    @classmethod
    def load(cls, path, *, model, node_cache_size: int = NODE_CACHE_SIZE, shared: bool = False) -> "ContactTable":
        """Read a table file and check it against ``model`` (:meth:`check_model`): a table is
        only ever used with the model it was built for.

        ``shared``: for a file that does not change while in use (the FMU's shipped table):
        its large arrays mapped into memory where stored uncompressed, and kept for the
        process (the last SHARED_FILES files), so that tables loaded from it share one copy;
        each table keeps its own node cache.

        Raises :class:`TableFileError` for a file that is not a table of this version and
        :class:`TableMismatchError` for a table of another model."""
        if model is None or not hasattr(model, "geometry"):
            raise InputError("model", model, "a contact table is loaded for the ContactModel it will be used with")
        path = Path(path)
        try:
            f = _shared_file(path) if shared else _read_file(path)
        except TableFileError:
            raise
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            raise TableFileError(path, f"cannot read the contact table: {exc}") from None
        table = cls(f["s_grid"], f["y_grid"], {k: f[k] for k in _Accumulator.KEYS}, f["meta"],
                    node_cache_size=node_cache_size, path=path)
        table.check_model(model)
        return table

    # ------------------------------------------------------------ lookup
    def covers(self, s_m: float, y_mm: float) -> bool:
        s, y = self._s_list, self._y_list     # (plain floats: this runs at every step)
        return bool(s[0] <= s_m <= s[-1] and y[0] <= y_mm <= y[-1])

    @property
    def has_patches(self) -> bool:
        """True when the table gives creep forces (a lazy table: its candidates draw their patch
        strips on first use; a table file holds none, its creep steps are the exact solve's)."""
        return self.is_lazy

    def solve(self, s_m: float, y_mm: float, load_N: float,
              stock_stiffness_N_per_mm: float | None, motion=None, friction: float | None = None,
              opposite_wheel: bool = True) -> Solution:
        """The contact solution at (s, y) for a load (mm, N) at zero yaw: the stock rail's
        point stiffness with relative motion considered, ``None`` when it is ignored.

        With a ``motion`` (``rolling.WheelsetMotion``; needs :attr:`has_patches`) the solution
        carries its creep forces (``Solution.rolling``, see :mod:`.table_creep`) with Coulomb
        ``friction``, and with ``opposite_wheel`` the opposite wheel's (one blended contact).

        Returns a :class:`Solution` (``rigid`` holds the rigid summary only, no candidates;
        contacts carry no patch)."""
        if motion is not None and not self.has_patches:
            raise InputError("motion", motion, "a contact table file holds no patches: creep forces need the exact "
                             "solve (or a lazy table)")
        load_N = check_real("load_N", load_N, lo=0.0, hi=MAX_LOAD_N)
        if not self.covers(s_m, y_mm):
            raise InputError("(s_m, y_mm)", (s_m, y_mm), "outside the contact table",
                             f"s in [{self.s_grid[0]:g}, {self.s_grid[-1]:g}] m, "
                             f"y in [{self.y_grid[0]:g}, {self.y_grid[-1]:g}] mm")
        i, fs = _cell(self._s_list, s_m)
        j, fy = _cell(self._y_list, y_mm)
        keyed = [((a, b), wa * wb) for a, wa in ((i, 1.0 - fs), (i + 1, fs))
                 for b, wb in ((j, 1.0 - fy), (j + 1, fy)) if wa * wb > 0.0]
        if motion is None and load_N > 0.0 and len(keyed) > 1:
            keys, weights = zip(*keyed)
            sol = self._from_cell(keys, weights, s_m, y_mm, load_N, stock_stiffness_N_per_mm)
            if sol is not None:
                return sol
        corners = [(w, self._node(*k)) for k, w in keyed]
        if not all(node.ok for _, node in corners):
            raise NoContactError(f"no static equilibrium near s = {s_m:g} m, y = {y_mm:g} mm (table node flagged)")
        if len(corners) == 1:
            sol, results = self._at_node(corners[0][1], s_m, y_mm, load_N, stock_stiffness_N_per_mm)
        else:
            sol, results = self._between(corners, s_m, y_mm, load_N, stock_stiffness_N_per_mm)
        if motion is None:
            return sol
        return self._with_rolling(sol, corners, results, load_N, motion, friction, opposite_wheel)

    def _with_rolling(self, sol, corners, results, load_N, motion, friction, opposite_wheel) -> Solution:
        """``sol`` with the creep forces of its nodes' contacts (and of the opposite wheel's:
        its own load sharing per node, as the exact solve's, one blended contact)."""
        from dataclasses import replace
        from .rolling.fastsim import DEFAULT_FRICTION
        total = sum(w for w, _ in corners)
        node_contacts = [(w / total, list(cs)) for (w, _), cs in zip(corners, results)]
        contacts = sol.contacts
        opp_patches = {}
        if opposite_wheel:
            opp = []
            for w, node in corners:
                cs = loaded_contacts(share_load(list(node.opposite), load_N, None), load_N) if node.opposite else []
                opp_patches.update((id(lw), cp) for lw, cp in zip(node.opposite, node.opposite_patches))
                opp.append(cs)
            if len(corners) == 1:
                contacts += tuple(opp[0])
            elif (c := _blend_rail("opposite", corners, opp)) is not None:
                contacts += (c,)
            node_contacts = [(w, cs + o) for (w, cs), o in zip(node_contacts, opp)]
        patches_of = lambda c: c.law.creep_patches if c.rail != "opposite" else opp_patches[id(c.law)]  # noqa: E731
        rolling = blended_rolling(node_contacts, contacts, motion,
                                  DEFAULT_FRICTION if friction is None else friction, patches_of=patches_of,
                                  **self._model.rolling_constants())
        return replace(sol, contacts=contacts, rolling=rolling)

    def _at_node(self, node: _Node, s_m, y_mm, load_N, K):
        """A node's own laws: the exact solve's load sharing and contacts (and them as the
        node's results)."""
        share = share_load(list(node.laws), load_N, K)
        contacts = loaded_contacts(share, load_N)
        roll, drop, g_st, g_sw, _ = node.values
        state, sw = contact_state(share.vertical_on("stock"), share.vertical_on("switch"), load_N, g_st <= g_sw)
        return (_solution(s_m, y_mm, load_N, K, state, sw, share.approach_mm, share.stock_deflection_mm,
                          tuple(contacts), node.values), [tuple(contacts)])

    def _from_cell(self, keys: tuple, weights, s_m, y_mm, load_N, K) -> Solution | None:
        """The law path's solution (:meth:`_between`) from the cell's rail tables
        (table_rails.TableCell) at its corner nodes ``keys`` with their ``weights``; None for a
        load beyond them or a node without equilibrium."""
        cell = self._cells.get(keys)
        if cell is None:
            nodes = [self._node(*k) for k in keys]
            if not all(node.ok for node in nodes):
                return None
            last = next(reversed(self._cells.values()), None)
            cell = self._cells[keys] = TableCell(nodes, RAILS, hint=None if last is None else last.hint)
            if len(self._cells) > CELL_CACHE_SIZE:
                self._cells.popitem(last=False)
        else:
            self._cells.move_to_end(keys)
        found = cell.solve(weights, load_N, K)
        if found is None:
            return None
        approach, deflection, contacts, values, (v_stock, v_switch) = found
        state, sw = contact_state(v_stock, v_switch, load_N, values[2] <= values[3])
        return _solution(s_m, y_mm, load_N, K, state, sw, approach, deflection, contacts, values)

    def _between(self, corners, s_m, y_mm, load_N, K):
        """Interpolated laws, one load sharing; each node's contacts at it, blended."""
        rail_gap = {}
        for rail in RAILS:
            if any(rail in node.rail_gap for _, node in corners):
                rail_gap[rail] = interpolated_gap([w for w, _ in corners],
                                                  [node.rail_gap.get(rail) for _, node in corners])
        g0 = min(rail_gap.values(), default=0.0)   # the primary point's gap is zero
        laws, owner = [], {}
        # heaviest node first: among the laws at the primary gap the load sharing scales its
        # first bracket on the first one, which must not be a nearly weightless one
        order = sorted(range(len(corners)), key=lambda k: -corners[k][0])
        for k in order:
            w, node = corners[k]
            for law in node.laws:
                cand = law.candidate
                shift = rail_gap[cand.rail] - g0 - node.rail_gap[cand.rail]
                scaled = law.scaled(w, _Shifted(cand, cand.gap_mm + shift))
                laws.append(scaled)
                owner[id(scaled)] = (k, law)
        share = share_load(laws, load_N, K)
        # each node's own contacts at the common closures (their unscaled laws)
        per_node = [[] for _ in corners]
        for sc in share.contacts:
            if sc.closure_v_mm > 0.0 or load_N == 0.0:  # (only those are reported under load)
                k, law = owner[id(sc.law)]
                per_node[k].append(shared_contact(law, sc.closure_v_mm))
        results = [loaded_contacts(LoadShare(share.approach_mm, share.stock_deflection_mm, tuple(cs), load_N), load_N)
                   for cs in per_node]
        contacts = tuple(c for rail in RAILS if (c := _blend_rail(rail, corners, results)) is not None)
        values = _blend_values(corners)
        v = {rail: sum(c.vertical_force_N for c in contacts if c.rail == rail) for rail in RAILS}
        state, sw = contact_state(v["stock"], v["switch"], load_N, values[2] <= values[3])
        return (_solution(s_m, y_mm, load_N, K, state, sw, share.approach_mm, share.stock_deflection_mm, contacts,
                          values), results)

    def _node(self, i: int, j: int) -> _Node:
        """Node (i, j): from the cache, else decoded (dense table) or computed (lazy table)."""
        key = (i, j)
        node = self._nodes.get(key)
        if node is not None:
            self._nodes.move_to_end(key)
            return node
        if self.is_lazy:
            try:
                rc = self._model.geometry.solve(self.s_grid[i], self.y_grid[j], 0.0)
            except (NoContactError, InputError):
                rc = None
            node = _node_of(self._model, rc)
            self._computed += 1
        else:
            node = _decode(self._plain, i * self.y_grid.size + j, self._law_approach)
        self._nodes[key] = node
        if len(self._nodes) > self.node_cache_size:
            self._nodes.popitem(last=False)
        return node


# ------------------------------------------------------------------ helpers
def _grids(s_grid, y_grid):
    s_grid = np.unique(np.asarray(s_grid, dtype=float))
    y_grid = np.unique(np.asarray(y_grid, dtype=float))
    if s_grid.size < 2 or y_grid.size < 2:
        raise InputError("grid", f"{s_grid.size} x {y_grid.size}", "a table needs at least 2 values of s and of y")
    return s_grid, y_grid


def _bounded(s_grid, y_grid):
    """The grid of a built (dense) table, refused beyond MAX_TABLE_NODES nodes."""
    if s_grid.size * y_grid.size > MAX_TABLE_NODES:
        raise InputError("grid", f"{s_grid.size} x {y_grid.size}", f"{s_grid.size * y_grid.size} nodes, more "
                         f"than {MAX_TABLE_NODES} (a coarser s or y step, or a smaller range)")
    return s_grid, y_grid


def _meta(model) -> dict:
    return {"format": TABLE_FORMAT, "model": model.describe(), "built_for": model_identity(model)}


def shipped_grids(model) -> tuple[np.ndarray, np.ndarray]:
    """The grid of the table build_fmu.py ships for ``model`` (m, mm): the nodes of its lazy
    table (:meth:`ContactModel.tabulated`, the paper's cell) within SHIPPED_Y_RANGE_MM."""
    lazy = model.tabulated()
    lo, hi = SHIPPED_Y_RANGE_MM
    y = lazy.y_grid
    return lazy.s_grid, y[(y >= lo - 1e-9) & (y <= hi + 1e-9)]


def node_rows(model, s_values, y_grid, progress=None) -> dict:
    """The node arrays (:class:`_Accumulator`, float64) of ``model`` at the rows ``s_values``
    of a grid with columns ``y_grid``: a part of a table, joined by ContactTable.from_rows."""
    acc = _Accumulator()
    S, Y = np.meshgrid(np.asarray(s_values, dtype=float), np.asarray(y_grid, dtype=float), indexing="ij")
    for rc in _rigid_all(model, S.ravel(), Y.ravel()):
        acc.add(_node_of(model, rc))
        if progress is not None:
            progress(1)
    return acc.arrays(S.shape[0], S.shape[1])


def _read_file(path: Path, mapped: bool = False) -> dict:
    """A table file's arrays (``meta`` decoded), its format checked; ``mapped``: arrays of
    at least _MAP_BYTES stored uncompressed are memory-mapped (read-only), not read."""
    with np.load(path, allow_pickle=False) as f:
        if "meta" not in f.files:
            raise TableFileError(path, "not a contact table (no table metadata); build one with turnout-contact table")
        meta = json.loads(str(f["meta"]))
        fmt = meta.get("format")
        if fmt != TABLE_FORMAT:
            raise TableFileError(path, f"a contact table of format {fmt!r}, not {TABLE_FORMAT!r}: it was "
                                       "written by an older version; rebuild it with turnout-contact table")
        if not np.allclose(f["patch_approach"], PATCH_APPROACH_MM):
            raise TableFileError(path, "table written with another approach grid; "
                                       "rebuild it with turnout-contact table")
        maps = _stored_members(path) if mapped else {}
        out = {k: maps[k] if k in maps else f[k] for k in ("s_grid", "y_grid", *_Accumulator.KEYS)}
    out["meta"] = meta
    return out


def _stored_members(path: Path) -> dict:
    """The ``.npy`` members of the ``.npz`` at ``path`` stored uncompressed and at least
    _MAP_BYTES large, as read-only memory maps of the file (numpy maps a ``.npy`` file, not
    an ``.npz`` member: the member's array data is found past its zip and npy headers)."""
    out = {}
    with zipfile.ZipFile(path) as z, open(path, "rb") as fp:
        for info in z.infolist():
            if info.compress_type != zipfile.ZIP_STORED or info.file_size < _MAP_BYTES:
                continue
            fp.seek(info.header_offset)
            head = fp.read(30)      # the zip local file header: name and extra field lengths at its end
            if head[:4] != b"PK\x03\x04":
                raise ValueError(f"member {info.filename}: no zip local header")
            name_len, extra_len = struct.unpack("<HH", head[26:30])
            fp.seek(info.header_offset + 30 + name_len + extra_len)
            version = np.lib.format.read_magic(fp)
            read_header = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                           else np.lib.format.read_array_header_2_0)
            shape, fortran, dtype = read_header(fp)
            if dtype.hasobject:
                raise ValueError(f"member {info.filename}: object arrays are not table arrays")
            out[info.filename.removesuffix(".npy")] = np.memmap(path, dtype=dtype, mode="r", offset=fp.tell(),
                                                                shape=shape, order="F" if fortran else "C")
    return out


#: ContactTable.load(shared=True)'s files: (path, size, mtime) -> their arrays
_SHARED: OrderedDict = OrderedDict()


def _shared_file(path: Path) -> dict:
    st = os.stat(path)
    key = (os.path.realpath(path), st.st_size, st.st_mtime_ns)
    f = _SHARED.get(key)
    if f is None:
        f = _SHARED[key] = _read_file(path, mapped=True)
        if len(_SHARED) > SHARED_FILES:
            _SHARED.popitem(last=False)
    else:
        _SHARED.move_to_end(key)
    return f


def _node_of(model, rc: RigidContact | None) -> _Node:
    """A node from its rigid contact (None: no equilibrium there): every panel-side
    candidate's law (built now) and its patch summaries (tabulated on first use, over the
    approaches used: TabulatedLaw.cover_patch)."""
    if rc is None:
        return _Node(ok=False)
    E, nu = model.material.E_MPa, model.material.nu
    laws = []
    for c in rc.candidates:
        lw = ForceLaw.of(c, E, nu, model.normal_model)   # as the exact solve builds it
        cand = TableCandidate(**{f: getattr(c, f) for f in CANDIDATE_FIELDS})
        laws.append(TabulatedLaw(cand, lw.approach_mm, lw.force23, source=lw))
    node = _with_rail_gaps(laws, (rc.roll_rad, rc.drop_mm, rc.g_stock_mm, rc.g_switch_mm,
                                  rc.opposite_rolling_radius_mm))
    # the opposite wheel's laws, built only if a creep step needs them
    opposite = tuple(ForceLaw.of(c, E, nu, model.normal_model) for c in rc.opposite)
    return _Node(ok=True, laws=node.laws, values=node.values, rail_gap=node.rail_gap, opposite=opposite,
                 opposite_patches=tuple(CreepPatches(lw) for lw in opposite))


class _PatchTable:
    """A candidate's ``(log approach, log max pressure, log area)`` table, built step of
    PATCH_APPROACH_MM by step over the approaches asked for (a run of consecutive steps):
    each step's middle evaluated, the steps whose middle is off the interpolation by more
    than PATCH_TOLERANCE halved again, worst first, up to PATCH_MAX_POINTS points in all.
    Each step's points depend on that step alone, so inside the steps built the table built
    in parts is the one built at once, but where the point budget runs out (then the steps
    built first keep theirs)."""

    __slots__ = ("_lw", "_pts", "_steps")

    def __init__(self, lw: ForceLaw):
        self._lw, self._pts, self._steps = lw, {}, None     # steps built: range(k0, k1)

    def cover(self, lo_mm: float, hi_mm: float) -> tuple[float, float]:
        """Build the steps holding approaches ``lo_mm`` to ``hi_mm`` (below the first
        approach: the first step, whose first point scales; beyond the last: the last step,
        extended) and those between them and the steps built; the approaches between which
        the table now holds (0 and inf at its ends)."""
        xs = _LOG_PATCH_APPROACH
        last = len(xs) - 2
        step = lambda d: min(max(bisect.bisect_left(xs, math.log(d)) - 1, 0), last) if d > 0.0 else 0
        k0, k1 = step(lo_mm), step(hi_mm) + 1
        if self._steps is not None:
            k0, k1 = min(k0, self._steps.start), max(k1, self._steps.stop)
        heap = []
        for k in range(k0, k1):
            if self._steps is not None and k in self._steps:
                continue
            a, b = xs[k], xs[k + 1]
            for x in (a, b):
                if x not in self._pts:
                    self._pts[x] = self._at(x)
            self._split(a, b, heap)
        self._steps = range(k0, k1)
        # the worst step first: the point budget goes where the interpolation is worst
        while heap and len(self._pts) + 2 * (1 + PATCH_JUMP_HALVINGS) <= PATCH_MAX_POINTS:
            _, a, m, b = heapq.heappop(heap)
            self._split(a, m, heap)
            self._split(m, b, heap)
        return self.covered()

    def covered(self) -> tuple[float, float]:
        """The approaches between which the table holds (0 and inf at its ends; 0 and 0: nowhere yet)."""
        if self._steps is None:
            return 0.0, 0.0
        k0, k1 = self._steps.start, self._steps.stop
        return (0.0 if k0 == 0 else float(PATCH_APPROACH_MM[k0]),
                math.inf if k1 == len(_LOG_PATCH_APPROACH) - 1 else float(PATCH_APPROACH_MM[k1]))

    def table(self):
        pts = self._pts
        xs = sorted(pts)
        return (xs, [pts[x][0] for x in xs], [pts[x][1] for x in xs])

    def _at(self, x):
        p, a = self._lw.patch_summary(math.exp(x))
        return math.log(max(p, 1e-300)), math.log(max(a, 1e-300))

    def _split(self, a, b, heap):  # evaluate the middle of [a, b]; queue the step by its interpolation error
        pts = self._pts
        m = 0.5 * (a + b)
        vm = pts[m] = self._at(m)
        err = max(abs(vm[q] - 0.5 * (pts[a][q] + pts[b][q])) for q in (0, 1))
        if err > PATCH_TOLERANCE and b - a > 2 * PATCH_MIN_STEP:
            heapq.heappush(heap, (-err, a, m, b))
        elif err > PATCH_JUMP:
            self._locate_jump(a, b)

    def _locate_jump(self, a, b):  # halve toward the half that keeps the change: a smooth one vanishes
        pts = self._pts
        for _ in range(PATCH_JUMP_HALVINGS):
            m = 0.5 * (a + b)
            vm = pts.get(m) or self._at(m)
            pts[m] = vm
            if _excess(pts[a], vm, m - a) >= _excess(vm, pts[b], b - m):
                b = m
            else:
                a = m


def _excess(va, vb, dx: float) -> float:
    """How far log pressure and log area change over a step of ``dx`` beyond their Hertzian trend."""
    return max(abs(vb[0] - va[0] - 0.5 * dx), abs(vb[1] - va[1] - dx))


def _rail_gaps(pairs) -> dict:
    """rail -> its smallest candidate gap, from (rail, gap) pairs."""
    rail_gap = {}
    for r, g in pairs:
        rail_gap[r] = min(g, rail_gap.get(r, math.inf))
    return rail_gap


def _with_rail_gaps(laws, values) -> _Node:
    return _Node(ok=True, laws=tuple(laws), values=tuple(float(v) for v in values),
                 rail_gap=_rail_gaps((lw.candidate.rail, lw.candidate.gap_mm) for lw in laws))


class _Accumulator:
    """A dense table's node arrays, filled node by node (row-major over s, then y):
    each node's candidates are rows ``node_start[n]:node_start[n + 1]`` of the candidate
    arrays, candidate c's patch summary the columns ``patch_start[c]:patch_start[c + 1]`` of
    ``patch_log`` (rows: log approach, log max pressure, log area)."""

    KEYS = ("ok", "node_values", "node_start", "cand_values", "cand_force23", "patch_start", "patch_log",
            "law_approach")

    def __init__(self):
        self.ok, self.node_values, self.start = [], [], [0]
        self.cand_values, self.cand_f23, self.cand_patch, self.patch_start = [], [], [], [0]
        self.law_approach = None

    def add(self, node: _Node) -> None:
        self.ok.append(node.ok)
        self.node_values.append(node.values)
        for lw in node.laws:
            c = lw.candidate
            self.cand_values.append([RAILS.index(c.rail)] + [getattr(c, f) for f in CANDIDATE_FIELDS[1:]])
            if self.law_approach is None:
                self.law_approach = np.asarray(lw.approach_mm, dtype=float)
            elif not np.array_equal(lw.approach_mm, self.law_approach):
                raise ValueError("candidate force laws tabulated on different approach grids")
            self.cand_f23.append(np.asarray(lw.force23, dtype=float))
            patch = np.asarray(lw.log_patch, dtype=float)
            self.cand_patch.append(patch)
            self.patch_start.append(self.patch_start[-1] + patch.shape[1])
        self.start.append(len(self.cand_values))

    def arrays(self, ns: int, ny: int) -> dict:
        la = self.law_approach if self.law_approach is not None else np.zeros(0)
        nf = len(CANDIDATE_FIELDS)
        return dict(ok=np.array(self.ok, dtype=bool).reshape(ns, ny),
                    node_values=np.array(self.node_values, dtype=float).reshape(ns, ny, len(NODE_FIELDS)),
                    node_start=np.array(self.start, dtype=np.int64),
                    cand_values=np.array(self.cand_values, dtype=float).reshape(-1, nf),
                    cand_force23=np.array(self.cand_f23, dtype=float).reshape(-1, la.size),
                    patch_start=np.array(self.patch_start, dtype=np.int64),
                    patch_log=(np.concatenate(self.cand_patch, axis=1) if self.cand_patch else np.zeros((3, 0))),
                    law_approach=la)

    @staticmethod
    def joined(blocks: list[dict], ns: int, ny: int) -> dict:
        """The arrays of consecutive row blocks (``arrays`` of each) as one table's."""
        if len(blocks) == 1:
            return blocks[0]
        approaches = [b["law_approach"] for b in blocks if b["law_approach"].size]
        la = approaches[0] if approaches else np.zeros(0)
        if any(not np.array_equal(a, la) for a in approaches):
            raise ValueError("candidate force laws tabulated on different approach grids")
        offsets = lambda key: np.cumsum([0] + [b[key][-1] for b in blocks[:-1]])   # noqa: E731
        nodes, patches = offsets("node_start"), offsets("patch_start")
        cat = lambda key, axis=0: np.concatenate([b[key] for b in blocks], axis=axis)   # noqa: E731
        return dict(ok=cat("ok").reshape(ns, ny), node_values=cat("node_values").reshape(ns, ny, len(NODE_FIELDS)),
                    node_start=np.concatenate([[0]] + [b["node_start"][1:] + o for b, o in zip(blocks, nodes)]),
                    cand_values=cat("cand_values"), cand_force23=cat("cand_force23").reshape(-1, la.size),
                    patch_start=np.concatenate([[0]] + [b["patch_start"][1:] + o for b, o in zip(blocks, patches)]),
                    patch_log=cat("patch_log", axis=1), law_approach=la)


def _decode(arrays: dict, n: int, law_approach: np.ndarray) -> _Node:
    """Node number n (row-major) of a dense table's arrays: its part of them (slices; its
    laws made on first use, :func:`_file_laws`)."""
    ns, ny = arrays["ok"].shape
    if not arrays["ok"][n // ny, n % ny]:
        return _Node(ok=False)
    lo, hi = arrays["node_start"][n:n + 2].tolist()
    rows = arrays["cand_values"][lo:hi].tolist()
    starts = arrays["patch_start"][lo:hi + 1].tolist()
    rail_gap = _rail_gaps((RAILS[int(r)], g) for r, g, *_ in rows)
    file = (rows, arrays["cand_force23"][lo:hi], law_approach, arrays["patch_log"][:, starts[0]:starts[-1]],
            [b - a for a, b in zip(starts, starts[1:])])
    return _Node(ok=True, laws=None, values=tuple(arrays["node_values"][n // ny, n % ny].tolist()),
                 rail_gap=rail_gap, file=file)


def _file_columns(rows, force23, law_approach, patch, sizes) -> NodeColumns:
    """A loaded node's candidates as NodeColumns: its part of the file's arrays (every patch
    summary held over all approaches)."""
    return NodeColumns(rail_names=RAILS, rows=rows, approach_mm=law_approach, force23=force23, patch=patch,
                       patch_size=sizes, patch_held=[(0.0, math.inf)] * len(rows))


def _file_laws(rows, force23, law_approach, patch, sizes) -> tuple:
    """A loaded node's TabulatedLaws (as float64, in new arrays: the kernels take them writeable)."""
    force23, patch = np.array(force23, dtype=float), patch.tolist()
    laws, at = [], 0
    for k, v in enumerate(rows):
        b = at + sizes[k]
        laws.append(TabulatedLaw(TableCandidate(RAILS[int(v[0])], *v[1:]), law_approach, force23[k],
                                 tuple(row[at:b] for row in patch)))
        at = b
    return tuple(laws)


def _blend_rail(rail: str, corners, results) -> ContactResult | None:
    """One contact for ``rail`` from each node's contacts: forces, max pressure and area
    blended with the node weights (a node without contact there adds 0); the dominant
    contact's position blended over the nodes where the rail touches."""
    row = None
    for (w, _), res in zip(corners, results):
        r = [w * v for v in rail_row([c for c in res if c.rail == rail])]
        row = r if row is None else [a + b for a, b in zip(row, r)]
    return rail_result(rail, row)


def _blend_values(corners) -> tuple:
    """NODE_FIELDS blended; a gap infinite at any node (no switch rail there) stays infinite
    (``table_cell_kernels.blend_values``, the cell steps' rule)."""
    out = np.empty(len(NODE_FIELDS))
    _cell_kernels().blend_values(np.array([w for w, _ in corners], dtype=float),
                                 np.array([node.values for _, node in corners], dtype=float), out, 0)
    return tuple(out.tolist())


@frozen
class TabulatedRigid(RigidContact):
    """The rigid summary a table keeps: no candidates, the opposite wheel's rolling radius as a number."""
    opposite_radius_mm: float = math.nan

    @property
    def opposite_rolling_radius_mm(self) -> float:
        return self.opposite_radius_mm


def _solution(s_m, y_mm, load_N, K, state, sw, approach_mm, deflection_mm, contacts, values) -> Solution:
    roll, drop, g_st, g_sw, r_opp = values
    s_m, y_mm = float(s_m), float(y_mm)
    rigid = TabulatedRigid(s_m=s_m, y_mm=y_mm, yaw_mrad=0.0, roll_rad=roll, drop_mm=drop, g_stock_mm=g_st,
                           g_switch_mm=g_sw, candidates=(), opposite=(), opposite_radius_mm=r_opp)
    return Solution(s_m=s_m, y_mm=y_mm, yaw_mrad=0.0, load_N=float(load_N), relative_motion=K is not None,
                    state=state, switch_share=float(sw), roll_rad=roll, approach_mm=approach_mm,
                    stock_deflection_mm=deflection_mm, contacts=contacts, rigid=rigid)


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


#: a point this close to a node (as a fraction of its cell) is the node: grid values and
#: inputs written alike differ by rounding (5.45 + 7 * 0.05 is not 5.8)
NODE_SNAP = 1e-9


def _cell(grid: list, v: float):
    """Cell index k of ``v`` in the increasing ``grid`` and its fraction in [0, 1]."""
    k = min(max(bisect.bisect_right(grid, v) - 1, 0), len(grid) - 2)
    f = (v - grid[k]) / (grid[k + 1] - grid[k])
    return k, (0.0 if f < NODE_SNAP else 1.0 if f > 1.0 - NODE_SNAP else f)


#: why a table-mode step was solved exactly instead of from the table
TABLE_FALLBACKS = ("rolling", "yaw", "outside")
#: the normal contact model whose force laws the tables hold
TABLE_NORMAL_MODEL = "analyn"


class TableMode:
    """The table mode's rule (the FMU's solver_mode 1): a step at zero yaw comes from the
    first of the ``tables`` (in the order given: the FMU's shipped table, then its lazy one)
    whose grid holds it and, with rolling, that has patches (a lazy one); any other step
    from the model's exact solve. ``solve`` returns the Solution and why the exact solve was
    used (one of ``TABLE_FALLBACKS``), or None when a table gave it."""

    def __init__(self, model, table: ContactTable, *more: ContactTable):
        self.model, self.table = model, table
        self.tables = (table, *more)
        self._K = model.foundation.point_stiffness_N_per_mm

    def solve(self, s_m: float, y_mm: float, load_N: float, yaw_mrad: float = 0.0,
              relative_motion: bool = True, opposite_wheel: bool = True, **rolling) -> tuple[Solution, str | None]:
        friction, motion = None, None           # a static step (no rolling keywords) has no motion
        if rolling:
            keywords = dict(rolling)
            friction = keywords.pop("friction", None)
            motion = motion_of(**keywords)
        if yaw_mrad == 0.0:
            for table in self.tables:
                if table.covers(s_m, y_mm) and (motion is None or table.has_patches):
                    # the exact solve warns before the tip / past the panel end itself; the table does not
                    self.model.note_range(s_m)
                    K = self._K if relative_motion else None
                    return table.solve(s_m, y_mm, load_N, K, motion=motion, friction=friction,
                                       opposite_wheel=opposite_wheel), None
        if motion is not None and not any(t.has_patches for t in self.tables):
            why = "rolling"     # a table file holds no contact patches for the creep forces
        elif yaw_mrad != 0.0:
            why = "yaw"
        else:
            why = "outside"
        return self.model.solve(s_m=s_m, y_mm=y_mm, load_N=load_N, yaw_mrad=yaw_mrad, relative_motion=relative_motion,
                                opposite_wheel=opposite_wheel, **rolling), why
