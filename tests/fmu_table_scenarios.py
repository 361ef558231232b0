"""Scenarios of the FMU's shipped contact table (solver_mode 1), run in fresh processes
(tests/test_fmu_table.py, through fmu_util.run_fresh)."""
from __future__ import annotations

import gc
import sys

from fmu_scenarios import Driver, unzip

STEP_OUTPUTS = ("switch_share", "stock_vertical_force", "switch_vertical_force", "stock_normal_force",
                "switch_normal_force", "stock_lateral_force", "switch_lateral_force", "wheel_approach",
                "stock_max_pressure", "switch_max_pressure", "contact_state")


def _tables():
    """The FMU's contact tables alive in this process (its private package's ContactTable):
    for each, whether it is lazy, its nodes computed (lazy) and kept."""
    names = [n for n in sys.modules if n.endswith(".turnout_contact.contact_table")]
    assert len(names) == 1, names
    cls = sys.modules[names[0]].ContactTable
    gc.collect()
    return [{"lazy": t.is_lazy, "computed": t._computed, "kept": t.nodes_kept, "y": [t.y_grid[0], t.y_grid[-1]]}
            for t in gc.get_objects() if type(t) is cls]


def shipped_run(fmu: str, points, params, beyond):
    """solver_mode 1 with ``params``: a step at each (s m, y m, load N) of ``points`` (the
    outputs of each, then the tables as they are), then each step of ``beyond`` ((s, y, load,
    forward_speed): steps the shipped table cannot serve), the tables again, and the log."""
    d = Driver(unzip(fmu), "table")
    d.set(solver_mode=1, **params)
    s, y, q = points[0]
    d.init(section_position=s, lateral_displacement=y, wheel_load=q)
    rows, statuses = [], []
    for s, y, q in points:
        statuses.append(d.step(1e-3, section_position=s, lateral_displacement=y, wheel_load=q))
        rows.append(d.get(*STEP_OUTPUTS))
    inside = _tables()
    for s, y, q, v in beyond:
        statuses.append(d.step(1e-3, section_position=s, lateral_displacement=y, wheel_load=q, forward_speed=v))
    after = _tables()
    d.close()
    return {"rows": rows, "statuses": statuses, "inside": inside, "after": after, "log": d.log}


if __name__ == "__main__":
    import json
    func = globals()[sys.argv[1]]
    result = func(**json.loads(sys.argv[2]))
    sys.stdout.write("\n@@RESULT@@" + json.dumps(result) + "\n")
