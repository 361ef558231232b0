"""The one profile type of the project.

A profile is a planar curve ``z(y)`` sampled in mm. Conventions (those of
Simpack ``.prr``/``.prw`` files and of CONTACT):

* ``y`` lateral, positive toward the field side of the rail / wheel;
* ``z`` vertical, **positive downward** (a rail top is near ``z = 0`` and its
  gauge face goes to positive ``z``; a wheel flange tip has positive ``z``);
* a rail has its gauge face at negative ``y``; a wheel has its flange at
  negative ``y`` (so a wheel profile sits directly above the rail profile it
  runs on, both in their own frames).

Evaluation uses a monotone piecewise-cubic Hermite interpolant (PCHIP): it is
C1, never overshoots the samples at arc junctions or corners, and gives a
usable (piecewise-continuous) curvature.
"""
from __future__ import annotations

import bisect
import math

import numpy as np
from scipy.interpolate import PPoly

from .. import accel
from ..errors import InputError

#: samples closer than this (mm) in y are merged into one
MERGE_TOL_MM = 1e-9
#: most points :meth:`Profile.resampled` makes (0.1 um steps over a 100 mm head)
MAX_RESAMPLED_POINTS = 1_000_000

KINDS = ("rail", "wheel")
#: what scipy's ``PPoly.derivative`` multiplies a cubic's coefficients by (highest power first)
_SLOPE_FACTORS = np.array([[3.0], [2.0], [1.0]])


class Profile:
    """An immutable sampled profile ``z(y)`` in mm, z positive downward."""

    __slots__ = ("_y", "_z", "_kind", "_name", "_spline", "_d1", "_d2", "_pieces", "_d1_pieces", "_top")

    def __init__(self, y, z, kind: str = "rail", name: str = ""):
        if kind not in KINDS:
            raise InputError("kind", kind, "unknown profile kind", "'rail' or 'wheel'")
        y = np.asarray(y, dtype=float).ravel()
        z = np.asarray(z, dtype=float).ravel()
        if y.shape != z.shape:
            raise InputError("z", f"{z.size} values", f"must have as many values as y ({y.size})")
        if y.size and not (np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
            raise InputError("profile points", name or "<unnamed>", "contain NaN or infinite values")
        y, z = _sorted_unique(y, z)
        if y.size < 3:
            raise InputError("profile points", y.size, "a profile needs at least 3 distinct lateral positions")
        self._set(y, z, kind, name)

    @classmethod
    def from_valid_samples(cls, y: np.ndarray, z: np.ndarray, kind: str, name: str = "") -> "Profile":
        """A profile of samples the caller has made valid itself, without checking them again:
        float arrays of at least 3 finite points, ``y`` increasing by more than
        :data:`MERGE_TOL_MM` at each step, ``kind`` one of :data:`KINDS`. The profile keeps
        (and freezes) the arrays. For code that builds many profiles from its own
        samples (a switch rail section at every new ``s``)."""
        out = object.__new__(cls)
        out._set(y, z, kind, name)
        return out

    def _set(self, y: np.ndarray, z: np.ndarray, kind: str, name: str) -> None:
        self._y = y
        self._z = z
        self._y.flags.writeable = False
        self._z.flags.writeable = False
        self._kind = kind
        self._name = name
        # breakpoints and coefficients: what the scalar path and compiled code evaluate
        c = pchip_coefficients(y, z)
        self._pieces = (y, c)
        # the slope's as scipy's derivative makes them (the coefficients times the powers)
        self._d1_pieces = (y, c[:-1] * _SLOPE_FACTORS)
        # scipy's piecewise polynomials of the curve, its slope and curvature, when first asked
        # for (a switch rail section built at every new s is mostly read through its pieces)
        self._spline = self._d1 = self._d2 = None
        self._top = None

    # ------------------------------------------------------------------ data
    @property
    def y(self) -> np.ndarray:
        """Lateral sample positions (mm), strictly increasing, read-only."""
        return self._y

    @property
    def z(self) -> np.ndarray:
        """Vertical sample positions (mm, positive downward), read-only."""
        return self._z

    @property
    def kind(self) -> str:
        return self._kind

    @property
    def name(self) -> str:
        return self._name

    @property
    def domain(self) -> tuple[float, float]:
        """Lateral extent ``(y_min, y_max)`` in mm."""
        return float(self._y[0]), float(self._y[-1])

    @property
    def pieces(self) -> tuple[np.ndarray, np.ndarray]:
        """``(breakpoints, coefficients)`` of the piecewise cubic ``z(y)`` (scipy's ``PPoly``
        layout, coefficients (4, n - 1), highest power first): what compiled code evaluates."""
        return self._pieces

    @property
    def slope_pieces(self) -> tuple[np.ndarray, np.ndarray]:
        """``pieces`` of the slope ``dz/dy`` (coefficients (3, n - 1))."""
        return self._d1_pieces

    def __len__(self) -> int:
        return self._y.size

    def __repr__(self) -> str:
        y0, y1 = self.domain
        return (f"Profile({self._kind!r}, name={self._name!r}, {self._y.size} points, "
                f"y {y0:.3f}..{y1:.3f} mm, z {self._z.min():.3f}..{self._z.max():.3f} mm)")

    # ------------------------------------------------------------ evaluation
    def height(self, y) -> np.ndarray:
        """``z(y)`` in mm; NaN outside the lateral domain (never extrapolated)."""
        y = np.asarray(y, dtype=float)
        if y.ndim == 1 and accel.enabled():
            if not (y.flags.c_contiguous and y.flags.writeable):
                y = y.copy()      # one array type for the kernel
            return _kernels().ppoly_values(*self._pieces, y)
        return self._curves()[0](y)

    def slope(self, y) -> np.ndarray:
        """``dz/dy`` (NaN outside the domain)."""
        return self._curves()[1](np.asarray(y, dtype=float))

    def height_at(self, y: float) -> float:
        """``height`` at one point, as a float: the same value, without the array call."""
        return ppoly_at(*self._pieces, float(y))

    def slope_at(self, y: float) -> float:
        """``slope`` at one point, as a float: the same value, without the array call."""
        return ppoly_at(*self._d1_pieces, float(y))

    def curvature(self, y) -> np.ndarray:
        """Signed curvature ``z'' / (1 + z'^2)^1.5`` in 1/mm.

        Positive where the curve bends toward +z (a rail crown, z down, has
        positive curvature; a concave wheel flange root negative).
        """
        spline, d1_curve = self._curves()
        if self._d2 is None:
            self._d2 = spline.derivative(2)
        d1 = d1_curve(np.asarray(y, dtype=float))
        d2 = self._d2(np.asarray(y, dtype=float))
        return d2 / (1.0 + d1 * d1) ** 1.5

    def _curves(self) -> tuple[PPoly, PPoly]:
        """scipy's piecewise polynomials of the curve and its slope (made on first use)."""
        if self._spline is None:
            self._spline = PPoly.construct_fast(self._pieces[1], self._y, extrapolate=False)
            self._d1 = PPoly.construct_fast(self._d1_pieces[1], self._y, extrapolate=False)
        return self._spline, self._d1

    def top(self) -> tuple[float, float]:
        """``(y, z)`` of the highest sample (smallest z)."""
        if self._top is None:
            i = int(np.argmin(self._z))
            self._top = float(self._y[i]), float(self._z[i])
        return self._top

    # ------------------------------------------------------------ transforms
    def _new(self, y, z, name: str | None = None) -> "Profile":
        return Profile(y, z, kind=self._kind, name=self._name if name is None else name)

    def shifted(self, dy: float = 0.0, dz: float = 0.0) -> "Profile":
        """Translate by ``dy`` (toward the field side) and ``dz`` (downward), mm."""
        return self._new(self._y + dy, self._z + dz)

    def lowered(self, dz: float) -> "Profile":
        """Move down by ``dz`` mm (z positive downward)."""
        return self.shifted(dz=dz)

    def mirrored(self) -> "Profile":
        """Mirror about ``y = 0`` (swap gauge and field side)."""
        return self._new(-self._y[::-1], self._z[::-1])

    def rotated(self, angle_rad: float, centre: tuple[float, float] = (0.0, 0.0)) -> "Profile":
        """Rigid rotation in the (y, z) plane about ``centre``.

        A positive angle turns +y toward -z: the field side goes **up** and the
        head leans toward the gauge side (the track centre). That is the rail
        inclination of a rail with its gauge face at -y: cant 1:40 is
        ``rotated(math.atan(1/40))``, which moves the crown's highest point
        about 7.5 mm toward the field side of the head centre (R300 crown).
        Where a steep flank passes the vertical (a 1:20 face turned by 1:20),
        the part hidden under the overhang is dropped: a contact search looks
        at the profile from above.
        """
        c, s = math.cos(angle_rad), math.sin(angle_rad)
        yc, zc = centre
        dy = self._y - yc
        dz = self._z - zc
        yn = yc + c * dy + s * dz
        zn = zc - s * dy + c * dz
        if np.any(np.diff(yn) <= 0):
            yn, zn = _visible_from_above(yn, zn)
            if yn.size < 3:
                raise InputError("angle_rad", angle_rad,
                                 f"rotating profile {self._name!r} leaves too little of it visible from above")
        return self._new(yn, zn)

    def resampled(self, step: float = 0.1, y_range: tuple[float, float] | None = None) -> "Profile":
        """Resample on a uniform lateral grid of ``step`` mm."""
        y0, y1 = self.domain if y_range is None else y_range
        if not (math.isfinite(step) and step > 0.0):
            raise InputError("step", step, "the resampling step must be a positive number of mm")
        n = max(int(math.ceil((y1 - y0) / step)) + 1, 3)
        if n > MAX_RESAMPLED_POINTS:
            raise InputError("step", step, f"resampling {self._name or 'the profile'!r} over {y1 - y0:.4g} mm "
                             f"at this step gives {n} points, more than {MAX_RESAMPLED_POINTS}",
                             f">= {(y1 - y0) / (MAX_RESAMPLED_POINTS - 1):.3g} mm")
        yy = np.linspace(y0, y1, n)
        return self._new(yy, self.height(yy))

    def cropped(self, y_min: float, y_max: float) -> "Profile":
        """Keep only the samples with ``y_min <= y <= y_max``."""
        keep = (self._y >= y_min) & (self._y <= y_max)
        return self._new(self._y[keep], self._z[keep])

    def renamed(self, name: str) -> "Profile":
        return self._new(self._y, self._z, name=name)


def pchip_coefficients(y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The coefficients (4, n - 1) of scipy's ``PchipInterpolator(y, z, extrapolate=False)``
    pieces without its input checks, highest power first.

    ``y`` strictly increasing, at least 3 points, all finite: what :class:`Profile`
    has already made sure of. The checks and array-API dispatch cost about 0.4 ms a
    call, most of building a switch rail section's profile at every new ``s``. The
    slopes are scipy's rule (Fritsch-Butland weighted harmonic mean inside, the
    shape-preserving three-point formula at the ends), computed in the same order,
    so the piecewise cubic is bit for bit scipy's (tests/test_profile_pchip.py); the
    numba kernel (``profiles.interpolant_kernels``) makes the same numbers in one loop.
    """
    if accel.enabled():
        return _kernels().pchip_coefficients(y, z)
    h = y[1:] - y[:-1]
    m = (z[1:] - z[:-1]) / h
    with np.errstate(divide="ignore", invalid="ignore"):
        inner = pchip_inner_slope(h[:-1], h[1:], m[:-1], m[1:])
    d = np.empty_like(z)
    d[1:-1] = np.where(pchip_flat(m[:-1], m[1:]), 0.0, inner)
    d[0] = pchip_end_slope(h[0], h[1], m[0], m[1])
    d[-1] = pchip_end_slope(h[-1], h[-2], m[-1], m[-2])
    return np.stack(hermite_pieces(h, m, d[:-1], d[1:], z[:-1]))


def pchip_flat(m0, m1):
    """Where PCHIP's slope is 0 between the secants ``m0`` and ``m1``: they differ in sign or
    one is flat (arrays or floats)."""
    return (np.sign(m1) != np.sign(m0)) | (m1 == 0) | (m0 == 0)


def pchip_inner_slope(h0, h1, m0, m1):
    """PCHIP's slope between the secants ``m0`` and ``m1`` of steps ``h0`` and ``h1`` (where
    not :func:`pchip_flat`): their weighted harmonic mean (arrays or floats)."""
    w1 = 2 * h1 + h0
    w2 = h1 + 2 * h0
    return 1.0 / ((w1 / m0 + w2 / m1) / (w1 + w2))


def pchip_end_slope(h0: float, h1: float, m0: float, m1: float) -> float:
    """PCHIP's end slope: the one-sided three-point estimate, kept to the shape."""
    d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if np.sign(d) != np.sign(m0):
        return 0.0
    if np.sign(m0) != np.sign(m1) and abs(d) > 3.0 * abs(m0):
        return 3.0 * m0
    return d


def hermite_pieces(h, m, d0, d1, z0):
    """The cubic Hermite piece of step ``h``, secant ``m``, end slopes ``d0``, ``d1`` and start
    height ``z0`` in power form, highest power first (scipy's CubicHermiteSpline; arrays or
    floats)."""
    t = (d0 + d1 - 2 * m) / h
    return t / h, (m - d0) / h - t, d0, z0


def ppoly_at(x: np.ndarray, c: np.ndarray, y: float) -> float:
    """Value at one point of a non-extrapolating scipy PPoly (breakpoints ``x``,
    coefficients ``c``, highest order first), in plain floats.

    Bit-identical to the array call: the same interval (``x[i] <= y < x[i + 1]``,
    closed on the right at the last breakpoint, NaN outside) and the same sum,
    ``c[k-1] + c[k-2] s + c[k-3] s^2 + ...`` accumulated in that order with the
    powers of ``s`` built by repeated products (scipy's order, not Horner's).
    Memoryviews read the arrays as floats without copying them.
    """
    x = memoryview(x)
    n = len(x)
    if not x[0] <= y <= x[n - 1]:   # also NaN
        return math.nan
    i = min(bisect.bisect_right(x, y), n - 1) - 1
    return piece_value(memoryview(c), i, y - x[i])


def piece_value(c, i: int, s: float) -> float:
    """Piece ``i`` of the coefficients ``c`` (highest power first) at ``s`` past its breakpoint,
    in scipy's order (:func:`ppoly_at`); the compiled evaluations
    (``profiles.interpolant_kernels``) compile this same function."""
    res = 0.0
    p = 1.0
    for r in range(c.shape[0] - 1, -1, -1):
        res += c[r, i] * p
        p *= s
    return res


def _visible_from_above(y: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Samples of a curve (in order along it) that stay monotone walking out from its top.

    Points that fold back under an overhang are hidden from above and are dropped.
    """
    i_top = int(np.argmin(z))
    right_y, right_z = y[i_top:], z[i_top:]
    keep_r = right_y >= np.maximum.accumulate(right_y)
    keep_r[1:] &= right_y[1:] > np.maximum.accumulate(right_y)[:-1]
    left_y, left_z = y[:i_top + 1][::-1], z[:i_top + 1][::-1]
    keep_l = left_y <= np.minimum.accumulate(left_y)
    keep_l[1:] &= left_y[1:] < np.minimum.accumulate(left_y)[:-1]
    ly, lz = left_y[keep_l][::-1], left_z[keep_l][::-1]
    ry, rz = right_y[keep_r][1:], right_z[keep_r][1:]
    return np.concatenate([ly, ry]), np.concatenate([lz, rz])


def _sorted_unique(y: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sort by y and merge points whose y coincide (their z averaged)."""
    if y.size >= 2 and (np.diff(y) > MERGE_TOL_MM).all():   # the usual case: nothing to do
        return y.copy(), z.copy()
    order = np.argsort(y, kind="stable")
    y = y[order]
    z = z[order]
    if y.size < 2:
        return y.copy(), z.copy()
    new_group = np.concatenate(([True], np.diff(y) > MERGE_TOL_MM))
    if new_group.all():
        return y.copy(), z.copy()
    gid = np.cumsum(new_group) - 1
    counts = np.bincount(gid)
    return np.bincount(gid, weights=y) / counts, np.bincount(gid, weights=z) / counts


#: the numba forms (``profiles.interpolant_kernels``), imported on first use: they import this module
_kernels = accel.lazy_module(".interpolant_kernels", __package__)
