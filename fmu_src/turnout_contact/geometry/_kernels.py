"""Numba forms of the rigid geometry's hot loops (used when ``accel.enabled()``).

* ``solve_roll``: the roll iteration of ``equilibrium.solve_roll``, one case at a
  time, each wheel evaluation (``side_gap``: trace line, rail cells, refined
  minimum) in one pass over the wheel samples;
* ``basin_separation``: ``SeparationBasin.separation`` (``candidates.local_separation`` of a
  basin's trace line) in loops;
* ``_case``: ``RigidGeometry._case`` after the convergence test (gaps, rail checks,
  candidate extraction) on arrays.

The numeric rules (roll step limit, stop tests, tolerances) are imported from the numpy
modules, their one home. numba's on-disk cache is keyed on this file alone (a constant it
imports is frozen into the cached code): after changing a rule in its home, clear
``__pycache__`` (or touch this file) before the kernel-vs-numpy tests.

The numpy code is the reference; these are its loop form, operation for operation
(same order of floating-point operations, so the roll iteration follows the same
trajectory to the bit and finds the same root where there are several). Only
``arctan2`` may differ in the last bit (numpy's SIMD version), which moves ``A``
by about 1e-16 relative.
"""
from __future__ import annotations

import math

import numpy as np

from .. import accel
from ..contact.local import LocalGeometry
from ..profiles.interpolant_kernels import insertion_index, ppoly_at_point
from .candidates import tangent_plane_angle
from .equilibrium import COLLAPSED_BRACKET_RAD, MAX_ROLL_STEP_RAD, STEP_TOLERANCE_MM, Equilibrium, _refine_one
from .rail_grid import ABSENT, ABSENT_LIMIT, RailCells, RailGridSpec
from .trace_line import HIDDEN_TOL_MM, WheelSamples

_refine = accel.kernel(_refine_one)
_tangent_plane = accel.kernel(tangent_plane_angle)


# ------------------------------------------------------------------ roll iteration
@accel.kernel
def _steepest(lx, lx2, steep_lx2):
    """The slope bound of ``trace_points`` (``steepest_traced_slope``), infinite where no
    sample of the wheel reaches it (numpy clips only then)."""
    if not lx2 > steep_lx2:
        return np.inf
    a = abs(lx)
    return math.sqrt(1.0 - a * a) / a


@accel.kernel
def _fold_hidden(Y, Z, hidden):
    """``trace_line.fold_hidden`` into ``hidden`` (all False on entry); returns how many."""
    m = Y.size
    count = 0
    a = 0
    while a < m - 1:
        if not Y[a + 1] < Y[a]:
            a += 1
            continue
        b = a + 1
        while b < m - 1 and Y[b + 1] < Y[b]:
            b += 1
        y_lo, y_hi = Y[b], Y[a]
        i0, i1 = a, b
        while i0 > 0 and Y[i0] > y_lo:
            i0 -= 1
        while i1 < m - 1 and Y[i1] < y_hi:
            i1 += 1
        for j in range(i0, i1 + 1):
            yj = Y[j]
            if hidden[j] or not (y_lo <= yj and yj <= y_hi):
                continue
            for i in range(i0, i1):
                if i == j or i + 1 == j:
                    continue
                ya, yb = Y[i], Y[i + 1]
                if not (min(ya, yb) <= yj and yj <= max(ya, yb) and yb != ya):
                    continue
                z = Z[i] + (Z[i + 1] - Z[i]) * (yj - ya) / (yb - ya)
                if z > Z[j] + HIDDEN_TOL_MM:
                    hidden[j] = True
                    count += 1
                    break
        a = b
    return count


@accel.kernel
def _bridge_hidden(g, hidden):
    """``trace_line.bridge_hidden(g, hidden, ABSENT_LIMIT)``."""
    m = g.size
    p = 0
    while p < m:
        if not hidden[p]:
            p += 1
            continue
        q = p
        while q + 1 < m and hidden[q + 1]:
            q += 1
        lo, hi = p - 1, q + 1
        if lo < 0 or hi >= m:
            v = g[hi] if lo < 0 else g[lo]
            for k in range(p, q + 1):
                g[k] = v
        else:
            ga, gb = g[lo], g[hi]
            if max(ga, gb) >= ABSENT_LIMIT:
                for k in range(p, q + 1):
                    g[k] = max(ga, gb)
            else:
                for k in range(p, q + 1):
                    g[k] = ga + (gb - ga) * (k - lo) / (hi - lo)
        p = q + 1


@accel.kernel
def _pose(phi, psi, steep_lx2):
    """The terms of ``trace_points`` that depend on the pose alone:
    ``(cos phi, sin phi, lx, ly, lx^2, 1 - lx^2, slope bound)``."""
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    lx = -cphi * math.sin(psi)
    ly = cphi * math.cos(psi)
    lx2 = lx * lx
    return cphi, sphi, lx, ly, lx2, 1.0 - lx2, _steepest(lx, lx2, steep_lx2)


@accel.kernel
def _trace_point(s, r, tan_d, yc, r0, psi, pose):
    """``trace_points`` of one wheel sample (lateral ``s``, radius ``r``, profile slope ``tan_d``):
    ``(X, Y, Z)``, the rolled profile at zero yaw, else the general formula. The only copy of the
    trace-line formula in the kernels."""
    cphi, sphi, lx, ly, lx2, den, t_max = pose
    if psi == 0.0:
        return 0.0, s * cphi + yc - r * sphi, s * sphi + -r0 + r * cphi
    t = min(max(tan_d, -t_max), t_max)
    m = math.sqrt(max(1.0 - lx2 * (1.0 + t * t), 0.0))
    return (s * lx + lx * r * t,
            yc + s * ly - r * (lx2 * ly * t + sphi * m) / den,
            -r0 + s * sphi - r * (lx2 * sphi * t - ly * m) / den)


@accel.kernel
def _side_min(wheel, cells, grid, yc, phi, psi, off, g):
    """``side_gap(...).g_min`` of one pose. ``wheel`` is ``(s, r, slope, r0)``, ``cells``
    ``(base, rise, open_ends)`` of one rail placed at ``off``, ``grid`` ``(y0, dy, n)``;
    ``g`` is scratch space for the distances (one per wheel sample)."""
    s, r, tan_d, r0, steep_lx2 = wheel
    base, rise, open_ends = cells
    y0, dy, n = grid
    pose = _pose(phi, psi, steep_lx2)
    k = 0
    for j in range(s.size):
        _, Y, Z = _trace_point(s[j], r[j], tan_d[j], yc, r0, psi, pose)
        # RailGridSpec.interpolate
        u = Y - off - y0
        u /= dy
        i = min(max(int(u), 0), n - 2)
        z = rise[i] * (u - i) + base[i]
        if open_ends and (u < 0.0 or u > n - 1):
            z = ABSENT
        g[j] = z - Z
        if g[j] < g[k]:
            k = j
    return _refine(g, k)[1]


@accel.kernel
def _trace(wheel, yc, phi, psi, lo, hi, X, Y, Z):
    """``trace_points`` of one pose for wheel samples ``lo:hi``, written to ``X, Y, Z``."""
    s, r, tan_d, r0, steep_lx2 = wheel
    pose = _pose(phi, psi, steep_lx2)
    for j in range(lo, hi):
        X[j - lo], Y[j - lo], Z[j - lo] = _trace_point(s[j], r[j], tan_d[j], yc, r0, psi, pose)


@accel.kernel
def _roll_batch(right, right_cells, right_off, left, left_cells, left_off, grid,
                rows, yc, psi, slope_guess, tol, max_iter):
    """Roll of each case and the two sides' refined minima there (``solve_roll``'s loop,
    one case at a time: a case's trajectory depends on its own values alone)."""
    B = yc.size
    phi_out = np.empty(B)
    g_right = np.empty(B)
    g_left = np.empty(B)
    g = np.empty(max(right[0].size, left[0].size))
    RX, RY, RZ = np.empty((B, right[0].size)), np.empty((B, right[0].size)), np.empty((B, right[0].size))
    LX, LY, LZ = np.empty((B, left[0].size)), np.empty((B, left[0].size)), np.empty((B, left[0].size))
    r_base, r_rise, r_open = right_cells
    l_base, l_rise, l_open = left_cells
    for b in range(B):
        rc = (r_base[rows[b]], r_rise[rows[b]], r_open)
        lc = (l_base[rows[b]], l_rise[rows[b]], l_open)
        phi = 0.0
        gr = _side_min(right, rc, grid, yc[b], phi, psi[b], right_off[b], g)
        gl = _side_min(left, lc, grid, -yc[b], -phi, -psi[b], left_off[b], g)
        h = gr - gl
        lo, hi = -np.inf, np.inf   # h(lo) > 0, h(hi) < 0
        phi_prev, h_prev = np.nan, np.nan
        for _ in range(max_iter):
            if abs(h) <= tol:
                break
            if h > 0:
                lo = max(lo, phi)
            if h < 0:
                hi = min(hi, phi)
            # the secant slope; 0/0 (after a step that did not move) is not finite either
            slope = slope_guess
            if phi != phi_prev:
                sec = (h - h_prev) / (phi - phi_prev)
                if np.isfinite(sec) and sec < 0:
                    slope = sec
            step = phi - h / slope
            bracketed = np.isfinite(lo) and np.isfinite(hi)
            if bracketed and (step <= lo or step >= hi):
                step = 0.5 * (lo + hi)
            step = min(max(step, phi - MAX_ROLL_STEP_RAD), phi + MAX_ROLL_STEP_RAD)
            if bracketed and hi - lo < COLLAPSED_BRACKET_RAD:
                break
            phi_prev, h_prev = phi, h
            if step != phi:   # a case whose roll did not change keeps its h
                phi = step
                gr = _side_min(right, rc, grid, yc[b], phi, psi[b], right_off[b], g)
                gl = _side_min(left, lc, grid, -yc[b], -phi, -psi[b], left_off[b], g)
                h = gr - gl
        phi_out[b] = phi
        g_right[b] = gr
        g_left[b] = gl
        # the trace lines at the final roll (trace_points' values)
        _trace(right, yc[b], phi, psi[b], 0, right[0].size, RX[b], RY[b], RZ[b])
        _trace(left, -yc[b], -phi, -psi[b], 0, left[0].size, LX[b], LY[b], LZ[b])
    return phi_out, g_right, g_left, RX, RY, RZ, LX, LY, LZ


def _wheel(w: WheelSamples):
    return w.s, w.r, w.slope, w.radius_mm, w.steep_lx2


def _cells(c: RailCells):
    # rows of a stack; a single rail is one row (every case is on row 0 then)
    n = c.base.shape[-1]
    return c.base.reshape(-1, n), c.rise.reshape(-1, n), c.open_ends


def solve_roll(right_wheel: WheelSamples, left_wheel: WheelSamples, grid: RailGridSpec,
               right_rail: RailCells, right_offset, left_rail: RailCells, left_offset,
               rail_rows, yc, psi, tol_mm: float, max_iter: int) -> Equilibrium:
    """``equilibrium.solve_roll`` with the iteration compiled (same arguments, same result)."""
    yc = np.ascontiguousarray(yc, dtype=float)
    psi = np.ascontiguousarray(psi, dtype=float)
    phi, g_right, g_left, RX, RY, RZ, LX, LY, LZ = _roll_batch(
        _wheel(right_wheel), _cells(right_rail), np.ascontiguousarray(right_offset, dtype=float),
        _wheel(left_wheel), _cells(left_rail), np.ascontiguousarray(left_offset, dtype=float),
        (grid.y0, grid.dy, grid.n),
        np.ascontiguousarray(rail_rows, dtype=np.int64), yc, psi,
        -(right_wheel.offset_mm + left_wheel.offset_mm), float(tol_mm), int(max_iter))
    # the trace lines at the final roll: the values the iteration last evaluated there
    h = g_right - g_left
    return Equilibrium(roll=phi, drop=0.5 * (g_right + g_left),
                       right=list(zip(RX, RY, RZ)), left=list(zip(LX, LY, LZ)),
                       converged=np.abs(h) <= STEP_TOLERANCE_MM, residual=np.abs(h))


# ------------------------------------------------------------- separation field
@accel.kernel
def _interp(x, xp, fp):
    """``np.interp(x, xp, fp)`` for increasing ``x`` (numpy's formula and end values)."""
    out = np.empty(x.size)
    n = xp.size
    j = 0
    for i in range(x.size):
        v = x[i]
        if v < xp[0]:
            out[i] = fp[0]
        elif v >= xp[n - 1]:
            out[i] = fp[n - 1]
        else:
            while xp[j + 1] <= v:
                j += 1
            if xp[j] == v:
                out[i] = fp[j]
            else:
                out[i] = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]) * (v - xp[j]) + fp[j]
    return out


@accel.kernel
def _tangent_frame(Y, Z, yc, zc, c, s):
    """``candidates._tangent_frame``: ``(t, n, lo, hi)`` over the run monotone in ``t``."""
    m = Y.size
    t = np.empty(m)
    i0 = 0
    for j in range(m):
        t[j] = (Y[j] - yc) * c - (Z[j] - zc) * s
        if abs(t[j]) < abs(t[i0]):
            i0 = j
    lo = i0
    while lo > 0 and t[lo] > t[lo - 1]:
        lo -= 1
    hi = i0
    while hi < m - 1 and t[hi + 1] > t[hi]:
        hi += 1
    nrm = np.empty(hi - lo + 1)
    for j in range(lo, hi + 1):
        nrm[j - lo] = (Y[j] - yc) * s + (Z[j] - zc) * c
    return t[lo:hi + 1], nrm, lo, hi


@accel.kernel
def _gradient_at(f, j):
    """``candidates._unit_gradient(f)[j]`` (for two or more points)."""
    if j == 0:
        return f[1] - f[0]
    if j == f.size - 1:
        return f[j] - f[j - 1]
    return (f[j + 1] - f[j - 1]) / 2.0


@accel.kernel
def _covering(xp, a, b):
    """Index range ``[ja, jb]`` of increasing ``xp`` that ``np.interp`` reads for queries in ``[a, b]``."""
    ja = 0
    while ja < xp.size - 1 and xp[ja + 1] <= a:
        ja += 1
    jb = ja
    while jb < xp.size - 1 and xp[jb] <= b:
        jb += 1
    return ja, jb


@accel.kernel
def _separation(wheel_Y, wheel_Z, wheel_r, rail_Y, rail_Z, yc, zc, gamma, dt, half, cap):
    """``(t, h, A)`` of ``candidates.local_separation``; empty arrays where the wheel's
    monotone run is a single point (the numpy code raises there)."""
    c, s = math.cos(gamma), math.sin(gamma)
    tw, nw, wl, wh = _tangent_frame(wheel_Y, wheel_Z, yc, zc, c, s)
    tr, nr, _, _ = _tangent_frame(rail_Y, rail_Z, yc, zc, c, s)
    if wh == wl:
        return np.empty(0), np.empty(0), np.empty(0)
    t_lo = max(max(tw[0], tr[0]), -half)
    t_hi = min(min(tw[-1], tr[-1]), half)
    k_lo = max(int(math.floor(-t_lo / dt)), 1)
    k_hi = max(int(math.floor(t_hi / dt)), 1)
    t = dt * np.arange(-k_lo, k_hi + 1).astype(np.float64)
    h = _interp(t, tr, nr) - _interp(t, tw, nw)
    h0 = h[k_lo]
    for j in range(h.size):
        h[j] = max(h[j] - h0, 0.0)
    # _true_run(h <= cap, k_lo): up to the nearest strips above the cap
    lo = k_lo
    while lo > 0 and h[lo - 1] <= cap:
        lo -= 1
    hi = k_lo
    while hi < h.size and h[hi] <= cap:
        hi += 1
    hi -= 1
    lo = max(min(lo, k_lo - 1), 0)
    hi = min(max(hi, k_lo + 1), t.size - 1)
    t = dt * np.arange(lo - k_lo, hi - k_lo + 1).astype(np.float64)
    # inclination of the wheel surface, at the samples the strips read (numpy: all of the run)
    ja, jb = _covering(tw, t[0], t[-1])
    wz, wy = wheel_Z[wl:wh + 1], wheel_Y[wl:wh + 1]
    theta = np.empty(jb - ja + 1)
    for j in range(ja, jb + 1):
        theta[j - ja] = math.atan2(-_gradient_at(wz, j), _gradient_at(wy, j))
    A = _interp(t, tw[ja:jb + 1], theta)
    r = _interp(t, tw[ja:jb + 1], wheel_r[wl + ja:wl + jb + 1])
    for j in range(A.size):
        A[j] = max(abs(math.cos(A[j])) * 0.5 / r[j], 1e-9)
    return t, h[lo:hi + 1].copy(), A


@accel.kernel
def _basin_separation(wheel, lo, hi, yc, phi, psi, drop, grid_y, rail_z, offset, ycc, zc, gamma,
                      dt, half, cap):
    """``SeparationBasin.separation``'s ``(t, h, A)``: the basin's trace line (wheel samples
    ``lo:hi``) at the pose, lowered by ``drop``, against the present rail points."""
    m = hi - lo
    X, Y, Z = np.empty(m), np.empty(m), np.empty(m)
    _trace(wheel, yc, phi, psi, lo, hi, X, Y, Z)
    for j in range(m):
        Z[j] += drop
    wr = wheel[1][lo:hi]
    hidden = np.zeros(m, dtype=np.bool_)
    n_hidden = _fold_hidden(Y, Z, hidden)
    if n_hidden:
        # the wheel's surface toward the rail without the inside of a fold
        keep = np.flatnonzero(~hidden)
        Y, Z, wr = Y[keep], Z[keep], wr[keep]
    k = 0
    for j in range(rail_z.size):
        if rail_z[j] < ABSENT_LIMIT:
            k += 1
    ys, zs = np.empty(k), np.empty(k)
    k = 0
    for j in range(rail_z.size):
        if rail_z[j] < ABSENT_LIMIT:
            ys[k] = grid_y[j] + offset
            zs[k] = rail_z[j]
            k += 1
    return _separation(Y, Z, wr, ys, zs, ycc, zc, gamma, dt, half, cap)


def basin_separation(basin) -> LocalGeometry | None:
    """``basin.separation()`` compiled; None where the numpy code must decide (it raises)."""
    part, st = basin.part, basin.settings
    yc, phi, psi = basin.pose
    t, h, A = _basin_separation(_wheel(basin.wheel), part.start, part.stop, float(yc), float(phi), float(psi),
                                float(basin.drop), basin.grid_y, basin.rail_z, float(basin.offset),
                                float(basin.yc), float(basin.zc), float(basin.gamma),
                                st.strip_width_mm, st.half_range_mm, st.separation_cap_mm)
    if not t.size:
        return None
    return LocalGeometry.from_samples(t, h, A)


# ------------------------------------------------------------- candidates of a case
@accel.kernel
def _gaps(cells, grid, Y, off, Z, drop, out):
    """``grid.interpolate(cells, Y - off) - (Z + drop)`` into ``out``."""
    base, rise, open_ends = cells
    y0, dy, n = grid
    for j in range(Y.size):
        u = Y[j] - off - y0
        u /= dy
        i = min(max(int(u), 0), n - 2)
        z = rise[i] * (u - i) + base[i]
        if open_ends and (u < 0.0 or u > n - 1):
            z = ABSENT
        out[j] = z - (Z[j] + drop)


@accel.kernel
def _refined_min(g):
    """``rigid._refined_min``."""
    i = 0
    for j in range(g.size):
        if g[j] < g[i]:
            i = j
    if g[i] >= ABSENT_LIMIT:
        return np.inf
    return _refine(g, i)[1]


@accel.kernel
def _rail_check(g_a, g_b, both, i_tip, Y, half_gauge):
    """``_check_on_rail``'s tests: 0 on the rail, 1 flange tip past the running edge, 2 off
    the rail, 3 climbed; and the index of the minimum."""
    if Y[i_tip] - half_gauge > 0.0:
        return 1, i_tip
    i = 0
    gi = g_a[0] if not both else min(g_a[0], g_b[0])
    for j in range(g_a.size):
        v = g_a[j] if not both else min(g_a[j], g_b[j])
        if v < gi:
            i, gi = j, v
    if gi >= ABSENT_LIMIT or i == 0 or i == g_a.size - 1:
        return 2, i
    if i <= i_tip:
        return 3, i
    return 0, i


@accel.kernel
def _minima(g, prominence, ks, los, his):
    """``candidates.local_minima`` into ``ks, los, his``; returns how many."""
    n = g.size
    gp = np.empty(n)
    for i in range(n):
        gp[i] = g[i] if g[i] < ABSENT_LIMIT else np.inf
    idx = np.empty(n, dtype=np.int64)
    cnt = 0
    if g[0] < ABSENT_LIMIT and not gp[1] < gp[0]:
        idx[cnt] = 0
        cnt += 1
    for i in range(n - 2):
        if gp[i + 1] < gp[i] and not gp[i + 2] < gp[i + 1]:
            idx[cnt] = i + 1
            cnt += 1
    if gp[n - 1] < gp[n - 2]:
        idx[cnt] = n - 1
        cnt += 1
    nk = 0
    for q in range(cnt):
        j = idx[q]
        if nk > 0:
            k = ks[nk - 1]
            barrier = gp[k]
            for p in range(k + 1, j + 1):
                if gp[p] > barrier:
                    barrier = gp[p]
            if barrier - max(gp[k], gp[j]) < prominence:
                if gp[j] < gp[k]:
                    ks[nk - 1] = j
                continue
        ks[nk] = j
        nk += 1
    for q in range(nk):
        k = ks[q]
        if q == 0:
            lo = 0
        else:
            lo = ks[q - 1]
            for p in range(ks[q - 1] + 1, k + 1):
                if gp[p] > gp[lo]:
                    lo = p
        if q == nk - 1:
            hi = n - 1
        else:
            hi = k
            for p in range(k + 1, ks[q + 1] + 1):
                if gp[p] > gp[hi]:
                    hi = p
        # the basin stops where the rail ends: the nearest absent points either side
        for p in range(k - 1, -1, -1):
            if not g[p] < ABSENT_LIMIT:
                lo = max(lo, p + 1)
                break
        for p in range(k, n):
            if not g[p] < ABSENT_LIMIT:
                hi = min(hi, p - 1)
                break
        los[q] = lo
        his[q] = hi
    return nk


@accel.kernel
def _interp_index(a, k, u):
    """``rigid._interp_index``."""
    j = k + u
    n = a.size
    if j <= 0.0:
        return a[0]
    if j >= n - 1:
        return a[n - 1]
    i = int(math.floor(j))
    return (a[i + 1] - a[i]) * (j - i) + a[i]


@accel.kernel
def _round_half_even(v):
    f = math.floor(v)
    d = v - f
    if d > 0.5 or (d == 0.5 and f % 2.0 == 1.0):
        f += 1.0
    return int(f)


@accel.kernel
def _tangent_angle(slope, y_rail, Y, Z, k, probe):
    """``rigid._common_tangent_angle`` (``slope``: the rail's derivative pieces)."""
    sx, sc = slope
    j = min(max(k, 2), Y.size - 3)
    y_j, z_j = Y[j], Z[j]
    step = max(1, _round_half_even(probe / max(abs(Y[j + 1] - y_j), 1e-9)))
    jl, jr = max(j - step, 0), min(j + step, Y.size - 1)
    w_mid = math.atan2(-(Z[j + 1] - Z[j - 1]), Y[j + 1] - Y[j - 1])
    d0 = ppoly_at_point(sx, sc, y_rail - probe)
    d1 = ppoly_at_point(sx, sc, y_rail + probe)
    d2 = ppoly_at_point(sx, sc, y_rail)
    if not (np.isfinite(d0) and np.isfinite(d1) and np.isfinite(d2)):
        return w_mid
    rl, rr, r_mid = math.atan(-d0), math.atan(-d1), math.atan(-d2)
    wl = math.atan2(-(z_j - Z[jl]), y_j - Y[jl])
    wr = math.atan2(-(Z[jr] - z_j), Y[jr] - y_j)
    return _tangent_plane(rl, rr, r_mid, wl, wr, w_mid)


@accel.kernel
def _rail_candidates(g, X, Y, Z, wheel, rail, offset, grid_y, lx, st, F, I, n):
    """``RigidGeometry._candidates``' numbers, appended to rows ``n, ...`` of ``F`` (floats:
    gap, y_track, z_rail, y_rail, y_wheel, rolling radius, contact angle, x offset) and
    ``I`` (rail, basin lo, hi, rail window a, b); returns the new row count and tables."""
    wy, w_r0, w_off, w_pieces = wheel
    pieces, slope, dom_lo, dom_hi = rail
    max_gap, prominence, cap, probe = st
    basin_rise = 2.0 * cap + 0.5
    ks = np.empty(g.size, dtype=np.int64)
    los = np.empty(g.size, dtype=np.int64)
    his = np.empty(g.size, dtype=np.int64)
    nk = _minima(g, prominence, ks, los, his)
    for q in range(nk):
        k, lo, hi = ks[q], los[q], his[q]
        g_k = g[k]
        if g_k > max_gap:
            continue
        # _true_run(g[lo:hi + 1] - g_k <= basin_rise, k - lo)
        a = k
        while a > lo and g[a - 1] - g_k <= basin_rise:
            a -= 1
        b = k
        while b < hi and g[b + 1] - g_k <= basin_rise:
            b += 1
        lo, hi = a, b
        u, gval = _refine(g, k)
        yw = _interp_index(wy, k, u)
        yt = _interp_index(Y, k, u)
        xt = _interp_index(X, k, u)
        y_rail = yt - offset
        z_rail = ppoly_at_point(pieces[0], pieces[1], y_rail)
        if not np.isfinite(z_rail):
            y_rail = min(max(y_rail, dom_lo), dom_hi)
            z_rail = ppoly_at_point(pieces[0], pieces[1], y_rail)
        gamma = _tangent_angle(slope, y_rail, Y, Z, k, probe)
        # the window [y_lo - 1, y_hi + 1] of the rail grid, as searchsorted left / right
        wa = insertion_index(grid_y, Y[lo] - offset - 1.0, False)
        ra = insertion_index(grid_y, Y[hi] - offset + 1.0, True)
        if n == F.shape[0]:
            F2 = np.empty((2 * n, F.shape[1]))
            I2 = np.empty((2 * n, I.shape[1]), dtype=np.int64)
            F2[:n] = F
            I2[:n] = I
            F, I = F2, I2
        F[n, 0] = gval if not gval < 0.0 else 0.0   # max(gval, 0.0)
        F[n, 1] = yt
        F[n, 2] = z_rail
        F[n, 3] = y_rail
        F[n, 4] = yw
        F[n, 5] = w_r0 + ppoly_at_point(w_pieces[0], w_pieces[1], yw)
        F[n, 6] = gamma
        F[n, 7] = xt - (w_off + yw) * lx
        I[n, 0] = -1   # the caller's
        I[n, 1] = lo
        I[n, 2] = hi
        I[n, 3] = wa
        I[n, 4] = ra
        n += 1
    return n, F, I


@accel.kernel
def _case(RX, RY, RZ, LX, LY, LZ, drop, grid, grid_y, stock_cells, switch_cells, has_switch,
          right_off, left_off, half_gauge, right_wheel, left_wheel, right_tip, left_tip, stock, switch,
          lx, st):
    """Everything of ``RigidGeometry._case`` after the convergence test but the objects:
    ``(error, index, g_st, g_sw, F, I, n_panel, n)``. ``error`` is 0, or the
    ``_check_on_rail`` failure (``_rail_check``'s code; +3 for the opposite side) at
    wheel sample ``index``."""
    m = RY.size
    g_stock, g_switch, g_left = np.empty(m), np.empty(m), np.empty(LY.size)
    _gaps(stock_cells, grid, RY, right_off, RZ, drop, g_stock)
    _gaps(switch_cells, grid, RY, right_off, RZ, drop, g_switch)
    _gaps(stock_cells, grid, LY, left_off, LZ, drop, g_left)
    hidden = np.zeros(m, dtype=np.bool_)
    if _fold_hidden(RY, RZ, hidden):
        _bridge_hidden(g_stock, hidden)
        _bridge_hidden(g_switch, hidden)
    hidden = np.zeros(LY.size, dtype=np.bool_)
    if _fold_hidden(LY, LZ, hidden):
        _bridge_hidden(g_left, hidden)
    F = np.empty((8, 8))
    I = np.empty((8, 5), dtype=np.int64)
    code, i = _rail_check(g_stock, g_switch, True, right_tip, RY, half_gauge)
    if code:
        return code, i, 0.0, 0.0, F, I, 0, 0
    code, i = _rail_check(g_left, g_left, False, left_tip, LY, half_gauge)
    if code:
        return code + 3, i, 0.0, 0.0, F, I, 0, 0
    g_st = _refined_min(g_stock)
    g_sw = _refined_min(g_switch) if has_switch else np.inf
    base = min(g_st, g_sw)
    base_l = _refined_min(g_left)
    Zr = np.empty(m)
    for j in range(m):
        Zr[j] = RZ[j] + drop
        g_stock[j] -= base
        g_switch[j] -= base
    Zl = np.empty(LY.size)
    for j in range(LY.size):
        Zl[j] = LZ[j] + drop
        g_left[j] -= base_l
    # one call site for the three rails (one compiled form)
    n = F.shape[0] - 8   # 0, typed as a plain integer (a literal 0 compiles a second form)
    n_panel = n
    for rail_id in range(3):
        if rail_id == 0:
            g, X, Y, Z, wheel, rail, off, l = g_stock, RX, RY, Zr, right_wheel, stock, right_off, lx
        elif rail_id == 1:
            g, X, Y, Z, wheel, rail, off, l = g_switch, RX, RY, Zr, right_wheel, switch, right_off, lx
        else:
            g, X, Y, Z, wheel, rail, off, l = g_left, LX, LY, Zl, left_wheel, stock, left_off, -lx
            n_panel = n
        if rail_id == 1 and not has_switch:
            continue
        n0 = n
        n, F, I = _rail_candidates(g, X, Y, Z, wheel, rail, off, grid_y, l, st, F, I, n)
        for q in range(n0, n):
            I[q, 0] = rail_id
    return 0, i, g_st - base, g_sw - base, F, I, n_panel, n
