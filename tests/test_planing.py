"""The planed switch rail section: edge rounding (a disc opening) and the planing depth.

The fast paths (the opening computed only where asked, the top found without
rounding the whole section) must give the full computation's numbers bit for bit, and
the opening (whose dilation is skipped where an eroded disc touches the sample) the
opening by its definition to within a few roundings.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from numpy.lib.stride_tricks import sliding_window_view

from turnout_contact.panel import planing
from turnout_contact.panel.parametric import cn60_18

STEP = planing.GRID_STEP_MM


def test_opening_rounds_a_wedge_apex_to_the_disc():
    # z down: a peak z = a|y| (flanks falling away from the top at y = 0); the disc of radius r
    # that fits it touches both flanks with its centre r sqrt(1 + a^2) below the apex
    a, r = 0.25 ** -1, 1.5
    y = np.arange(-400, 401) * STEP
    z = a * np.abs(y)
    out = planing._opened(z, STEP, r)
    assert out.min() == pytest.approx(r * (math.sqrt(1 + a * a) - 1), abs=1e-3)
    assert np.all(out >= z - 1e-12)                   # opening only takes material away
    far = (np.abs(y) > 2 * r) & (np.abs(y) < y[-1] - 2 * r)   # the flanks stay (off the apex and the ends)
    np.testing.assert_allclose(out[far], z[far], atol=1e-12)


def test_opening_leaves_a_round_crown_alone():
    y = np.arange(-400, 401) * STEP
    z = 300.0 - np.sqrt(300.0 ** 2 - y ** 2)          # crown radius 300 mm >> 1.5 mm disc
    out = planing._opened(z, STEP, 1.5)
    inner = np.abs(y) < 8.0                           # away from the ends (no material beyond)
    np.testing.assert_allclose(out[inner], z[inner], atol=1e-5)   # the disc sampled at 0.025 mm


@pytest.mark.parametrize("seed", range(4))
def test_windowed_opening_and_top_are_the_full_ones_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    z = np.cumsum(rng.normal(0.0, 0.05, 700)) + 0.002 * (np.arange(700) - 350.0) ** 2 * STEP
    full = planing._opened(z, STEP, 1.5)
    for lo, hi in [(0, 1), (0, 700), (3, 90), (250, 400), (650, 700), (699, 700)]:
        np.testing.assert_array_equal(planing._opened(z, STEP, 1.5, lo, hi), full[lo:hi])
    assert planing._opened_min(z, STEP, 1.5) == full.min()


def _opening_by_definition(z, step, r):
    """Erosion (the deepest disc centre over each sample that keeps the disc in the
    material) then dilation (the highest disc surface over each sample), every sum formed,
    centres only over the section, no material beyond its ends."""
    m = int(r // step)
    cap = np.sqrt(np.maximum(r * r - (np.arange(-m, m + 1) * step) ** 2, 0.0))
    far = 1e9
    centres = (sliding_window_view(np.r_[np.full(m, far), z, np.full(m, far)], 2 * m + 1) + cap).max(axis=1)
    return (sliding_window_view(np.r_[np.full(m, far), centres, np.full(m, far)], 2 * m + 1) - cap).min(axis=1)


@pytest.fixture(scope="module")
def panel():
    return cn60_18()


@pytest.mark.parametrize("s", [0.05, 0.9, 2.9, 5.8, 10.9])
def test_opening_is_the_definitions_within_roundings(panel, s):
    shape = panel.shape
    w = panel.width_table(s)
    delta = panel.planing_depth(s)
    y, z = shape.samples(w, delta)
    surface = shape._unrounded(shape._sampled(w), delta)
    ref = _opening_by_definition(surface, y[1] - y[0], shape.edge_radius_mm)
    assert np.max(ref - surface) > 0.05                # the rounding does cut corners here
    np.testing.assert_allclose(np.minimum(z, shape.bottom_z), np.minimum(ref, shape.bottom_z), rtol=0, atol=1e-13)


@pytest.mark.parametrize("seed", range(3))
def test_opening_of_a_rough_surface_is_the_definitions(seed):
    rng = np.random.default_rng(seed)
    z = np.cumsum(rng.normal(0.0, 0.05, 900)) + 0.002 * (np.arange(900) - 450.0) ** 2 * STEP
    np.testing.assert_allclose(planing._opened(z, STEP, 1.5), _opening_by_definition(z, STEP, 1.5),
                               rtol=0, atol=1e-13)


@pytest.mark.parametrize("s", [0.05, 0.4, 0.9, 1.3, 2.9, 5.2, 5.8, 7.3, 10.5])
def test_section_top_and_planing_depth(panel, s):
    shape = panel.shape
    w = panel.width_table(s)
    target = panel.stock_top_z + panel.lowering_table(s)
    delta = shape.delta_for_top(w, target)
    y, z = shape.samples(w, delta)
    assert shape.top_z(w, delta) == z.min()           # the top found without rounding it all
    deepest = shape.bottom_z - shape.head.top()[1]
    if 0.0 < delta < deepest:
        assert z.min() == pytest.approx(target, abs=1e-4)  # brentq's xtol 1e-5 on the depth
    else:                                             # a clamped depth: the top as near as it gets
        assert (delta == 0.0 and z.min() >= target) or (delta == deepest and z.min() <= target)


# where the section's top rests on one sample over a range of depths (a plateau), the guess's
# secant misses: found along the FMU benchmark's trajectories (0.38, 1.1, 1.24 near the tip,
# 5.368 and 5.6425 mid-panel)
@pytest.mark.parametrize("s", [0.38, 1.1, 1.24, 5.368, 5.6425])
def test_depth_from_a_guess_across_a_plateau(panel, s, monkeypatch):
    shape = panel.shape
    w = panel.width_table(s)
    target = panel.stock_top_z + panel.lowering_table(s)
    exact = shape.delta_for_top(w, target)
    tries = []
    top_z = planing.SectionShape.top_z
    monkeypatch.setattr(planing.SectionShape, "top_z",
                        lambda self, *a: tries.append(a[1]) or top_z(self, *a))
    for offset in (-0.05, -0.01, -0.002, 0.002, 0.01, 0.05):
        tries.clear()
        delta = shape.delta_near(w, target, exact + offset)
        assert delta is not None, offset                          # no fallback to the full search
        assert abs(top_z(shape, w, delta) - target) <= planing.DEPTH_TOL_MM
        # the top falls at a rate of at least corner_share about the target: the depth is the
        # full search's within both tolerances
        assert delta == pytest.approx(exact, abs=2 * planing.DEPTH_TOL_MM / shape.corner_share)
        assert len(tries) <= 16                      # within the bracket, not over the whole depth
