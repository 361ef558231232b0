"""Candidate contact points on one rail and the local separation around each.

With the wheelset held at its rigid equilibrium, every separate local minimum of
a rail's vertical distance function that a realistic approach could close is a
candidate contact: tread and flange root, or tread and gauge corner, on one rail
are two candidates (METHOD.md section 2.4). Around each one the undeformed
separation is sampled normal to the contact tangent plane: the input of the
normal contact model.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..contact.local import LocalGeometry
from .rail_grid import ABSENT_LIMIT


@dataclass(frozen=True)
class CandidatePoint:
    """One possible contact point between a wheel and a rail (rigid geometry)."""

    rail: str                  # 'stock', 'switch' or 'opposite'
    gap_mm: float              # vertical gap at the rigid equilibrium (0: touching)
    y_track_mm: float          # lateral position, track frame (mirrored frame for 'opposite')
    z_track_mm: float
    y_rail_mm: float           # on the rail, in the rail profile's own frame
    z_rail_mm: float
    y_wheel_mm: float          # on the wheel, in the wheel profile's own frame
    rolling_radius_mm: float
    contact_angle_rad: float   # atan(-dz/dy) of the surface at the point, rail frame
    x_offset_mm: float         # longitudinal offset from the axle plane (yaw)
    local: LocalGeometry       # separation field for the normal contact model

    @property
    def lateral_curvature(self) -> float:
        """Relative lateral curvature B at the point (1/mm), from the separation field."""
        return self.local.lateral_curvature_at_min()


@dataclass(frozen=True)
class CandidateSettings:
    """Knobs of the candidate search (mm)."""

    max_gap_mm: float = 5.0        # minima with a larger rigid gap cannot close under load
    prominence_mm: float = 0.002   # minima closer than this in barrier height are one contact
    strip_width_mm: float = 0.1    # lateral strip width of the separation field
    separation_cap_mm: float = 1.0 # largest separation kept around a candidate
    half_range_mm: float = 25.0    # largest lateral half-extent of the separation field


def local_minima(g: np.ndarray, prominence: float) -> list[tuple[int, int, int]]:
    """Separate local minima of ``g`` as ``(index, basin_lo, basin_hi)``.

    Two minima are one contact unless the barrier between them rises more than
    ``prominence`` above the higher of the two. Absent-rail points never count.
    """
    present = g < ABSENT_LIMIT
    if not present.any():
        return []
    gp = np.where(present, g, np.inf)
    left = np.concatenate(([np.inf], gp[:-1]))
    right = np.concatenate((gp[1:], [np.inf]))
    idx = np.flatnonzero(present & (gp < left) & (gp <= right))
    kept: list[int] = []
    for j in idx:
        if kept:
            k = kept[-1]
            barrier = gp[k:j + 1].max()
            if barrier - max(gp[k], gp[j]) < prominence:
                if gp[j] < gp[k]:
                    kept[-1] = int(j)
                continue
        kept.append(int(j))
    out = []
    for n, k in enumerate(kept):
        lo = 0 if n == 0 else int(kept[n - 1] + np.argmax(gp[kept[n - 1]:k + 1]))
        hi = g.size - 1 if n == len(kept) - 1 else int(k + np.argmax(gp[k:kept[n + 1] + 1]))
        # the basin stops where the rail ends
        seg = present[lo:hi + 1]
        rel = k - lo
        left_absent = np.flatnonzero(~seg[:rel])
        right_absent = np.flatnonzero(~seg[rel:])
        if left_absent.size:
            lo = lo + int(left_absent[-1]) + 1
        if right_absent.size:
            hi = k + int(right_absent[0]) - 1
        out.append((k, lo, hi))
    return out


def _monotone_run(t: np.ndarray, i0: int) -> tuple[int, int]:
    """Largest index range around ``i0`` over which ``t`` increases strictly."""
    return _run_around(np.diff(t) > 0, i0)


def _run_around(step_ok: np.ndarray, i0: int) -> tuple[int, int]:
    """Index range ``[lo, hi]`` around ``i0`` joined by steps where ``step_ok`` holds.

    ``step_ok[k]`` tells whether points ``k`` and ``k + 1`` belong together.
    """
    breaks_left = np.flatnonzero(~step_ok[:i0])
    breaks_right = np.flatnonzero(~step_ok[i0:])
    lo = int(breaks_left[-1]) + 1 if breaks_left.size else 0
    hi = i0 + int(breaks_right[0]) if breaks_right.size else step_ok.size
    return lo, hi


def _unit_gradient(f: np.ndarray) -> np.ndarray:
    """``np.gradient(f)`` (unit spacing, first-order edges) without its generic set-up."""
    if f.size < 2:
        return np.gradient(f)
    out = np.empty_like(f)
    np.subtract(f[2:], f[:-2], out=out[1:-1])
    out[1:-1] /= 2.0
    out[0] = f[1] - f[0]
    out[-1] = f[-1] - f[-2]
    return out


def local_separation(wheel_Y, wheel_Z, wheel_r, rail_Y, rail_Z, yc, zc, gamma,
                     settings: CandidateSettings) -> LocalGeometry:
    """Separation normal to the tangent plane at ``(yc, zc)`` inclined by ``gamma``.

    Both curves are in the track frame (wheel at its equilibrium height);
    ``wheel_r`` is the rolling radius of each wheel point, for the longitudinal
    curvature ``A = cos(theta) / (2 r)`` (theta: the wheel surface inclination
    there; the rail is straight along the track).
    """
    c, s = np.cos(gamma), np.sin(gamma)
    # tangent e_t = (cos g, -sin g) toward +Y, normal e_n = (sin g, cos g) into the rail
    dyw, dzw = wheel_Y - yc, wheel_Z - zc
    tw = dyw * c - dzw * s
    nw = dyw * s + dzw * c
    dyr, dzr = rail_Y - yc, rail_Z - zc
    tr = dyr * c - dzr * s
    nr = dyr * s + dzr * c
    iw = int(np.argmin(np.abs(tw)))
    ir = int(np.argmin(np.abs(tr)))
    wl, wh = _monotone_run(tw, iw)
    rl, rh = _monotone_run(tr, ir)
    t_lo = max(tw[wl], tr[rl], -settings.half_range_mm)
    t_hi = min(tw[wh], tr[rh], settings.half_range_mm)
    dt = settings.strip_width_mm
    k_lo = int(np.floor(-t_lo / dt))
    k_hi = int(np.floor(t_hi / dt))
    k_lo, k_hi = max(k_lo, 1), max(k_hi, 1)
    t = dt * np.arange(-k_lo, k_hi + 1)
    h = np.interp(t, tr[rl:rh + 1], nr[rl:rh + 1]) - np.interp(t, tw[wl:wh + 1], nw[wl:wh + 1])
    # inclination of the wheel surface along the strips, for the longitudinal curvature
    dY = _unit_gradient(wheel_Y[wl:wh + 1])
    dZ = _unit_gradient(wheel_Z[wl:wh + 1])
    theta = np.arctan2(-dZ, dY)
    r = np.interp(t, tw[wl:wh + 1], wheel_r[wl:wh + 1])
    A = 0.5 * np.abs(np.cos(np.interp(t, tw[wl:wh + 1], theta))) / r
    A = np.maximum(A, 1e-9)
    # discretisation can leave the sampled minimum a hair off zero at t = 0
    h = h - h[k_lo]
    h = np.maximum(h, 0.0)
    # keep the contiguous part around t = 0 below the separation cap (at least 3 strips)
    below = h <= settings.separation_cap_mm
    lo, hi = _run_around(below[:-1] & below[1:], k_lo)
    lo = max(min(lo, k_lo - 1), 0)
    hi = min(max(hi, k_lo + 1), t.size - 1)
    return LocalGeometry.from_samples(t[lo:hi + 1].copy(), h[lo:hi + 1].copy(), A[lo:hi + 1].copy())

