"""FMU scenarios of the rolling contact (creep forces), run in fresh processes by
tests/test_fmu_rolling.py through fmu_util.run_fresh(script=...)."""
from __future__ import annotations

import math
import sys
import time

from fmu_scenarios import Driver, unzip

TANGENTIAL = ("stock_tangential_force_long", "stock_tangential_force_lat", "stock_spin_moment",
              "switch_tangential_force_long", "switch_tangential_force_lat", "switch_spin_moment",
              "rail_force_x", "rail_force_y", "rail_force_z",
              "opposite_tangential_force_long", "opposite_tangential_force_lat", "opposite_spin_moment",
              "opposite_rail_force_x", "opposite_rail_force_y", "opposite_rail_force_z")
BASE = ("stock_vertical_force", "switch_vertical_force", "stock_lateral_force", "switch_lateral_force",
        "switch_share")


def rolling_points(fmu: str, points, params=None):
    """Steps at (y, s, Q, V, Omega or None, ydot, psidot); returns statuses, outputs, log."""
    d = Driver(unzip(fmu))
    d.init(**(params or {}))
    out = []
    for y, s, q, v, w, ydot, psid in points:
        inputs = dict(lateral_displacement=y, section_position=s, wheel_load=q, forward_speed=v,
                      lateral_velocity=ydot, yaw_rate=psid)
        if w is not None:
            inputs["wheelset_angular_velocity"] = w
        st = d.step(**inputs)
        out.append({"status": st, **d.get(*(TANGENTIAL + BASE))})
    d.close()
    return {"rows": out, "log": d.log}


def step_speed(fmu: str, n: int, params=None):
    """Mean time per doStep (ms) along a lateral sweep, static and with creep, measured alternately."""
    d = Driver(unzip(fmu))
    d.init(**(params or {}))
    times = {"static": 0.0, "creep": 0.0}
    for k in range(n):
        for mode in ("static", "creep"):
            y = 0.001 + 0.008 * k / n + (1e-6 if mode == "creep" else 0.0)
            t = time.perf_counter()
            d.step(lateral_displacement=y, section_position=5.2 + 0.8 * k / n, wheel_load=80e3,
                   forward_speed=0.0 if mode == "static" else 22.2, lateral_velocity=0.01)
            times[mode] += time.perf_counter() - t
    d.close()
    return {k: 1e3 * v / n for k, v in times.items()}


def reference(solver_parent: str, points, section_grid=None):
    """The library's solve at the same points (panel side), FMU units; with the FMU's
    shipped ``section_grid`` (a file), as its exact mode uses on the default panel."""
    sys.path.insert(0, solver_parent)
    from turnout_contact.model import ContactModel
    from turnout_contact.panel.section_grid import SectionGrid
    model = ContactModel(section_grid=None if section_grid is None else SectionGrid.load(section_grid))
    out = []
    for y, s, q, v, w, ydot, psid in points:
        kw = {} if v == 0.0 else dict(speed_m_s=v, angular_velocity_rad_s=w, lateral_velocity_m_s=ydot,
                                      yaw_rate_rad_s=psid)
        sol = model.solve(s, y * 1e3, q, opposite_wheel=bool(kw), **kw)
        row = {}
        for rail in ("stock", "switch", "opposite"):
            f = sol.rolling.on_rail(sol.contacts, rail) if sol.rolling else None
            row[f"{rail}_tangential_force_long"] = f.long_N if f else 0.0
            row[f"{rail}_tangential_force_lat"] = f.lat_N if f else 0.0
            row[f"{rail}_spin_moment"] = f.spin_moment_Nmm * 1e-3 if f else 0.0
        x, yy, z = sol.rolling.rail_force_N if sol.rolling else (math.nan,) * 3
        row.update(rail_force_x=x, rail_force_y=yy, rail_force_z=z)
        xo, yo, zo = sol.rolling.opposite_rail_force_N if sol.rolling else (0.0,) * 3
        row.update(opposite_rail_force_x=xo, opposite_rail_force_y=yo, opposite_rail_force_z=zo)
        out.append(row)
    return out


if __name__ == "__main__":
    import json
    func = globals()[sys.argv[1]]
    result = func(**json.loads(sys.argv[2]))
    sys.stdout.write("\n@@RESULT@@" + json.dumps(result) + "\n")
