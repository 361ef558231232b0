"""The rigid contact geometry of one case: ``RigidGeometry`` and ``RigidContact``.

``RigidGeometry(wheelset, panel, track).solve(s, y, yaw)`` finds, for a wheelset
at lateral displacement ``y`` (mm, positive toward the panel side) and yaw
(mrad) at section ``s`` (m):

* the rigid equilibrium: roll and vertical drop at which both wheels just touch
  (the panel-side wheel touches the upper envelope of stock and switch rail);
* with the wheelset held there and the rails taken apart: the minimum vertical
  distance to the stock rail ``g_st`` and to the switch rail ``g_sw``, the
  primary rail (gap 0) and the secondary gap ``d``;
* every candidate contact point on each rail, and on the opposite plain rail.

Its parts live beside it: ``trace_line`` (the wheel's trace line), ``rail_grid`` (rails
sampled on a lateral grid), ``equilibrium`` (the roll iteration), ``candidates`` (candidate
points and their separation fields), ``_kernels`` (their numba forms).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import accel
from ..errors import InputError, NoContactError
from ..validation import check_real, check_real_array
from ..wheelset import Track, Wheelset, gauge_face_y
from .candidates import (CandidatePoint, CandidateSettings, SeparationBasin, _true_run, local_minima,
                         tangent_plane_angle)
from .equilibrium import _refine_one, solve_roll
from .rail_grid import ABSENT_LIMIT, RailCells, RailGridSpec
from .trace_line import WheelSamples, bridge_hidden, fold_hidden

#: largest yaw angle handled (mrad): the solver's every path and the FMU's yaw_angle range.
#: The trace line holds past it (circles steeper than the yaw are held on the wheel, folds
#: of a steep flank are cut out: ``trace_line``); 30 mrad covers a leading wheelset in
#: flange contact through the diverging route and the Manchester benchmark's 24 mrad.
MAX_YAW_MRAD = 30.0
#: largest lateral displacement accepted (mm); beyond it no wheel stays on a rail
MAX_LATERAL_MM = 60.0
#: lateral distance (mm) either side of a candidate at which the tangent angle compares
#: the slopes of wheel and rail (the smoother body's decides)
TANGENT_PROBE_MM = 0.15
#: sections (rails sampled on the grid, about 100 kB each) kept per geometry
SECTION_CACHE_SIZE = 128


@dataclass(frozen=True)
class RigidContact:
    """Rigid contact geometry of one case."""

    s_m: float
    y_mm: float
    yaw_mrad: float
    roll_rad: float
    drop_mm: float                 # vertical wheelset position below the nominal height
    g_stock_mm: float              # minimum vertical distance to the stock rail
    g_switch_mm: float             # ... to the switch rail (inf where there is none)
    candidates: tuple[CandidatePoint, ...]   # panel side: stock and switch rail
    opposite: tuple[CandidatePoint, ...]     # opposite wheel on its plain rail
    roll_residual_mm: float = 0.0

    @property
    def opposite_rolling_radius_mm(self) -> float:
        """Rolling radius of the opposite wheel at its rigid contact point (nan if none)."""
        return min(self.opposite, key=lambda c: c.gap_mm).rolling_radius_mm if self.opposite else math.nan

    @property
    def primary(self) -> str:
        """Rail that carries the primary contact point (gap 0)."""
        return "stock" if self.g_stock_mm <= self.g_switch_mm else "switch"

    @property
    def secondary_gap_mm(self) -> float:
        """Vertical gap ``d`` of the secondary point (inf without a switch rail)."""
        return max(self.g_stock_mm, self.g_switch_mm)

    def on(self, rail: str) -> tuple[CandidatePoint, ...]:
        """Candidates on one rail ('stock', 'switch' or 'opposite')."""
        if rail == "opposite":
            return self.opposite
        return tuple(c for c in self.candidates if c.rail == rail)


@dataclass
class _Section:
    """Rails of one section, sampled on the grid (cached per s)."""

    stock: object
    switch: object
    stock_z: np.ndarray
    switch_z: np.ndarray
    stock_cells: RailCells
    switch_cells: RailCells
    envelope_cells: RailCells   # upper envelope of stock and switch rail
    right_offset: float   # track Y of the panel-side rail frame origin
    left_offset: float    # track Y' (mirrored) of the opposite rail frame origin
    kernel_args: tuple | None = None   # its arrays as the compiled ``_case`` takes them


class RigidGeometry:
    """Rigid contact search for one wheelset on one panel and track.

    Caches the wheel samples and the rails of each section so that repeated and
    batched calls are cheap.
    """

    def __init__(self, wheelset: Wheelset, panel, track: Track | None = None,
                 candidates: CandidateSettings | None = None, wheel_step_mm: float = 0.1,
                 grid: RailGridSpec | None = None):
        self.wheelset = wheelset
        self.panel = panel
        self.track = Track() if track is None else track
        self.settings = CandidateSettings() if candidates is None else candidates
        self.grid = RailGridSpec() if grid is None else grid
        self._grid_y = self.grid.y
        r0 = wheelset.radius_mm
        self.right_wheel = WheelSamples.from_profile(
            wheelset.wheel, r0, wheelset.taping_line_offset_mm(wheelset.wheel), wheel_step_mm)
        self.left_wheel = WheelSamples.from_profile(
            wheelset.opposite, r0, wheelset.taping_line_offset_mm(wheelset.opposite), wheel_step_mm)
        # sample index of each wheel's flange tip (its deepest point)
        self._flange_tip = {id(w): int(np.argmax(w.z)) for w in (self.right_wheel, self.left_wheel)}
        # bounded: a host stepping along the panel asks for a new s at every step
        self._section = lru_cache(maxsize=SECTION_CACHE_SIZE)(self._build_section)
        self._last_stock = None     # (stock profile, its grid heights, cells, gauge face)

    # -------------------------------------------------------------- sections
    def _build_section(self, s_m: float) -> _Section:
        stock = self.panel.stock_rail(s_m)
        switch = self.panel.switch_rail(s_m)
        gh = self.track.gauge_height_mm
        stock_z, stock_cells, stock_face = self._stock_sampled(stock)
        switch_z = self.grid.sample(switch)
        run_edge = float(self.panel.running_edge_y(s_m, gh))
        half = 0.5 * self.track.gauge_mm
        return _Section(stock=stock, switch=switch, stock_z=stock_z, switch_z=switch_z,
                        stock_cells=stock_cells, switch_cells=RailCells(switch_z),
                        envelope_cells=RailCells.envelope(stock_z, switch_z),
                        right_offset=half - run_edge,
                        left_offset=half - stock_face)

    def _stock_sampled(self, stock) -> tuple:
        """The stock rail on the grid, its cells and gauge face: sampled once for as long as
        the panel hands out the same (immutable) stock profile, as a parametric panel does
        at every ``s``."""
        last = self._last_stock
        if last is None or last[0] is not stock:
            z = self.grid.sample(stock)
            last = self._last_stock = (stock, z, RailCells(z), gauge_face_y(stock, self.track.gauge_height_mm))
        return last[1:]

    def section(self, s_m: float) -> _Section:
        return self._section(float(s_m))

    # ----------------------------------------------------------------- solve
    def solve(self, s_m: float, y_mm: float, yaw_mrad: float = 0.0) -> RigidContact:
        """Rigid contact of one case."""
        return self.solve_many([s_m], [y_mm], [yaw_mrad])[0]

    def solve_many(self, s_m, y_mm, yaw_mrad=0.0, chunk: int = 8) -> list[RigidContact]:
        """Rigid contact of a batch of cases (arrays broadcast together)."""
        s_arr, y_arr, psi_arr = np.broadcast_arrays(
            check_real_array("s_m", s_m), check_real_array("y_mm", y_mm),
            check_real_array("yaw_mrad", yaw_mrad))
        s_arr, y_arr, psi_arr = s_arr.ravel(), y_arr.ravel(), psi_arr.ravel()
        bad = np.flatnonzero(np.abs(y_arr) > MAX_LATERAL_MM)
        if bad.size:
            raise InputError("y_mm", float(y_arr[bad[0]]), "lateral displacement out of range",
                             f"[-{MAX_LATERAL_MM:g}, {MAX_LATERAL_MM:g}] mm")
        bad = np.flatnonzero(np.abs(psi_arr) > MAX_YAW_MRAD)
        if bad.size:
            raise InputError("yaw_mrad", float(psi_arr[bad[0]]), "yaw angle out of range",
                             f"[-{MAX_YAW_MRAD:g}, {MAX_YAW_MRAD:g}] mrad")
        out: list[RigidContact] = []
        for a in range(0, s_arr.size, chunk):
            out.extend(self._solve_chunk(s_arr[a:a + chunk], y_arr[a:a + chunk], psi_arr[a:a + chunk]))
        return out

    def _solve_chunk(self, s_arr, y_arr, psi_mrad):
        secs = [self.section(s) for s in s_arr]
        # each distinct section once in the rail stacks: small tables stay in cache
        distinct = list({id(sec): sec for sec in secs}.values())
        row_of = {id(sec): n for n, sec in enumerate(distinct)}
        rail_rows = np.array([row_of[id(sec)] for sec in secs])
        env = RailCells.stack([sec.envelope_cells for sec in distinct])
        stock = RailCells.stack([sec.stock_cells for sec in distinct])
        r_off = np.array([sec.right_offset for sec in secs])
        l_off = np.array([sec.left_offset for sec in secs])
        psi = 1e-3 * psi_mrad
        eq = solve_roll(self.right_wheel, self.left_wheel, self.grid, env, r_off, stock, l_off,
                        rail_rows, y_arr, psi)
        results = []
        for b, sec in enumerate(secs):
            results.append(self._case(b, sec, float(s_arr[b]), float(y_arr[b]), float(psi_mrad[b]), eq))
        return results

    def _case(self, b, sec: _Section, s_m, y_mm, yaw_mrad, eq) -> RigidContact:
        drop = float(eq.drop[b])
        if not eq.converged[b]:
            raise NoContactError(
                f"no rigid equilibrium at s = {s_m:g} m, y = {y_mm:g} mm, yaw = {yaw_mrad:g} mrad "
                f"(roll iteration left a residual of {eq.residual[b]:.3g} mm)")
        if accel.enabled():
            return self._case_compiled(b, sec, s_m, y_mm, yaw_mrad, eq, drop)
        RX, RY, RZ = eq.right[b]
        LX, LY, LZ = eq.left[b]
        Zr = RZ + drop
        Zl = LZ + drop
        grid = self.grid
        z_stock, z_switch = grid.interpolate_each((sec.stock_cells, sec.switch_cells), RY - sec.right_offset)
        g_stock = z_stock - Zr
        g_switch = z_switch - Zr
        g_left = grid.interpolate(sec.stock_cells, LY - sec.left_offset) - Zl
        # a trace line folded over (steep flange, large yaw): no minimum inside the fold
        hidden = fold_hidden(RY, RZ)
        if hidden is not None:
            bridge_hidden(g_stock, hidden, ABSENT_LIMIT)
            bridge_hidden(g_switch, hidden, ABSENT_LIMIT)
        hidden = fold_hidden(LY, LZ)
        if hidden is not None:
            bridge_hidden(g_left, hidden, ABSENT_LIMIT)
        self._check_on_rail(g_stock, g_switch, self.right_wheel, "panel-side", s_m, y_mm, RY)
        self._check_on_rail(g_left, None, self.left_wheel, "opposite", s_m, y_mm, LY)
        g_st = _refined_min(g_stock)
        g_sw = _refined_min(g_switch) if sec.switch is not None else float("inf")
        # the primary gap is zero by construction; remove the residual of the iteration
        base = min(g_st, g_sw)
        g_st, g_sw = g_st - base, g_sw - base
        # axle direction x-component; the mirrored opposite side sees the opposite yaw
        roll, psi = float(eq.roll[b]), 1e-3 * yaw_mrad
        lx = -math.cos(roll) * math.sin(psi)
        # the poses the trace lines were computed at (the opposite one mirrored)
        right = (RX, RY, Zr, self.right_wheel, (y_mm, roll, psi), drop)
        left = (LX, LY, Zl, self.left_wheel, (-y_mm, -roll, -psi), drop)
        cands = self._candidates("stock", g_stock - base, sec.stock, sec.stock_z, sec.right_offset,
                                 *right, lx)
        if sec.switch is not None:
            cands += self._candidates("switch", g_switch - base, sec.switch, sec.switch_z,
                                      sec.right_offset, *right, lx)
        base_l = _refined_min(g_left)
        opp = self._candidates("opposite", g_left - base_l, sec.stock, sec.stock_z, sec.left_offset,
                               *left, -lx)
        cands.sort(key=lambda c: c.gap_mm)
        opp.sort(key=lambda c: c.gap_mm)
        return RigidContact(s_m=s_m, y_mm=y_mm, yaw_mrad=yaw_mrad, roll_rad=roll,
                            drop_mm=drop, g_stock_mm=float(g_st), g_switch_mm=float(g_sw),
                            candidates=tuple(cands), opposite=tuple(opp),
                            roll_residual_mm=float(eq.residual[b]))

    def _check_on_rail(self, g_a, g_b, wheel: WheelSamples, side, s_m, y_mm, Y):
        i_tip = self._flange_tip[id(wheel)]
        # the flange tip past the running edge (gauge/2 in the track frame): the wheel has
        # climbed over the rail; any "contact" found beyond that is a wheel through the rail
        past = Y[i_tip] - 0.5 * self.track.gauge_mm
        if past > 0.0:
            self._rail_error(1, i_tip, wheel, side, s_m, y_mm, Y)
        g = g_a if g_b is None else np.minimum(g_a, g_b)
        i = int(np.argmin(g))
        if g[i] >= ABSENT_LIMIT or i == 0 or i == g.size - 1:
            self._rail_error(2, i, wheel, side, s_m, y_mm, Y)
        if i <= i_tip:
            self._rail_error(3, i, wheel, side, s_m, y_mm, Y)

    def _rail_error(self, code: int, i: int, wheel: WheelSamples, side, s_m, y_mm, Y):
        """Raise the ``_check_on_rail`` failure ``code`` (1 flange tip past the running edge,
        2 off the rail, 3 contact on the flange's back) with the minimum at sample ``i``."""
        i_tip = self._flange_tip[id(wheel)]
        climbed = f"{side} wheel flange has climbed past its tip at s = {s_m:g} m, y = {y_mm:g} mm"
        if code == 1:
            past = Y[i_tip] - 0.5 * self.track.gauge_mm
            raise NoContactError(f"{climbed} (the flange tip is {past:.2f} mm past the running edge): "
                                 "no static equilibrium")
        if code == 2:
            raise NoContactError(
                f"{side} wheel is off its rail at s = {s_m:g} m, y = {y_mm:g} mm: no contact within the wheel profile")
        raise NoContactError(f"{climbed} (contact at wheel y = {wheel.y[i]:.2f} mm, flange tip at "
                             f"{wheel.y[i_tip]:.2f} mm): no static equilibrium")

    # ------------------------------------------------------ compiled case
    def _kernel_args(self, sec: _Section) -> tuple:
        """The section's and wheels' arrays as ``_kernels._case`` takes them (kept per section)."""
        if sec.kernel_args is None:
            def rail(p):
                x, c = p.pieces
                dx, dc = p.slope_pieces
                lo, hi = p.domain
                return ((np.ascontiguousarray(x), np.ascontiguousarray(c)),
                        (np.ascontiguousarray(dx), np.ascontiguousarray(dc)), lo, hi)

            def wheel(w):
                x, c = w.profile.pieces
                return (w.y, w.radius_mm, w.offset_mm, (np.ascontiguousarray(x), np.ascontiguousarray(c)))

            def cells(c):
                return (c.base, c.rise, c.open_ends)

            st = self.settings
            stock = rail(sec.stock)
            g = self.grid
            sec.kernel_args = (
                (g.y0, g.dy, g.n), self._grid_y, cells(sec.stock_cells), cells(sec.switch_cells),
                sec.switch is not None, sec.right_offset, sec.left_offset, 0.5 * self.track.gauge_mm,
                wheel(self.right_wheel), wheel(self.left_wheel),
                self._flange_tip[id(self.right_wheel)], self._flange_tip[id(self.left_wheel)],
                stock, stock if sec.switch is None else rail(sec.switch),
                (st.max_gap_mm, st.prominence_mm, st.separation_cap_mm, TANGENT_PROBE_MM))
        return sec.kernel_args

    def _case_compiled(self, b, sec: _Section, s_m, y_mm, yaw_mrad, eq, drop) -> RigidContact:
        """``_case`` with its numbers from ``_kernels._case`` (the same values)."""
        from ._kernels import _case
        RX, RY, RZ = eq.right[b]
        LX, LY, LZ = eq.left[b]
        roll, psi = float(eq.roll[b]), 1e-3 * yaw_mrad
        lx = -math.cos(roll) * math.sin(psi)
        (grid, grid_y, stock_cells, switch_cells, has_switch, r_off, l_off, half_gauge,
         r_wheel, l_wheel, r_tip, l_tip, stock, switch, st) = self._kernel_args(sec)
        err, i, g_st, g_sw, F, I, n_panel, n = _case(
            RX, RY, RZ, LX, LY, LZ, drop, grid, grid_y, stock_cells, switch_cells, has_switch,
            r_off, l_off, half_gauge, r_wheel, l_wheel, r_tip, l_tip, stock, switch, lx, st)
        if err:
            if err <= 3:
                self._rail_error(err, i, self.right_wheel, "panel-side", s_m, y_mm, RY)
            self._rail_error(err - 3, i, self.left_wheel, "opposite", s_m, y_mm, LY)
        settings = self.settings
        poses = ((self.right_wheel, (y_mm, roll, psi), r_off), (self.left_wheel, (-y_mm, -roll, -psi), l_off))
        rails = (("stock", sec.stock_z, 0), ("switch", sec.switch_z, 0), ("opposite", sec.stock_z, 1))
        cands, opp = [], []
        for (gap, yt, z_rail, y_rail, yw, r_roll, gamma, x_off), (rail, lo, hi, a, b_) in zip(
                F[:n].tolist(), I[:n].tolist()):
            name, rail_z, side = rails[rail]
            wheel, pose, offset = poses[side]
            basin = SeparationBasin(wheel, slice(lo, hi + 1), pose, drop, grid_y[a:b_], rail_z[a:b_],
                                    offset, yt, z_rail, gamma, settings)
            (opp if side else cands).append(CandidatePoint(
                rail=name, gap_mm=gap, y_track_mm=yt, z_track_mm=z_rail,
                y_rail_mm=y_rail, z_rail_mm=z_rail, y_wheel_mm=yw, rolling_radius_mm=r_roll,
                contact_angle_rad=gamma, x_offset_mm=x_off, local=None, basin=basin))
        cands.sort(key=lambda c: c.gap_mm)
        opp.sort(key=lambda c: c.gap_mm)
        return RigidContact(s_m=s_m, y_mm=y_mm, yaw_mrad=yaw_mrad, roll_rad=roll,
                            drop_mm=drop, g_stock_mm=g_st, g_switch_mm=g_sw,
                            candidates=tuple(cands), opposite=tuple(opp),
                            roll_residual_mm=float(eq.residual[b]))

    def _candidates(self, rail_name, g, rail, rail_z, offset, X, Y, Z, wheel: WheelSamples, pose,
                    drop: float, lx: float):
        """Candidates of one rail: ``X, Y, Z`` the wheel's trace line at ``pose`` (lateral
        position, roll, yaw) lowered by ``drop``; ``lx`` the axle's X direction component."""
        st = self.settings
        out = []
        grid_y = self._grid_y
        # vertical gaps exceed normal ones, so twice the separation cap keeps all of it
        basin_rise = 2.0 * st.separation_cap_mm + 0.5
        for k, lo, hi in local_minima(g, st.prominence_mm):
            g_k = g[k]
            if g_k > st.max_gap_mm:
                continue
            # the separation field only matters where it is below its cap: trim the basin
            run_lo, run_hi = _true_run(g[lo:hi + 1] - g_k <= basin_rise, k - lo)
            lo, hi = lo + run_lo, lo + run_hi
            u, gval = _refine_one(g, k)
            yw = _interp_index(wheel.y, k, u)
            yt = _interp_index(Y, k, u)
            xt = _interp_index(X, k, u)
            y_rail = yt - offset
            z_rail = rail.height_at(y_rail)
            if not math.isfinite(z_rail):
                # a corner at the very end of the rail: take the nearest sample
                y_min, y_max = rail.domain
                y_rail = min(max(y_rail, y_min), y_max)
                z_rail = rail.height_at(y_rail)
            gamma = _common_tangent_angle(rail, y_rail, Y, Z, k)
            # rail curve in the track frame over the candidate's basin; grid_y is
            # increasing: the window [y_lo - 1, y_hi + 1] is one index range
            a = int(grid_y.searchsorted(Y[lo] - offset - 1.0, side="left"))
            b = int(grid_y.searchsorted(Y[hi] - offset + 1.0, side="right"))
            basin = SeparationBasin(wheel, slice(lo, hi + 1), pose, drop, grid_y[a:b], rail_z[a:b],
                                    offset, yt, z_rail, gamma, st)
            r_roll = wheel.radius_mm + wheel.profile.height_at(yw)
            out.append(CandidatePoint(
                rail=rail_name, gap_mm=max(gval, 0.0), y_track_mm=yt, z_track_mm=z_rail,
                y_rail_mm=y_rail, z_rail_mm=z_rail, y_wheel_mm=yw, rolling_radius_mm=r_roll,
                contact_angle_rad=gamma, x_offset_mm=xt - (wheel.offset_mm + yw) * lx,
                local=None, basin=basin))
        return out


def _common_tangent_angle(rail, y_rail: float, Y, Z, k: int, probe_mm: float = TANGENT_PROBE_MM) -> float:
    """Contact angle at a candidate: the inclination of the common tangent plane.

    At a smooth contact wheel and rail have the same slope. Where one body has a
    corner (a planed ridge of the switch rail, a tread break of the wheel), the
    tangent plane is the other, smooth body's: the body whose slope changes least
    across the point decides, continuously (:func:`.candidates.tangent_plane_angle`).
    Rail angles are ``atan(-dz/dy)`` in its own frame, wheel angles from its points in
    the track frame (same lateral axis).
    """
    j = min(max(k, 2), Y.size - 3)
    y_j, z_j = float(Y[j]), float(Z[j])
    step = max(1, int(round(probe_mm / max(abs(float(Y[j + 1]) - y_j), 1e-9))))
    jl, jr = max(j - step, 0), min(j + step, Y.size - 1)
    w_mid = math.atan2(-(float(Z[j + 1]) - float(Z[j - 1])), float(Y[j + 1]) - float(Y[j - 1]))
    d = [rail.slope_at(y_rail - probe_mm), rail.slope_at(y_rail + probe_mm), rail.slope_at(y_rail)]
    if not all(map(math.isfinite, d)):
        return w_mid
    rl, rr, r_mid = (math.atan(-v) for v in d)
    wl = math.atan2(-(z_j - float(Z[jl])), y_j - float(Y[jl]))
    wr = math.atan2(-(float(Z[jr]) - z_j), float(Y[jr]) - y_j)
    return tangent_plane_angle(rl, rr, r_mid, wl, wr, w_mid)


def _interp_index(a: np.ndarray, k: int, u: float) -> float:
    """``np.interp(k + u, arange(a.size), a)`` for one point, in plain floats."""
    j = k + u
    n = a.size
    if j <= 0.0:
        return float(a[0])
    if j >= n - 1:
        return float(a[n - 1])
    i = int(math.floor(j))
    a0 = float(a[i])
    return (float(a[i + 1]) - a0) * (j - i) + a0


def _refined_min(g: np.ndarray) -> float:
    """Sub-grid minimum of a distance function (inf where the rail is absent)."""
    i = int(np.argmin(g))
    if g[i] >= ABSENT_LIMIT:
        return float("inf")
    return _refine_one(g, i)[1]


def rigid_contact(wheelset: Wheelset, panel, s_m, y_mm, yaw_mrad=0.0, track: Track | None = None,
                  settings: CandidateSettings | None = None):
    """Functional form: one RigidContact for scalars, a list for arrays."""
    geo = RigidGeometry(wheelset, panel, track, candidates=settings)
    scalar = np.ndim(s_m) == 0 and np.ndim(y_mm) == 0 and np.ndim(yaw_mrad) == 0
    if scalar:
        check_real("s_m", s_m)
        check_real("y_mm", y_mm)
        check_real("yaw_mrad", yaw_mrad)
        return geo.solve(s_m, y_mm, yaw_mrad)
    return geo.solve_many(s_m, y_mm, yaw_mrad)
