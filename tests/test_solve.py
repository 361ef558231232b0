"""The static solve end to end on the cn60_18 panel with the LMA wheel (issue 4)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from turnout_contact import ContactModel, InputError, solve

Q = 80e3
JSON_KEYS = {"state", "switch_share", "roll_rad", "approach_mm", "stock_deflection_mm", "contacts"}
CONTACT_KEYS = {"rail", "y_rail_mm", "z_rail_mm", "y_wheel_mm", "rolling_radius_mm", "contact_angle_rad",
                "normal_force_N", "vertical_force_N", "lateral_force_N", "penetration_mm",
                "max_pressure_MPa", "area_mm2"}


@pytest.fixture(scope="module")
def model():
    return ContactModel()


def test_json_form_has_exactly_the_documented_keys(model):
    sol = model.solve(5.8, 3.0, Q)
    d = json.loads(sol.to_json())
    assert set(d) == JSON_KEYS
    assert d["contacts"] and all(set(c) == CONTACT_KEYS for c in d["contacts"])
    assert {c["rail"] for c in d["contacts"]} >= {"opposite"}
    with_patches = json.loads(sol.to_json(patches=True))
    assert all("patch" in c for c in with_patches["contacts"])


@pytest.mark.parametrize("s, y", [(5.2, 0.0), (5.8, 3.0), (5.8, 8.0), (6.4, 4.0), (5.5, 6.5)])
@pytest.mark.parametrize("relative", [True, False])
def test_forces_add_up_to_the_load_and_share_is_a_fraction(model, s, y, relative):
    sol = model.solve(s, y, Q, relative_motion=relative)
    panel = [c for c in sol.contacts if c.rail != "opposite"]
    assert sum(c.vertical_force_N for c in panel) == pytest.approx(Q, rel=1e-6)
    assert sum(c.vertical_force_N for c in sol.on("opposite")) == pytest.approx(Q, rel=1e-6)
    assert 0.0 <= sol.switch_share <= 1.0
    assert sol.switch_share == pytest.approx(sol.rail_total("switch").vertical_N / Q, abs=1e-9)
    for c in sol.contacts:
        # frictionless: the force is normal to the contact plane
        assert c.vertical_force_N == pytest.approx(c.normal_force_N * math.cos(c.contact_angle_rad), rel=1e-9)
        assert c.lateral_force_N == pytest.approx(c.normal_force_N * math.sin(c.contact_angle_rad), rel=1e-9, abs=1e-9)
        assert c.max_pressure_MPa > 0 and c.area_mm2 > 0 and c.penetration_mm > 0
    if not relative:
        assert sol.stock_deflection_mm == 0.0
    else:
        st = sol.rail_total("stock").vertical_N
        assert sol.stock_deflection_mm == pytest.approx(st / model.foundation.point_stiffness_N_per_mm, rel=1e-9)


def test_panel_side_alone_is_the_full_solve_without_the_opposite_wheel():
    """``opposite_wheel=False`` (the FMU's and the sweep's solve) changes nothing on the panel side."""
    full_model, side_model = ContactModel(), ContactModel()
    for s, y, relative in ((5.2, 0.0, True), (5.8, 3.0, False), (6.4, 11.5, True)):
        full = full_model.solve(s, y, Q, relative_motion=relative)
        side = side_model.solve(s, y, Q, relative_motion=relative, opposite_wheel=False)
        assert full.on("opposite") and not side.on("opposite")
        assert side.contacts == tuple(c for c in full.contacts if c.rail != "opposite")
        assert side.scalars() == full.scalars()
    # the laws of the opposite wheel were never built
    entry = next(iter(side_model._laws.values()))
    assert all(lw._contact is None for lw in entry[2])


def test_small_load_gives_the_rigid_primary_point_alone(model):
    for s, y in ((5.5, 2.0), (5.8, 3.0), (6.0, 1.0)):
        rc = model.rigid(s, y)
        sol = model.solve(s, y, 1.0)
        panel = [c for c in sol.contacts if c.rail != "opposite"]
        assert len(panel) == 1 and panel[0].rail == rc.primary
        assert sol.switch_share == pytest.approx(1.0 if rc.primary == "switch" else 0.0, abs=1e-9)


def test_zero_load_reports_no_force(model):
    sol = model.solve(5.8, 3.0, 0.0)
    assert sol.state == "none"
    assert all(c.normal_force_N == 0.0 for c in sol.contacts)


def test_stiff_pad_makes_the_modes_agree_and_soft_pad_moves_load_to_the_switch():
    shares = {}
    for k in (1e8, 25e3, 5e3):
        m = ContactModel(pad_stiffness_N_per_mm=k)
        shares[k] = (m.solve(5.5, 3.0, Q).switch_share, m.solve(5.5, 3.0, Q, relative_motion=False).switch_share)
    assert shares[1e8][0] == pytest.approx(shares[1e8][1], abs=2e-3)
    assert shares[5e3][0] > shares[25e3][0] > shares[1e8][0]
    assert shares[5e3][0] > 0.9


def test_switch_share_is_continuous_in_y_and_s(model):
    ys = np.arange(0.0, 9.0, 0.1)
    for rel in (True, False):
        sh = np.array([model.solve(5.6, y, Q, relative_motion=rel).switch_share for y in ys])
        assert np.max(np.abs(np.diff(sh))) < 0.05
    ss = np.arange(5.2, 6.2, 0.01)
    sh = np.array([model.solve(s, 2.0, Q).switch_share for s in ss])
    assert np.max(np.abs(np.diff(sh))) < 0.03
    # the load transfers from the stock rail to the switch rail along the panel
    assert sh[0] < sh[-1] and sh[-1] == pytest.approx(1.0, abs=1e-9)


def test_relative_motion_widens_the_two_point_zone_as_the_paper_describes(model):
    """Paper, Figs 10 and 13: with relative motion the wheel touches both rails over a
    much wider range; ignoring it keeps the load on one rail except near the crossover."""
    ss = np.arange(5.2, 6.21, 0.1)
    ys = np.arange(0.0, 12.1, 1.0)
    both = {True: 0, False: 0}
    more = 0
    for s in ss:
        for y in ys:
            a = model.solve(s, y, Q, relative_motion=True)
            b = model.solve(s, y, Q, relative_motion=False)
            both[True] += a.state == "both"
            both[False] += b.state == "both"
            # two-point contact without relative motion stays two-point with it
            if b.state == "both":
                assert a.state == "both", (s, y)
            # the stock rail sinking on its pad can only move load to the switch rail
            assert a.switch_share >= b.switch_share - 1e-6
            more += a.switch_share > b.switch_share + 0.05
    # with the default panel the zone is about 1.6 times as large (the paper's geometry,
    # whose switch rail sits lower at 5.8 m, shows a larger ratio; see the issue note)
    assert both[True] >= 1.4 * both[False]
    assert more >= 10


def test_functional_solve_matches_the_model(model):
    a = solve(5.8, 3.0, Q)
    b = model.solve(5.8, 3.0, Q)
    assert a.switch_share == pytest.approx(b.switch_share, abs=1e-12)


@pytest.mark.parametrize("kw, name", [
    (dict(s_m=float("nan")), "s_m"), (dict(y_mm=float("inf")), "y_mm"), (dict(load_N=-1.0), "load_N"),
    (dict(load_N="80000"), "load_N"), (dict(yaw_mrad=float("nan")), "yaw_mrad"), (dict(y_mm=80.0), "y_mm"),
])
def test_bad_inputs_raise_errors_naming_the_value(model, kw, name):
    args = dict(s_m=5.8, y_mm=3.0, load_N=Q) | kw
    with pytest.raises(InputError) as e:
        model.solve(**args)
    assert e.value.name == name
    assert name in str(e.value)


def test_yaw_is_accepted_and_moves_contacts_off_the_axle_plane(model):
    sol = model.solve(5.8, 3.0, Q, yaw_mrad=5.0)
    assert sum(c.vertical_force_N for c in sol.contacts if c.rail != "opposite") == pytest.approx(Q, rel=1e-6)
    assert any(abs(c.x_offset_mm) > 0.01 for c in sol.contacts)


def test_rolling_radius_difference_is_odd_in_y_on_plain_track():
    """Same wheel and rail on both sides: delta r(-y) = -delta r(y), zero when centred, growing
    with y; delta r / 2y is the equivalent conicity (LMA on CHN60 1:40: a few hundredths)."""
    from turnout_contact import ContactModel
    plain = ContactModel(plain_rail="chn60")
    dr = {y: plain.solve(s_m=0.0, y_mm=y, load_N=80e3).rolling_radius_difference_mm for y in (0, 1, 2, 3, 4, 5)}
    assert dr[0] == pytest.approx(0.0, abs=1e-9)
    for y in (1, 2, 3, 4, 5):
        assert plain.solve(s_m=0.0, y_mm=-y, load_N=80e3).rolling_radius_difference_mm == pytest.approx(-dr[y],
                                                                                                           abs=1e-9)
    assert all(dr[y + 1] > dr[y] for y in range(5))
    assert 0.01 < dr[2] / (2 * 2) < 0.2


def test_the_dominant_contact_is_the_first_with_the_largest_normal_force():
    """The contact a rail's positions are given at (RailTotal.dominant, the FMU's outputs)."""
    from turnout_contact.solution import ContactResult, dominant

    def contact(rail, n):
        return ContactResult(rail, 0.0, 0.0, 0.0, 430.0, 0.0, n, n, 0.0, 0.01, 1000.0, 50.0)

    a, b, c = contact("stock", 10e3), contact("switch", 30e3), contact("switch", 30e3)
    assert dominant([a, b, c]) is b and dominant([c, b, a]) is c and dominant([a]) is a
    assert dominant([]) is None
