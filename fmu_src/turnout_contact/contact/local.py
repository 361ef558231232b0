"""Undeformed separation of the two surfaces near one contact candidate.

This is the interface between the rigid geometry (which finds candidate points
and samples the gap around them) and the normal-contact models (Hertz, ANALYN).
Everything is in the contact tangent plane: ``x`` along the rolling direction,
``t`` lateral, the separation measured along the contact normal, all in mm.
"""
from __future__ import annotations

from dataclasses import dataclass
from operator import mul

import numpy as np

from ..errors import InputError
from ..validation import check_positive, check_real_array

#: relative tolerance on the spacing of ``t`` for it to count as uniform
UNIFORM_RTOL = 1e-6


@dataclass(frozen=True)
class LocalGeometry:
    """Separation ``h(t) + A(t) x^2`` of wheel and rail around one contact.

    t : (n,) lateral coordinate in the tangent plane, mm; increasing and uniform,
        ``t = 0`` at the rigid contact point.
    h : (n,) undeformed separation normal to the tangent plane, mm; by contract
        ``h >= 0`` with its minimum 0 at ``t = 0`` (only finiteness is enforced so
        that a geometry with several wells can be passed as it is).
    A : (n,) or scalar longitudinal relative curvature, 1/mm, > 0:
        ``A = 0.5 (1/R_wheel_long + 1/R_rail_long)``; broadcast to ``t``.
    """

    t: np.ndarray
    h: np.ndarray
    A: np.ndarray

    def __post_init__(self):
        t = check_real_array("t", self.t).ravel()
        h = check_real_array("h", self.h).ravel()
        if t.size < 3:
            raise InputError("t", t.size, "needs at least 3 lateral samples")
        if h.shape != t.shape:
            raise InputError("h", f"{h.size} values", f"must have as many values as t ({t.size})")
        steps = np.diff(t)
        if np.any(steps <= 0.0):
            raise InputError("t", "not increasing", "lateral samples must be strictly increasing")
        dt = (t[-1] - t[0]) / (t.size - 1)
        if np.max(np.abs(steps - dt)) > UNIFORM_RTOL * dt:
            raise InputError("t", f"spacing {steps.min():g}..{steps.max():g} mm",
                             "lateral samples must be uniformly spaced")
        A = check_real_array("A", self.A)
        if A.ndim == 0:
            A = np.full_like(t, float(A))
        A = A.ravel()
        if A.shape != t.shape:
            raise InputError("A", f"{A.size} values", f"must be a scalar or have as many values as t ({t.size})")
        if np.any(A <= 0.0):
            raise InputError("A", float(A[A <= 0.0][0]),
                             "longitudinal relative curvature must be positive", "(0, inf) 1/mm")
        for name, arr in (("t", t), ("h", h), ("A", A)):
            arr = arr.copy()
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    @classmethod
    def from_samples(cls, t: np.ndarray, h: np.ndarray, A: np.ndarray) -> "LocalGeometry":
        """Wrap arrays the geometry has just built (uniform increasing ``t``, finite ``h``,
        positive ``A``, all of one length) without re-checking them: the checks of the
        public constructor cost more than the separation field itself on the solve path.
        The arrays are taken over (made read-only), not copied.
        """
        self = object.__new__(cls)
        for name, arr in (("t", t), ("h", h), ("A", A)):
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        return self

    # ------------------------------------------------------------ properties
    @property
    def n(self) -> int:
        """Number of lateral strips."""
        return self.t.size

    @property
    def dt(self) -> float:
        """Strip width (sample spacing of ``t``), mm."""
        return float((self.t[-1] - self.t[0]) / (self.t.size - 1))

    @property
    def has_uniform_A(self) -> bool:
        """True when the longitudinal curvature is the same on every strip."""
        return bool((self.A == self.A[0]).all())

    # ---------------------------------------------------------- constructors
    @classmethod
    def elliptic(cls, A: float, B: float, half_width: float, n: int) -> "LocalGeometry":
        """The Hertz case ``h = B t^2`` with constant ``A`` on ``n`` strips over ``[-half_width, half_width]``.

        A, B in 1/mm, half_width in mm. This is a torus-shaped wheel on a
        cylindrical rail head (or any pair of constant-curvature surfaces).
        """
        A = check_positive("A", A)
        B = check_positive("B", B)
        half_width = check_positive("half_width", half_width)
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 3:
            raise InputError("n", n, "expected an integer number of strips", ">= 3")
        t = np.linspace(-half_width, half_width, int(n))
        return cls(t, B * t**2, A)

    # -------------------------------------------------------------- analysis
    def lateral_curvature_at_min(self, index: int | None = None, points: int = 5) -> float:
        """Lateral relative curvature B (1/mm, ``h ~ h_min + B (t - t_min)^2``) at a minimum of h.

        Least-squares quadratic through ``points`` samples centred on the
        minimum (the global one, or sample ``index``), clipped at the ends of
        the domain. Used for the Hertz fallback; may be <= 0 on a flat bottom.
        """
        i = int(np.argmin(self.h)) if index is None else int(index)
        if not 0 <= i < self.n:
            raise InputError("index", index, "outside the strips", f"[0, {self.n - 1}]")
        half = max(1, int(points) // 2)
        lo = max(0, i - half)
        hi = min(self.n, lo + 2 * half + 1)
        lo = max(0, hi - (2 * half + 1))
        return _quadratic_coefficient((self.t[lo:hi] - self.t[i]).tolist(), (self.h[lo:hi] - self.h[i]).tolist())


def _quadratic_coefficient(x: list, y: list) -> float:
    """Coefficient of x^2 in the least-squares quadratic through the points (x, y), at least 3.

    It is the projection of y on the part q of x^2 orthogonal to 1 and x (closed form on a
    handful of floats: a general fit costs far more than the fallback it serves).
    """
    m = len(x)
    mean = sum(x) / m
    u = [v - mean for v in x]
    u2 = [v * v for v in u]
    s2 = sum(u2)
    mean2, c = s2 / m, sum(map(mul, u2, u)) / s2
    q = [a - mean2 - c * b for a, b in zip(u2, u)]
    return sum(map(mul, q, y)) / sum(map(mul, q, q))
