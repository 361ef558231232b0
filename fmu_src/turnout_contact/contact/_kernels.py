"""Numba versions of ANALYN's hot loops (see ``accel.py``), used when the kernels are enabled.

The numpy code in ``analyn.py`` is the reference: these kernels evaluate the same
formulas in the same order of operations, per approach and well in plain loops (the
numpy path's cost on these small arrays is call overhead, not arithmetic). Results
agree to rounding (transcendental functions and sums may differ in the last bits).

Data layout (``AnalynContact._kernel_data``): the wells' sorted tables of
``_ramp_table`` concatenated in well order, ``hs`` (n,) and ``cum`` (rows, n + n_wells),
well w's part being ``hs[lo:hi]`` and ``cum[:, lo + w:hi + w + 1]``; ``order`` (n,) the
sorted order within each well (general branch only, else empty); per-well bounds
``wi`` (n_wells, 2) and scalars ``wf`` (n_wells, 7), columns below.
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
#: columns of the per-well scalars wf: bottom of h, log A0, Hertz approach coefficient kappa,
#: has a Hertz fallback (1/0), and the fallback's alpha, m1 and major-along-x (1/0)
HMIN, LOGA0, KAPPA, HAS_HERTZ, ALPHA, M1, MAJOR_X = range(7)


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
def _general_sum(x, L0, jl, lo, hi, hs, order, c, h_rel, T):
    """``_contact_sums`` of the well ``[lo, hi)`` and level x, before its factor dt: the strips
    below x in the well's sorted order, summed in that order (jl: the cell of L0, a first guess)."""
    total = 0.0
    for j in range(lo, lo + _count_below(hs, lo, hi, x)):
        i = order[j] + lo
        L = c[i] + L0
        jl = _cell(L, T, jl)
        total += (x - h_rel[i]) * _interp(jl, L, T, _EPS_X) * _interp(jl, L, T, _F)
    return total


@kernel
def _well_state(delta, w, guess, mode, wi, wf, hs, cum, order, c, h_rel, dt, min_strips, E_star, T):
    """``(force, eps_y, ed, L0, strips, cell of L0)`` of well w at approach delta as ``_state``
    computes them (guess: a first guess of the cell); force 0 at or below the well's bottom (the
    other values are then unused)."""
    d = delta - wf[w, HMIN]
    if not d > 0.0:
        return 0.0, 1.0, 0.0, 0.0, 0.0, guess
    lo, hi = wi[w, 0], wi[w, 1]
    k = lo + w + _count_below(hs, lo, hi, d)  # the ramp sums x V[k] - HV[k] of _ramp_sums
    inv_root_B = max(d * cum[0, k] - cum[1, k], _TINY) * 0.75 / (d * math.sqrt(d))
    L0 = wf[w, LOGA0] + 2.0 * math.log(inv_root_B)
    jl = _cell(L0, T, guess)
    eps_y = _interp(jl, L0, T, _EPS_Y)
    ed = max(eps_y * d, 0.0)
    scale = (0.5 * math.pi * E_star) / eps_y
    k = lo + w + _count_below(hs, lo, hi, ed)
    if mode == UNIFORM:
        F0 = _interp(jl, L0, T, _F)
        force = scale * (F0 * _interp(jl, L0, T, _EPS_X)) * (ed * cum[0, k] - cum[1, k])
    elif mode == TAYLOR:
        Q, Q1, Q2 = _interp(jl, L0, T, _QT), _interp(jl, L0, T, _QT1), _interp(jl, L0, T, _QT2)
        s0, s1, s2 = ed * cum[0, k] - cum[1, k], ed * cum[2, k] - cum[3, k], ed * cum[4, k] - cum[5, k]
        force = scale * (Q * s0 + Q1 * s1 + 0.5 * Q2 * s2)
    else:
        force = scale * (_general_sum(ed, L0, jl, lo, hi, hs, order, c, h_rel, T) * dt)
    strips = math.sqrt(ed) * inv_root_B * (2.0 / dt)
    if wf[w, HAS_HERTZ] != 0.0:
        w_hertz = min(max(2.0 - strips / min_strips, 0.0), 1.0)
        if w_hertz > 0.0:
            force = force + w_hertz * ((d / wf[w, KAPPA]) ** 1.5 - force)
    return force, eps_y, ed, L0, strips, jl


@kernel
def well_forces(delta, mode, wi, wf, hs, cum, order, c, h_rel, dt, min_strips, E_star, T):
    """Force of each well at each approach, (len(delta), n_wells): ``_state(delta)``."""
    nw = wi.shape[0]
    out = np.empty((delta.size, nw))
    cells = np.zeros(nw, dtype=np.int64)  # each well's last cell: the next approach's first guess
    for i in range(delta.size):
        for w in range(nw):
            out[i, w], _, _, _, _, cells[w] = _well_state(delta[i], w, cells[w], mode, wi, wf, hs, cum, order,
                                                          c, h_rel, dt, min_strips, E_star, T)
    return out


@kernel
def peak_and_area(delta, A, mode, wi, wf, hs, cum, order, c, h_rel, dt, min_strips, E_star, T):
    """``(force, max pressure, area)`` of the strips ``_contact_strips`` gives at one approach
    (A: the strips' longitudinal curvatures): a well's own strips in contact, or its
    Hertz-fallback ellipse below min_strips strips."""
    force, p_max, area = 0.0, 0.0, 0.0
    for w in range(wi.shape[0]):
        f, eps_y, ed, L0, strips, jl = _well_state(delta, w, T.shape[1] // 2, mode, wi, wf, hs, cum, order, c,
                                                   h_rel, dt, min_strips, E_star, T)
        force += f
        if not delta - wf[w, HMIN] > 0.0:
            continue
        well_area = 0.0
        if strips < min_strips and wf[w, HAS_HERTZ] != 0.0:
            p, well_area = _hertz_peak_and_area(f, wf[w, ALPHA], wf[w, M1], wf[w, MAJOR_X] != 0.0)
            p_max = max(p_max, p)
        else:
            for i in range(wi[w, 0], wi[w, 1]):
                g = ed - h_rel[i]
                if g > 0.0:
                    L = c[i] + L0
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
