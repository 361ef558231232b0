"""Rigid contact on real profiles: plain track (Manchester pair) and the cn60_18 panel (issue 3)."""
from __future__ import annotations

import numpy as np
import pytest

from turnout_contact.model import ContactModel


@pytest.fixture(scope="module")
def manchester(reference_dir):
    """S1002 on UIC60 canted 1:40 (already in the file), benchmark case A-2.2 set-up."""
    return ContactModel(wheel=str(reference_dir / "MBench_S1002_v3.prw"),
                        plain_rail=str(reference_dir / "MBench_UIC60_v3.prr"), rail_cant=0.0,
                        back_to_back_mm=1360.0, wheel_radius_mm=460.0, gauge_mm=1435.0,
                        gauge_height_mm=14.0, flange_back_y_mm=-70.0)


@pytest.fixture(scope="module")
def builtin_plain():
    """The same pair from the built-in S1002 and 60E1 definitions, inclined 1:40 here."""
    return ContactModel(wheel="s1002", plain_rail="60e1", rail_cant=1 / 40, back_to_back_mm=1360.0,
                        wheel_radius_mm=460.0, gauge_height_mm=14.0)


@pytest.fixture(scope="module")
def panel():
    return ContactModel()


def _primary(rc):
    return min(rc.candidates, key=lambda c: c.gap_mm)


# Regression values for the Manchester pair (y mm -> wheel contact y mm, rolling radius difference mm).
# Checked by: the built-in S1002/60E1 pair (independent of the files) gives the same wheel positions
# within 0.5 mm and radius differences within 0.07 mm; the flange root is reached near y = 5 mm,
# which is the nominal flangeway clearance (1435 - 1360 - 2 x 32.5) / 2 = 5 mm.
MANCHESTER = {0.0: (3.23, 0.000), 1.0: (-9.36, 0.637), 2.0: (-11.15, 0.805), 3.0: (-13.10, 0.994),
              4.0: (-15.38, 1.235), 5.0: (-28.62, 3.694), 6.0: (-31.25, 4.680), 7.0: (-41.06, 18.819)}


@pytest.mark.parametrize("y", sorted(MANCHESTER))
def test_manchester_pair_regression(manchester, builtin_plain, y):
    yw, dr = MANCHESTER[y]
    for model, tol_y, tol_r in ((manchester, 0.05, 0.005), (builtin_plain, 0.5, 0.07)):
        rc = model.rigid(0.0, y)
        c = _primary(rc)
        (o,) = rc.opposite[:1]
        assert c.y_wheel_mm == pytest.approx(yw, abs=tol_y)
        assert c.rolling_radius_mm - o.rolling_radius_mm == pytest.approx(dr, abs=tol_r)


def test_manchester_contact_moves_gradually_then_jumps_to_the_flange(manchester):
    ys = np.arange(0.5, 7.51, 0.25)
    rcs = [manchester.rigid(0.0, y) for y in ys]
    yw = np.array([_primary(rc).y_wheel_mm for rc in rcs])
    dr = np.array([_primary(rc).rolling_radius_mm - rc.opposite[0].rolling_radius_mm for rc in rcs])
    angle = np.array([_primary(rc).contact_angle_rad for rc in rcs])
    # toward the flange as y grows, and the radius difference grows
    assert np.all(np.diff(yw) < 0)
    assert np.all(np.diff(dr) > 0)
    steps = -np.diff(yw)
    tread = ys[1:] <= 4.5
    assert steps[tread].max() < 1.5            # gradual along the tread (0.25 mm steps of y)
    assert steps.max() > 5.0                   # and at least one jump toward the flange
    assert angle[-1] > 0.8                     # flange contact at the end (> 45 deg)
    assert angle[0] < 0.1


def test_rigid_equilibrium_is_tight_on_real_profiles(manchester, panel):
    for model, s in ((manchester, 0.0), (panel, 5.8)):
        for y in (0.0, 2.3, 5.1):
            rc = model.rigid(s, y)
            assert rc.roll_residual_mm < 2e-3
            assert _primary(rc).gap_mm == pytest.approx(0.0, abs=1e-9)


def test_panel_at_5_2_m_is_on_the_stock_rail_except_flange_side_contact(panel):
    for y in np.arange(0.0, 4.01, 0.5):
        rc = panel.rigid(5.2, y)
        assert rc.primary == "stock", y
    for y in np.arange(0.0, 12.01, 0.5):
        rc = panel.rigid(5.2, y)
        if rc.primary == "switch":
            # where the switch rail takes the primary contact, it is with the wheel's flange side
            assert _primary(rc).y_wheel_mm < -15.0, y


def test_panel_at_6_4_m_is_on_the_switch_rail(panel):
    for y in np.arange(0.0, 12.01, 0.5):
        assert panel.rigid(6.4, y).primary == "switch", y


def test_secondary_gap_is_continuous_except_where_the_contact_jumps(panel):
    for s in (5.2, 5.8, 6.4):
        ys = np.arange(0.0, 9.01, 0.05)
        rcs = [panel.rigid(s, y) for y in ys]
        d = np.array([rc.g_switch_mm - rc.g_stock_mm for rc in rcs])  # signed: continuous through the swap
        pos = np.array([_primary(rc).y_rail_mm for rc in rcs])
        jump = np.abs(np.diff(pos)) > 1.0
        assert np.max(np.abs(np.diff(d))[~jump]) < 0.03, s
    ss = np.arange(5.2, 6.4, 0.01)
    d = np.array([(lambda rc: rc.g_switch_mm - rc.g_stock_mm)(panel.rigid(s, 3.0)) for s in ss])
    assert np.max(np.abs(np.diff(d))) < 0.03
    # the switch rail rises relative to the stock rail along the panel
    assert d[0] > 0 > d[-1]


def test_separation_fields_are_built_on_first_use_and_equal_the_eager_ones():
    """A candidate's separation field is computed when a force law first asks for it, once;
    two geometries give the same field and equal candidates for the same case."""
    cand = ContactModel().geometry.solve(5.8, 3.0).candidates[0]
    other = ContactModel().geometry.solve(5.8, 3.0).candidates[0]
    first = cand.local
    assert cand.local is first                      # cached
    assert first.n >= 3 and first.h.min() == 0.0 and np.all(first.A > 0)
    assert np.array_equal(first.t, other.local.t) and np.array_equal(first.h, other.local.h)
    assert cand == other and hash(cand) == hash(other)
