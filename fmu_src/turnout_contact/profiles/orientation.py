"""Put a profile on the project's side convention: gauge face / flange at -y.

Files come in both side conventions. After a reader has honoured the file's
own flags, :func:`oriented` finds the gauge face of a rail or the flange of a
wheel from the shape and, if it lies at +y, mirrors the profile about
``y = 0`` (so a wheel's taping line at y = 0 stays there) and warns.

A profile drawn with z positive upward is refused, rail or wheel alike: a
mirror in y keeps every height, but a sign flip of z is a guess about the file
(a wheel given as a rail looks like an upside-down rail), and solving on it
gives no right answer. :func:`rail_inclination` measures how far a rail head
is tilted (a file drawn inclined 1:40 already, like the Manchester benchmark's
UIC60), so that the model does not incline it twice.
"""
from __future__ import annotations

import warnings

import numpy as np

from ..errors import InputError
from .profile import Profile

#: gauge height band used to compare the two flanks of a rail (mm below the top)
FLANK_BAND_MM = (14.0, 18.0)
#: flanks whose lateral run over the band differs by less than this are taken
#: as symmetric (an uncanted new head): then the profile is left as it is
SYMMETRY_TOL_MM = 0.05
#: a rail whose both ends are this much higher than its deepest inner point is taken as z-up
UPSIDE_DOWN_MM = 5.0
#: a wheel whose highest inner point (its flange tip, if z is up) lies this much above both
#: ends is taken as z-up (a flange is 25-36 mm high; a tread and flange back vary by < 10 mm)
WHEEL_UPSIDE_DOWN_MM = 12.0
#: depth below the top (mm) of the chord whose midpoint is the head centre for the tilt
TILT_CHORD_DEPTH_MM = 10.0
#: a rail head tilted more than this (tan) is taken as drawn inclined (half of 1:40)
INCLINED_TAN = 1.0 / 80.0


class ProfileOrientationWarning(UserWarning):
    """A profile was mirrored to put its gauge face / flange at -y, or a rail drawn inclined gets a cant."""


def _flank_run(profile: Profile, side: int, band: tuple[float, float]) -> float | None:
    """Lateral run (mm) of the flank on ``side`` (-1/+1) between two depths
    below the top; ``None`` if that flank does not reach the lower depth."""
    y_top, z_top = profile.top()
    mask = profile.y < y_top if side < 0 else profile.y > y_top
    y, depth = profile.y[mask], profile.z[mask] - z_top
    if side < 0:  # walk away from the top
        y, depth = y[::-1], depth[::-1]
    if y.size < 2 or depth.max() < band[1]:
        return None
    # first crossing of each depth walking outward from the top
    crossings = []
    for d in band:
        i = int(np.argmax(depth >= d))
        t = (d - depth[i - 1]) / (depth[i] - depth[i - 1]) if i > 0 else 0.0
        crossings.append(y[i - 1] + t * (y[i] - y[i - 1]) if i > 0 else y[0])
    return abs(crossings[1] - crossings[0])


def gauge_side(profile: Profile) -> int:
    """-1 or +1: the side of a rail's gauge face, 0 if the head is symmetric.

    The gauge face is the steeper flank at gauge height: on a rail inclined
    toward the track centre it is close to vertical (1:20 - 1:40), the field
    flank leans the other way (1:20 + 1:40); wear steepens it further. The
    steepness is measured as the lateral run of each flank between 14 and
    18 mm below the top (or shallower, if the profile is cut higher): above
    that the corner arcs decide, and a cant lowers the gauge corner, which
    makes a higher band pick the wrong side.
    """
    depth_available = min(profile.z[0], profile.z[-1]) - profile.top()[1]
    lo, hi = FLANK_BAND_MM
    if depth_available < hi:
        hi = 0.9 * depth_available
        lo = 0.6 * hi
    runs = [_flank_run(profile, side, (lo, hi)) for side in (-1, +1)]
    if runs[0] is None or runs[1] is None:
        return 0
    if abs(runs[0] - runs[1]) < SYMMETRY_TOL_MM:
        return 0
    return -1 if runs[0] < runs[1] else +1


def flange_side(profile: Profile) -> int:
    """-1 or +1: the side of a wheel's flange (its tip is the lowest point,
    the largest z), measured from the middle of the profile's lateral extent."""
    y_tip = profile.y[int(np.argmax(profile.z))]
    y0, y1 = profile.domain
    return -1 if y_tip < 0.5 * (y0 + y1) else +1


def guess_kind(profile: Profile) -> str:
    """'wheel' if the lowest point (largest z) lies inside the profile but
    toward one end (a flange tip: 10-15 % in from the flange back for S1002 and
    LMA), else 'rail' (a rail head is deepest at its cut ends; one given z-up
    would be 'deepest' mid-head, and is then caught as upside down)."""
    y0, y1 = profile.domain
    at = (profile.y[int(np.argmax(profile.z))] - y0) / (y1 - y0)
    near_an_end = 0.02 < min(at, 1.0 - at) < 0.3
    return "wheel" if near_an_end else "rail"


def looks_upside_down(profile: Profile) -> bool:
    """True for a profile that looks drawn with z positive upward.

    A rail's cut ends then lie well above its interior (its head top looks like
    the deepest point); a wheel's flange tip looks like a peak far above both ends.
    """
    z = profile.z
    if profile.kind == "rail":
        return max(z[0], z[-1]) < z[1:-1].max() - UPSIDE_DOWN_MM
    shallowest_inside = z[1:-1].min()
    return (min(z[0], z[-1]) > shallowest_inside + WHEEL_UPSIDE_DOWN_MM
            and z[1:-1].max() < max(z[0], z[-1]) + UPSIDE_DOWN_MM)


def upside_down_reason(profile: Profile) -> str:
    """Why :func:`looks_upside_down` says so, and what to do, for an error message."""
    if profile.kind == "rail":
        seen = "the rail's cut ends lie above its middle"
        other = "; or is it a wheel profile given as a rail?"
    else:
        seen = "the wheel's flange tip points up (a peak above both ends)"
        other = ""
    return (f"{seen}: is z positive upward in the file? The project reads z positive downward; "
            f"negate z in the file (Simpack: mirror.z = 1){other}")


def oriented(profile: Profile) -> Profile:
    """The profile with its gauge face (rail) or flange (wheel) at -y.

    Mirrors about y = 0 and warns with :class:`ProfileOrientationWarning`
    when the feature is found at +y; returns the profile unchanged otherwise.
    A profile that looks upside down (z up) raises :class:`InputError`: the
    project reads z positive downward and does not guess a sign flip.
    """
    if looks_upside_down(profile):
        raise InputError("profile", profile.name or "<unnamed>", upside_down_reason(profile))
    if profile.kind == "rail":
        side, feature = gauge_side(profile), "gauge face"
    else:
        side, feature = flange_side(profile), "flange"
    if side <= 0:
        return profile
    warnings.warn(
        f"profile {profile.name!r}: {feature} found at +y; mirrored about y = 0 to the project "
        f"convention ({feature} at -y)", ProfileOrientationWarning, stacklevel=2)
    return profile.mirrored()


def rail_inclination(profile: Profile) -> float:
    """Tilt (tan) of a rail head's symmetry axis: 0 for a head drawn upright, about 1/40
    for one drawn inclined 1:40 toward the track centre (positive: field side up).

    The tilt is the rotation that brings the crown's top midway between the two
    flanks ``TILT_CHORD_DEPTH_MM`` below it (an upright head is symmetric). NaN
    where the profile has no such chord (a cut-off head). Wear that is not
    symmetric shows as tilt too: a measure for a warning, not a correction.
    """
    def offset(angle: float) -> float:
        q = profile.rotated(-angle, profile.top()) if angle else profile
        y_top, z_top = q.top()
        level = z_top + TILT_CHORD_DEPTH_MM
        left = _level_crossing(q.y, q.z, level)
        right = -_level_crossing(-q.y[::-1], q.z[::-1], level)
        return y_top - 0.5 * (left + right)

    lo, hi = -0.1, 0.1
    try:
        f_lo, f_hi = offset(lo), offset(hi)
    except InputError:
        return float("nan")
    if not (np.isfinite(f_lo) and np.isfinite(f_hi)) or (f_lo > 0) == (f_hi > 0):
        return float("nan")
    for _ in range(24):     # bisection to 1e-8
        mid = 0.5 * (lo + hi)
        f_mid = offset(mid)
        if not np.isfinite(f_mid):
            return float("nan")
        if (f_mid > 0) == (f_lo > 0):
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    return float(np.tan(0.5 * (lo + hi)))


def _level_crossing(y: np.ndarray, z: np.ndarray, level: float) -> float:
    """y where the samples, walked from index 0, first rise to ``z <= level`` (NaN if never)."""
    above = np.flatnonzero(z <= level)
    if above.size == 0 or above[0] == 0:
        return float("nan")
    i = int(above[0])
    t = (z[i - 1] - level) / (z[i - 1] - z[i])
    return float(y[i - 1] + t * (y[i] - y[i - 1]))
