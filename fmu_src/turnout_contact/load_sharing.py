"""Which candidate points actually touch, and how the wheel load is shared.

METHOD.md sections 3 and 6. Under load the wheel moves down by ``D`` from its
rigid position. A candidate on the switch rail closes by ``D - g``; one on the
stock rail by ``D - g - w``, where ``w = P_stock / K`` is the stock rail's own
deflection on its pad (relative motion considered) or zero (relative motion
ignored: both rails move together). Its vertical force follows from its
non-linear force-approach law. Equilibrium: the forces add up to the load ``Q``.

All candidates on one rail share that rail's deflection. Writing
``x = D - w`` (the closure measured on the deflected stock rail) makes the stock
force an explicit increasing function of ``x``, hence ``w`` and ``D`` too, and
the total force a monotone function of the single unknown ``x``: one bracketed
scalar root find (Brent) solves the problem. The actual-contact conditions of
the paper (equations 4-5) are the sign of each candidate's closure at the root.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from . import accel
from .errors import LoadSharingError
from .contact.normal_models import DEFAULT_NORMAL_MODEL, normal_contact
from .contact.patch import ContactPatch
from .geometry.candidates import CandidatePoint

#: normal approaches (mm) at which each force-approach law is tabulated
_LAW_APPROACH_MM = np.concatenate(([0.0], np.geomspace(1e-5, 1.0, 60)))
#: the same approaches as plain floats (every built law's ``_a``: the scalar path's)
_LAW_APPROACH_TUPLE = tuple(_LAW_APPROACH_MM.tolist())
#: smallest normal approach at which a patch is resolved (mm); below it patches are scaled
_MIN_PATCH_APPROACH_MM = 1e-6
#: the numba form of the root find (``load_sharing_kernels``), imported on first use
_kernels_module = accel.lazy_module(".load_sharing_kernels", __package__)
#: patches remembered per law (by normal approach)
_PATCH_CACHE_SIZE = 2

# The root find's rules: ``share_load`` and its numba form (``load_sharing_kernels``) both use these.
#: closure (mm) at which the first-touching law's force sets the closure scale
SCALE_PROBE_MM = 1e-3
#: smallest closure scale (mm), also the floor of brentq's absolute tolerance (subnormal loads)
MIN_SCALE_MM = 1e-300
#: the bracket's closure steps grow up to this (mm): no load needs a larger approach
MAX_BRACKET_STEP_MM = 100.0
#: brentq's absolute tolerance per unit closure scale, its relative tolerance and iteration limit
XTOL_PER_SCALE = 1e-12
BRENTQ_RTOL = 4 * float(np.finfo(float).eps)
BRENTQ_MAXITER = 200


class ForceLaw:
    """Vertical force of one candidate as a function of its vertical closure.

    The normal law ``N(delta_n)`` is tabulated from ANALYN (or the model ``normal_model``
    names, ``contact.normal_models``) and interpolated in
    ``N^(2/3)``, which is linear in the approach for a Hertzian contact, so the
    table is accurate between its points and extrapolates sensibly. The table
    (and the ANALYN set-up behind it) is built on first use: a candidate whose
    gap no load closes never costs anything.
    """

    __slots__ = ("candidate", "_contact", "_E", "_nu", "_approach", "_f23", "_a", "_f", "_cos", "_patches",
                 "normal_model")

    def __init__(self, candidate, contact=None, approach_mm=None, force23=None, E: float = 206000.0,
                 nu: float = 0.3, normal_model: str = DEFAULT_NORMAL_MODEL):
        self.candidate = candidate
        self._contact = contact
        self._E, self._nu = E, nu
        self.normal_model = normal_model
        self._cos = math.cos(candidate.contact_angle_rad)
        self._approach = self._f23 = self._a = self._f = None
        self._patches = None
        if force23 is not None:
            self._set_table(np.asarray(approach_mm, dtype=float), np.asarray(force23, dtype=float))

    @classmethod
    def of(cls, candidate: CandidatePoint, E: float, nu: float,
           normal_model: str = DEFAULT_NORMAL_MODEL) -> "ForceLaw":
        """The law of a rigid candidate, for elastic constants E (MPa) and nu, on the normal-contact
        model ``normal_model`` (``contact.normal_models``)."""
        return cls(candidate, E=E, nu=nu, normal_model=normal_model)

    def scaled(self, factor: float, candidate) -> "ForceLaw":
        """This law with its forces multiplied by ``factor`` > 0, for ``candidate`` (its rail,
        gap and angle; the angle must be this law's): one node's weighted part of a contact
        table's interpolated rail law. It shares this law's approach grid."""
        if self._a is None:
            self._build()
        law = ForceLaw.__new__(ForceLaw)
        law.candidate, law._contact, law._E, law._nu = candidate, None, self._E, self._nu
        law.normal_model = self.normal_model
        law._cos, law._patches = self._cos, None
        k23 = factor ** (2.0 / 3.0)
        law._approach, law._a = self.approach_mm, self._a
        law._f23 = self._f23 * k23
        law._f = tuple([v * k23 for v in self._f])
        return law

    def _set_table(self, approach: np.ndarray, f23: np.ndarray) -> None:
        self._approach, self._f23 = approach, f23
        # plain-float copies for the scalar path of the root finder (numpy scalars are slow);
        # tuples, not lists: the cyclic GC stops tracking a tuple of floats at its first
        # collection, while every cached law's lists would be traversed at every collection
        self._a, self._f = tuple(approach.tolist()), tuple(f23.tolist())

    def _build(self) -> None:
        contact = self.contact
        # ANALYN's table in one call (compiled when the kernels are), the other models' from their force
        table = getattr(contact, "force23_table", None)
        if table is not None:
            f23 = table(_LAW_APPROACH_MM)
        else:
            f23 = force23_table(np.asarray(contact.force(_LAW_APPROACH_MM), dtype=float))
        self._approach, self._f23 = _LAW_APPROACH_MM, f23
        self._a, self._f = _LAW_APPROACH_TUPLE, tuple(f23.tolist())

    @property
    def contact(self):
        """The normal contact of this candidate (built on first use): an AnalynContact by
        default, else the one ``normal_model`` names."""
        if self._contact is None:
            self._contact = normal_contact(self.normal_model, self.candidate.local, self._E, self._nu)
        return self._contact

    def pressure_field(self, delta_n: float):
        """The exact solution (pressure on its grid) at normal approach ``delta_n`` > 0 for the
        ``exact`` model; None for the others (their patches give the pressure)."""
        if self.normal_model != "exact":
            return None
        return self.contact.solution(max(delta_n, _MIN_PATCH_APPROACH_MM))

    def patch_summary(self, delta_n: float) -> tuple[float, float]:
        """``(max_pressure_MPa, area_mm2)`` of the contact at normal approach ``delta_n`` > 0.

        Below a nanometre the strips cannot resolve the patch: it is taken at 1 nm and
        scaled with the Hertzian exponents (p ~ delta^1/2, area ~ delta). The last few
        approaches are remembered: both relative-motion modes often reach the same one.
        """
        cache = self._patches
        if cache is None:
            cache = self._patches = {}
        hit = cache.get(delta_n)
        if hit is not None:
            return hit
        d = max(delta_n, _MIN_PATCH_APPROACH_MM)
        _, p_max, area = self.contact.peak_and_area(d)
        ratio = delta_n / d
        hit = (p_max * ratio ** 0.5, area * ratio)
        if len(cache) >= _PATCH_CACHE_SIZE:
            cache.pop(next(iter(cache)))
        cache[delta_n] = hit
        return hit

    def patch(self, delta_n: float) -> ContactPatch:
        """The contact patch at normal approach ``delta_n`` > 0: below a nanometre, the one at
        1 nm (the patch :meth:`patch_summary` scales)."""
        return self.contact.patch(max(delta_n, _MIN_PATCH_APPROACH_MM))

    @property
    def approach_mm(self) -> np.ndarray:
        if self._approach is None:
            self._build()
        return self._approach

    @property
    def force23(self) -> np.ndarray:
        if self._f23 is None:
            self._build()
        return self._f23

    @property
    def cos_gamma(self) -> float:
        return self._cos

    def build(self) -> None:
        """Tabulate the law now (nothing if it is already)."""
        if self._a is None:
            self._build()

    def packed(self):
        """``(gap_mm, cos_gamma, moves, approach_mm, force23)``: the law as the compiled root find
        takes it (``moves``: the candidate sinks with the stock rail). The two table columns are
        None while the law is not built: building it is the root find's decision."""
        c = self.candidate
        return float(c.gap_mm), self._cos, c.rail != "switch", self._approach, self._f23

    def normal_force(self, delta_n):
        """Normal force (N) at normal approach ``delta_n`` (mm); 0 for no closure."""
        d = np.maximum(np.asarray(delta_n, dtype=float), 0.0)
        a, f = self.approach_mm, self.force23
        inside = np.interp(d, a, f)
        # beyond the table: continue the last segment's slope
        slope = (f[-1] - f[-2]) / (a[-1] - a[-2])
        f23 = np.where(d > a[-1], f[-1] + slope * (d - a[-1]), inside)
        return f23 ** 1.5

    def vertical_force(self, closure_v):
        """Vertical force (N) for a vertical closure ``closure_v`` (mm)."""
        c = self.cos_gamma
        return c * self.normal_force(np.asarray(closure_v) * c)

    def vertical_force_scalar(self, closure_v: float) -> float:
        """``vertical_force`` for one float, without numpy overhead."""
        c = self._cos
        return c * self.normal_force_scalar(closure_v * c)

    def normal_force_scalar(self, d: float) -> float:
        """``normal_force`` for one float: linear in N^(2/3), the last segment extended."""
        if d <= 0.0:
            return 0.0
        if self._a is None:
            self._build()
        a, f = self._a, self._f
        k = bisect.bisect_right(a, d)
        if k >= len(a):
            k = len(a) - 1
        f23 = f[k - 1] + (f[k] - f[k - 1]) * (d - a[k - 1]) / (a[k] - a[k - 1])
        return f23 ** 1.5 if f23 > 0.0 else 0.0


def force23_table(N: np.ndarray) -> np.ndarray:
    """A force law's table column from its normal forces ``N`` (N) at increasing approaches:
    ``N^(2/3)`` of their running maximum floored at 0, so the law is monotone by construction
    (an ANALYN merge blend can dip by ~1 %). ``contact._kernels.law_force23`` is its numba twin."""
    return np.maximum.accumulate(np.maximum(N, 0.0)) ** (2.0 / 3.0)


@dataclass(frozen=True)
class SharedContact:
    """One candidate's share of the load at the solution."""

    law: ForceLaw
    closure_v_mm: float          # vertical closure (negative: not touching)
    normal_approach_mm: float    # normal penetration of the contact (0 when not touching)
    normal_force_N: float
    vertical_force_N: float
    lateral_force_N: float       # on the rail, toward its field side

    @property
    def rail(self) -> str:
        return self.law.candidate.rail

    @property
    def active(self) -> bool:
        return self.normal_force_N > 0.0


@dataclass(frozen=True)
class LoadShare:
    """Solution of the load sharing on one wheel."""

    approach_mm: float            # vertical wheel approach D from the rigid position
    stock_deflection_mm: float    # stock rail deflection on its pad (0 when ignored)
    contacts: tuple[SharedContact, ...]
    load_N: float

    def vertical_on(self, rail: str) -> float:
        return float(sum(c.vertical_force_N for c in self.contacts if c.rail == rail))


def shared_contact(law: ForceLaw, closure: float, N: float | None = None) -> SharedContact:
    """The share of ``law`` at vertical closure ``closure``; its normal force ``N`` if known."""
    c = law.cos_gamma
    closure = float(closure)
    dn = max(closure * c, 0.0)
    if N is None:
        N = law.normal_force_scalar(dn)
    s = math.sin(law.candidate.contact_angle_rad)
    return SharedContact(law=law, closure_v_mm=float(closure), normal_approach_mm=dn,
                         normal_force_N=N, vertical_force_N=N * c, lateral_force_N=N * s)


def _closure_scale(laws, load_N: float) -> float:
    """Rough closure (mm) that carries ``load_N`` on the first-touching law alone.

    Hertzian scaling from the force at 1 um: it sets the bracket's first step and
    the root finder's tolerance, so that a 1e-300 N load is solved as well as 80 kN.
    """
    return scale_from_probe(first_touching(laws).vertical_force_scalar(SCALE_PROBE_MM), load_N)


def scale_from_probe(f1: float, load_N: float) -> float:
    """``_closure_scale`` from the force ``f1`` at ``SCALE_PROBE_MM`` (also compiled, as is)."""
    if not f1 > 0.0:
        return SCALE_PROBE_MM
    # in logarithms: load / f1 underflows for subnormal loads
    return max(SCALE_PROBE_MM * math.exp((2.0 / 3.0) * (math.log(load_N) - math.log(f1))), MIN_SCALE_MM)


def root_xtol(scale: float) -> float:
    """brentq's absolute tolerance (mm) for a closure scale (also compiled, as is)."""
    return max(XTOL_PER_SCALE * scale, MIN_SCALE_MM)


def _bracket(residual, x0: float, load_N: float, step: float):
    """A bracket of the root: ``x0`` (nothing touches yet) and closures growing
    geometrically from ``x0 + step`` (usually already past the root)."""
    lo = x0
    while step < MAX_BRACKET_STEP_MM:
        hi = x0 + step
        if residual(hi) >= 0.0:
            return lo, hi
        lo, step = hi, 2.0 * step
    raise LoadSharingError(f"no approach up to {MAX_BRACKET_STEP_MM:g} mm carries this load", load_N)


def share_load(laws: list[ForceLaw], load_N: float, stock_stiffness_N_per_mm: float | None,
               rel_tol: float = 1e-6) -> LoadShare:
    """Solve the load sharing for the candidates of one wheel.

    ``stock_stiffness_N_per_mm`` is the stock rail's point stiffness on its pad
    with relative motion considered, or ``None`` when it is ignored (the
    stock rail then moves with the switch rail). Candidates on 'opposite' and
    'stock' rails sink with ``w``; 'switch' ones do not.
    """
    if not laws:
        raise LoadSharingError("no contact candidates to carry the load")
    if load_N > 0.0 and accel.enabled():
        share = _compiled_share(laws, load_N, stock_stiffness_N_per_mm, rel_tol)
        if share is not None:
            return share
    moving = [law for law in laws if law.candidate.rail != "switch"]
    fixed = [law for law in laws if law.candidate.rail == "switch"]
    g_m = [float(law.candidate.gap_mm) for law in moving]
    g_f = [float(law.candidate.gap_mm) for law in fixed]
    K = stock_stiffness_N_per_mm

    def forces(x: float):
        p_m = 0.0
        for law, g in zip(moving, g_m):
            p_m += law.vertical_force_scalar(x - g)
        w = p_m / K if K else 0.0
        d = x + w
        p_f = 0.0
        for law, g in zip(fixed, g_f):
            p_f += law.vertical_force_scalar(d - g)
        return p_m, p_f, w, d

    def residual(x: float) -> float:
        p_m, p_f, _, _ = forces(x)
        return p_m + p_f - load_N

    # the root is found on P^(2/3), which is close to linear in the closure for
    # Hertz-like laws, so Brent's interpolation steps converge in a few evaluations
    q23 = load_N ** (2.0 / 3.0)

    def residual23(x: float) -> float:
        p_m, p_f, _, _ = forces(x)
        return (p_m + p_f) ** (2.0 / 3.0) - q23

    if load_N <= 0.0:
        x = 0.0
    else:
        # the first-touching law alone would carry the load at x0 + scale: the bracket's
        # first probe is usually already past the root
        scale = _closure_scale(laws, load_N)
        x0 = min(law.candidate.gap_mm for law in laws)
        x_lo, x_hi = _bracket(residual23, x0, load_N, scale)
        x = brentq(residual23, x_lo, x_hi, xtol=root_xtol(scale), rtol=BRENTQ_RTOL, maxiter=BRENTQ_MAXITER)
        if abs(residual(x)) > rel_tol * load_N:
            raise LoadSharingError("the load sharing did not converge", load_N)
    _, _, w, d = forces(x)
    contacts = [shared_contact(law, x - g) for law, g in zip(moving, g_m)]
    contacts += [shared_contact(law, d - g) for law, g in zip(fixed, g_f)]
    return LoadShare(approach_mm=float(d), stock_deflection_mm=float(w), contacts=tuple(contacts),
                     load_N=float(load_N))


def _compiled_share(laws: list[ForceLaw], load_N: float, K: float | None, rel_tol: float) -> LoadShare | None:
    """``share_load`` for a positive load through the numba root find (``load_sharing_kernels``);
    ``None`` where that finds no root: the Python path then runs, and raises its error."""
    S = _kernels_module()
    load = float(load_N)
    out = np.empty((2, len(laws)))
    # the first-touching law sets the closure scale: the root find always reaches it first
    first_touching(laws).build()
    while True:
        info, a, f = _packed(laws)
        if info is None:
            return None
        status, x, w, d, need = S.share(load, float(K) if K else 0.0, float(rel_tol), info, a, f, out)
        if status != S.NEED:
            break
        laws[need].build()  # reached by the root find: as the Python path would
    if status != S.OK:
        return None
    closure, normal = out.tolist()
    moving = [i for i, law in enumerate(laws) if law.candidate.rail != "switch"]
    fixed = [i for i, law in enumerate(laws) if law.candidate.rail == "switch"]
    contacts = tuple(shared_contact(laws[i], closure[i], normal[i]) for i in moving + fixed)
    return LoadShare(approach_mm=d, stock_deflection_mm=w, contacts=contacts, load_N=load)


def first_touching(laws: list[ForceLaw]) -> ForceLaw:
    """The law whose candidate has the smallest rigid gap: the one the load reaches first."""
    return min(laws, key=lambda lw: lw.candidate.gap_mm)


def _packed(laws: list[ForceLaw]):
    """``(info, a, f)`` of ``load_sharing_kernels``, the built laws' tables concatenated;
    ``(None, None, None)`` when a table's two columns differ in length."""
    rows, a_parts, f_parts = [], [], []
    start = 0
    for law in laws:
        gap, cos_gamma, moves, approach, force23 = law.packed()
        size = 0
        if approach is not None:
            size = len(approach)
            if len(force23) != size:
                return None, None, None
            a_parts.append(approach)
            f_parts.append(force23)
        rows.append((gap, cos_gamma, moves, start, size))
        start += size
    if not a_parts:
        return np.array(rows, dtype=float), np.empty(0), np.empty(0)
    return np.array(rows, dtype=float), np.concatenate(a_parts), np.concatenate(f_parts)

