"""The result of one static solve and its JSON form.

Keys follow CONTACT's habit of plain, unit-suffixed names. Positions are in
each rail profile's own frame (as its file or built-in definition gives it),
wheel positions in the wheel profile's frame, forces on the rail: vertical
downward, lateral toward the rail's field side.
"""
from __future__ import annotations

import json
import math
from dataclasses import field
from functools import cached_property
from operator import attrgetter
from typing import TYPE_CHECKING

import numpy as np

from .contact.patch import ContactPatch
from .geometry import RigidContact
from .records import frozen

if TYPE_CHECKING:
    from .load_sharing import ForceLaw

STATES = ("none", "stock", "switch", "both")
#: a rail whose vertical force is below this fraction of the load does not count as touching
ACTIVE_FRACTION = 1e-9


def contact_state(stock_N: float, switch_N: float, load_N: float, stock_is_primary: bool):
    """``(state, switch_share)`` from the rails' vertical forces.

    Without load nothing carries force (state 'none'); the share is then the
    limit Q -> 0, i.e. all on the rail of the rigid primary point.
    """
    if load_N <= 0.0:
        return "none", 0.0 if stock_is_primary else 1.0
    tiny = ACTIVE_FRACTION * load_N
    on_st, on_sw = stock_N > tiny, switch_N > tiny
    state = "both" if (on_st and on_sw) else ("stock" if on_st else "switch")
    return state, min(max(switch_N / load_N, 0.0), 1.0)


@frozen
class ContactResult:
    """One contact that carries load (or the rigid primary point at zero load)."""

    rail: str                    # 'stock', 'switch' or 'opposite'
    y_rail_mm: float
    z_rail_mm: float
    y_wheel_mm: float
    rolling_radius_mm: float
    contact_angle_rad: float
    normal_force_N: float
    vertical_force_N: float
    lateral_force_N: float
    penetration_mm: float        # normal approach of the contact
    max_pressure_MPa: float
    area_mm2: float
    x_offset_mm: float = 0.0     # longitudinal offset from the axle plane (yaw)
    law: ForceLaw | None = field(default=None, repr=False, compare=False)  # the candidate's force law

    @cached_property
    def patch(self) -> ContactPatch | None:
        """The contact patch (None without penetration), built on first access: a sweep row
        needs only ``max_pressure_MPa`` and ``area_mm2``, which the solve gives without it."""
        if self.law is None or not self.penetration_mm > 0.0:
            return None
        return self.law.patch(self.penetration_mm)

    @cached_property
    def pressure_field(self):
        """With ``normal_model='exact'``: the pressure on the solution's grid
        (``contact.exact.ExactSolution``), built on first access; None otherwise."""
        if self.law is None or not self.penetration_mm > 0.0:
            return None
        return self.law.pressure_field(self.penetration_mm)

    def to_dict(self, patch: bool = False) -> dict:
        d = {
            "rail": self.rail,
            "y_rail_mm": self.y_rail_mm,
            "z_rail_mm": self.z_rail_mm,
            "y_wheel_mm": self.y_wheel_mm,
            "rolling_radius_mm": self.rolling_radius_mm,
            "contact_angle_rad": self.contact_angle_rad,
            "normal_force_N": self.normal_force_N,
            "vertical_force_N": self.vertical_force_N,
            "lateral_force_N": self.lateral_force_N,
            "penetration_mm": self.penetration_mm,
            "max_pressure_MPa": self.max_pressure_MPa,
            "area_mm2": self.area_mm2,
        }
        if patch:
            d["patch"] = _patch_dict(self.patch)
            field_ = self.pressure_field
            if field_ is not None:
                d["pressure_field"] = field_.to_dict()
        return d


def dominant(contacts):
    """The contact carrying the largest normal force (the first of equals), None if there is none:
    the contact a rail's positions, radius and angle are given at."""
    return max(contacts, key=_normal_force, default=None)


_normal_force = attrgetter("normal_force_N")


@frozen
class RailTotal:
    """Forces summed over the contacts of one rail, and its dominant contact."""

    rail: str
    normal_N: float
    vertical_N: float
    lateral_N: float
    dominant: ContactResult | None   # the contact with the largest normal force

    @property
    def n_contacts(self) -> int:
        return 0 if self.dominant is None else 1


@frozen
class Solution:
    """Static contact solution of one case."""

    s_m: float
    y_mm: float
    yaw_mrad: float
    load_N: float
    relative_motion: bool
    state: str
    switch_share: float
    roll_rad: float
    approach_mm: float
    stock_deflection_mm: float
    contacts: tuple[ContactResult, ...]
    rigid: RigidContact = field(repr=False, compare=False)
    #: creepages and tangential forces (a rolling.RollingSolution) when solved with a speed, else None
    rolling: object = field(default=None, repr=False, compare=False)

    def on(self, rail: str) -> tuple[ContactResult, ...]:
        return tuple(c for c in self.contacts if c.rail == rail)

    def rail_total(self, rail: str) -> RailTotal:
        cs = self.on(rail)
        if not cs:
            return RailTotal(rail, 0.0, 0.0, 0.0, None)
        dom = dominant(cs)
        return RailTotal(rail=rail,
                         normal_N=float(sum(c.normal_force_N for c in cs)),
                         vertical_N=float(sum(c.vertical_force_N for c in cs)),
                         lateral_N=float(sum(c.lateral_force_N for c in cs)),
                         dominant=dom)

    @property
    def secondary_gap_mm(self) -> float:
        return self.rigid.secondary_gap_mm

    @property
    def opposite_rolling_radius_mm(self) -> float:
        """Rolling radius of the opposite wheel at its rigid contact point (nan if none)."""
        return self.rigid.opposite_rolling_radius_mm

    @property
    def rolling_radius_difference_mm(self) -> float:
        """Panel-side wheel's rolling radius at its dominant contact (largest normal force on
        stock or switch rail) minus the opposite wheel's: what the equivalent conicity is
        computed from. nan where the panel-side wheel has no contact."""
        panel = [c for c in self.contacts if c.rail in ("stock", "switch")]
        if not panel:
            return math.nan
        return dominant(panel).rolling_radius_mm - self.opposite_rolling_radius_mm

    def to_dict(self, patches: bool = False) -> dict:
        d = {
            "state": self.state,
            "switch_share": self.switch_share,
            "roll_rad": self.roll_rad,
            "approach_mm": self.approach_mm,
            "stock_deflection_mm": self.stock_deflection_mm,
            "contacts": [c.to_dict(patch=patches) for c in self.contacts],
        }
        return d if self.rolling is None else self.rolling.add_to(d)

    def to_json(self, patches: bool = False, **kw) -> str:
        return json.dumps(_finite(self.to_dict(patches=patches)), **kw)

    def scalars(self) -> dict:
        """Flat scalar fields (one row of a sweep table)."""
        row = {"s_m": self.s_m, "y_mm": self.y_mm, "yaw_mrad": self.yaw_mrad, "load_N": self.load_N,
               "relative_motion": self.relative_motion, "state": self.state,
               "switch_share": self.switch_share, "roll_rad": self.roll_rad,
               "approach_mm": self.approach_mm, "stock_deflection_mm": self.stock_deflection_mm,
               "g_stock_mm": self.rigid.g_stock_mm, "g_switch_mm": self.rigid.g_switch_mm}
        for rail in ("stock", "switch"):
            t = self.rail_total(rail)
            d = t.dominant
            on = self.on(rail)    # once: a sweep asks for millions of rows
            row.update({
                f"{rail}_normal_N": t.normal_N, f"{rail}_vertical_N": t.vertical_N,
                f"{rail}_lateral_N": t.lateral_N,
                f"{rail}_n_contacts": len(on),
                f"{rail}_y_rail_mm": d.y_rail_mm if d else math.nan,
                f"{rail}_z_rail_mm": d.z_rail_mm if d else math.nan,
                f"{rail}_y_wheel_mm": d.y_wheel_mm if d else math.nan,
                f"{rail}_rolling_radius_mm": d.rolling_radius_mm if d else math.nan,
                f"{rail}_contact_angle_rad": d.contact_angle_rad if d else math.nan,
                f"{rail}_max_pressure_MPa": max((c.max_pressure_MPa for c in on), default=0.0),
                f"{rail}_area_mm2": float(sum(c.area_mm2 for c in on)),
            })
        return row


def _patch_dict(p: ContactPatch | None) -> dict | None:
    if p is None:
        return None
    x, t, pr = p.pressure_grid()
    return {
        "outline_x_t_mm": np.asarray(p.outline).tolist(),
        "strip_t_mm": p.t_mm.tolist(),
        "strip_half_length_mm": p.half_length_mm.tolist(),
        "strip_p0_MPa": p.p0_MPa.tolist(),
        "grid_x_mm": np.asarray(x).tolist(),
        "grid_t_mm": np.asarray(t).tolist(),
        "grid_pressure_MPa": np.asarray(pr).tolist(),
    }


def _finite(obj):
    """JSON has no inf/NaN: write them as null."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj
