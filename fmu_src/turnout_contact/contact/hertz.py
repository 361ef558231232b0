"""Hertz elliptic contact of two elastic bodies with the same material.

Undeformed separation ``h = A x^2 + B y^2`` (x rolling, y lateral; A, B in 1/mm),
combined modulus ``E* = E / (2 (1 - nu^2))`` (MPa). With the pressure
``p0 sqrt(1 - x^2/a^2 - y^2/b^2)`` and the ellipse written by its major and minor
semi-axes (``m1 = (minor/major)^2``, ``m = 1 - m1`` the parameter of the complete
elliptic integrals K(m), E(m)), the half-space solution gives (Johnson, Contact
Mechanics, 3.4):

* curvature along the major axis  ``C_maj = p0 minor/(E* major^2) D1``,
  ``D1 = (K - E)/m``;
* curvature along the minor axis  ``C_min = p0 /(E* minor) D2``,
  ``D2 = (E - m1 K)/m``;
* approach ``delta = p0 minor K / E*``; force ``N = 2/3 pi a b p0``.

``D1`` and ``D2`` lose all precision as ``m -> 0`` when taken as differences of
``ellipk``/``ellipe``, so they come from Carlson's symmetric integral
``R_D`` (``K - E = m R_D(0, m1, 1)/3``, ``E - m1 K = m m1 R_D(0, 1, m1)/3``).
K itself is ``ellipkm1(m1)``, exact as ``m1 -> 0`` (long thin ellipses).
"""
from __future__ import annotations

import math
from bisect import bisect_left

import numpy as np
from scipy.optimize import brentq
from scipy.special import cython_special, ellipkm1, elliprd

from ..errors import InputError
from ..validation import check_positive, check_real, check_real_array

#: strips a Hertz ellipse is drawn on in a patch (HertzContact.strips)
ELLIPSE_STRIPS = 41

#: largest curvature ratio max(A,B)/min(A,B) accepted (aspect ratio ~ 1e-6)
MAX_CURVATURE_RATIO = 1e10
_M1_MIN = 1e-16


def combined_modulus(E: float, nu: float) -> float:
    """Plane-strain modulus of two equal bodies, ``E/(2(1-nu^2))``, MPa."""
    E = check_positive("E", E)
    nu = check_real("nu", nu, lo=-1.0, hi=0.5, lo_open=True, hi_open=True)
    return E / (2.0 * (1.0 - nu * nu))


def ellipse_integrals(m1):
    """``(K, D1, D2)`` for ``m1 = (minor/major)^2`` in (0, 1]; vectorised.

    ``K = K(1 - m1)``, ``D1 = (K - E)/m``, ``D2 = (E - m1 K)/m``; ``D1 + D2 = K``.
    """
    km1, rd = _special_for(m1)
    if km1 is ellipkm1:
        m1 = np.asarray(m1, dtype=float)
    K = km1(m1)
    D1 = rd(0.0, m1, 1.0) / 3.0
    D2 = m1 * rd(0.0, 1.0, m1) / 3.0
    return K, D1, D2


def curvature_ratio(m1):
    """``C_min / C_maj`` (>= 1) of the ellipse with ``m1 = (minor/major)^2``."""
    # D2 / (m1 D1) with the common factor m1/3 cancelled: K is not needed
    rd = _special_for(m1)[1]
    return rd(0.0, 1.0, m1) / rd(0.0, m1, 1.0)


def _special_for(x):
    """``(ellipkm1, elliprd)`` for ``x``: scipy's ufuncs, or for one Python float the same
    compiled functions through ``scipy.special.cython_special`` (the same values to the bit,
    without a ufunc call's overhead: the Hertz fallback of every ANALYN contact calls them)."""
    if type(x) is float:
        return cython_special.ellipkm1, cython_special.elliprd
    return ellipkm1, elliprd


def solve_aspect(ratio: float) -> float:
    """``m1 = (minor/major)^2`` of the Hertz ellipse for a curvature ratio ``C_min/C_maj >= 1``."""
    if ratio < 1.0 or not math.isfinite(ratio):
        raise InputError("curvature ratio", ratio, "must be >= 1 and finite")
    if ratio - 1.0 < 1e-13:
        return 1.0
    target = math.log(ratio)
    # log(ratio) is smooth and monotone in log(m1)
    f = lambda s: math.log(curvature_ratio(math.exp(s))) - target
    if target >= _LOG_RHO[0]:  # beyond the factor table: a bracketed root
        return math.exp(brentq(f, math.log(_M1_MIN), _LOG_M1[0], xtol=1e-15, rtol=1e-15, maxiter=200))
    # seeded from the table (linear in its cell, ~1e-6 off), secant steps converge in 2-3 evaluations
    # (np.searchsorted(_TABLE_L, -target), on plain floats: numpy scalars cost more than the search)
    j = bisect_left(_TABLE_L_LIST, -target)  # its first half is -_LOG_RHO, increasing
    log_m1, log_rho = _LOG_M1_LIST, _LOG_RHO_LIST
    slope = (log_m1[j] - log_m1[j - 1]) / (log_rho[j] - log_rho[j - 1])
    s0 = log_m1[j - 1] + slope * (target - log_rho[j - 1])
    f0 = f(s0)
    s1 = min(s0 - slope * f0, 0.0)
    for _ in range(8):
        f1 = f(s1)
        if f1 == f0:
            break
        s0, f0, s1 = s1, f1, min(s1 - f1 * (s1 - s0) / (f1 - f0), 0.0)
        if abs(s1 - s0) <= 1e-15 * max(1.0, abs(s1)):
            break
    return math.exp(s1)


class HertzContact:
    """Hertz elliptic contact, units mm, N, MPa.

    A : relative curvature along the rolling direction x, 1/mm (> 0)
    B : relative curvature along the lateral direction y, 1/mm (> 0)
    E, nu : Young's modulus (MPa) and Poisson's ratio of both bodies.

    Both ``A < B`` (patch long in the rolling direction) and ``A > B`` work.
    """

    def __init__(self, A: float, B: float, E: float = 206000.0, nu: float = 0.3):
        self._setup(check_positive("A", A), check_positive("B", B), float(E), float(nu), combined_modulus(E, nu))

    @classmethod
    def prevalidated(cls, A: float, B: float, E: float, nu: float, E_star: float) -> "HertzContact":
        """For callers whose curvatures (> 0) and material (with its ``E_star``) are already
        validated, as ANALYN's per-well fallback: the checks would cost as much as the set-up."""
        self = object.__new__(cls)
        self._setup(A, B, E, nu, E_star)
        return self

    def _setup(self, A: float, B: float, E: float, nu: float, E_star: float) -> None:
        self.A, self.B = A, B
        ratio = max(self.A, self.B) / min(self.A, self.B)
        if ratio > MAX_CURVATURE_RATIO:
            raise InputError("A/B", self.A / self.B, "curvature ratio too extreme for an elliptic contact",
                             f"[{1 / MAX_CURVATURE_RATIO:g}, {MAX_CURVATURE_RATIO:g}]")
        self.E, self.nu, self.E_star = E, nu, E_star
        #: True when the major axis lies along the rolling direction (A <= B)
        self.major_along_x = self.A <= self.B
        self.m1 = solve_aspect(ratio)
        K, D1, D2 = ellipse_integrals(self.m1)
        self.K, self.D1, self.D2 = float(K), float(D1), float(D2)
        c_major = min(self.A, self.B)
        # major semi-axis = alpha N^(1/3); approach = kappa N^(2/3)
        self._alpha = (3.0 * self.D1 / (2.0 * math.pi * self.E_star * c_major)) ** (1.0 / 3.0)
        self._kappa = 3.0 * self.K / (2.0 * math.pi * self.E_star * self._alpha)

    # ----------------------------------------------------------------- shape
    @property
    def approach_coefficient(self) -> float:
        """kappa in ``delta = kappa N^(2/3)``, mm / N^(2/3)."""
        return self._kappa

    @property
    def semi_axis_coefficient(self) -> float:
        """alpha in ``major semi-axis = alpha N^(1/3)``, mm / N^(1/3)."""
        return self._alpha

    @property
    def aspect(self) -> float:
        """b/a: lateral over rolling semi-axis."""
        r = math.sqrt(self.m1)
        return r if self.major_along_x else 1.0 / r

    def semi_axes(self, N):
        """Semi-axes ``(a, b)`` in mm for normal force N (N): a along rolling, b lateral."""
        N = _forces(N)
        major = self._alpha * np.cbrt(N)
        minor = major * math.sqrt(self.m1)
        a, b = (major, minor) if self.major_along_x else (minor, major)
        return (float(a), float(b)) if np.ndim(a) == 0 else (a, b)

    def area(self, N):
        """Contact area ``pi a b`` in mm^2."""
        a, b = self.semi_axes(N)
        return math.pi * a * b

    def max_pressure(self, N):
        """Peak pressure ``p0 = 3N/(2 pi a b)`` in MPa (0 for N = 0)."""
        N = _forces(N)
        major = self._alpha * np.cbrt(N)
        # p0 = 3N/(2 pi a b) = 3 N^(1/3) / (2 pi alpha^2 sqrt(m1)); finite at N = 0
        p0 = 3.0 * np.cbrt(N) / (2.0 * math.pi * self._alpha**2 * math.sqrt(self.m1))
        return float(p0) if np.ndim(major) == 0 else p0

    def strips(self, N: float, t0: float, n: int | None = None):
        """The ellipse at force ``N`` centred on lateral position ``t0`` (mm), drawn on ``n``
        equal strips across it (default :data:`ELLIPSE_STRIPS`): strip centres, half-lengths,
        peak pressures, the strip width and the lateral edges ``(t0 - b, t0 + b)``."""
        n = ELLIPSE_STRIPS if n is None else n
        a, b = self.semi_axes(N)
        p0 = self.max_pressure(N)
        width = 2.0 * b / n
        u = -b + (np.arange(n) + 0.5) * width
        shape = np.sqrt(np.maximum(1.0 - (u / b) ** 2, 0.0))
        return t0 + u, a * shape, p0 * shape, width, (t0 - b, t0 + b)

    # ---------------------------------------------------------- force law
    def approach(self, N):
        """Normal approach delta (mm) for normal force N (N): ``delta = kappa N^(2/3)``."""
        N = _forces(N)
        d = self._kappa * np.cbrt(N) ** 2
        return float(d) if np.ndim(d) == 0 else d

    def force(self, delta):
        """Normal force (N) for approach ``delta`` (mm), vectorised; 0 where ``delta <= 0``."""
        d = check_real_array("delta", delta)
        N = (np.maximum(d, 0.0) / self._kappa) ** 1.5
        return float(N) if N.ndim == 0 else N

    def __repr__(self) -> str:
        return f"HertzContact(A={self.A:g}, B={self.B:g}, E={self.E:g}, nu={self.nu:g})"


# --------------------------------------------------------------- shape factors
# ANALYN needs, for a curvature ratio r = A/B, the ratios of the Hertz ellipse to
# its interpenetration ellipse (a^2 = eps_x delta/A, b^2 = eps_y delta/B) and the
# factor F of p0 = F E* A a. They depend on r alone; a fine table in log(r) with
# linear interpolation is exact to ~1e-6 and vectorises over strips.

def hertz_shape_factors_exact(log_ratio):
    """``(eps_x, eps_y, F_x)`` for ``log(A/B)``; exact (one root solve per value)."""
    L = np.atleast_1d(np.asarray(log_ratio, dtype=float))
    out = np.empty((3, L.size))
    for k, l in enumerate(L):
        m1 = solve_aspect(math.exp(abs(l)))
        out[:, k] = _factors_from_m1(np.array([m1]), x_is_major=(l <= 0.0))[:, 0]
    return out[0], out[1], out[2]


def _factors_from_m1(m1, x_is_major: bool):
    K, D1, D2 = ellipse_integrals(m1)
    eps_major, eps_minor = D1 / K, D2 / K
    if x_is_major:
        return np.array([eps_major, eps_minor, 1.0 / (np.sqrt(m1) * D1)])
    return np.array([eps_minor, eps_major, 1.0 / D2])


#: the table's grid of log(m1) (major/minor up to 1e7) and log(C_min/C_maj) on it (decreasing)
_LOG_M1 = np.linspace(math.log(1e-14), 0.0, 6001)
_LOG_RHO = np.log(curvature_ratio(np.exp(_LOG_M1)))
_LOG_RHO[-1] = 0.0


def _build_factor_table():
    m1 = np.exp(_LOG_M1)
    major = _factors_from_m1(m1, True)   # x along major: A < B, log(A/B) = -log_rho
    minor = _factors_from_m1(m1, False)  # x along minor: A > B, log(A/B) = +log_rho
    # increasing abscissa: A<B branch from large log_rho down to 0, then A>B branch
    L = np.concatenate((-_LOG_RHO, _LOG_RHO[::-1][1:]))
    tab = np.concatenate((major, minor[:, ::-1][:, 1:]), axis=1)
    return L, tab


_TABLE_L, _TABLE = _build_factor_table()
_TABLE_L_LIST, _LOG_M1_LIST, _LOG_RHO_LIST = _TABLE_L.tolist(), _LOG_M1.tolist(), _LOG_RHO.tolist()
#: range of log(A/B) covered by the table; beyond it values are clamped
TABLE_LOG_RATIO_LIMIT = float(_TABLE_L[-1])


def shape_factor_table() -> tuple[np.ndarray, np.ndarray]:
    """``(log_ratio, table)`` behind :func:`hertz_shape_factors`: the increasing abscissa
    ``log(A/B)`` and the rows eps_x, eps_y, F_x on it (3, n), for compiled code."""
    return _TABLE_L, _TABLE


def hertz_shape_factors(log_ratio):
    """``(eps_x, eps_y, F_x)`` for ``log(A/B)``, vectorised (table interpolation).

    eps_x = (a/a_i)^2, eps_y = (b/b_i)^2 with ``a_i = sqrt(delta/A)``,
    ``b_i = sqrt(delta/B)`` the interpenetration semi-axes; ``eps_x + eps_y = 1``.
    F_x = p0 / (E* A a). Circle: 1/2, 1/2, 4/pi; long lateral strip (A >> B): 0, 1, 1.
    """
    L = np.asarray(log_ratio, dtype=float)
    return (np.interp(L, _TABLE_L, _TABLE[0]), np.interp(L, _TABLE_L, _TABLE[1]),
            np.interp(L, _TABLE_L, _TABLE[2]))


def _forces(N):
    arr = check_real_array("N", N)
    if np.any(arr < 0.0):
        raise InputError("N", float(arr[arr < 0.0].flat[0]), "normal force must not be negative", "[0, inf) N")
    return float(arr) if arr.ndim == 0 else arr
