"""The Profile type: interpolation without overshoot and transforms."""
from __future__ import annotations


import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from turnout_contact.errors import InputError
from turnout_contact.profiles import Profile, chn60, lma_wheel


def test_pchip_does_not_overshoot_a_corner():
    # a flat tread meeting a 45 deg chamfer: a cubic spline would bulge past both lines
    y = np.array([-10.0, -5.0, 0.0, 1.0, 2.0, 3.0])
    z = np.array([0.0, 0.0, 0.0, -1.0, -2.0, -3.0])
    p = Profile(y, z)
    yy = np.linspace(-10, 3, 2001)
    zz = p.height(yy)
    assert zz.max() <= 1e-12  # never above the flat (z down: never below z = 0)
    assert np.all(zz >= np.interp(yy, y, z) - 1e-12)  # never outside the corner
    assert np.all(np.diff(zz) <= 1e-12)  # monotone samples stay monotone


def test_lma_tread_corners_are_not_overshot():
    wheel = lma_wheel()
    for corner in (30.0, 65.0):  # 1:40 -> 1:15 and 1:15 -> 45 deg chamfer
        yy = np.linspace(corner - 0.5, corner + 0.5, 4001)
        zz = wheel.height(yy)
        assert np.all(np.diff(zz) < 0)  # monotone data stay monotone: no bump at the kink
        # between two samples the curve stays within their heights
        i = np.searchsorted(wheel.y, yy, side="right") - 1
        lo = np.minimum(wheel.z[i], wheel.z[np.minimum(i + 1, len(wheel) - 1)])
        hi = np.maximum(wheel.z[i], wheel.z[np.minimum(i + 1, len(wheel) - 1)])
        assert np.all((zz >= lo - 1e-12) & (zz <= hi + 1e-12))


def test_evaluation_is_nan_outside_the_domain():
    rail = chn60()
    y0, y1 = rail.domain
    assert np.isnan(rail.height(y0 - 0.01)) and np.isnan(rail.slope(y1 + 0.01))
    assert np.isfinite(rail.height(y0)) and np.isfinite(rail.height(y1))


def test_curvature_of_the_crown():
    # (away from the crown top: within about 1 mm of an extremum the PCHIP's own
    # second derivative is off by up to a factor 2, its heights stay within 1e-6 mm)
    rail = chn60()
    assert rail.curvature(5.0) == pytest.approx(1 / 300, rel=1e-2)
    assert rail.curvature(18.0) == pytest.approx(1 / 80, rel=1e-2)
    assert rail.curvature(33.0) == pytest.approx(1 / 13, rel=1e-2)


def test_mirror_twice_is_identity():
    wheel = lma_wheel()
    twice = wheel.mirrored().mirrored()
    assert np.array_equal(twice.y, wheel.y) and np.array_equal(twice.z, wheel.z)
    once = wheel.mirrored()
    assert once.height(53.0) == pytest.approx(wheel.height(-53.0))


@settings(max_examples=25, deadline=None)
@given(angle=st.floats(-0.04, 0.04), yc=st.floats(-20, 20), zc=st.floats(-5, 5))
def test_rotate_then_back_is_identity(angle, yc, zc):
    rail = chn60()
    back = rail.rotated(angle, (yc, zc)).rotated(-angle, (yc, zc))
    assert np.allclose(back.y, rail.y, atol=1e-9) and np.allclose(back.z, rail.z, atol=1e-9)


def test_rotation_that_folds_a_flank_keeps_what_is_visible_from_above():
    rail = chn60()
    turned = rail.rotated(0.2)  # turns the 1:20 field face past the vertical
    assert np.all(np.diff(turned.y) > 0)
    # the overhung part of the field face is gone; the rest is the rigidly rotated head
    assert turned.domain[1] < rail.rotated(0.04).domain[1] + 5.0
    c, s = np.cos(0.2), np.sin(0.2)
    y0 = -20.0
    z0 = float(rail.height(y0))
    assert float(turned.height(c * y0 + s * z0)) == pytest.approx(-s * y0 + c * z0, abs=1e-6)


def test_shift_lower_crop_resample():
    rail = chn60()
    moved = rail.shifted(2.0, 1.0).lowered(0.5)
    assert moved.height(2.0) == pytest.approx(1.5, abs=1e-9)
    assert moved.domain == pytest.approx((rail.domain[0] + 2, rail.domain[1] + 2))
    cut = rail.cropped(-20.0, 20.0)
    assert cut.domain[0] >= -20.0 and cut.domain[1] <= 20.0
    even = rail.resampled(0.1, (-30.0, 30.0))
    assert np.allclose(np.diff(even.y), 0.1) and np.allclose(even.z, rail.height(even.y))


def test_samples_are_read_only_and_merged():
    p = Profile([3.0, 1.0, 2.0, 2.0], [0.3, 0.1, 0.2, 0.4])
    assert list(p.y) == [1.0, 2.0, 3.0] and p.z[1] == pytest.approx(0.3)  # duplicate averaged
    with pytest.raises(ValueError):
        p.y[0] = 5.0


@pytest.mark.parametrize("make", [chn60, lma_wheel], ids=["chn60 rail", "lma wheel"])
def test_scalar_evaluation_is_the_spline_to_the_bit(make):
    """height_at/slope_at (the geometry's per-point path) give exactly the spline's values,
    at and either side of every breakpoint, at random points, at the domain ends and outside."""
    p = make()
    y0, y1 = p.domain
    rng = np.random.default_rng(3)
    ys = np.concatenate([p.y, np.nextafter(p.y, -np.inf), np.nextafter(p.y, np.inf),
                         rng.uniform(y0 - 2.0, y1 + 2.0, 2000), [y0, y1, np.nan]])
    for many, one in ((p.height, p.height_at), (p.slope, p.slope_at)):
        ref = many(ys)
        got = np.array([one(v) for v in ys.tolist()])
        assert np.array_equal(ref, got, equal_nan=True)
    assert np.isnan(p.height_at(y1 + 1e-9)) and np.isnan(p.slope_at(y0 - 1e-9))
