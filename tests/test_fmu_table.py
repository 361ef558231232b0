"""The contact table build_fmu.py ships in the FMU: the default panel's whole table (tip to end,
y -2 to 14 mm, the paper's cell), within the documented table accuracy of the exact solve
off-node over all of it, and what the FMU's solver_mode 1 runs on from its first step; another
model falls back to tables filled along the run, with a message naming what differs."""
from __future__ import annotations

import zipfile

import numpy as np
import pytest

from fmu_util import ATOL, run_fresh, session_fmu, unit_of
from test_table_rails import FLANGE_ANGLE_RAD, _diff
from turnout_contact import ContactModel
from turnout_contact.contact_table import SHIPPED_TABLE_NAME, SHIPPED_Y_RANGE_MM, ContactTable, TableMode
from turnout_contact.model_identity import model_identity

SCRIPT = "fmu_table_scenarios.py"


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return session_fmu(tmp_path_factory)


@pytest.fixture(scope="module")
def model():
    return ContactModel()


@pytest.fixture(scope="module")
def shipped(fmu, model, tmp_path_factory):
    """The FMU's table, extracted and loaded by the library."""
    path = tmp_path_factory.mktemp("shipped") / SHIPPED_TABLE_NAME
    with zipfile.ZipFile(fmu) as z:
        info = z.getinfo(f"resources/{SHIPPED_TABLE_NAME}")
        assert info.compress_type == zipfile.ZIP_DEFLATED      # in the archive; the file inside is stored
        path.write_bytes(z.read(info))
    return ContactTable.load(path, model=model, shared=True)


def test_the_shipped_table_is_the_whole_default_panel_at_the_papers_cell(shipped, model):
    lazy = model.tabulated()
    s, y = shipped.s_grid, shipped.y_grid
    # the lazy table's nodes (so a run crossing from one to the other sees the same laws)
    assert np.array_equal(s, lazy.s_grid) and s[0] == 0.0 and s[-1] >= model.panel.s_range[1]
    assert np.allclose(np.diff(s), 0.05, atol=1e-9) and np.allclose(np.diff(y), 0.1, atol=1e-9)
    assert (y[0], y[-1]) == pytest.approx(SHIPPED_Y_RANGE_MM, abs=1e-9)
    assert set(y.tolist()) <= set(lazy.y_grid.tolist())
    assert shipped.nodes_without_equilibrium == 0
    assert shipped.built_for == model_identity(model)


def _off_node(shipped, n_centres, n_random, seed):
    """Cell centres and random points, tip to the panel's last section, y over the table;
    loads 30 to 130 kN, relative motion on and off by turns."""
    rng = np.random.default_rng(seed)
    s_end = 10.962
    s, y = shipped.s_grid, shipped.y_grid
    i = rng.integers(0, np.searchsorted(s, s_end) - 1, n_centres)
    j = rng.integers(0, y.size - 1, n_centres)
    pts = list(zip(0.5 * (s[i] + s[i + 1]), 0.5 * (y[j] + y[j + 1])))
    pts += list(zip(rng.uniform(0.0, s_end, n_random), rng.uniform(y[0], y[-1], n_random)))
    return [(float(a), float(b), float(rng.uniform(30e3, 130e3)), k % 2 == 0) for k, (a, b) in enumerate(pts)]


#: share of the off-node points at which the table may miss the stated bounds: cells across
#: which the contact jumps (a flange climbing the switch rail, y about 9.2 to 10 mm: the contact
#: angle goes from 0.6 to 1.1-1.3 rad inside a cell of 0.1 mm, a second flange contact appears;
#: the normal force there is the vertical one over cos(angle)), measured 2 % of the points
JUMP_CELLS_AT_MOST = 0.05
#: ... at which it stays within the range of the exact solutions at the cell's corners (fraction of the load)
CORNER_RANGE_TOL = 1e-3


def _values(sol):
    """Switch share, then each rail's normal, lateral and vertical force (N)."""
    out = [sol.switch_share]
    for rail in ("stock", "switch"):
        tot = sol.rail_total(rail)
        out += [tot.normal_N, tot.lateral_N, tot.vertical_N]
    return np.array(out)


def test_the_shipped_table_agrees_with_the_exact_solve_off_node_over_the_whole_panel(shipped, model):
    """contact_table's stated accuracy between nodes: switch share within 0.01, vertical forces
    within 1 % of the load, the same state; normal and lateral forces within 1 % of the load on
    the tread, 3 % on a flange (contact angle above FLANGE_ANGLE_RAD). Where it is not (at most
    JUMP_CELLS_AT_MOST of the points), the table blends its corners across the jump of the
    contact: its share and forces within the range of the exact solutions at the cell's corners."""
    K = model.foundation.point_stiffness_N_per_mm
    points = _off_node(shipped, 150, 150, seed=13)
    worst, off = {"share": 0.0, "vertical": 0.0, "tread": 0.0, "flange": 0.0}, []
    for s, y, q, rel in points:
        ex = model.solve(s, y, q, relative_motion=rel, opposite_wheel=False)
        tb = shipped.solve(s, y, q, K if rel else None)
        d = _diff(ex, tb, q)
        flange = max(c.contact_angle_rad for c in ex.contacts) > FLANGE_ANGLE_RAD
        assert not d["state"], (s, y, q, rel, d)
        for k, v in (("share", d["share"]), ("vertical", d["vertical"]),
                     ("flange" if flange else "tread", d["normal_lateral"])):
            worst[k] = max(worst[k], v)
        if d["share"] >= 0.01 or d["vertical"] >= 0.01 or d["normal_lateral"] >= (0.03 if flange else 0.01):
            i = min(int(np.searchsorted(shipped.s_grid, s, "right")) - 1, shipped.s_grid.size - 2)
            j = min(int(np.searchsorted(shipped.y_grid, y, "right")) - 1, shipped.y_grid.size - 2)
            corners = np.array([_values(model.solve(float(shipped.s_grid[a]), float(shipped.y_grid[b]), q,
                                                    relative_motion=rel, opposite_wheel=False))
                                for a in (i, i + 1) for b in (j, j + 1)])
            v, scale = _values(tb), np.array([1.0] + [q] * 6)
            beyond = np.max(np.maximum(corners.min(axis=0) - v, v - corners.max(axis=0)) / scale)
            assert beyond < CORNER_RANGE_TOL, (s, y, q, rel, d, beyond)
            off.append((round(s, 3), round(y, 3), round(d["share"], 4), round(d["normal_lateral"], 3)))
    print(f"largest differences (share; forces of the load): {worst}; off the bounds at {len(off)} of "
          f"{len(points)} points (s, y, share, normal/lateral): {off}")
    assert len(off) <= JUMP_CELLS_AT_MOST * len(points), off


def _run(fmu, points, params=None, beyond=()):
    return run_fresh("shipped_run", script=SCRIPT, fmu=str(fmu), points=points, params=params or {},
                     beyond=list(beyond))


def test_the_fmu_runs_on_the_shipped_table_from_its_first_step(fmu, shipped, model):
    """A fresh process: no node is built along a run inside the table (the lazy table computed
    none), each step gives the library's step on the shipped table; a step beyond its y range
    and a creep step come from the lazy table, not the exact solve."""
    rng = np.random.default_rng(4)
    pts = [(float(5.0 + 0.0025 * k), float(0.002 + 0.004 * k / 40), float(rng.uniform(30e3, 130e3)))
           for k in range(40)]
    r = _run(fmu, pts, beyond=[(5.8, 0.0153, 80e3, 0.0), (5.8, 0.003, 80e3, 20.0)])
    assert r["statuses"] == [0] * (len(pts) + 2), r["log"]
    lazy, = [t for t in r["inside"] if t["lazy"]]
    table, = [t for t in r["inside"] if not t["lazy"]]
    assert lazy["computed"] == 0 and table["kept"] >= 4
    assert table["y"] == pytest.approx(SHIPPED_Y_RANGE_MM)
    assert any(status == 0 and "tables shipped in the FMU" in m for status, _, m in r["log"])
    lazy_after, = [t for t in r["after"] if t["lazy"]]
    assert lazy_after["computed"] > 0
    assert not any("exact solve" in m for _, _, m in r["log"]), r["log"]
    mode = TableMode(model, shipped)
    for (s, y, q), row in zip(pts, r["rows"]):
        sol, why = mode.solve(s, y * 1e3, q, opposite_wheel=False)
        assert why is None
        want = sol.scalars()
        assert row["switch_share"] == pytest.approx(want["switch_share"], abs=1e-9)
        for rail in ("stock", "switch"):
            for kind in ("vertical", "normal", "lateral"):
                name = f"{rail}_{kind}_force"
                assert row[name] == pytest.approx(want[f"{rail}_{kind}_N"], abs=ATOL[unit_of(name)]), name
        assert row["wheel_approach"] == pytest.approx(want["approach_mm"] * 1e-3, abs=ATOL["m"])


def test_another_model_falls_back_to_the_lazy_table_and_says_why(fmu):
    r = _run(fmu, [(5.8, 0.003, 80e3), (5.85, 0.0031, 80e3)], params={"wheel_radius": 0.45})
    assert r["statuses"] == [0, 0]
    lazy, = r["inside"]
    assert lazy["lazy"] and lazy["computed"] > 0
    said = [(status, m) for status, _, m in r["log"] if "tables shipped in the FMU" in m]
    assert len(said) == 1 and said[0][0] == 0, r["log"]
    assert "wheel radius: table built for 430 mm, model uses 450 mm" in said[0][1]
