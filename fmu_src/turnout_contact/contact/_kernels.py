"""Numba versions of ANALYN's hot loops (see ``accel.py``), used when the kernels are enabled.

The numpy code in ``analyn.py`` is the reference: these kernels evaluate the same
formulas in the same order of operations, per approach and well in plain loops (the
numpy path's cost on these small arrays is call overhead, not arithmetic). Results
agree to rounding (transcendental functions and sums may differ in the last bits).

Data layout (``AnalynContact._kernel_data``): the regions' (``AnalynContact.regions``)
strips one after the other, region w's ``m = hi - lo`` strips ``lo..hi-1`` at entries
``off..off+m-1`` (``wi[w]``: lo, hi, off, and the tree of ``_regions``: parent, left and right
region; one region: all strips, off 0) of ``h_rel``, ``c``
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
#: has a Hertz fallback (1/0), the fallback's alpha, m1 and major-along-x (1/0), and the crest
#: and flood depth of a union's merge (``_regions``)
HMIN, LOGA0, KAPPA, HAS_HERTZ, ALPHA, M1, MAJOR_X, CREST, MERGE_DEPTH = range(9)
N_COLUMNS = 9
#: columns of the per-region integers wi: strips lo..hi-1, entry offset, the union it goes into,
#: the two regions a union is made of (-1: none)
LO, HI, OFF, PARENT, LEFT, RIGHT = range(6)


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
def _weights(delta, wi, wf, weight, merged):
    """``AnalynContact._weights`` at one approach, into ``weight`` and ``merged`` (n_regions,)."""
    nr = wi.shape[0]
    for r in range(nr):
        if wi[r, LEFT] < 0:
            merged[r] = 1.0
        else:
            x = (delta - wf[r, CREST]) / max(wf[r, MERGE_DEPTH], _TINY)
            merged[r] = min(max(x, 0.0), 1.0)
    for r in range(nr - 1, -1, -1):  # weight holds the product over the unions above, first
        up = wi[r, PARENT]
        weight[r] = 1.0 if up < 0 else weight[up] * (1.0 - merged[up])
    for r in range(nr):
        weight[r] = merged[r] * weight[r]


@kernel
def _well_state(delta, w, guess, mode, wi, wf, hs, cum, order, c, h_rel, dt, min_strips, E_star, T):
    """``(force, eps_y, ed, L0, strips, cell of L0)`` of region w at approach delta as ``_state``
    computes them (guess: a first guess of the cell), its own force (before its weight); force 0
    at or below the region's bottom (the other values are then unused)."""
    d = delta - wf[w, HMIN]
    if not d > 0.0:
        return 0.0, 1.0, 0.0, 0.0, 0.0, guess
    off = wi[w, OFF]
    end = off + wi[w, HI] - wi[w, LO]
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
    """Weighted force of each region at each approach, (len(delta), n_regions): ``_state(delta)``."""
    nw = wi.shape[0]
    out = np.empty((delta.size, nw))
    cells = np.zeros(nw, dtype=np.int64)  # each region's last cell: the next approach's first guess
    weight, merged = np.empty(nw), np.empty(nw)
    for i in range(delta.size):
        if nw > 1:
            _weights(delta[i], wi, wf, weight, merged)
        for w in range(nw):
            out[i, w], _, _, _, _, cells[w] = _well_state(delta[i], w, cells[w], mode, wi, wf, hs, cum, order,
                                                          c, h_rel, dt, min_strips, E_star, T)
            if nw > 1:
                out[i, w] = out[i, w] * weight[w]
    return out


@kernel
def _region_peak_and_area(delta, w, A, mode, wi, wf, hs, cum, order, c, h_rel, dt, min_strips, E_star, T):
    """``(force, max pressure, area)`` of region w alone at one approach (its own force, before
    its weight): its strips in contact, or its Hertz-fallback ellipse below min_strips strips,
    the two blended up to 2 min_strips as the force is."""
    f, eps_y, ed, L0, strips, jl = _well_state(delta, w, T.shape[1] // 2, mode, wi, wf, hs, cum, order, c,
                                               h_rel, dt, min_strips, E_star, T)
    if not delta - wf[w, HMIN] > 0.0:
        return f, 0.0, 0.0
    if strips < min_strips and wf[w, HAS_HERTZ] != 0.0:
        p_max, area = _hertz_peak_and_area(f, wf[w, ALPHA], wf[w, M1], wf[w, MAJOR_X] != 0.0)
        return f, p_max, area
    p_max, area = 0.0, 0.0
    shift = wi[w, OFF] - wi[w, LO]  # strip i is entry i + shift of the region's arrays
    for i in range(wi[w, LO], wi[w, HI]):
        g = ed - h_rel[i + shift]
        if g > 0.0:
            L = c[i + shift] + L0
            jl = _cell(L, T, jl)
            eps_x, F = _interp(jl, L, T, _EPS_X), _interp(jl, L, T, _F)
            a = math.sqrt(g / A[i] * eps_x / eps_y)
            p_max = max(p_max, F * E_star * A[i] * a)
            area += 2.0 * a * dt
    if wf[w, HAS_HERTZ] != 0.0:  # Hertz blend zone: blended as the force is
        w_hertz = min(max(2.0 - strips / min_strips, 0.0), 1.0)
        if w_hertz > 0.0:
            p_h, area_h = _hertz_peak_and_area(f, wf[w, ALPHA], wf[w, M1], wf[w, MAJOR_X] != 0.0)
            p_max = w_hertz * p_h + (1.0 - w_hertz) * p_max
            area = w_hertz * area_h + (1.0 - w_hertz) * area
    return f, p_max, area


@kernel
def peak_and_area(delta, A, mode, wi, wf, hs, cum, order, c, h_rel, dt, min_strips, E_star, T):
    """``(force, max pressure, area)`` of the strips ``_contact_strips`` gives at one approach
    (A: the strips' longitudinal curvatures), each region's by :func:`_region_peak_and_area`;
    several regions blended by their weights, as ``AnalynContact.peak_and_area`` blends them."""
    nw = wi.shape[0]
    if nw == 1:
        return _region_peak_and_area(delta, 0, A, mode, wi, wf, hs, cum, order, c, h_rel, dt, min_strips,
                                     E_star, T)
    weight, merged = np.empty(nw), np.empty(nw)
    _weights(delta, wi, wf, weight, merged)
    force, area = 0.0, 0.0
    peak = np.zeros(nw)
    for w in range(nw):
        f, p_max, well_area = _region_peak_and_area(delta, w, A, mode, wi, wf, hs, cum, order, c, h_rel, dt,
                                                    min_strips, E_star, T)
        if weight[w] > 0.0:  # (the numpy path leaves the regions without weight out)
            peak[w] = p_max
            area += well_area * weight[w]
        force += f * weight[w]
        left, right = wi[w, LEFT], wi[w, RIGHT]
        if left >= 0:
            m = merged[w]
            peak[w] = m * peak[w] + (1.0 - m) * max(peak[left], peak[right])
    return force, peak[nw - 1], area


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
def regions(h, wells, i_min, ratio):
    """``_regions`` of the wells ``(wells, i_min)`` of :func:`find_wells`: the regions' integers
    (n_regions, 6: lo, hi, off, parent, left, right; off the entry offset of the kernels'
    layout), minima (n_regions,), crests and merge depths (n_regions,)."""
    nw = wells.shape[0]
    nr = 2 * nw - 1
    out = np.full((nr, 6), -1, dtype=np.int64)
    mins = np.empty(nr, dtype=np.int64)
    crest = np.full(nr, -np.inf)
    depth = np.zeros(nr)
    for w in range(nw):
        out[w, LO], out[w, HI] = wells[w, 0], wells[w, 1]
        mins[w] = i_min[w]
    crests = np.empty(nw - 1)
    for k in range(nw - 1):
        crests[k] = h[wells[k + 1, 0] - 1]
    group = np.arange(nw)
    new = nw
    for k in stable_argsort(crests):  # as sorted(): stable, so ties from the left
        left, right = group[k], group[k + 1]
        lo, hi = out[left, LO], out[right, HI]
        out[new, LO], out[new, HI] = lo, hi
        out[new, LEFT], out[new, RIGHT] = left, right
        out[left, PARENT] = new
        out[right, PARENT] = new
        mins[new] = _segment_argmin(h, lo, hi)
        crest[new] = crests[k]
        depth[new] = ratio * (crests[k] - max(h[mins[left]], h[mins[right]]))
        for j in range(nw):
            if group[j] == left or group[j] == right:
                group[j] = new
        new += 1
    off = 0
    for r in range(nr):
        out[r, OFF] = off
        off += out[r, HI] - out[r, LO]
    return out, mins, crest, depth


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
def setup(h, t, A, logA, dt, min_prominence, taylor_limit, merge_ratio):
    """Everything ``AnalynContact.__init__`` derives from the separation field, in the packed
    layout of the kernels above: ``(mode, wells, wi, i_min, wf, hs, cum, order, c, h_rel, B)``
    with wells (n_wells, 3: lo, hi, i_min), the regions' integers wi and minima i_min of
    :func:`regions`, wf's HMIN, LOGA0, CREST and MERGE_DEPTH filled (the Hertz ones zero) and B the
    lateral curvature of h at each region's minimum (``lateral_curvature_at_min``). logA is
    ``np.log(A)`` (numpy's logarithm: the same values as the numpy path)."""
    n = h.size
    well_bounds, well_min = find_wells(h, min_prominence)
    nw0 = well_bounds.shape[0]
    wells = np.empty((nw0, 3), dtype=np.int64)
    for w in range(nw0):
        wells[w, 0], wells[w, 1], wells[w, 2] = well_bounds[w, 0], well_bounds[w, 1], well_min[w]
    wi, i_min, crest, depth = regions(h, well_bounds, well_min, merge_ratio)
    nw = wi.shape[0]
    total = wi[nw - 1, OFF] + wi[nw - 1, HI] - wi[nw - 1, LO]
    wf = np.zeros((nw, N_COLUMNS))
    h_rel = np.empty(total)
    c = np.empty(total)
    uniform = True
    c_max = 0.0
    for w in range(nw):
        hmin, logA0 = h[i_min[w]], logA[i_min[w]]
        wf[w, HMIN], wf[w, LOGA0] = hmin, logA0
        wf[w, CREST], wf[w, MERGE_DEPTH] = crest[w], depth[w]
        shift = wi[w, OFF] - wi[w, LO]
        for i in range(wi[w, LO], wi[w, HI]):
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
        off = wi[w, OFF]
        m = wi[w, HI] - wi[w, LO]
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
