"""Numba versions of ANALYN's hot loops (see ``accel.py``), used when the kernels are enabled.

The numpy code in ``analyn.py`` is the reference: these kernels evaluate the same
formulas in the same order of operations, per approach and well in plain loops (the
numpy path's cost on these small arrays is call overhead, not arithmetic). Results
agree to rounding (transcendental functions and sums may differ in the last bits).

Data layout (``AnalynContact._kernel_data``): the regions' (``AnalynContact.regions``)
strips one after the other, region w's ``m = hi - lo`` strips ``lo..hi-1`` at entries
``off..off+m-1`` (``wi[w] = lo, hi, off``; one region: all strips, off 0) of ``h_rel``, ``c``
and of their sorted tables of ``_ramp_table``, ``hs`` (total,) and ``cum`` (rows, total +
n_regions), region w's part being ``hs[off:off + m]`` and ``cum[:, off + w:off + m + w + 1]``;
``order`` (total,) the sorted order within each region (general branch only, else empty);
per-region scalars ``wf`` (n_regions, N_COLUMNS), columns below.
"""
from __future__ import annotations

import math

import numpy as np

from ..accel import kernel
from .analyn import _FALLBACK_STRIPS, _TINY
from .hertz import _Q, _Q1, _Q2, _TABLE, _TABLE_L

#: shape-factor tables as rows: log(A/B), eps_x, eps_y, F_x, Q, dQ/dL, d2Q/dL2
TABLES = np.ascontiguousarray(np.vstack((_TABLE_L, _TABLE, _Q, _Q1, _Q2)))
_EPS_X, _EPS_Y, _F, _QT, _QT1, _QT2 = 1, 2, 3, 4, 5, 6
#: branches of the longitudinal factor (``AnalynContact._state``)
UNIFORM, TAYLOR, GENERAL = 0, 1, 2
#: columns of the per-region scalars wf: bottom of h, log A0, Hertz approach coefficient kappa,
#: has a Hertz fallback (1/0), the fallback's alpha, m1 and major-along-x (1/0), and the
#: approaches between which it is one region (``AnalynContact.levels``)
HMIN, LOGA0, KAPPA, HAS_HERTZ, ALPHA, M1, MAJOR_X, LEVEL_LO, LEVEL_HI = range(9)
N_COLUMNS = 9


# (the helpers index the tables in place: array views inside a kernel cost reference counting)
@kernel
def _cell(x, T, guess):
    """numpy.interp's cell of x in the increasing abscissa ``T[0]``: -1 left of it, its size right
    of it, else the largest j with ``T[0, j] <= x``. Searched from the cell ``guess`` outward
    (galloping, then bisection): successive look-ups (approaches, strips) are mostly close."""
    n = T.shape[1]
    if x > T[0, n - 1]:
        return n
    if x < T[0, 0]:
        return -1
    j = min(max(guess, 0), n - 1)
    step = 1
    if T[0, j] <= x:  # bracket [lo, hi] with T[0, lo] <= x < T[0, hi] (or hi the last point)
        lo, hi = j, j + 1
        while hi < n - 1 and T[0, hi] <= x:
            lo, step = hi, 2 * step
            hi = lo + step
        hi = min(hi, n - 1)
    else:
        lo, hi = j - 1, j
        while lo > 0 and T[0, lo] > x:
            hi, step = lo, 2 * step
            lo = hi - step
        lo = max(lo, 0)
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if T[0, mid] <= x:
            lo = mid
        else:
            hi = mid
    return hi if T[0, hi] <= x else lo


@kernel
def _interp(j, x, T, row):
    """``numpy.interp(x, T[0], T[row])`` in the cell j of :func:`_cell` (finite tables: no NaN
    fallback)."""
    if x != x:
        return x
    if j < 0:
        return T[row, 0]
    n = T.shape[1]
    if j >= n - 1:
        return T[row, n - 1]
    if T[0, j] == x:
        return T[row, j]
    slope = (T[row, j + 1] - T[row, j]) / (T[0, j + 1] - T[0, j])
    return slope * (x - T[0, j]) + T[row, j]


@kernel
def _count_below(hs, lo, hi, x):
    """``np.searchsorted(hs[lo:hi], x)`` (side left): how many of the sorted ``hs[lo:hi]`` are < x."""
    a, b = lo, hi
    while a < b:
        mid = (a + b) >> 1
        if hs[mid] < x:
            a = mid + 1
        else:
            b = mid
    return a - lo


@kernel
def _general_sum(x, L0, jl, off, end, hs, order, c, h_rel, T):
    """``_contact_sums`` of the region at entries ``[off, end)`` and level x, before its factor dt:
    the strips below x in the region's sorted order, summed in that order (jl: the cell of L0, a
    first guess)."""
    total = 0.0
    for j in range(off, off + _count_below(hs, off, end, x)):
        i = order[j] + off
        L = c[i] + L0
        jl = _cell(L, T, jl)
        total += (x - h_rel[i]) * _interp(jl, L, T, _EPS_X) * _interp(jl, L, T, _F)
    return total


@kernel
def _in_contact(delta, w, wf):
    """``_state``'s ``pos``: the approach exceeds region w's bottom and it is one region there."""
    return delta - wf[w, HMIN] > 0.0 and delta > wf[w, LEVEL_LO] and delta <= wf[w, LEVEL_HI]


@kernel
def _well_state(delta, w, guess, mode, wi, wf, hs, cum, order, c, h_rel, dt, min_strips, E_star, T):
    """``(force, eps_y, ed, L0, strips, cell of L0)`` of region w at approach delta as ``_state``
    computes them (guess: a first guess of the cell); force 0 where it is not in contact
    (``_in_contact``; the other values are then unused)."""
    if not _in_contact(delta, w, wf):
        return 0.0, 1.0, 0.0, 0.0, 0.0, guess
    d = delta - wf[w, HMIN]
    off = wi[w, 2]
    end = off + wi[w, 1] - wi[w, 0]
    k = off + w + _count_below(hs, off, end, d)  # the ramp sums x V[k] - HV[k] of _ramp_sums
    inv_root_B = max(d * cum[0, k] - cum[1, k], _TINY) * 0.75 / (d * math.sqrt(d))
    L0 = wf[w, LOGA0] + 2.0 * math.log(inv_root_B)
    jl = _cell(L0, T, guess)
    eps_y = _interp(jl, L0, T, _EPS_Y)
    ed = max(eps_y * d, 0.0)
    scale = (0.5 * math.pi * E_star) / eps_y
    k = off + w + _count_below(hs, off, end, ed)
    if mode == UNIFORM:
        F0 = _interp(jl, L0, T, _F)
        force = scale * (F0 * _interp(jl, L0, T, _EPS_X)) * (ed * cum[0, k] - cum[1, k])
    elif mode == TAYLOR:
        Q, Q1, Q2 = _interp(jl, L0, T, _QT), _interp(jl, L0, T, _QT1), _interp(jl, L0, T, _QT2)
        s0, s1, s2 = ed * cum[0, k] - cum[1, k], ed * cum[2, k] - cum[3, k], ed * cum[4, k] - cum[5, k]
        force = scale * (Q * s0 + Q1 * s1 + 0.5 * Q2 * s2)
    else:
        force = scale * (_general_sum(ed, L0, jl, off, end, hs, order, c, h_rel, T) * dt)
    strips = math.sqrt(ed) * inv_root_B * (2.0 / dt)
    if wf[w, HAS_HERTZ] != 0.0:
        w_hertz = min(max(2.0 - strips / min_strips, 0.0), 1.0)
        if w_hertz > 0.0:
            force = force + w_hertz * ((d / wf[w, KAPPA]) ** 1.5 - force)
    return force, eps_y, ed, L0, strips, jl


@kernel
def well_forces(delta, mode, wi, wf, hs, cum, order, c, h_rel, dt, min_strips, E_star, T):
    """Force of each region at each approach, (len(delta), n_regions): ``_state(delta)``."""
    nw = wi.shape[0]
    out = np.empty((delta.size, nw))
    cells = np.zeros(nw, dtype=np.int64)  # each region's last cell: the next approach's first guess
    for i in range(delta.size):
        for w in range(nw):
            out[i, w], _, _, _, _, cells[w] = _well_state(delta[i], w, cells[w], mode, wi, wf, hs, cum, order,
                                                          c, h_rel, dt, min_strips, E_star, T)
    return out


@kernel
def peak_and_area(delta, A, mode, wi, wf, hs, cum, order, c, h_rel, dt, min_strips, E_star, T):
    """``(force, max pressure, area)`` of the strips ``_contact_strips`` gives at one approach
    (A: the strips' longitudinal curvatures): a region's own strips in contact, or its
    Hertz-fallback ellipse below min_strips strips."""
    force, p_max, area = 0.0, 0.0, 0.0
    for w in range(wi.shape[0]):
        f, eps_y, ed, L0, strips, jl = _well_state(delta, w, T.shape[1] // 2, mode, wi, wf, hs, cum, order, c,
                                                   h_rel, dt, min_strips, E_star, T)
        force += f
        if not _in_contact(delta, w, wf):
            continue
        well_area = 0.0
        if strips < min_strips and wf[w, HAS_HERTZ] != 0.0:
            p, well_area = _hertz_peak_and_area(f, wf[w, ALPHA], wf[w, M1], wf[w, MAJOR_X] != 0.0)
            p_max = max(p_max, p)
        else:
            shift = wi[w, 2] - wi[w, 0]  # strip i is entry i + shift of the region's arrays
            for i in range(wi[w, 0], wi[w, 1]):
                g = ed - h_rel[i + shift]
                if g > 0.0:
                    L = c[i + shift] + L0
                    jl = _cell(L, T, jl)
                    eps_x, F = _interp(jl, L, T, _EPS_X), _interp(jl, L, T, _F)
                    a = math.sqrt(g / A[i] * eps_x / eps_y)
                    p_max = max(p_max, F * E_star * A[i] * a)
                    well_area += 2.0 * a * dt
        area += well_area
    return force, p_max, area


@kernel
def _hertz_peak_and_area(N, alpha, m1, major_along_x):
    """Peak pressure and area of the Hertz ellipse at force N drawn on ``_FALLBACK_STRIPS`` strips
    (``AnalynContact._hertz_strips`` with ``HertzContact.semi_axes``/``max_pressure``)."""
    cbrt_N = np.cbrt(N)
    major = alpha * cbrt_N
    minor = major * math.sqrt(m1)
    a, b = (major, minor) if major_along_x else (minor, major)
    p0 = 3.0 * cbrt_N / (2.0 * math.pi * alpha**2 * math.sqrt(m1))
    width = 2.0 * b / _FALLBACK_STRIPS
    p_max, area = 0.0, 0.0
    for k in range(_FALLBACK_STRIPS):
        u = -b + (k + 0.5) * width
        shape = math.sqrt(max(1.0 - (u / b) ** 2, 0.0))
        p_max = max(p_max, p0 * shape)
        area += 2.0 * (a * shape) * width
    return p_max, area


# ----------------------------------------------------------------- set-up
@kernel
def _segment_argmin(h, lo, hi):
    """``lo + np.argmin(h[lo:hi])``: the first smallest value."""
    best = lo
    for i in range(lo + 1, hi):
        if h[i] < h[best]:
            best = i
    return best


@kernel
def stable_argsort(a):
    """``np.argsort(a, kind="stable")``: a natural merge sort (runs that do not decrease, and
    strictly decreasing runs reversed, merged pairwise), a few passes over a well's h, which
    falls to its bottom and rises after it (two runs)."""
    n = a.size
    idx = np.empty(n, dtype=np.intp)
    starts = np.empty(n + 1, dtype=np.int64)
    nr = 0
    i = 0
    while i < n:
        starts[nr] = i
        nr += 1
        j = i + 1
        if j < n and a[j] < a[i]:  # strictly decreasing (no ties): reversed, it stays stable
            while j + 1 < n and a[j + 1] < a[j]:
                j += 1
            j += 1
            for k in range(i, j):
                idx[k] = i + j - 1 - k
        else:
            while j < n and a[j] >= a[j - 1]:
                j += 1
            for k in range(i, j):
                idx[k] = k
        i = j
    starts[nr] = n
    buf = np.empty(n, dtype=np.intp)
    while nr > 1:
        new_nr = 0
        for r in range(0, nr, 2):
            lo = starts[r]
            hi = starts[min(r + 2, nr)]
            mid = starts[r + 1] if r + 1 < nr else hi
            p, q, k = lo, mid, lo
            while p < mid and q < hi:
                if a[idx[q]] < a[idx[p]]:  # ties from the left run first: stable
                    buf[k] = idx[q]
                    q += 1
                else:
                    buf[k] = idx[p]
                    p += 1
                k += 1
            while p < mid:
                buf[k] = idx[p]
                p += 1
                k += 1
            while q < hi:
                buf[k] = idx[q]
                q += 1
                k += 1
            starts[new_nr] = lo
            new_nr += 1
        starts[new_nr] = n
        nr = new_nr
        idx, buf = buf, idx
    return idx


@kernel
def find_wells(h, min_prominence):
    """``_find_wells`` as arrays: the wells' bounds (n_wells, 2) and their minima (n_wells,)."""
    n = h.size
    i = _segment_argmin(h, 0, n)
    single = True
    for k in range(n - 1):
        dh = h[k + 1] - h[k]
        if (k < i and dh > 0.0) or (k >= i and dh < 0.0):
            single = False
            break
    if single:
        wi = np.empty((1, 2), dtype=np.int64)
        wi[0, 0], wi[0, 1] = 0, n
        i_min = np.empty(1, dtype=np.int64)
        i_min[0] = i
        return wi, i_min
    # cuts right after each crest: a rise followed (across plateaus) by a fall
    cuts = np.empty(n + 1, dtype=np.int64)
    nc = 0
    prev = 0  # sign of the last non-zero step: 1 rising, -1 falling, 0 none yet
    for k in range(n - 1):
        dh = h[k + 1] - h[k]
        if dh == 0.0:
            continue
        rising = 1 if dh > 0.0 else -1
        if prev == 1 and rising == -1:
            cuts[nc] = k + 1
            nc += 1
        prev = rising
    mins = np.empty(n + 1)
    while True:
        # bounds 0, cuts[:nc], n; segment j is [bound j, bound j+1)
        for j in range(nc + 1):
            lo = 0 if j == 0 else cuts[j - 1]
            hi = n if j == nc else cuts[j]
            m = h[lo]
            for q in range(lo + 1, hi):
                if h[q] < m:
                    m = h[q]
            mins[j] = m
        weakest, weakest_k = np.inf, -1
        for k in range(nc):
            prom = h[cuts[k] - 1] - max(mins[k], mins[k + 1])
            if prom < weakest:
                weakest, weakest_k = prom, k
        if weakest_k < 0 or weakest >= min_prominence:
            break
        for k in range(weakest_k, nc - 1):
            cuts[k] = cuts[k + 1]
        nc -= 1
    wi = np.empty((nc + 1, 2), dtype=np.int64)
    i_min = np.empty(nc + 1, dtype=np.int64)
    for j in range(nc + 1):
        lo = 0 if j == 0 else cuts[j - 1]
        hi = n if j == nc else cuts[j]
        wi[j, 0], wi[j, 1] = lo, hi
        i_min[j] = _segment_argmin(h, lo, hi)
    return wi, i_min


@kernel
def regions(h, wi, i_min):
    """``_regions`` of the wells ``(wi, i_min)`` of :func:`find_wells`: the regions' bounds and
    entry offsets (n_regions, 3: lo, hi, off), minima (n_regions,) and levels (n_regions, 2)."""
    nw = wi.shape[0]
    nr = 2 * nw - 1
    out = np.empty((nr, 3), dtype=np.int64)
    mins = np.empty(nr, dtype=np.int64)
    levels = np.empty((nr, 2))
    for w in range(nw):
        out[w, 0], out[w, 1] = wi[w, 0], wi[w, 1]
        mins[w] = i_min[w]
        levels[w, 0], levels[w, 1] = -np.inf, np.inf
    crests = np.empty(nw - 1)
    for k in range(nw - 1):
        crests[k] = h[wi[k + 1, 0] - 1]
    group = np.arange(nw)
    new = nw
    for k in stable_argsort(crests):  # as sorted(): stable, so ties from the left
        left, right = group[k], group[k + 1]
        lo, hi = out[left, 0], out[right, 1]
        levels[left, 1] = crests[k]
        levels[right, 1] = crests[k]
        out[new, 0], out[new, 1] = lo, hi
        mins[new] = _segment_argmin(h, lo, hi)
        levels[new, 0], levels[new, 1] = crests[k], np.inf
        for j in range(nw):
            if group[j] == left or group[j] == right:
                group[j] = new
        new += 1
    off = 0
    for r in range(nr):
        out[r, 2] = off
        off += out[r, 1] - out[r, 0]
    return out, mins, levels


@kernel
def _quadratic_at(t, h, i, points):
    """``LocalGeometry.lateral_curvature_at_min(i, points)`` (``local._quadratic_coefficient``,
    its sums in the same order)."""
    n = t.size
    half = max(1, points // 2)
    lo = max(0, i - half)
    hi = min(n, lo + 2 * half + 1)
    lo = max(0, hi - (2 * half + 1))
    m = hi - lo
    x = np.empty(m)
    y = np.empty(m)
    for k in range(m):
        x[k] = t[lo + k] - t[i]
        y[k] = h[lo + k] - h[i]
    total = 0.0
    for k in range(m):
        total += x[k]
    mean = total / m
    u = x - mean  # elementwise: the same as the list of differences
    s2, s3 = 0.0, 0.0
    for k in range(m):
        s2 += u[k] * u[k]
    for k in range(m):
        s3 += (u[k] * u[k]) * u[k]
    mean2, c = s2 / m, s3 / s2
    num, den = 0.0, 0.0
    for k in range(m):
        q = u[k] * u[k] - mean2 - c * u[k]
        num += q * y[k]
    for k in range(m):
        q = u[k] * u[k] - mean2 - c * u[k]
        den += q * q
    return num / den


@kernel
def setup(h, t, A, logA, dt, min_prominence, taylor_limit):
    """Everything ``AnalynContact.__init__`` derives from the separation field, in the packed
    layout of the kernels above: ``(mode, wells, wi, i_min, wf, hs, cum, order, c, h_rel, B)``
    with wells (n_wells, 3: lo, hi, i_min), the regions' bounds wi and minima i_min of
    :func:`regions`, wf's HMIN, LOGA0 and LEVEL columns filled (the Hertz ones zero) and B the
    lateral curvature of h at each region's minimum (``lateral_curvature_at_min``). logA is
    ``np.log(A)`` (numpy's logarithm: the same values as the numpy path)."""
    n = h.size
    well_bounds, well_min = find_wells(h, min_prominence)
    nw0 = well_bounds.shape[0]
    wells = np.empty((nw0, 3), dtype=np.int64)
    for w in range(nw0):
        wells[w, 0], wells[w, 1], wells[w, 2] = well_bounds[w, 0], well_bounds[w, 1], well_min[w]
    wi, i_min, levels = regions(h, well_bounds, well_min)
    nw = wi.shape[0]
    total = wi[nw - 1, 2] + wi[nw - 1, 1] - wi[nw - 1, 0]
    wf = np.zeros((nw, N_COLUMNS))
    h_rel = np.empty(total)
    c = np.empty(total)
    uniform = True
    c_max = 0.0
    for w in range(nw):
        hmin, logA0 = h[i_min[w]], logA[i_min[w]]
        wf[w, HMIN], wf[w, LOGA0] = hmin, logA0
        wf[w, LEVEL_LO], wf[w, LEVEL_HI] = levels[w, 0], levels[w, 1]
        shift = wi[w, 2] - wi[w, 0]
        for i in range(wi[w, 0], wi[w, 1]):
            h_rel[i + shift] = h[i] - hmin
            c[i + shift] = logA[i] - logA0
            c_max = max(c_max, abs(c[i + shift]))
            if A[i] != A[0]:
                uniform = False
    mode = UNIFORM if uniform else TAYLOR if c_max <= taylor_limit else GENERAL
    rows = 6 if mode == TAYLOR else 2
    hs = np.empty(total)
    cum = np.empty((rows, total + nw))
    order = np.empty(total if mode == GENERAL else 0, dtype=np.intp)
    for w in range(nw):
        off = wi[w, 2]
        m = wi[w, 1] - wi[w, 0]
        o = stable_argsort(h_rel[off:off + m])  # as _ramp_table's
        if mode == GENERAL:
            order[off:off + m] = o
        base = off + w  # the region's leading 0 column
        for r in range(rows):
            cum[r, base] = 0.0
        for j in range(m):
            i = off + o[j]
            x = h_rel[i]
            hs[off + j] = x
            col = base + j + 1
            cum[0, col] = cum[0, col - 1] + dt
            cum[1, col] = cum[1, col - 1] + dt * x
            if rows == 6:
                v1 = c[i] * dt
                v2 = v1 * c[i]
                cum[2, col] = cum[2, col - 1] + v1
                cum[3, col] = cum[3, col - 1] + v1 * x
                cum[4, col] = cum[4, col - 1] + v2
                cum[5, col] = cum[5, col - 1] + v2 * x
    B = np.empty(nw)
    for w in range(nw):
        B[w] = _quadratic_at(t, h, i_min[w], 5)
    return mode, wells, wi, i_min, wf, hs, cum, order, c, h_rel, B
