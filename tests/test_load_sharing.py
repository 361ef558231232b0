"""Load sharing between stock and switch rail (METHOD.md sections 3, 4 and 6).

Synthetic candidates with Hertzian separation fields, so that each check is
against the compatibility equations themselves.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from turnout_contact.contact.hertz import HertzContact
from turnout_contact.errors import LoadSharingError
from turnout_contact.contact.local import LocalGeometry
from turnout_contact.foundation import WinklerFoundation
from turnout_contact.geometry.candidates import CandidatePoint
from turnout_contact.load_sharing import ForceLaw, force23_table, share_load

E, NU = 206000.0, 0.3
A_LONG = 1.0 / (2 * 430.0)


def candidate(rail, gap, B=1 / 600.0, gamma=0.025):
    geom = LocalGeometry.elliptic(A_LONG, B, half_width=25.0, n=501)
    return CandidatePoint(rail=rail, gap_mm=gap, y_track_mm=0.0, z_track_mm=0.0, y_rail_mm=0.0,
                          z_rail_mm=0.0, y_wheel_mm=0.0, rolling_radius_mm=430.0,
                          contact_angle_rad=gamma, x_offset_mm=0.0, local=geom)


def law(rail, gap, **kw):
    return ForceLaw.of(candidate(rail, gap, **kw), E, NU)


K = WinklerFoundation().point_stiffness_N_per_mm


def test_winkler_point_stiffness_closed_form():
    f = WinklerFoundation(pad_stiffness_N_per_mm=25e3, fastener_spacing_mm=600.0,
                          rail_E_MPa=206000.0, rail_I_mm4=3.217e7)
    k = 25e3 / 600.0
    beta = (k / (4 * 206000.0 * 3.217e7)) ** 0.25
    assert f.deflection_mm(80e3) == pytest.approx(80e3 * beta / (2 * k), rel=1e-12)
    # stiffer pad, smaller deflection, as k^(3/4)
    g = WinklerFoundation(pad_stiffness_N_per_mm=2 * 25e3)
    assert f.deflection_mm(1.0) / g.deflection_mm(1.0) == pytest.approx(2 ** 0.75, rel=1e-12)


def test_tabulated_law_matches_hertz():
    lw = law("stock", 0.0, B=1 / 600.0, gamma=0.0)
    hz = HertzContact(A_LONG, 1 / 600.0, E, NU)
    for N in (1e3, 2e4, 1e5):
        d = hz.approach(N)
        assert float(lw.normal_force(d)) == pytest.approx(N, rel=2e-3)
        assert lw.vertical_force_scalar(d) == pytest.approx(float(lw.vertical_force(d)), rel=1e-12)


def test_law_table_is_the_running_maximum_of_the_force_floored_at_zero():
    # a dip (a merge blend's) and negative forces are flattened; N^(2/3) as the table interpolates
    N = np.array([-1.0, 0.0, 8.0, 6.0, 27.0, 20.0, 64.0])
    assert np.array_equal(force23_table(N), np.array([0.0, 0.0, 8.0, 8.0, 27.0, 27.0, 64.0]) ** (2.0 / 3.0))
    assert force23_table(N)[-1] == pytest.approx(16.0, rel=1e-15)


def test_tabulated_law_of_each_normal_model_is_monotone_from_zero():
    # analyn and hertz build their tables by different calls (ANALYN's in one compiled call)
    for model in ("analyn", "hertz"):
        lw = ForceLaw.of(candidate("stock", 0.0), E, NU, normal_model=model)
        f23 = lw.force23
        assert f23[0] == 0.0 and np.all(np.diff(f23) >= 0.0) and f23[-1] > 0.0
        assert lw.normal_force_scalar(0.01) == pytest.approx(float(lw.normal_force(0.01)), rel=1e-12)
    # the hertz model's table is Hertz's law itself at the table's approaches
    hz = HertzContact(A_LONG, 1 / 600.0, E, NU)
    np.testing.assert_allclose(lw.force23, hz.force(lw.approach_mm) ** (2.0 / 3.0), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("relative, gap", [(True, 0.3), (False, 0.05)])
def test_compatibility_and_equilibrium_hold_at_the_solution(relative, gap):
    laws = [law("stock", 0.0), law("switch", gap, B=1 / 100.0, gamma=0.05)]
    Q = 80e3
    sol = share_load(laws, Q, K if relative else None)
    st, sw = sol.contacts
    assert st.vertical_force_N + sw.vertical_force_N == pytest.approx(Q, rel=1e-6)
    assert st.active and sw.active
    w = st.vertical_force_N / K if relative else 0.0
    assert sol.stock_deflection_mm == pytest.approx(w, rel=1e-9, abs=1e-12)
    # D = g_sw + delta_sw(P_sw) = g_st + w + delta_st(P_st) (vertical approaches)
    d_st = st.normal_approach_mm / math.cos(0.025)
    d_sw = sw.normal_approach_mm / math.cos(0.05)
    assert sol.approach_mm == pytest.approx(gap + d_sw, abs=1e-9)
    assert sol.approach_mm == pytest.approx(0.0 + w + d_st, abs=1e-9)


def test_zero_load_limit_is_the_rigid_primary_point_alone():
    laws = [law("stock", 0.0), law("switch", 0.05)]
    for Q in (1.0, 10.0):
        sol = share_load(laws, Q, K)
        st, sw = sol.contacts
        assert st.vertical_force_N == pytest.approx(Q, rel=1e-6)
        assert sw.vertical_force_N == 0.0


def test_secondary_point_touches_exactly_when_the_gap_is_closed():
    """Paper eq. (4): the switch point stays open while d >= w(Q) + delta_st(Q)."""
    Q = 80e3
    lw = law("stock", 0.0)
    # vertical approach of the stock contact alone under Q (normal force Q / cos gamma)
    delta_v = lw.contact.approach(Q / math.cos(0.025)) / math.cos(0.025)
    w_plus_delta = Q / K + delta_v
    for d, touches in ((w_plus_delta * 1.02, False), (w_plus_delta * 0.98, True)):
        sol = share_load([lw, law("switch", d)], Q, K)
        assert sol.contacts[1].active is touches, d
    # relative motion ignored: the limit is delta alone
    for d, touches in ((delta_v * 1.02, False), (delta_v * 0.98, True)):
        sol = share_load([lw, law("switch", d)], Q, None)
        assert sol.contacts[1].active is touches, d


def test_stiff_pad_makes_the_modes_agree_and_soft_pad_moves_load_to_the_switch():
    laws = [law("stock", 0.0), law("switch", 0.2)]
    Q = 80e3
    ignored = share_load(laws, Q, None).vertical_on("switch")
    stiff = share_load(laws, Q, WinklerFoundation(pad_stiffness_N_per_mm=1e9).point_stiffness_N_per_mm)
    assert stiff.vertical_on("switch") == pytest.approx(ignored, rel=1e-3, abs=1.0)
    shares = [share_load(laws, Q, WinklerFoundation(pad_stiffness_N_per_mm=k).point_stiffness_N_per_mm)
              .vertical_on("switch") / Q for k in (1e9, 1e5, 25e3, 5e3, 1e3)]
    assert all(b >= a - 1e-12 for a, b in zip(shares, shares[1:]))
    assert shares[-1] > 0.9


def test_share_is_continuous_in_the_gap():
    Q = 80e3
    gaps = np.linspace(0.0, 1.5, 301)
    shares = np.array([share_load([law("stock", 0.0), law("switch", g)], Q, K).vertical_on("switch") / Q
                       for g in gaps])
    assert np.max(np.abs(np.diff(shares))) < 0.02
    assert shares[0] > 0.5 and shares[-1] == 0.0


def test_several_candidates_on_one_rail_share_its_deflection():
    Q = 80e3
    laws = [law("stock", 0.0), law("stock", 0.02, B=1 / 50.0), law("switch", 0.4)]
    sol = share_load(laws, Q, K)
    a, b, sw = sol.contacts
    w = (a.vertical_force_N + b.vertical_force_N) / K
    assert sol.stock_deflection_mm == pytest.approx(w, rel=1e-9)
    # both stock points see the same wheel approach D - w
    assert a.closure_v_mm - 0.0 == pytest.approx(sol.approach_mm - w, abs=1e-9)
    assert b.closure_v_mm == pytest.approx(sol.approach_mm - w - 0.02, abs=1e-9)
    assert a.vertical_force_N + b.vertical_force_N + sw.vertical_force_N == pytest.approx(Q, rel=1e-6)


def test_no_candidates_is_an_error():
    with pytest.raises(LoadSharingError, match="no contact candidates"):
        share_load([], 1e3, K)


def test_a_load_no_approach_carries_is_a_load_sharing_error_naming_it():
    # a 1e15 N load would need metres of approach: the bracket stops at 100 mm
    with pytest.raises(LoadSharingError, match=r"load_N = 1000000000000000\.0: no approach up to 100 mm") as info:
        share_load([law("stock", 0.0)], 1e15, K)
    assert info.value.load_N == 1e15


def test_patch_summary_and_the_lazy_patch_agree():
    from turnout_contact.model import _result
    share = share_load([law("stock", 0.0), law("switch", 0.05)], 80e3, K)
    for c in share.contacts:
        res = _result(c)
        if c.normal_approach_mm <= 0.0:
            assert res.patch is None and res.max_pressure_MPa == 0.0
            continue
        patch = res.patch  # built on first access, from the law
        assert patch is res.patch and patch.approach_mm == c.normal_approach_mm
        assert res.max_pressure_MPa == patch.max_pressure_MPa
        assert res.area_mm2 == pytest.approx(patch.area_mm2, rel=1e-14)
    # below a nanometre: the 1 nm patch, scaled with the Hertzian exponents
    lw = law("stock", 0.0)
    p = lw.patch(1e-8)
    assert p.approach_mm == 1e-6
    assert lw.patch_summary(1e-8) == pytest.approx((p.max_pressure_MPa * 0.1, p.area_mm2 * 0.01), rel=1e-14)
