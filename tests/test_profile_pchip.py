"""Profile's interpolant is scipy's PchipInterpolator, bit for bit, without its per-call checks.

``profiles.profile.pchip_coefficients`` builds the piecewise cubic itself (scipy's slopes, in scipy's
order of operations) because the checks cost most of a switch rail section's profile at
every new ``s``. Any difference from scipy, however small, would move every result, so
the comparison is exact, for the numpy code and its numba form (``profiles.interpolant_kernels``, the
same operations looped): coefficients, values, slopes and curvatures, on the built-in
profiles, panel sections, and point sets made to hit PCHIP's special cases (flat pieces,
slope sign changes, uneven spacing, the fewest points a profile may have).
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator, PPoly

from turnout_contact import accel
from turnout_contact.panel.parametric import cn60_18
from turnout_contact.profiles import BUILTIN_PROFILES, Profile
from turnout_contact.profiles.profile import MERGE_TOL_MM, pchip_coefficients


def _point_sets():
    sets = [(f().y, f().z) for f in BUILTIN_PROFILES.values()]
    panel = cn60_18()
    sets += [(p.y, p.z) for p in (panel.switch_rail(s) for s in (0.0, 0.4, 3.0, 10.9))]
    rng = np.random.default_rng(3)
    for n in (3, 4, 7, 60):
        for _ in range(25):
            y = np.sort(rng.choice(2000, n, replace=False)) * 0.05          # uneven spacing
            flat_and_steps = rng.choice([0.0, 1.0, -1.0, 2.5], n)          # zero slopes, sign changes
            sets.append((y, flat_and_steps if rng.random() < 0.5 else rng.normal(size=n)))
    return sets


@pytest.fixture(scope="module")
def point_sets():
    return _point_sets()


@pytest.mark.parametrize("compiled", [False, True], ids=["numpy", "numba"])
def test_pieces_are_scipys_bit_for_bit(point_sets, compiled, monkeypatch):
    if compiled:
        pytest.importorskip("numba")
    monkeypatch.setattr(accel, "_enabled", compiled)
    for y, z in point_sets:
        ref = PchipInterpolator(y, z, extrapolate=False)
        y_, z_ = np.asarray(y, float), np.asarray(z, float)
        got = PPoly.construct_fast(pchip_coefficients(y_, z_), y_, extrapolate=False)
        np.testing.assert_array_equal(got.x, ref.x)
        np.testing.assert_array_equal(got.c, ref.c)
        q = np.linspace(y[0] - 0.5, y[-1] + 0.5, 401)          # outside the domain: NaN, both
        for nu in (0, 1, 2):
            np.testing.assert_array_equal(got.derivative(nu)(q), ref.derivative(nu)(q))


@pytest.mark.parametrize("compiled", [False, True], ids=["numpy", "numba"])
def test_a_profile_evaluates_as_scipy_would(point_sets, compiled, monkeypatch):
    if compiled:
        pytest.importorskip("numba")
    monkeypatch.setattr(accel, "_enabled", compiled)
    y, z = point_sets[0]
    prof = Profile(y, z, kind="wheel")
    ref = PchipInterpolator(prof.y, prof.z, extrapolate=False)
    q = np.linspace(prof.y[0], prof.y[-1], 999)
    np.testing.assert_array_equal(prof.height(q), ref(q))
    rng = np.random.default_rng(7)
    # beyond the ends (NaN), unsorted, on the breakpoints, the ends themselves, read-only, strided
    for q2 in (np.linspace(prof.y[0] - 2.0, prof.y[-1] + 2.0, 501), rng.uniform(prof.y[0] - 1, prof.y[-1] + 1, 300),
               prof.y, np.array([prof.y[0], prof.y[-1], np.nan]), q[::3]):
        np.testing.assert_array_equal(prof.height(q2), ref(q2))
    np.testing.assert_array_equal(prof.slope(q), ref.derivative()(q))
    assert prof.height_at(float(q[500])) == float(ref(q[500]))


def test_unsorted_and_repeated_points_still_merge():
    # the shortcut for points already sorted and distinct must not skip the merge
    prof = Profile([2.0, 0.0, 1.0, 1.0, 3.0], [4.0, 0.0, 1.0, 3.0, 9.0])
    np.testing.assert_array_equal(prof.y, [0.0, 1.0, 2.0, 3.0])
    np.testing.assert_array_equal(prof.z, [0.0, 2.0, 4.0, 9.0])


def test_a_section_built_unchecked_is_the_checked_profile():
    # the panel builds its sections with Profile.from_valid_samples: samples that keep what it
    # asks of its caller, so the checked constructor would have taken them unchanged
    panel = cn60_18()
    for s in (0.0, 5.5, 10.9):
        fast = panel.switch_rail(s)
        assert fast.y.size >= 3 and (np.diff(fast.y) > MERGE_TOL_MM).all()
        assert np.isfinite(fast.z).all() and fast.kind == "rail"
        assert not fast.y.flags.writeable and not fast.z.flags.writeable
        ref = Profile(fast.y, fast.z, kind="rail", name=fast.name)
        np.testing.assert_array_equal(fast.y, ref.y)
        np.testing.assert_array_equal(fast.z, ref.z)
