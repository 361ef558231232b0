"""The numba forms of the planed section (``panel._kernels``) give the numpy path's numbers.

The opening kernel finds each disc centre's height by halving (the touch point never moves
back as the centre moves on, the disc's heights being concave), where numpy forms every
sum: both take the largest of the same sums, so they agree to the last bit except where
two sums tie to the last bit. They are compared on surfaces made to tie (heights on a
coarse lattice, flat runs), on rough ones, with every window, and on the panel's sections
along its whole length, also with a vertical machined cut.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("numba")

from turnout_contact import accel  # noqa: E402
from turnout_contact.panel import planing  # noqa: E402
from turnout_contact.panel.parametric import cn60_18  # noqa: E402

#: agreement asked (mm): rounding
TOL = 1e-12
STEP = planing.GRID_STEP_MM


@pytest.fixture(scope="module")
def K():
    """The kernels, compiled (whatever the environment says)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(accel, "_enabled", True)
        from turnout_contact.panel import _kernels
        yield _kernels


def _surface(seed: int, n: int, kind: str) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = np.arange(n) - n / 2
    if kind == "rough":
        return np.cumsum(rng.normal(0.0, 0.05, n)) + 0.002 * x * x * STEP
    if kind == "lattice":      # heights on a 0.125 mm lattice: many sums tie exactly
        return np.round(np.cumsum(rng.normal(0.0, 0.1, n)) / 0.125) * 0.125
    # wedges and flat runs (a tip section's shape): flanks of slope 4 meeting at corners
    return np.minimum(4.0 * np.abs(x * STEP - rng.uniform(-1, 1)), rng.uniform(0.5, 3.0))


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(1, 400), kind=st.sampled_from(["rough", "lattice", "wedge"]),
       radius=st.sampled_from([0.1, 0.6, 1.5]), window=st.tuples(st.floats(0, 1), st.floats(0, 1)))
def test_opening_kernel_is_numpys(K, seed, n, kind, radius, window):
    z = _surface(seed, n, kind)
    cap = planing._disc(STEP, radius)[1]
    lo = int(window[0] * (n - 1))
    hi = lo + 1 + int(window[1] * (n - 1 - lo))        # samples lo .. hi-1, at least one
    np.testing.assert_allclose(K.opened(z, cap, lo, hi), planing._opened(z, STEP, radius, lo, hi), rtol=0, atol=TOL)
    assert abs(K.opened_min(z, cap) - planing._opened_min(z, STEP, radius)) <= TOL


def _section_numbers(panel, s_values, enabled: bool):
    """Per s: the samples, the top and the width's samples of fresh sections, one path."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(accel, "_enabled", enabled)
        shape = panel.shape
        out = []
        deepest = shape.bottom_z - shape.head.top()[1]
        for s in s_values:
            w = panel.width_table(s)
            sampled = planing.SectionShape._sampled.__wrapped__(shape, w)    # not the cache
            for delta in (0.0, panel.planing_depth(s), 0.5 * deepest, deepest):
                y, z = shape.samples(w, delta)
                out.append((sampled, z, shape.top_z(w, delta)))
        return out


@pytest.mark.parametrize("options", [{}, {"machined_slope": 0.0}])
def test_section_kernels_are_numpys(K, options):
    panel = cn60_18(**options)
    s_values = [0.0, 0.2, 0.575, 1.3, 2.889, 5.161, 5.6, 7.304, 9.0, 10.962]
    fast, ref = (_section_numbers(panel, s_values, flag) for flag in (True, False))
    for (sampled_f, z_f, top_f), (sampled_r, z_r, top_r) in zip(fast, ref, strict=True):
        for a, b in zip(sampled_f, sampled_r, strict=True):
            np.testing.assert_allclose(a, b, rtol=0, atol=TOL)
        np.testing.assert_allclose(z_f, z_r, rtol=0, atol=TOL)
        assert abs(top_f - top_r) <= TOL
        assert top_r == pytest.approx(z_r.min(), abs=TOL)     # the top is the samples' top
