"""The FMU driven by fmpy (each scenario in a fresh process) against the library's solve."""
from __future__ import annotations

import math

import pytest

from fmu_util import ATOL, SOLVER_SRC, run_fresh, session_fmu, shipped_section_grid, unit_of, variables

pytestmark = pytest.mark.slow

OUTPUTS = [v.name for v in variables() if v.causality.name == "output"]
POINTS = [(0.002, 5.5, 80e3, 0.0), (0.006, 5.9, 60e3, 0.0), (0.010, 6.2, 100e3, 0.0)]


#: the section grid the session FMU ships: the library solves with it where the FMU does
_SHIPPED: dict = {}


@pytest.fixture(scope="session")
def fmu(tmp_path_factory):
    path = session_fmu(tmp_path_factory)
    _SHIPPED["grid"] = shipped_section_grid(path)
    return str(path)


@pytest.fixture(scope="session")
def sweep_result(fmu):
    import fmu_scenarios
    rows = fmu_scenarios.sweep(n=60)
    return run_fresh("simulate", fmu=fmu, rows=rows, outputs=OUTPUTS)


def _reference(points, params=None):
    return run_fresh("reference", solver_parent=str(SOLVER_SRC.parent), points=points, params=params or {},
                     section_grid=_SHIPPED["grid"])


def _assert_close(name, got, want):
    tol = ATOL[unit_of(name)]
    assert got == pytest.approx(want, rel=1e-7, abs=tol), name


def _assert_rows_close(got_rows, want_rows):
    for got, want in zip(got_rows, want_rows, strict=True):
        for name in OUTPUTS:
            _assert_close(name, got[name], want[name])


def test_sweep_equals_library_solve(sweep_result):
    r = sweep_result
    # each recorded row holds the inputs the FMU solved at and the outputs it gave for them
    points = [(y, s, q, yaw) for y, s, q, yaw in zip(r["lateral_displacement"], r["section_position"],
                                                      r["wheel_load"], r["yaw_angle"])]
    assert points[0][:3] == (0.0, 5.2, 80e3) and points[-1][0] > 0.011 and points[-1][1] > 6.3
    want = _reference(points)
    got = [{name: r[name][k] for name in OUTPUTS} for k in range(len(points))]
    _assert_rows_close(got, want)


def test_sweep_is_physically_consistent(sweep_result):
    r = sweep_result
    states = set()
    for k, q in enumerate(r["wheel_load"]):
        share = r["switch_share"][k]
        assert 0.0 <= share <= 1.0
        p_st, p_sw = r["stock_vertical_force"][k], r["switch_vertical_force"][k]
        assert p_st + p_sw == pytest.approx(q, rel=1e-6)
        assert p_sw == pytest.approx(share * q, rel=1e-6, abs=1e-3)
        state = r["contact_state"][k]
        states.add(state)
        assert state == (1 if p_sw <= 1e-9 * q else 3 if p_st <= 1e-9 * q else 2)
        for rail in ("stock", "switch"):
            assert r[f"{rail}_normal_force"][k] >= r[f"{rail}_vertical_force"][k] - 1e-6
    assert 1 in states or 2 in states


def test_bad_inputs_discard_and_recover(fmu):
    r = run_fresh("bad_inputs", fmu=fmu)
    assert r["first"] == 0
    for case in r["cases"]:
        assert case["status"] == 2, case                      # fmi2Discard, not fatal
        errors = [m for m in case["log"] if m[0] >= 3]
        assert errors, case
        assert case["name"] in errors[0][2], errors            # names the variable ...
        value = case["value"]
        shown = "nan" if isinstance(value, float) and math.isnan(value) else repr(value)
        assert shown in errors[0][2], errors                   # ... and its value
        assert case["after"] == 0                              # the next valid step works
        for name in OUTPUTS:
            _assert_close(name, case["after_outputs"][name], r["first_outputs"][name])


def test_simulate_fmu_stops_cleanly_at_a_bad_input(fmu):
    import fmu_scenarios
    rows = [list(r) for r in fmu_scenarios.sweep(n=10)]
    for r in rows[6:]:
        r[1] = math.nan                      # lateral displacement NaN from t = 0.6
    res = run_fresh("simulate", fmu=fmu, rows=rows, outputs=["switch_share"])
    # pythonfmu reports fmi2Terminated after a discard: fmpy ends early, without an exception
    assert 0.5 <= res["time"][-1] < 1.0
    assert all(0.0 <= x <= 1.0 for x in res["switch_share"])


def test_bad_parameter_is_an_error_at_initialisation_and_steps_discard(fmu):
    for case in run_fresh("bad_parameters", fmu=fmu):
        assert case["init"] == 3, case                       # fmi2Error from fmi2ExitInitializationMode
        assert case["status"] == 2, case                     # later steps: fmi2Discard, no crash
        errors = [m[2] for m in case["log"] if m[0] >= 3]
        assert errors and f"{case['name']} = {case['value']!r}" in errors[0], case   # FMU name, SI value


def test_errors_reach_the_host_with_logging_off(fmu):
    r = run_fresh("quiet_errors", fmu=fmu)
    assert r["status"] == 2
    assert any(m[0] == 3 and "lateral_displacement" in m[2] for m in r["log"]), r["log"]


def test_two_instances_stay_independent(fmu):
    pa = {"pad_stiffness": 25e6, "relative_motion": True}
    pb = {"pad_stiffness": 80e6, "relative_motion": False, "wheel_radius": 0.46}
    r = run_fresh("two_instances", fmu=fmu, params_a=pa, params_b=pb, points=POINTS)
    _assert_rows_close(r["a"], _reference(POINTS, pa))
    _assert_rows_close(r["b"], _reference(POINTS, pb))
    assert any(r["a"][k]["stock_rail_deflection"] != r["b"][k]["stock_rail_deflection"] for k in range(len(POINTS)))


def test_tunable_parameter_change_rebuilds_the_model(fmu):
    params = {"pad_stiffness": 80e6, "fastener_spacing": 0.65, "relative_motion": False}
    r = run_fresh("tunable_change", fmu=fmu, params=params, point=list(POINTS[1]))
    assert r["status"] == 0
    _assert_rows_close([r["before"]], _reference([POINTS[1]]))
    _assert_rows_close([r["after"]], _reference([POINTS[1]], params))


def test_gauge_height_parameter_sets_up_the_uic_gauge(fmu):
    """UIC/EN gauge at 14 mm below the rail top (the default is China's 16 mm): as the library."""
    params = {"gauge_height": 0.014}
    r = run_fresh("tunable_change", fmu=fmu, params=params, point=list(POINTS[1]))
    assert r["status"] == 0
    _assert_rows_close([r["after"]], _reference([POINTS[1]], params))
    assert r["after"]["wheelset_roll"] != r["before"]["wheelset_roll"]   # the set-up really differs


def test_large_yaw_and_the_flange_back_position_as_the_library(fmu):
    """A yaw of 24 mrad (past the former 15 mrad limit, in flange contact) and the flange back
    moved 0.5 mm by the flange_back_position parameter (CONTACT's FBPOS): as the library."""
    point = (0.009, 5.9, 80e3, 0.024)
    params = {"flange_back_position": -0.0695}
    r = run_fresh("tunable_change", fmu=fmu, params=params, point=list(point))
    assert r["status"] == 0
    _assert_rows_close([r["after"]], _reference([point], params))
    assert r["after"]["wheelset_roll"] != r["before"]["wheelset_roll"]   # the wheels really moved


def test_in_contact_flags_and_rolling_radii(sweep_result):
    """A rail without contact says so (its positions are 0, which is also a valid position);
    the rolling radius difference is the panel-side radius minus the opposite one."""
    r = sweep_result
    for k in range(len(r["time"])):
        for rail in ("stock", "switch"):
            assert bool(r[f"{rail}_in_contact"][k]) == (r[f"{rail}_vertical_force"][k] > 0.0), (rail, k)
        assert 0.40 < r["opposite_rolling_radius"][k] < 0.46
        radii = [r[f"{rail}_rolling_radius"][k] for rail in ("stock", "switch") if r[f"{rail}_in_contact"][k]]
        assert any(r["rolling_radius_difference"][k] == pytest.approx(x - r["opposite_rolling_radius"][k], abs=1e-12)
                   for x in radii)
    assert any(not x for x in r["stock_in_contact"]) and any(r["stock_in_contact"])   # the sweep crosses over


def test_reset_gives_a_fresh_instance(fmu):
    pb = {"pad_stiffness": 60e6, "relative_motion": False}
    r = run_fresh("reset_scenario", fmu=fmu, params_b=pb, point=list(POINTS[1]))
    assert r["after_reset_defaults"] == r["fresh_defaults"]
    assert r["reset"] == r["fresh"]
    _assert_rows_close([r["reset"]], _reference([POINTS[1]], pb))
    assert len(r["warn_before"]) == 1 and len(r["warn_after"]) == 1   # warn-once memory is reset too


def test_the_same_arrays_every_step_across_a_reset(fmu):
    """Hosts set and get the same value-reference arrays every step (the runtime keeps them
    resolved): after fmi2Reset they reach the new instance's values, as a fresh instance's do."""
    # Real inputs: lateral_displacement, section_position, wheel_load, yaw_angle, forward_speed, ...
    runs = [[[0.002, 5.5, 80e3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.006, 5.9, 60e3, 0.0, 0.0, 0.0, 0.0, 0.0]],
            [[0.010, 6.2, 100e3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.004, 5.7, 90e3, 0.0, 0.0, 0.0, 0.0, 0.0]]]
    r = run_fresh("same_arrays_across_reset", fmu=fmu, runs=runs)
    assert r["after_reset"] == r["fresh_start"]
    assert r["second"] == r["fresh"]
    share = r["names"].index("switch_share")
    assert [row[share] for row in r["first"]] != [row[share] for row in r["second"]]
    # the rows are the table's answers at those inputs: within its accuracy of the exact solve
    reference = _reference([tuple(u[:4]) for u in runs[1]])
    for row, want in zip(r["second"], reference):
        assert row[share] == pytest.approx(want["switch_share"], abs=0.01)


def test_fmu_state_round_trips_exactly(fmu):
    import fmu_scenarios
    pts = [tuple(p[1:]) + (0.0,) for p in fmu_scenarios.sweep(n=8)]
    r = run_fresh("state_roundtrip", fmu=fmu, points=pts)
    assert r["restored"] == r["saved"]
    assert r["deserialized"] == r["saved"]
    assert r["second"] == r["first"]
    assert r["third"] == r["first"]


def test_section_before_tip_or_past_panel_warns_once(fmu):
    r = run_fresh("warn_once", fmu=fmu)
    assert r["statuses"] == [0] * 6
    warnings = [m[2] for m in r["log"] if m[0] == 1 and "section position" in m[2]]
    assert len(warnings) == 2, r["log"]
    assert "before the switch rail tip" in warnings[0] and "past the panel" in warnings[1]


def test_exact_normal_model_as_the_library(fmu):
    """normal_model = 'exact' (solver_mode 0): the FMU's outputs are the library's exact-model solve
    (within 1e-3: the FMU runs numpy only, so the law's nodes sit within rounding of the library's
    and the constrained CG may stop an iteration apart)."""
    rows = [(0.0, 0.006, 5.5, 80e3), (0.01, 0.006, 5.5, 80e3)]   # one case (the second step reuses it)
    r = run_fresh("simulate", fmu=fmu, rows=rows, outputs=OUTPUTS, start_values={"normal_model": "exact"})
    # each recorded row holds the inputs the FMU solved at and the outputs it gave for them
    points = [(y, s, q, 0.0) for y, s, q in zip(r["lateral_displacement"], r["section_position"], r["wheel_load"])]
    want = _reference(points, {"normal_model": "exact"})
    for k, w in enumerate(want):
        for name in ("switch_share", "stock_max_pressure", "switch_max_pressure", "wheel_approach"):
            assert r[name][k] == pytest.approx(w[name], rel=1e-3, abs=ATOL[unit_of(name)]), name
    assert max(r["switch_max_pressure"]) > 4e9   # the corner contact's exact peak (analyn: ~3.2 GPa)


def test_table_mode_agrees_with_exact(fmu, sweep_result):
    import fmu_scenarios
    rows = fmu_scenarios.sweep(n=60)
    r = run_fresh("simulate", fmu=fmu, rows=rows, outputs=OUTPUTS, start_values={"solver_mode": 1})
    exact = sweep_result
    for k, q in enumerate(exact["wheel_load"]):
        assert abs(r["switch_share"][k] - exact["switch_share"][k]) <= 0.01
        # forces within 1 % of the load (the criterion); contact points and pressures are
        # interpolated across the tread-flange jump by the table and are not held to it
        for rail in ("stock", "switch"):
            for kind in ("vertical", "normal", "lateral"):
                name = f"{rail}_{kind}_force"
                assert abs(r[name][k] - exact[name][k]) <= 0.01 * q, (k, name)


def test_table_file_built_ahead(fmu, tmp_path):
    made = run_fresh("make_table", solver_parent=str(SOLVER_SRC.parent), path=str(tmp_path / "table.npz"),
                     s_grid=[5.2 + 0.1 * k for k in range(13)], y_grid=[0.5 * k for k in range(25)])
    inside = [(0.002, 5.5, 80e3, 0.0), (0.006, 5.9, 60e3, 0.0)]
    outside = [(0.002, 3.0, 80e3, 0.0), (0.002, 5.5, 80e3, 0.002)]     # s off the grid; yaw
    r = run_fresh("table_file_run", fmu=fmu, table_file=made["path"], points=inside + outside)
    assert [row["status"] for row in r["rows"]] == [0] * 4
    want = _reference(inside + outside)
    for got, exp, (_, _, q, _) in zip(r["rows"], want, inside + outside):
        assert abs(got["switch_share"] - exp["switch_share"]) <= 0.01
        assert abs(got["switch_vertical_force"] - exp["switch_vertical_force"]) <= 0.01 * q
    _assert_rows_close(r["rows"][2:], want[2:])          # exact solve off the table / with yaw
    warned = [m[2] for m in r["log"] if m[0] == 1]
    assert any("outside the table" in w for w in warned) and any("zero yaw" in w for w in warned)


@pytest.mark.parametrize("model, words", [({"wheel": "s1002"}, ["wheel profile", "s1002", "lma"]),
                                          ({"back_to_back_mm": 1360.0}, ["back to back", "1360", "1353"])])
def test_a_table_built_for_another_model_is_refused_at_initialisation(fmu, tmp_path, model, words):
    """Issue 18 item 1: the S1002 table used with the LMA wheel gave S1002's share silently."""
    made = run_fresh("make_table", solver_parent=str(SOLVER_SRC.parent), path=str(tmp_path / "t.npz"),
                     s_grid=[5.7, 5.8, 5.9], y_grid=[1.9, 2.0, 2.1], model=model)
    r = run_fresh("table_file_init", fmu=fmu, table_file=made["path"])
    assert r["init"] == 3 and r["step"] == 2, r
    errors = [m[2] for m in r["log"] if m[0] >= 3]
    assert errors and "table_file" in errors[0] and all(w in errors[0] for w in words), errors
