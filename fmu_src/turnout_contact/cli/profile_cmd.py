"""``turnout-contact profile``: what the tool thinks a profile is."""
from __future__ import annotations

import numpy as np

from .options import add_unit_option, positive_float


def register(sub) -> None:
    p = sub.add_parser("profile", help="print a profile (built-in name or file)",
                       description="Print a wheel or rail profile, resampled, in the project "
                                   "convention (mm, y toward the field side, z down).")
    p.add_argument("source", metavar="NAME|FILE", help="built-in (s1002, lma, chn60, 60e1) or a profile file")
    p.add_argument("--csv", action="store_true", help="print y_mm,z_mm rows")
    p.add_argument("--step", type=positive_float, default=0.5, metavar="MM", help="resampling step (default 0.5)")
    add_unit_option(p)
    p.add_argument("--kind", choices=("rail", "wheel"), default=None, help="rail or wheel (text files)")
    p.set_defaults(run=run)


def run(args) -> int:
    from ..profiles import load_profile
    prof = load_profile(args.source, kind=args.kind, unit=args.unit)
    if args.csv:
        print(rows_csv(prof.resampled(args.step)))
    else:
        print(describe_profile(prof))
    return 0


def rows_csv(prof, prefix: str = "") -> str:
    head = ("rail," if prefix else "") + "y_mm,z_mm"
    lines = [head] + [f"{prefix}{y:.4f},{z:.4f}" for y, z in zip(prof.y, prof.z)]
    return "\n".join(lines)


def describe_profile(prof) -> str:
    y0, y1 = prof.domain
    yt, zt = prof.top()
    lines = [f"{prof.kind} profile {prof.name!r}: {len(prof)} points",
             f"  lateral extent {y0:.3f} .. {y1:.3f} mm, z {prof.z.min():.3f} .. {prof.z.max():.3f} mm (down)",
             f"  highest point y = {yt:.3f} mm, z = {zt:.3f} mm"]
    if prof.kind == "rail":
        from ..wheelset import gauge_face_y
        for depth in (14.0, 16.0):
            try:
                lines.append(f"  gauge face {depth:g} mm below the top at y = {gauge_face_y(prof, depth):.3f} mm")
            except ValueError as exc:
                lines.append(f"  gauge face {depth:g} mm below the top: {exc}")
    else:
        import numpy as np
        i = int(np.argmax(prof.z))
        lines.append(f"  flange tip y = {prof.y[i]:.3f} mm, flange height {prof.z[i] - float(prof.height(0.0)):.3f} mm "
                     "above the taping line (y = 0)")
    return "\n".join(lines)
