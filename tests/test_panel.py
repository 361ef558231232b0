"""The switch panel API and the parametric default ``cn60_18`` (no reference data needed)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from turnout_contact.errors import InputError
from turnout_contact.panel import (CN60_18_LOWERING, CN60_18_WIDTH, KeyTable, SwitchPanel, describe_section,
                                   format_section, load_panel)
from turnout_contact.panel.measure import field_side_y, gauge_side_y


@pytest.fixture(scope="module")
def panel() -> SwitchPanel:
    return load_panel("cn60_18")


def _max_height_change(a, b, z_limit):
    """Largest |z_a - z_b| over the common y range, where either is above ``z_limit``."""
    lo, hi = max(a.domain[0], b.domain[0]), min(a.domain[1], b.domain[1])
    y = np.linspace(lo, hi, 4000)
    za, zb = a.height(y), b.height(y)
    keep = (za < z_limit) | (zb < z_limit)
    return float(np.nanmax(np.abs(za - zb)[keep])) if keep.any() else 0.0


def test_api_basics(panel):
    assert panel.name == "cn60_18"
    assert panel.s_range == (0.0, 10.962)
    assert panel.gauge_height_mm == 16
    assert load_panel(panel) is panel


def test_stock_rail_is_the_inclined_chn60(panel):
    stock = panel.stock_rail(5.0)
    top_y, top_z = stock.top()
    # 1:40 inclination: the crown top moves ~7.5 mm to the field side and stays at z ~ 0
    assert 6.5 < top_y < 7.6 and abs(top_z) < 0.1
    assert panel.stock_gauge_face_y() == pytest.approx(-35.5, abs=1e-6)
    assert panel.opposite_rail() is stock


def test_no_switch_rail_before_the_tip(panel):
    assert panel.switch_rail(-0.001) is None
    assert panel.switch_rail(-5) is None
    assert panel.top_width(-1) == 0.0
    assert math.isnan(panel.lowering(-1))
    assert panel.running_edge_y(-1) == pytest.approx(panel.stock_gauge_face_y())
    assert panel.switch_rail(0.0) is not None


def test_switch_rail_on_the_gauge_side_closed_against_the_stock_rail(panel):
    g = panel.stock_gauge_face_y()
    z_ref = panel.stock_top_z
    for s in (1.0, 2.889, 5.2, 5.8, 6.4, 8.0, 10.962):
        sw = panel.switch_rail(s)
        w = panel.top_width(s)
        # machined side at the stock gauge face, running edge w toward the track centre
        assert field_side_y(sw, 16, z_ref) == pytest.approx(g, abs=0.01)
        assert gauge_side_y(sw, 16, z_ref) == pytest.approx(g - w, abs=0.01)
        assert panel.running_edge_y(s) == pytest.approx(g - w, abs=0.01)
        assert panel.lowering(s) == pytest.approx(panel.design_lowering(s), abs=0.02)


def test_gap_moves_the_switch_rail_toward_the_track_centre():
    closed, open_ = load_panel("cn60_18"), load_panel("cn60_18", gap_mm=2.0)
    a, b = closed.switch_rail(5.8), open_.switch_rail(5.8)
    assert b.domain[0] == pytest.approx(a.domain[0] - 2.0)
    assert open_.running_edge_y(5.8) == pytest.approx(closed.running_edge_y(5.8) - 2.0, abs=1e-6)


def test_beyond_the_last_section_the_last_one_holds(panel):
    last = panel.switch_rail(10.962)
    assert panel.switch_rail(15.0) is last
    assert panel.top_width(20.0) == pytest.approx(72.2)


def test_switch_sections_are_cached(panel):
    assert panel.switch_rail(5.8) is panel.switch_rail(5.8 + 1e-9)


def test_width_grows_monotonically(panel):
    s = np.linspace(0.0, 12.0, 1201)
    w = np.array([panel.top_width(x) for x in s])
    assert w[0] == 0.0 and w[-1] == pytest.approx(72.2)
    assert np.all(np.diff(w) >= 0.0)
    # the built sections have that width at the gauge height
    z_ref = panel.stock_top_z
    measured = [field_side_y(panel.switch_rail(x), 16, z_ref) - gauge_side_y(panel.switch_rail(x), 16, z_ref)
                for x in np.linspace(0.6, 11.0, 53)]
    assert np.all(np.diff(measured) > 0.0)


def test_lowering_falls_to_zero(panel):
    h = np.array([panel.lowering(x) for x in np.linspace(0.0, 11.0, 111)])
    assert np.all(np.diff(h) <= 1e-3)
    assert h[0] > 20.0 and abs(h[-1]) < 1e-3


# continuity: the largest height change (mm) of the section between s and s + 1e-4 m.
# Reached: 0.018 mm, on the steep gauge corner (slope ~20) where the 1e-3 mm growth of
# the width in 1e-4 m shows up twenty-fold; on the top it is below 1e-3 mm.
CONTINUITY_BOUND_MM = 0.03


def test_sections_are_continuous_in_s(panel):
    worst = 0.0
    for s in np.linspace(0.0, 10.96, 60):
        a, b = panel.switch_rail(s), panel.switch_rail(s + 1e-4)
        worst = max(worst, _max_height_change(a, b, panel.stock_top_z + 22.0))
    print(f"parametric continuity: max height change {worst:.4f} mm over 1e-4 m")
    assert worst < CONTINUITY_BOUND_MM


@settings(max_examples=25, deadline=None)
@given(st.floats(min_value=0.0, max_value=12.0))
def test_running_edge_is_continuous(s):
    panel = load_panel("cn60_18")
    assert abs(panel.running_edge_y(s) - panel.running_edge_y(s + 1e-4)) < 5e-3  # w grows <= 11 mm/m


def test_bad_inputs_raise_named_errors(panel):
    with pytest.raises(InputError, match="s_m"):
        panel.switch_rail(float("nan"))
    with pytest.raises(InputError, match="panel"):
        load_panel("no_such_panel")
    with pytest.raises(InputError, match="gap_mm"):
        load_panel("cn60_18", gap_mm=-1.0)
    with pytest.raises(InputError, match="top width s"):
        KeyTable("top width", s=(0.0, 2.0, 1.0), values=(0.0, 1.0, 2.0))


def test_width_table_is_the_published_one():
    assert CN60_18_WIDTH(5.161) == pytest.approx(26.8)
    assert CN60_18_WIDTH(10.962) == pytest.approx(72.2)


def test_a_table_at_one_position_is_the_array_call():
    # one s (every new section asks for width and lowering) takes a scalar path: the same value
    s = np.concatenate([np.linspace(-0.5, 11.5, 2401), CN60_18_WIDTH.s, CN60_18_LOWERING.s])
    for table in (CN60_18_WIDTH, CN60_18_LOWERING):
        np.testing.assert_array_equal([table(float(v)) for v in s], table(s))
        assert table(5) == table(np.array(5.0)) and isinstance(table(np.float64(5.3)), float)


def test_describe_section(panel):
    info = describe_section(panel, 5.8)
    assert info["s_m"] == 5.8 and info["switch"] is not None
    assert info["top_width_mm"] == pytest.approx(panel.top_width(5.8))
    assert info["switch"]["field_side_y_mm"] == pytest.approx(info["stock"]["gauge_face_y_mm"], abs=0.01)
    assert info["running_edge_y_mm"] == pytest.approx(info["switch"]["gauge_face_y_mm"], abs=0.01)
    text = format_section(info)
    assert "top width" in text and "lowering" in text
    before = describe_section(panel, -0.5)
    assert before["switch"] is None and "none" in format_section(before)


def test_panels_pickle(panel):
    import pickle
    copy = pickle.loads(pickle.dumps(panel))
    assert copy.name == panel.name
    np.testing.assert_allclose(copy.switch_rail(5.8).z, panel.switch_rail(5.8).z)
