"""Contact tables: nodes give the exact solve, cells interpolate it closely, a table is used
only with the model it was built for, files round-trip, a lazy table's memory is bounded."""
from __future__ import annotations

import json

import numpy as np
import pytest

from turnout_contact import (ContactModel, InputError, ProfileFileError, Solution, TableFileError,
                             TableMismatchError, TurnoutContactError)
from turnout_contact.profiles import load_profile
from turnout_contact.contact_table import NODE_CACHE_SIZE, ContactTable

Q = 80e3
RAILS = ("stock", "switch")
POINT = ("y_rail_mm", "z_rail_mm", "y_wheel_mm", "rolling_radius_mm", "contact_angle_rad")
#: stated accuracy of max pressure and area at the nodes (table module docstring)
NODE_PATCH_REL = 0.05


@pytest.fixture(scope="module")
def model():
    return ContactModel()


@pytest.fixture(scope="module")
def table(model):
    # a slice of the paper's grid: the transfer zone, where the share changes fastest
    return ContactTable.build(model, np.arange(5.45, 5.851, 0.05), np.arange(0.0, 8.01, 0.1))


def _solve_both(model, table, s, y, q, rel):
    K = model.foundation.point_stiffness_N_per_mm if rel else None
    return model.solve(s, y, q, relative_motion=rel, opposite_wheel=False), table.solve(s, y, q, K)


def _rail_patch(sol, rail):
    on = sol.on(rail)
    return max(c.max_pressure_MPa for c in on), sum(c.area_mm2 for c in on)


def _compare(model, table, s, y, rel, q=Q):
    """Largest differences table - exact: share, forces / load, approach and deflection (mm),
    dominant point (mm, rad), max pressure and area (relative, rails carrying > 0.1 % of q)."""
    ex, tb = _solve_both(model, table, s, y, q, rel)
    d = dict(share=abs(ex.switch_share - tb.switch_share), force=0.0,
             approach=abs(ex.approach_mm - tb.approach_mm),
             deflection=abs(ex.stock_deflection_mm - tb.stock_deflection_mm),
             roll=abs(ex.roll_rad - tb.roll_rad), point=0.0, pressure=0.0, area=0.0,
             state=float(ex.state != tb.state))
    for r in RAILS:
        a, b = ex.rail_total(r), tb.rail_total(r)
        d["force"] = max(d["force"], abs(a.normal_N - b.normal_N) / q, abs(a.vertical_N - b.vertical_N) / q,
                         abs(a.lateral_N - b.lateral_N) / q)
        assert (a.dominant is None) == (b.dominant is None), (s, y, rel, r)
        if a.dominant is None:
            continue
        d["point"] = max([d["point"]] + [abs(getattr(a.dominant, f) - getattr(b.dominant, f)) for f in POINT])
        if a.normal_N > 1e-3 * q:
            (pa, aa), (pb, ab) = _rail_patch(ex, r), _rail_patch(tb, r)
            d["pressure"] = max(d["pressure"], abs(pb / pa - 1.0))
            d["area"] = max(d["area"], abs(ab / aa - 1.0))
    return d


def test_table_reproduces_the_exact_solve_at_the_reported_node(model, table):
    """Issue 18 item 3: at (5.8 m, 4 mm, 80 kN) the table gave a stock max pressure of 577 MPa
    (exact 1,484) and the switch contact on the wheel at -15.79 mm (exact -7.55): it took
    the lowest-gap point, not the contact with the largest normal force."""
    for rel in (True, False):
        ex, tb = _solve_both(model, table, 5.8, 4.0, Q, rel)
        assert isinstance(tb, Solution)
        assert tb.state == ex.state and tb.switch_share == pytest.approx(ex.switch_share, abs=1e-12)
        for r in RAILS:
            a, b = ex.rail_total(r), tb.rail_total(r)
            for f in POINT:
                assert getattr(b.dominant, f) == pytest.approx(getattr(a.dominant, f), abs=1e-12), (rel, r, f)
            (pa, aa), (pb, ab) = _rail_patch(ex, r), _rail_patch(tb, r)
            assert pb == pytest.approx(pa, rel=NODE_PATCH_REL) and ab == pytest.approx(aa, rel=NODE_PATCH_REL)


def test_table_nodes_give_the_exact_solve(model, table):
    """At the nodes every output is the exact solve's (same laws, same load sharing), max
    pressure and area within their stated tolerance; loads light and heavy, both modes."""
    worst = {}
    for s in table.s_grid[::2]:
        for y in table.y_grid[::5]:
            for q in (30e3, 130e3):
                for rel in (True, False):
                    for k, v in _compare(model, table, s, y, rel, q).items():
                        worst[k] = max(worst.get(k, 0.0), v)
    assert worst["state"] == 0.0
    for k in ("share", "force", "approach", "deflection", "roll", "point"):
        assert worst[k] < 1e-9, (k, worst[k])
    assert worst["pressure"] < NODE_PATCH_REL and worst["area"] < NODE_PATCH_REL, worst


def test_table_agrees_with_the_exact_solve_on_the_papers_grid(model, table):
    """Off-node points of the paper's grid (s step 0.01 m, y step 0.1 mm): the stated
    accuracy between nodes (table module docstring)."""
    points = [(s, y, rel) for s in np.arange(5.46, 5.85, 0.03) for y in np.arange(0.05, 8.0, 0.3)
              for rel in (True, False)]
    rows = [_compare(model, table, s, y, rel) for s, y, rel in points]
    worst = {k: max(r[k] for r in rows) for k in rows[0]}
    p95 = {k: float(np.percentile([r[k] for r in rows], 95)) for k in rows[0]}
    assert worst["share"] < 0.01 and worst["force"] < 0.01
    # Where the exact solve itself jumps inside the cell (the rigid geometry splits a candidate
    # off: the number of contacts changes and the approach steps, 0.016 mm at s = 5.62 m,
    # y = 1.84 -> 1.86 mm), the table's blend lies between the two sides of the jump.
    for (s, y, rel), r in zip(points, rows):
        jump = _exact_jump_in_cell(model, table, s, y, rel)
        assert r["approach"] < 0.01 + jump and r["deflection"] < 0.01 + jump, (s, y, rel, r, jump)
    assert worst["state"] == 0.0
    # where the dominant contact stays the same within the cell (95 % of the points)
    assert p95["point"] < 0.05 and p95["pressure"] < 0.05 and p95["area"] < 0.05, p95


def _exact_jump_in_cell(model, table, s, y, rel, n=5):
    """The largest step of the exact approach along a fine y ramp across the point's cell
    where the number of contacts changes (0 where the exact solve is continuous there)."""
    ys = table.y_grid
    k = int(np.searchsorted(ys, y)) - 1
    ramp = np.linspace(ys[k], ys[k + 1], 4 * n + 1)
    sols = [model.solve(s, v, Q, relative_motion=rel, opposite_wheel=False) for v in ramp]
    return max([abs(a.approach_mm - b.approach_mm) for a, b in zip(sols, sols[1:])
                if len(a.contacts) != len(b.contacts)] + [0.0])


def test_table_solution_has_the_solution_interface(model, table):
    sol = table.solve(5.63, 2.7, Q, model.foundation.point_stiffness_N_per_mm)
    assert isinstance(sol, Solution) and sol.relative_motion
    assert sol.state in ("stock", "switch", "both") and 0.0 <= sol.switch_share <= 1.0
    total = sum(sol.rail_total(r).vertical_N for r in RAILS)
    assert total == pytest.approx(Q, rel=1e-6)
    for c in sol.contacts:
        assert c.rail in RAILS and c.max_pressure_MPa > 0.0 and c.area_mm2 > 0.0
    assert sol.approach_mm > sol.stock_deflection_mm > 0.0
    assert set(sol.scalars()) >= {"switch_share", "stock_max_pressure_MPa", "switch_rolling_radius_mm"}


# ------------------------------------------------------------ the model a table belongs to
def _tiny(model):
    return ContactTable.lazy(model, [5.75, 5.8], [1.9, 2.0])


def test_table_refuses_another_wheel_profile_and_names_both(tmp_path):
    """Issue 18 item 1: a table built for the S1002 wheel was used with the LMA wheel."""
    table = _tiny(ContactModel(wheel="s1002"))
    with pytest.raises(TableMismatchError) as e:
        table.check_model(ContactModel())
    assert "wheel profile: table built for 's1002', model uses 'lma'" in str(e.value)
    assert isinstance(e.value, TurnoutContactError)
    path = table.save(tmp_path / "t.npz")
    with pytest.raises(TableMismatchError) as e:
        ContactTable.load(path, model=ContactModel())
    assert "t.npz" in str(e.value) and "rebuild it with turnout-contact table" in str(e.value)
    back = ContactTable.load(path, model=ContactModel(wheel="s1002"))
    # (a file's force laws are float32: tests/test_table_file.py)
    assert back.solve(5.8, 2.0, Q, None).switch_share == pytest.approx(table.solve(5.8, 2.0, Q, None).switch_share,
                                                                        abs=1e-7)


def test_table_refuses_other_dimensions_panel_and_constants():
    table = _tiny(ContactModel(back_to_back_mm=1360.0))
    with pytest.raises(TableMismatchError) as e:
        table.check_model(ContactModel())
    assert e.value.differences == ["back to back: table built for 1360 mm, model uses 1353 mm"]
    with pytest.raises(TableMismatchError) as e:
        _tiny(ContactModel()).check_model(ContactModel(plain_rail="chn60", gauge_height_mm=14.0,
                                                       material=None, wheel_radius_mm=460.0))
    msg = str(e.value)
    for part in ("panel: table built for 'cn60_18', model uses 'plain track, rail chn60'",
                 "wheel radius: table built for 430 mm, model uses 460 mm",
                 "gauge height: table built for 16 mm, model uses 14 mm"):
        assert part in msg


def test_table_accepts_the_same_model_and_another_support():
    """The support's stiffness is an argument of each step: a table does not depend on it."""
    _tiny(ContactModel()).check_model(ContactModel(pad_stiffness_N_per_mm=60e3, fastener_spacing_mm=650.0))


def test_table_refuses_an_edited_profile_file_of_the_same_name(tmp_path):
    lma = load_profile("lma")
    f = tmp_path / "wheel.csv"
    np.savetxt(f, np.column_stack((lma.y, lma.z)), delimiter=",", header="y_mm,z_mm", comments="")
    table = _tiny(ContactModel(wheel=str(f)))
    table.check_model(ContactModel(wheel=str(f)))
    bump = 0.05 * np.exp(-((lma.y - lma.y[len(lma.y) // 2]) / 5.0) ** 2)
    np.savetxt(f, np.column_stack((lma.y, lma.z + bump)), delimiter=",", header="y_mm,z_mm", comments="")
    with pytest.raises(TableMismatchError) as e:
        table.check_model(ContactModel(wheel=str(f)))
    assert "wheel profile" in str(e.value) and "content" in str(e.value)


def test_table_files_of_an_older_format_or_no_table_are_table_file_errors(table, tmp_path, model):
    old = tmp_path / "old.npz"
    np.savez(old, s_grid=table.s_grid, y_grid=table.y_grid,
             meta=np.array(json.dumps({"format": "turnout-contact-table/3", "model": model.describe()})))
    with pytest.raises(TableFileError) as e:
        ContactTable.load(old, model=model)
    assert "old.npz" in str(e.value) and "rebuild it with turnout-contact table" in str(e.value)
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a table")
    with pytest.raises(TableFileError) as e:
        ContactTable.load(bad, model=model)
    assert "bad.npz" in str(e.value) and not isinstance(e.value, ProfileFileError)
    other = tmp_path / "other.npz"
    np.savez(other, x=np.zeros(3))
    with pytest.raises(TableFileError, match="not a contact table"):
        ContactTable.load(other, model=model)


# -------------------------------------------------------------------- files and lazy tables
def test_table_file_round_trips(model, table, tmp_path):
    """Saved and loaded, the same table within the float32 of its force laws and patch logs
    (tests/test_table_file.py holds the bounds)."""
    from test_table_file import assert_same_within_file_precision
    path = table.save(tmp_path / "tab")
    back = ContactTable.load(path, model=model)
    assert np.array_equal(back.s_grid, table.s_grid) and np.array_equal(back.y_grid, table.y_grid)
    for s, y in ((5.63, 2.7), (5.8, 4.0)):
        assert_same_within_file_precision(back.solve(s, y, Q, 7e4), table.solve(s, y, Q, 7e4))
    assert back.meta["model"]["panel"] == "cn60_18"


def test_table_outside_its_grid_is_an_input_error(table):
    with pytest.raises(InputError):
        table.solve(7.0, 1.0, Q, None)
    with pytest.raises(InputError):
        table.solve(5.6, 1.0, -1.0, None)


def test_lazy_table_builds_only_the_cells_it_visits_and_equals_the_dense_one(model, table):
    lazy = ContactTable.lazy(model, table.s_grid, table.y_grid)
    assert lazy.nodes_built == 0
    for s, y in ((5.63, 2.73), (5.47, 0.33), (5.81, 7.95)):   # three cells, four nodes each
        a = table.solve(s, y, Q, 7e4)
        b = lazy.solve(s, y, Q, 7e4)
        assert a.to_dict() == b.to_dict()
    assert lazy.nodes_built == 12
    default = model.tabulated()
    assert default.covers(5.8, 3.0) and default.covers(0.0, -10.0) and default.is_lazy
    assert default.node_cache_size == NODE_CACHE_SIZE


def test_lazy_table_keeps_a_bounded_number_of_nodes(model):
    """Issue 18 item 8: a lazily filled table grew without bound along a run. A run along
    the panel, twice: the nodes kept stay within the cache, and the second pass (its nodes
    computed again) gives the same results as the first."""
    lazy = ContactTable.lazy(model, np.round(np.arange(4.0, 7.01, 0.05), 6), [2.9, 3.0, 3.1], node_cache_size=16)
    ramp = [(s, 3.0 + 0.04 * np.sin(7 * s)) for s in np.linspace(4.0, 7.0, 150)]
    first = [lazy.solve(s, y, Q, None).to_dict() for s, y in ramp]
    assert lazy.nodes_built > 60 and lazy.nodes_kept <= 16
    second = [lazy.solve(s, y, Q, None).to_dict() for s, y in ramp]
    assert second == first and lazy.nodes_kept <= 16 and lazy.nodes_built > 120
    s, y = ramp[-1]
    node = lazy.solve(7.0, 3.0, Q, None)
    assert node.switch_share == pytest.approx(model.solve(7.0, 3.0, Q, relative_motion=False).switch_share, abs=1e-12)
