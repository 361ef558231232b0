"""Numba versions of ANALYN's hot loops (see ``accel.py``), used when the kernels are enabled.

The numpy code in ``analyn.py`` is the reference: these kernels evaluate the same
formulas in the same order of operations, per approach and well in plain loops (the
numpy path's cost on these small arrays is call overhead, not arithmetic). Results
agree to rounding (square roots and sums may differ in the last bits).

Data layout (``AnalynContact._kernel_data``): the regions' (``AnalynContact.regions``)
strips one after the other, region w's ``m = hi - lo`` strips ``lo..hi-1`` at entries
``off..off+m-1`` (``wi[w]``: lo, hi, off, and the tree of ``_regions``: parent, left and right
region; one region: all strips, off 0) of ``u`` (the strips' ``g / eps_y``) and of its
sorted table of ``_ramp_table``, ``hs`` (total,) and ``cum`` (4, total + n_regions), region
w's part being ``hs[off:off + m]`` and ``cum[:, off + w:off + m + w + 1]``; per strip
(n,) ``eps_x``, ``F`` and ``A`` (``strip_factors``); per-region scalars ``wf``
(n_regions, N_COLUMNS), columns below.
"""
from __future__ import annotations

import math

import numpy as np

from ..accel import kernel
from .analyn import _FALLBACK_STRIPS, _TINY, floored_curvature, lateral_curvature_scale, log_curvature_ratio

_curvature_scale = kernel(lateral_curvature_scale)
_floored = kernel(floored_curvature)
_log_ratio = kernel(log_curvature_ratio)

#: columns of the per-region scalars wf: bottom of h, the Hertz fallback's approach coefficient
#: kappa, has a Hertz fallback (1/0), the fallback's alpha, m1 and major-along-x (1/0), and the
#: crest and flood depth of a union's merge (``_regions``)
HMIN, KAPPA, HAS_HERTZ, ALPHA, M1, MAJOR_X, CREST, MERGE_DEPTH = range(8)
N_COLUMNS = 8
#: columns of the per-region integers wi: strips lo..hi-1, entry offset, the union it goes into,
#: the two regions a union is made of (-1: none)
LO, HI, OFF, PARENT, LEFT, RIGHT = range(6)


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
def _well_state(delta, w, wi, wf, hs, cum, dt, min_strips, E_star):
    """``(force, d, strips)`` of region w at approach delta as ``_state`` computes them, its own
    force (before its weight); force 0 at or below the region's bottom (the others then unused)."""
    d = delta - wf[w, HMIN]
    if not d > 0.0:
        return 0.0, 0.0, 0.0
    off = wi[w, OFF]
    end = off + wi[w, HI] - wi[w, LO]
    k = off + w + _count_below(hs, off, end, d)  # the ramp sums d V[k] - UV[k] of _ramp_sums
    force = (0.5 * math.pi * E_star) * (d * cum[0, k] - cum[1, k])
    strips = (d * cum[2, k] - cum[3, k]) * 1.5 / (max(d, _TINY) * dt)
    if wf[w, HAS_HERTZ] != 0.0:
        w_hertz = min(max(2.0 - strips / min_strips, 0.0), 1.0)
        if w_hertz > 0.0:
            force = force + w_hertz * ((d / wf[w, KAPPA]) ** 1.5 - force)
    return force, d, strips


@kernel
def well_forces(delta, wi, wf, hs, cum, u, eps_x, F, A, dt, min_strips, E_star):
    """Weighted force of each region at each approach, (len(delta), n_regions): ``_state(delta)``."""
    nw = wi.shape[0]
    out = np.empty((delta.size, nw))
    weight, merged = np.empty(nw), np.empty(nw)
    for i in range(delta.size):
        if nw > 1:
            _weights(delta[i], wi, wf, weight, merged)
        for w in range(nw):
            out[i, w] = _well_state(delta[i], w, wi, wf, hs, cum, dt, min_strips, E_star)[0]
            if nw > 1:
                out[i, w] = out[i, w] * weight[w]
    return out


@kernel
def law_force23(delta, wi, wf, hs, cum, u, eps_x, F, A, dt, min_strips, E_star):
    """``load_sharing.force23_table(AnalynContact.force(delta))`` in one call: at the increasing
    approaches delta, the running maximum of the force (floored at 0) to the power 2/3, the
    table of a ``ForceLaw``. The regions' shares are added left to right, as numpy's sum does."""
    f = well_forces(delta, wi, wf, hs, cum, u, eps_x, F, A, dt, min_strips, E_star)
    out = np.empty(delta.size)
    top = 0.0
    for i in range(delta.size):
        N = f[i, 0]
        for w in range(1, f.shape[1]):
            N = N + f[i, w]
        top = max(top, N)  # (0 at first: the floor at 0 of force23_table)
        out[i] = top ** (2.0 / 3.0)
    return out


@kernel
def _region_peak_and_area(delta, w, wi, wf, hs, cum, u, eps_x, F, A, dt, min_strips, E_star):
    """``(force, max pressure, area)`` of region w alone at one approach (its own force, before
    its weight): its strips in contact, or its Hertz-fallback ellipse below min_strips strips,
    the two blended up to 2 min_strips as the force is."""
    f, d, strips = _well_state(delta, w, wi, wf, hs, cum, dt, min_strips, E_star)
    if not d > 0.0:
        return f, 0.0, 0.0
    if strips < min_strips and wf[w, HAS_HERTZ] != 0.0:
        p_max, area = _hertz_peak_and_area(f, wf[w, ALPHA], wf[w, M1], wf[w, MAJOR_X] != 0.0)
        return f, p_max, area
    p_max, area = 0.0, 0.0
    shift = wi[w, OFF] - wi[w, LO]  # strip i is entry i + shift of the region's arrays
    for i in range(wi[w, LO], wi[w, HI]):
        d_loc = d - u[i + shift]
        if d_loc > 0.0:
            a = math.sqrt(eps_x[i] * d_loc / A[i])
            p_max = max(p_max, F[i] * E_star * A[i] * a)
            area += 2.0 * a * dt
    if wf[w, HAS_HERTZ] != 0.0:  # Hertz blend zone: blended as the force is
        w_hertz = min(max(2.0 - strips / min_strips, 0.0), 1.0)
        if w_hertz > 0.0:
            p_h, area_h = _hertz_peak_and_area(f, wf[w, ALPHA], wf[w, M1], wf[w, MAJOR_X] != 0.0)
            p_max = w_hertz * p_h + (1.0 - w_hertz) * p_max
            area = w_hertz * area_h + (1.0 - w_hertz) * area
    return f, p_max, area


@kernel
def peak_and_area(delta, wi, wf, hs, cum, u, eps_x, F, A, dt, min_strips, E_star):
    """``(force, max pressure, area)`` of the strips ``_contact_strips`` gives at one approach,
    each region's by :func:`_region_peak_and_area`; several regions blended by their weights,
    as ``AnalynContact.peak_and_area`` blends them."""
    nw = wi.shape[0]
    if nw == 1:
        return _region_peak_and_area(delta, 0, wi, wf, hs, cum, u, eps_x, F, A, dt, min_strips, E_star)
    weight, merged = np.empty(nw), np.empty(nw)
    _weights(delta, wi, wf, weight, merged)
    force, area = 0.0, 0.0
    peak = np.zeros(nw)
    for w in range(nw):
        f, p_max, well_area = _region_peak_and_area(delta, w, wi, wf, hs, cum, u, eps_x, F, A, dt, min_strips,
                                                    E_star)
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
def setup(h, eps_y, q, t, dt, min_prominence, merge_ratio):
    """Everything ``AnalynContact.__init__`` derives from the separation field and the strips'
    factors (eps_y, ``q = eps_x F``), in the packed layout of the kernels above:
    ``(wells, wi, i_min, wf, hs, cum, u, B)`` with wells (n_wells, 3: lo, hi, i_min), the
    regions' integers wi and minima i_min of :func:`regions`, wf's HMIN, CREST and MERGE_DEPTH
    filled (the Hertz ones zero) and B the lateral curvature of h at each region's minimum
    (``lateral_curvature_at_min``)."""
    well_bounds, well_min = find_wells(h, min_prominence)
    nw0 = well_bounds.shape[0]
    wells = np.empty((nw0, 3), dtype=np.int64)
    for w in range(nw0):
        wells[w, 0], wells[w, 1], wells[w, 2] = well_bounds[w, 0], well_bounds[w, 1], well_min[w]
    wi, i_min, crest, depth = regions(h, well_bounds, well_min, merge_ratio)
    nw = wi.shape[0]
    total = wi[nw - 1, OFF] + wi[nw - 1, HI] - wi[nw - 1, LO]
    wf = np.zeros((nw, N_COLUMNS))
    u = np.empty(total)
    for w in range(nw):
        hmin = h[i_min[w]]
        wf[w, HMIN] = hmin
        wf[w, CREST], wf[w, MERGE_DEPTH] = crest[w], depth[w]
        shift = wi[w, OFF] - wi[w, LO]
        for i in range(wi[w, LO], wi[w, HI]):
            u[i + shift] = (h[i] - hmin) / eps_y[i]
    hs = np.empty(total)
    cum = np.empty((4, total + nw))
    for w in range(nw):
        off = wi[w, OFF]
        lo = wi[w, LO]
        m = wi[w, HI] - lo
        o = stable_argsort(u[off:off + m])  # as _ramp_table's
        base = off + w  # the region's leading 0 column
        for r in range(4):
            cum[r, base] = 0.0
        for j in range(m):
            x = u[off + o[j]]
            hs[off + j] = x
            col = base + j + 1
            v = q[lo + o[j]] * dt
            cum[0, col] = cum[0, col - 1] + v
            cum[1, col] = cum[1, col - 1] + v * x
            cum[2, col] = cum[2, col - 1] + dt
            cum[3, col] = cum[3, col - 1] + dt * x
    B = np.empty(nw)
    for w in range(nw):
        B[w] = _quadratic_at(t, h, i_min[w], 5)
    return wells, wi, i_min, wf, hs, cum, u, B


@kernel
def strip_factors(h, A, dt, step, table_L, table):
    """``analyn.strip_factors``: ``(A, eps_x, eps_y, F)`` per strip, the lateral curvature the
    second difference of h over ``step`` strips (``analyn.curvature_step``), the shape factors
    interpolated in ``hertz.shape_factor_table``'s ``(table_L, table)``."""
    n = h.size
    s = step
    B = np.empty(n)
    for i in range(s, n - s):
        B[i] = h[i + s] - 2.0 * h[i]
        B[i] += h[i - s]
    for i in range(s):
        B[i] = B[s]
    for i in range(n - s, n):
        B[i] = B[n - s - 1]
    scale = _curvature_scale(s, dt)
    A_out = np.empty(n)
    L = np.empty(n)
    for i in range(n):
        A_out[i] = _floored(A[i])
        L[i] = _log_ratio(A_out[i], B[i] * scale)
    rows = _interp_rows(L, table_L, table)
    return A_out, rows[0], rows[1], rows[2]


@kernel
def _interp_rows(x, xp, table):
    """``np.interp(x, xp, row)`` for each row of ``table`` (numpy's formula and end values), one
    search per query for all rows, starting from the previous query's cell (neighbouring strips
    have close curvature ratios)."""
    n = xp.size
    nr = table.shape[0]
    out = np.empty((nr, x.size))
    a = 0
    for i in range(x.size):
        v = x[i]
        if v != v:
            for r in range(nr):
                out[r, i] = v
            continue
        if v < xp[0]:
            for r in range(nr):
                out[r, i] = table[r, 0]
            continue
        if v >= xp[n - 1]:
            for r in range(nr):
                out[r, i] = table[r, n - 1]
            continue
        # a cell [a, b) with xp[a] <= v < xp[b], galloping out from the previous one
        b = a + 1
        if xp[a] <= v:
            step = 1
            while b < n - 1 and xp[b] <= v:
                a = b
                b = min(b + step, n - 1)
                step *= 2
        else:
            step = 1
            b = a
            a = max(a - step, 0)
            while a > 0 and xp[a] > v:
                b = a
                step *= 2
                a = max(a - step, 0)
        while b - a > 1:
            mid = (a + b) >> 1
            if xp[mid] <= v:
                a = mid
            else:
                b = mid
        for r in range(nr):
            if xp[a] == v:
                out[r, i] = table[r, a]
            else:
                out[r, i] = (table[r, a + 1] - table[r, a]) / (xp[a + 1] - xp[a]) * (v - xp[a]) + table[r, a]
    return out


@kernel
def setup_field(h, A, t, dt, step, table_L, table, min_prominence, merge_ratio):
    """:func:`strip_factors` and :func:`setup` in one call (what ``AnalynContact`` derives from its
    separation field): ``(A, eps_x, eps_y, F, wells, wi, i_min, wf, hs, cum, u, B)``."""
    A_f, eps_x, eps_y, F = strip_factors(h, A, dt, step, table_L, table)
    q = eps_x * F
    wells, wi, i_min, wf, hs, cum, u, B = setup(h, eps_y, q, t, dt, min_prominence, merge_ratio)
    return A_f, eps_x, eps_y, F, wells, wi, i_min, wf, hs, cum, u, B
