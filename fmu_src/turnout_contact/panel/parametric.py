"""A switch panel built from a rail head and the width/lowering tables.

The stock rail is the head inclined by ``cant`` (tan of the angle, 1:40 by
default; about its top point), placed so its gauge face 16 mm below the top
is at ``stock_gauge_face_y_mm``. The switch
rail at ``s`` is the same inclined head, in the switch rail's own frame with
its running edge at the stock gauge face, planed and machined by
:class:`~.planing.SectionShape` to the top width ``w(s)`` and the top-to-top
lowering ``h(s)`` of the tables, then moved by ``-(w + gap)`` into the panel
frame (closed position: its machined side ``gap`` from the stock gauge face).

The shape parameters default to what the 07(009) No.18 sections show: 1:4
flanks on both sides below the head, the gauge flank leaving the head's
gauge face 14 mm below the top, R1.5 edges, and a gauge corner that takes
half the crown's lowering.
"""
from __future__ import annotations

import copy
import hashlib

import numpy as np

from ..errors import InputError
from ..profiles.profile import Profile
from ..profiles.rail_heads import RAIL_CANT, canted, chn60
from ..validation import check_real
from .measure import gauge_side_y
from .planing import SectionShape
from .switch_panel import GAUGE_HEIGHT_MM, SwitchPanel
from .key_sections import CN60_18_LOWERING, CN60_18_WIDTH, KeyTable

#: where the 07(009) sections put the stock gauge face, 16 mm below the top (mm)
CN60_18_STOCK_GAUGE_FACE_Y = -35.5


class ParametricPanel(SwitchPanel):
    """Stock rail = inclined head; switch rail = the head planed to w(s), h(s)."""

    def __init__(self, name: str = "cn60_18", head: Profile | None = None,
                 width: KeyTable = CN60_18_WIDTH, lowering: KeyTable = CN60_18_LOWERING,
                 cant: float = RAIL_CANT,
                 stock_gauge_face_y_mm: float = CN60_18_STOCK_GAUGE_FACE_Y,
                 gap_mm: float = 0.0, gauge_height_mm: float = GAUGE_HEIGHT_MM,
                 joint_depth_mm: float = 14.0, section_depth_mm: float = 23.0,
                 crown_radius_mm: float = 300.0, corner_share: float = 0.5,
                 flank_slope: float = 0.25, machined_slope: float = 0.25,
                 edge_radius_mm: float = 1.5):
        head = chn60() if head is None else head
        cant = check_real("cant", cant, lo=-0.2, hi=0.2)
        inclined = canted(head, cant) if cant else head
        gh = check_real("gauge_height_mm", gauge_height_mm, lo=0.0, lo_open=True)
        g_y = check_real("stock_gauge_face_y_mm", stock_gauge_face_y_mm)
        stock = inclined.shifted(g_y - gauge_side_y(inclined, gh)).renamed(f"{name} stock rail")
        super().__init__(name, stock, (width.s[0], width.s[-1]), gap_mm, gh)
        self.width_table = width
        self.lowering_table = lowering
        z_top = self.stock_top_z
        joint = check_real("joint_depth_mm", joint_depth_mm, lo=0.0, hi=gh)
        slope = check_real("flank_slope", flank_slope, lo=0.0, lo_open=True)
        # the switch head sits where the gauge flank leaves its face at the joint depth
        joint_y = g_y + (gh - joint) * slope
        switch_head = inclined.shifted(joint_y - gauge_side_y(inclined, joint))
        self.shape = SectionShape(
            head=switch_head, gauge_y=g_y, gauge_z=z_top + gh, joint_z=z_top + joint,
            bottom_z=z_top + check_real("section_depth_mm", section_depth_mm, lo=gh, lo_open=True),
            crown_radius_mm=check_real("crown_radius_mm", crown_radius_mm, lo=0.0, lo_open=True),
            corner_share=check_real("corner_share", corner_share, lo=0.0, hi=1.0),
            flank_slope=slope,
            machined_slope=check_real("machined_slope", machined_slope, lo=0.0),
            edge_radius_mm=check_real("edge_radius_mm", edge_radius_mm, lo=0.0))
        #: planing depths interpolated along s instead of searched (None: exact sections)
        self.section_grid = None

    def _top_width(self, s_m: float) -> float:
        return self.width_table(s_m)

    def section_kinks(self) -> tuple[float, ...]:
        """The key sections of the width and lowering tables (the lowering is piecewise linear)."""
        return tuple(sorted(set(self.width_table.s) | set(self.lowering_table.s)))

    def design_lowering(self, s_m) -> float:
        """The lowering table's value at ``s`` (mm); :meth:`lowering` is what the
        built section has (they differ only near the tip, see :meth:`_build_switch`)."""
        return float(self.lowering_table(check_real("s_m", s_m)))

    def _build_switch(self, s_m: float) -> Profile:
        """Plane the head to ``w(s)`` and to the table lowering, top to top.

        Near the tip (lowering above about 15 mm) the section is a wedge of the
        two 1:4 flanks whose rounded apex cannot sink as deep as the table
        asks: there the section is as low as the wedge allows (about 21 mm at
        the tip itself, 23 mm in the table), well out of the tread's reach.
        """
        w = self.width_table(s_m)
        grid = self.section_grid
        target = self.stock_top_z + self.lowering_table(s_m)
        delta = None
        if grid is not None and grid.s_range[0] <= s_m <= grid.s_range[1]:
            delta = self.shape.delta_near(w, target, grid.depth(s_m))
        if delta is None:
            delta = self.shape.delta_for_top(w, target)
        y, z = self.shape.samples(w, delta)
        # the samples are valid by construction (increasing y, finite heights): not checked again
        return Profile.from_valid_samples(y - w - self.gap_mm, z, "rail", f"{self.name} switch rail s={s_m:.6f} m")

    def planing_depth(self, s_m) -> float:
        """The exact planing depth (mm) of the section at ``s`` (tip to last section):
        the one that puts its top at the table lowering (see :meth:`_build_switch`)."""
        s = min(max(check_real("s_m", s_m), self.s_range[0]), self.s_range[1])
        return self.shape.delta_for_top(self.width_table(s), self.stock_top_z + self.lowering_table(s))

    def design_fingerprint(self) -> str:
        """Hash (16 hex digits) of everything the sections are made from: the rails' points,
        the shape, the tables, the gap. Cheap (no section is built), unlike the model
        identity's content hash, which samples built sections."""
        h = hashlib.sha256(type(self).__name__.encode())
        for p in (self._stock, self.shape.head):
            h.update(np.ascontiguousarray(p.y).tobytes())
            h.update(np.ascontiguousarray(p.z).tobytes())
        fields = {k: v for k, v in vars(self.shape).items() if k != "head"}
        h.update(repr((sorted(fields.items()), self.width_table, self.lowering_table, self.gap_mm,
                       self.gauge_height_mm)).encode())
        return h.hexdigest()[:16]

    def with_section_grid(self, grid) -> "ParametricPanel":
        """This panel with its planing depths taken from ``grid`` (a
        :class:`~.section_grid.SectionGrid` built for it) instead of searched for each ``s``."""
        if self.section_grid is not None:
            raise InputError("section_grid", "given twice", "this panel already uses a section grid")
        mine = self.design_fingerprint()
        if grid.panel_fingerprint != mine:
            raise InputError("section_grid", grid.panel_fingerprint,
                             f"was built for another panel than this {self.name!r} (design {mine})")
        out = copy.copy(self)       # a fresh section cache (see SwitchPanel.__getstate__)
        out.section_grid = grid
        return out


def cn60_18(**options) -> ParametricPanel:
    """The default panel: CN60-1100-1:18 (07(009) No.18) from CHN60 arcs and tables."""
    return ParametricPanel(name="cn60_18", **options)
