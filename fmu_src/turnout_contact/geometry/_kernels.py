"""Numba forms of the rigid geometry's two hot loops (used when ``accel.enabled()``).

* ``solve_roll``: the roll iteration of ``equilibrium.solve_roll``, one case at a
  time, each wheel evaluation (``side_gap``: trace line, rail cells, refined
  minimum) in one pass over the wheel samples;
* ``local_separation``: ``candidates.local_separation`` in loops.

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
from .candidates import local_separation as _numpy_local_separation
from .equilibrium import STEP_TOLERANCE_MM, Equilibrium, _refine_one
from .rail_grid import ABSENT, RailCells, RailGridSpec
from .trace_line import WheelSamples, trace_points

_refine = accel.kernel(_refine_one)


# ------------------------------------------------------------------ roll iteration
@accel.kernel
def _side_min(wheel, cells, grid, yc, phi, psi, off, g):
    """``side_gap(...).g_min`` of one pose. ``wheel`` is ``(s, r, slope, r0)``, ``cells``
    ``(base, rise, open_ends)`` of one rail placed at ``off``, ``grid`` ``(y0, dy, n)``;
    ``g`` is scratch space for the distances (one per wheel sample)."""
    s, r, tan_d, r0 = wheel
    base, rise, open_ends = cells
    y0, dy, n = grid
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    # trace_points: the rolled profile at zero yaw, else the general formula
    lx = -cphi * math.sin(psi)
    ly = cphi * math.cos(psi)
    lx2 = lx * lx
    den = 1.0 - lx2
    k = 0
    for j in range(s.size):
        if psi == 0.0:
            Y = s[j] * cphi + yc - r[j] * sphi
            Z = s[j] * sphi + -r0 + r[j] * cphi
        else:
            t = tan_d[j]
            m = math.sqrt(max(1.0 - lx2 * (1.0 + t * t), 0.0))
            Y = yc + s[j] * ly - r[j] * (lx2 * ly * t + sphi * m) / den
            Z = -r0 + s[j] * sphi - r[j] * (lx2 * sphi * t - ly * m) / den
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
def _roll_batch(right, right_cells, right_off, left, left_cells, left_off, grid,
                rows, yc, psi, slope_guess, tol, max_iter):
    """Roll of each case and the two sides' refined minima there (``solve_roll``'s loop,
    one case at a time: a case's trajectory depends on its own values alone)."""
    B = yc.size
    phi_out = np.empty(B)
    g_right = np.empty(B)
    g_left = np.empty(B)
    g = np.empty(max(right[0].size, left[0].size))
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
            step = min(max(step, phi - 0.05), phi + 0.05)
            if bracketed and hi - lo < 1e-13:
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
    return phi_out, g_right, g_left


def _wheel(w: WheelSamples):
    return w.s, w.r, w.slope, w.radius_mm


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
    phi, g_right, g_left = _roll_batch(
        _wheel(right_wheel), _cells(right_rail), np.ascontiguousarray(right_offset, dtype=float),
        _wheel(left_wheel), _cells(left_rail), np.ascontiguousarray(left_offset, dtype=float),
        (grid.y0, grid.dy, grid.n),
        np.ascontiguousarray(rail_rows, dtype=np.int64), yc, psi,
        -(right_wheel.offset_mm + left_wheel.offset_mm), float(tol_mm), int(max_iter))
    # the trace lines at the final roll: the values the iteration last evaluated there
    RX, RY, RZ = trace_points(right_wheel, yc, phi, psi)
    LX, LY, LZ = trace_points(left_wheel, -yc, -phi, -psi)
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


def local_separation(wheel_Y, wheel_Z, wheel_r, rail_Y, rail_Z, yc, zc, gamma, settings) -> LocalGeometry:
    """``candidates.local_separation`` compiled (same arguments, same field)."""
    t, h, A = _separation(wheel_Y, wheel_Z, wheel_r, rail_Y, rail_Z, float(yc), float(zc), float(gamma),
                          settings.strip_width_mm, settings.half_range_mm, settings.separation_cap_mm)
    if not t.size:
        return _numpy_local_separation(wheel_Y, wheel_Z, wheel_r, rail_Y, rail_Z, yc, zc, gamma, settings)
    return LocalGeometry.from_samples(t, h, A)
