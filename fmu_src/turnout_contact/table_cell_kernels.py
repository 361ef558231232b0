"""A table cell's step, compiled (``accel.kernel``; their plain Python form without numba):
:func:`cell_step`, the rails' gaps between the nodes (:func:`interpolated_gap`), the load
sharing on the corner nodes' weighted rail forces (:func:`cell_share`), the blended rail rows at
its solution (:func:`cell_row`) and the nodes' rigid values blended (:func:`blend_values`), in
one call; and a candidate's tabulated patch summary (:func:`patch_at`, also
``TabulatedLaw.patch_summary``'s rule). ``table_rails.TableCell`` gathers the arrays and holds
the rules' description.

Data layout (float64): ``blob`` the cell's nodes one after the other (a new cell is one
concatenation of its nodes' parts), node k's from ``data[k, BASE]``: its candidates' rows
(``data[k, N_CAND]`` of ``N_COLUMNS``: ``RAIL`` to ``X_OFFSET``, each node's laws in their
order), its force laws (``data[k, N_LAW]`` approaches, then as many N^(2/3); candidate i's
``[START, START + SIZE)``) and its held log patch tables (``data[k, N_PATCH]`` log approaches,
then as many log max pressures and log areas; ``[PSTART, PSTART + PSIZE)``, held between the
approaches ``LO_COV`` and ``HI_COV``, the closures ``C_FROM`` to ``C_TO``). ``data`` one row per
node: each rail's nearest candidate's gap (NaN where the rail has none), those sizes, then its
rigid values (from ``VALUES``). ``grid`` ``table_rails.CLOSURE_GRID_MM``, ``memo`` (2, grid
size) the step's scratch.

The root find's tolerance and iteration limit live in ``table_rails`` and are imported from
there; numba's on-disk cache is keyed on this file alone (imported constants are frozen into
the cached code): after changing one, clear ``__pycache__`` (or touch this file).
"""
from __future__ import annotations

import math

import numpy as np

from .accel import kernel
from .load_sharing_kernels import normal_at
from .profiles.interpolant_kernels import insertion_index
from .table_rails import ROOT_MAX_ITER, ROOT_REL_TOL

(RAIL, ONSET, COS, SIN, START, SIZE, PSTART, PSIZE, LO_COV, HI_COV, C_FROM, C_TO,
 Y_RAIL, Z_RAIL, Y_WHEEL, RADIUS, ANGLE, X_OFFSET) = range(18)
N_COLUMNS = 18
GAP_STOCK, GAP_SWITCH, BASE, N_CAND, N_LAW, N_PATCH, VALUES = range(7)
#: cell_step's statuses: solved; a candidate touching in a rail row's grid step has its patch
#: summary not tabulated there yet (the caller covers the rail's candidates and calls again);
#: the load is beyond the grid
OK, NEED, BEYOND = 0, 1, 2
#: cell_step's ``out``: the stock closure x and wheel approach d (mm), the rails' gaps above the
#: lower one, then each rail's RAIL_ROW (ROW_SIZE values; all 0 where it does not touch) and the
#: blended rigid values
X, D, G_STOCK, G_SWITCH, ROWS = range(5)
ROW_SIZE = 13


@kernel
def _node_laws(blob, data, k):
    """Node k's candidate rows and force laws (2, n) in ``blob``."""
    at = int(data[k, BASE])
    n, n_law = int(data[k, N_CAND]), int(data[k, N_LAW])
    end = at + n * N_COLUMNS
    return blob[at:end].reshape((n, N_COLUMNS)), blob[end:end + 2 * n_law].reshape((2, n_law))


@kernel
def _node(blob, data, k):
    """Node k's candidate rows, force laws (2, n) and patch tables (3, n) in ``blob``."""
    cand, law = _node_laws(blob, data, k)
    end = int(data[k, BASE]) + cand.size + law.size
    n_patch = int(data[k, N_PATCH])
    return cand, law, blob[end:end + 3 * n_patch].reshape((3, n_patch))


@kernel
def interpolated_gap(w, gaps):
    """A rail's nearest-candidate gap between nodes: blended with the weights ``w`` over the
    nodes where the rail has candidates (``gaps`` NaN elsewhere); infinite where it has none."""
    num = den = 0.0
    for n in range(w.size):
        if not math.isnan(gaps[n]):
            num += w[n] * gaps[n]
            den += w[n]
    return num / den if den > 0.0 else math.inf


@kernel
def blend_values(w, values, out, at):
    """The nodes' rigid values (``values[node]``) blended with the weights ``w`` into
    ``out[at:]`` (divided by their sum); a value infinite at any node stays infinite."""
    total = 0.0
    for n in range(w.size):
        total += w[n]
    for k in range(values.shape[1]):
        v = 0.0
        inf = False
        for n in range(w.size):
            if math.isinf(values[n, k]):
                inf = True
            v += w[n] * values[n, k]
        out[at + k] = math.inf if inf else v / total


@kernel
def patch_at(patch, start, size, dn):
    """``(max_pressure_MPa, area_mm2)`` at normal approach ``dn`` > 0 from a log patch table
    (``patch[:, start:start + size]``): interpolated log-log, below the first approach scaled as
    ``dn^1/2`` and ``dn`` (a Hertz ellipse), beyond the last its last segment extended."""
    x = math.log(dn)
    x0 = patch[0, start]
    if x <= x0:
        dx = x - x0
        return math.exp(patch[1, start] + 0.5 * dx), math.exp(patch[2, start] + dx)
    k = start + min(insertion_index(patch[0, start:start + size], x, True), size - 1)
    fr = (x - patch[0, k - 1]) / (patch[0, k] - patch[0, k - 1])
    return (math.exp(patch[1, k - 1] + fr * (patch[1, k] - patch[1, k - 1])),
            math.exp(patch[2, k - 1] + fr * (patch[2, k] - patch[2, k - 1])))


@kernel
def _step(grid, c):
    """Index j of the grid step [j - 1, j] holding closure ``c`` > 0 (the last one extended)."""
    return min(insertion_index(grid, c, True), grid.size - 1)


@kernel
def _normal(cand, law, i, c):
    """Candidate i's normal approach and force at its rail's closure ``c``."""
    dn = max((c - cand[i, ONSET]) * cand[i, COS], 0.0)
    if dn <= 0.0:
        return dn, 0.0
    return dn, max(normal_at(law[0], law[1], int(cand[i, START]), int(cand[i, SIZE]), dn), 0.0)


@kernel
def _grid_force(w, blob, data, grid, rail, k, memo):
    """The rail's vertical force at grid closure k: each node's candidates' ``cos * N`` added,
    weighted with the node's weight and added (each grid closure evaluated once per step)."""
    v = memo[rail, k]
    if not math.isnan(v):
        return v
    total = 0.0
    for node in range(w.size):
        cand, law = _node_laws(blob, data, node)
        part = 0.0
        for i in range(cand.shape[0]):
            if int(cand[i, RAIL]) == rail:
                part += cand[i, COS] * _normal(cand, law, i, grid[k])[1]
        total += w[node] * part
    memo[rail, k] = total
    return total


@kernel
def _rail_force(w, blob, data, grid, rail, c, memo):
    """The rail's weighted vertical force at closure ``c`` (mm), linear between grid closures."""
    if c <= 0.0:
        return 0.0
    j = _step(grid, c)
    lo = _grid_force(w, blob, data, grid, rail, j - 1, memo)
    if c == grid[j - 1]:        # on the grid (the bracket's probes): the next closure is not needed
        return lo
    return lo + (c - grid[j - 1]) / (grid[j] - grid[j - 1]) * (_grid_force(w, blob, data, grid, rail, j, memo) - lo)


@kernel
def _total(x, g_st, g_sw, K, w, blob, data, grid, memo):
    """share_load's equation in the stock closure x: ``(load carried, wheel approach d)``."""
    p = _rail_force(w, blob, data, grid, 0, x - g_st, memo)
    d = x + (p / K if K != 0.0 else 0.0)
    if d - g_sw > grid[grid.size - 1]:
        return math.inf, d
    return p + _rail_force(w, blob, data, grid, 1, d - g_sw, memo), d


@kernel
def cell_share(load, K, hint, g_st, g_sw, w, blob, data, grid, memo):
    """The cell's load sharing at ``load`` > 0 N (``K`` the stock rail's point stiffness, 0:
    relative motion ignored; ``g_st``, ``g_sw`` the rails' gaps above the lower one):
    ``(found, x, d, j)``, the stock closure x (mm) at which the load carried reaches ``load``,
    the wheel approach d and the root's grid step j; ``found`` False beyond the grid.

    The load grows with x: the root is bracketed on the grid, galloping from step ``hint`` (the
    last root: a run's next is near), then found by regula falsi (Illinois) on the load,
    piecewise linear there, to ROOT_REL_TOL of the load."""
    memo[:, :] = np.nan
    last = grid.size - 1
    j = min(max(hint, 1), last)
    step = 1
    f_j = _total(grid[j], g_st, g_sw, K, w, blob, data, grid, memo)[0] - load
    if f_j >= 0.0:
        lo, hi, f_hi = j - 1, j, f_j
        f_lo = _total(grid[lo], g_st, g_sw, K, w, blob, data, grid, memo)[0] - load
        while lo > 0 and f_lo >= 0.0:
            lo, hi, f_hi, step = max(lo - 2 * step, 0), lo, f_lo, 2 * step
            f_lo = _total(grid[lo], g_st, g_sw, K, w, blob, data, grid, memo)[0] - load
    else:
        lo, hi, f_lo = j, min(j + 1, last), f_j
        f_hi = _total(grid[hi], g_st, g_sw, K, w, blob, data, grid, memo)[0] - load
        while f_hi < 0.0:
            if hi == last:
                return False, 0.0, 0.0, 0        # beyond the tables (a load no wheel takes)
            lo, f_lo, hi, step = hi, f_hi, min(hi + 2 * step, last), 2 * step
            f_hi = _total(grid[hi], g_st, g_sw, K, w, blob, data, grid, memo)[0] - load
    while hi - lo > 1:
        mid = (lo + hi) // 2
        f_mid = _total(grid[mid], g_st, g_sw, K, w, blob, data, grid, memo)[0] - load
        if f_mid >= 0.0:
            hi, f_hi = mid, f_mid
        else:
            lo, f_lo = mid, f_mid
    j = hi
    xa, xb, fa, fb = grid[j - 1], grid[j], f_lo, f_hi
    x, d = xb, 0.0
    for _ in range(ROOT_MAX_ITER):
        x = xb - fb * (xb - xa) / (fb - fa) if math.isfinite(fb) and fb != fa else 0.5 * (xa + xb)
        p, d = _total(x, g_st, g_sw, K, w, blob, data, grid, memo)
        fx = p - load
        if abs(fx) <= ROOT_REL_TOL * load:
            break
        if (fx > 0.0) == (fb > 0.0):
            xb, fb = x, fx
            fa *= 0.5
        else:
            xa, fa = xb, fb
            xb, fb = x, fx
    return True, x, d, j


@kernel
def cell_row(w, blob, data, grid, rail, c, checked, out, at):
    """The rail's RAIL_ROW at its closure ``c`` > 0 into ``out[at:at + ROW_SIZE]``: each node's
    row at the two grid closures around ``c`` (its candidates' forces, the highest pressure, the
    areas added, whether it touches, the dominant contact's point, the one with the largest
    normal force), blended linearly in ``c`` and with the node weights; a candidate's pressure
    and area only where its patch summary is tabulated. ``(status, j)``, j the grid step of
    ``c``: NEED (nothing written) when ``checked`` and a candidate touching in that step has its
    patch summary not tabulated over it."""
    j = _step(grid, c)
    c_lo, c_hi = grid[j - 1], grid[j]
    if checked:
        for node in range(w.size):
            cand = _node_laws(blob, data, node)[0]
            for i in range(cand.shape[0]):
                if (int(cand[i, RAIL]) == rail and cand[i, ONSET] < c_hi
                        and (c_hi > cand[i, C_TO] or c_lo < cand[i, C_FROM])):
                    return NEED, j
    fr = (c - c_lo) / (c_hi - c_lo)
    for node in range(w.size):
        cand, law, patch = _node(blob, data, node)
        for side in range(2):
            ck = c_lo if side == 0 else c_hi
            normal = vertical = lateral = p_max = area = 0.0
            dom = -1
            dom_n = dom_dn = 0.0
            for i in range(cand.shape[0]):
                if int(cand[i, RAIL]) != rail:
                    continue
                dn, n = _normal(cand, law, i, ck)
                if n > 0.0:
                    normal += n
                    vertical += n * cand[i, COS]
                    lateral += n * cand[i, SIN]
                    if cand[i, LO_COV] <= dn <= cand[i, HI_COV]:
                        p, ar = patch_at(patch, int(cand[i, PSTART]), int(cand[i, PSIZE]), dn)
                        p_max = max(p_max, p)
                        area += ar
                    if dom < 0 or n > dom_n:
                        dom, dom_n, dom_dn = i, n, dn
            if dom >= 0:
                k = w[node] * (1.0 - fr if side == 0 else fr)
                out[at] += k * normal
                out[at + 1] += k * vertical
                out[at + 2] += k * lateral
                out[at + 3] += k * p_max
                out[at + 4] += k * area
                out[at + 5] += k
                out[at + 6] += k * cand[dom, Y_RAIL]
                out[at + 7] += k * cand[dom, Z_RAIL]
                out[at + 8] += k * cand[dom, Y_WHEEL]
                out[at + 9] += k * cand[dom, RADIUS]
                out[at + 10] += k * cand[dom, ANGLE]
                out[at + 11] += k * dom_dn
                out[at + 12] += k * cand[dom, X_OFFSET]
    return OK, j


@kernel
def cell_step(load, K, hint, w, blob, data, grid, memo, check, out):
    """One step in the cell at ``load`` > 0 N (``K`` the stock rail's point stiffness, 0:
    relative motion ignored; ``hint`` the grid step to start the root find from) into ``out``
    (X, D, G_STOCK, G_SWITCH, each rail's row from ROWS, the blended rigid values):
    ``(status, j, rail)``, j the root's grid step; on NEED the rail (a bit of ``check``, those
    whose patch coverage is checked) and j its row's grid step."""
    g_st = interpolated_gap(w, data[:, GAP_STOCK])
    g_sw = interpolated_gap(w, data[:, GAP_SWITCH])
    g0 = min(g_st, g_sw)
    g_st -= g0
    g_sw -= g0
    found, x, d, j = cell_share(load, K, hint, g_st, g_sw, w, blob, data, grid, memo)
    if not found:
        return BEYOND, 0, -1
    out[:] = 0.0
    out[X], out[D], out[G_STOCK], out[G_SWITCH] = x, d, g_st, g_sw
    for rail in range(2):
        c = x - g_st if rail == 0 else d - g_sw
        if c > 0.0:
            status, k = cell_row(w, blob, data, grid, rail, c, (check >> rail) & 1 == 1, out, ROWS + rail * ROW_SIZE)
            if status == NEED:
                return NEED, k, rail
    blend_values(w, data[:, VALUES:], out, ROWS + 2 * ROW_SIZE)
    return OK, j, -1
