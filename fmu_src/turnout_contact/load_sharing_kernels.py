"""Numba form of ``share_load``'s root find (used when ``accel.enabled()``).

``load_sharing.share_load`` is the reference: ``_closure_scale``, the bracket of ``_bracket``, scipy's
``brentq`` (scipy/optimize/Zeros/brentq.c, step for step) on the same P^(2/3)
residual, the convergence check and the forces at the root, each law evaluated
as ``ForceLaw.vertical_force_scalar`` does, in the same order of operations. The
root is the same up to the last bits of ``pow``.

Data layout: the laws' tables concatenated, ``a`` the normal approaches and ``f``
N^(2/3), law i's part ``[start, start + size)``; ``size`` is 0 for a law not built
yet. ``info`` (n_laws, 5) holds each law's gap, cos(gamma), moves-with-the-stock-rail
(1/0), start and size, columns ``GAP`` to ``SIZE``. The root find stops with ``NEED``
when it reaches an unbuilt law's closure: the caller builds it and starts again
(the path to that point does not depend on laws not reached yet), so exactly the
laws the Python path would build get built.

The root find's rules (probe closure, bracket limit, brentq's tolerances and iteration limit,
the closure-scale and tolerance formulas) live in ``load_sharing`` and are imported from
there. numba's on-disk cache is keyed on this file alone (imported constants are frozen into
the cached code): after changing a rule there, clear ``__pycache__`` (or touch this file)
before the kernel-vs-numpy tests.
"""
from __future__ import annotations

import math

from .accel import kernel
from .load_sharing import BRENTQ_MAXITER, BRENTQ_RTOL, MAX_BRACKET_STEP_MM, SCALE_PROBE_MM, root_xtol, scale_from_probe

GAP, COS, MOVING, START, SIZE = range(5)
#: statuses: a root; law ``need`` must be built first; no root here (the Python path raises)
OK, NEED, FAIL = 0, 1, 2

_scale_from_probe = kernel(scale_from_probe)
_root_xtol = kernel(root_xtol)


@kernel
def _normal(a, f, start, size, d):
    """``ForceLaw.normal_force_scalar(d)``; -1 where the table cannot tell (not built,
    or a zero-width last segment, which the Python path divides by)."""
    if d <= 0.0:
        return 0.0
    if size < 2:
        return -1.0
    i, j = 0, size
    while i < j:  # bisect.bisect_right
        m = (i + j) // 2
        if d < a[start + m]:
            j = m
        else:
            i = m + 1
    k = min(i, size - 1)
    km = k - 1 if k > 0 else size - 1  # Python's f[-1] when d is below the table
    k += start
    km += start
    width = a[k] - a[km]
    if width == 0.0:
        return -1.0
    f23 = f[km] + (f[k] - f[km]) * (d - a[km]) / width
    return f23 ** 1.5 if f23 > 0.0 else 0.0


#: a force law's normal force at one approach, as the contact table's cell kernels read it
normal_at = _normal


@kernel
def _law_normal(info, i, a, f, x):
    """``(N, cos)`` of law i at closure ``x - gap`` (``vertical_force_scalar`` is ``cos * N``)."""
    c = info[i, COS]
    return _normal(a, f, int(info[i, START]), int(info[i, SIZE]), (x - info[i, GAP]) * c), c


@kernel
def _forces(x, K, info, a, f):
    """``share_load``'s ``forces(x)``: ``(p_m, p_f, w, d, law)``, ``law`` >= 0 the first
    law that could not be evaluated (then the rest is meaningless)."""
    p_m = 0.0
    for i in range(info.shape[0]):
        if info[i, MOVING] != 0.0:
            nf, c = _law_normal(info, i, a, f, x)
            if nf < 0.0:
                return 0.0, 0.0, 0.0, 0.0, i
            p_m += c * nf
    w = p_m / K if K != 0.0 else 0.0
    d = x + w
    p_f = 0.0
    for i in range(info.shape[0]):
        if info[i, MOVING] == 0.0:
            nf, c = _law_normal(info, i, a, f, d)
            if nf < 0.0:
                return 0.0, 0.0, 0.0, 0.0, i
            p_f += c * nf
    return p_m, p_f, w, d, -1


@kernel
def _residual23(x, q23, K, info, a, f):
    p_m, p_f, _, _, law = _forces(x, K, info, a, f)
    return (p_m + p_f) ** (2.0 / 3.0) - q23, law


@kernel
def _signbit(v):
    return math.copysign(1.0, v) < 0.0


@kernel
def _brentq(xa, xb, xtol, rtol, q23, K, info, a, f):
    """scipy's brentq on ``_residual23``: ``(status, root, law)``."""
    xpre, xcur = xa, xb
    xblk = fblk = spre = scur = 0.0
    fpre, law = _residual23(xpre, q23, K, info, a, f)
    if law >= 0:
        return NEED, 0.0, law
    fcur, law = _residual23(xcur, q23, K, info, a, f)
    if law >= 0:
        return NEED, 0.0, law
    if math.isnan(fpre) or math.isnan(fcur):  # scipy's wrapper raises
        return FAIL, 0.0, -1
    if fpre == 0.0:
        return OK, xpre, -1
    if fcur == 0.0:
        return OK, xcur, -1
    if _signbit(fpre) == _signbit(fcur):
        return FAIL, 0.0, -1
    for _ in range(BRENTQ_MAXITER):
        if fpre != 0.0 and fcur != 0.0 and _signbit(fpre) != _signbit(fcur):
            xblk = xpre
            fblk = fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre = xcur
            xcur = xblk
            xblk = xpre
            fpre = fcur
            fcur = fblk
            fblk = fpre
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return OK, xcur, -1
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:  # interpolate
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:  # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):  # good short step
                spre = scur
                scur = stry
            else:
                spre = sbis
                scur = sbis
        else:
            spre = sbis
            scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0.0 else -delta
        fcur, law = _residual23(xcur, q23, K, info, a, f)
        if law >= 0:
            return NEED, 0.0, law
        if math.isnan(fcur):
            return FAIL, 0.0, -1
    return FAIL, xcur, -1  # scipy raises RuntimeError


@kernel
def _x0_and_scale(load, info, a, f):
    """``(x0, scale, law)``: the smallest gap and ``_closure_scale``; ``law`` >= 0 the
    first-touching law if it must be built first, NaN ``x0`` for a NaN gap."""
    first = 0
    for i in range(info.shape[0]):
        if math.isnan(info[i, GAP]):
            return math.nan, 0.0, -1
        if info[i, GAP] < info[first, GAP]:
            first = i
    x0 = info[first, GAP]
    c = info[first, COS]
    nf = _normal(a, f, int(info[first, START]), int(info[first, SIZE]), SCALE_PROBE_MM * c)
    if nf < 0.0:
        return x0, 0.0, first
    return x0, _scale_from_probe(c * nf, load), -1


@kernel
def share(load, K, rel_tol, info, a, f, out):
    """``share_load`` for a load > 0: ``(status, x, w, d, law)``; on ``OK`` also each law's
    vertical closure and normal force in ``out[0]`` and ``out[1]``."""
    x0, scale, law = _x0_and_scale(load, info, a, f)
    if law >= 0:
        return NEED, 0.0, 0.0, 0.0, law
    if math.isnan(x0):
        return FAIL, 0.0, 0.0, 0.0, -1
    q23 = load ** (2.0 / 3.0)
    xtol = _root_xtol(scale)
    # _bracket
    lo = hi = x0
    step = scale
    found = False
    while step < MAX_BRACKET_STEP_MM:
        hi = x0 + step
        r, law = _residual23(hi, q23, K, info, a, f)
        if law >= 0:
            return NEED, 0.0, 0.0, 0.0, law
        if r >= 0.0:
            found = True
            break
        lo = hi
        step = 2.0 * step
    if not found:
        return FAIL, 0.0, 0.0, 0.0, -1
    status, x, law = _brentq(lo, hi, xtol, BRENTQ_RTOL, q23, K, info, a, f)
    if status != OK:
        return status, 0.0, 0.0, 0.0, law
    p_m, p_f, w, d, law = _forces(x, K, info, a, f)
    if law >= 0:
        return NEED, 0.0, 0.0, 0.0, law
    if abs(p_m + p_f - load) > rel_tol * load:
        return FAIL, 0.0, 0.0, 0.0, -1
    # shared_contact, per law
    for i in range(info.shape[0]):
        c = (x if info[i, MOVING] != 0.0 else d) - info[i, GAP]
        out[0, i] = c
        out[1, i] = _normal(a, f, int(info[i, START]), int(info[i, SIZE]), max(c * info[i, COS], 0.0))
    return OK, x, w, d, -1
