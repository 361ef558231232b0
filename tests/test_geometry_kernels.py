"""The numba kernels of the rigid geometry give the numpy path's results.

The roll iteration must follow the numpy trajectory (flange contact can have
several roll equilibria), so roll, drop and gaps agree to the bit; the separation
fields agree to rounding (numpy's SIMD arctan2 may differ in the last bit).
"""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

from turnout_contact import accel  # noqa: E402
from turnout_contact.model import ContactModel  # noqa: E402

TOL = 1e-12
SCALARS = ("roll_rad", "drop_mm", "g_stock_mm", "g_switch_mm", "roll_residual_mm")


def _grid():
    s, y = np.meshgrid(np.round(np.arange(5.0, 6.61, 0.2), 6), np.round(np.arange(-4.0, 12.01, 0.5), 6),
                       indexing="ij")
    s, y = s.ravel(), y.ravel()
    yaw = np.zeros_like(s)
    yaw[::7] = 5.0
    yaw[::11] = -10.0
    return s, y, yaw


# flange climbing on either side, off the rail (plain-rail model at y = -60), largest yaw
ERROR_CASES = [(0.2, 18.0, 0.0), (5.0, 20.0, 15.0), (6.0, -40.0, 0.0), (0.2, -60.0, -15.0), (5.0, 16.0, 0.0)]


def _solve_each(model, cases):
    out = []
    for s, y, yaw in cases:
        try:
            rig = model.geometry.solve(s, y, yaw)
        except Exception as exc:   # the error itself is compared
            out.append((type(exc), str(exc)))
            continue
        out.append((rig, [c.local for c in rig.candidates + rig.opposite]))
    return out


def _both(monkeypatch, kwargs, solve):
    results = {}
    for enabled in (True, False):
        monkeypatch.setattr(accel, "_enabled", enabled)
        results[enabled] = solve(ContactModel(**kwargs))
    return results[True], results[False]


def _close(a, b):
    """Equal within TOL (relative, or absolute below 1); equal infinities count as equal."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape
    diff = np.subtract(a, b, out=np.zeros_like(a), where=a != b)
    assert np.all(np.abs(diff) <= TOL * np.maximum(1.0, np.abs(b)))


def _compare(fast, ref):
    for (rig_f, loc_f), (rig_r, loc_r) in zip(fast, ref, strict=True):
        if isinstance(rig_r, type):
            assert (rig_f, loc_f) == (rig_r, loc_r)
            continue
        assert not isinstance(rig_f, type), loc_f
        for name in SCALARS:
            _close(getattr(rig_f, name), getattr(rig_r, name))
        cands_f, cands_r = rig_f.candidates + rig_f.opposite, rig_r.candidates + rig_r.opposite
        assert [c.rail for c in cands_f] == [c.rail for c in cands_r]
        for cf, cr in zip(cands_f, cands_r):
            for name in ("gap_mm", "y_track_mm", "z_track_mm", "y_rail_mm", "z_rail_mm", "y_wheel_mm",
                         "rolling_radius_mm", "contact_angle_rad", "x_offset_mm"):
                _close(getattr(cf, name), getattr(cr, name))
        for lf, lr in zip(loc_f, loc_r, strict=True):
            for name in ("t", "h", "A"):
                _close(getattr(lf, name), getattr(lr, name))


@pytest.mark.parametrize("kwargs", [{}, {"plain_rail": "60e1", "wheel": "s1002"}], ids=["panel", "plain"])
def test_kernels_match_numpy_case_by_case(monkeypatch, kwargs):
    cases = list(zip(*_grid())) + ERROR_CASES
    fast, ref = _both(monkeypatch, kwargs, lambda m: _solve_each(m, cases))
    assert sum(isinstance(r[0], type) for r in ref) >= 3   # the error cases fail as errors
    _compare(fast, ref)


def test_kernels_match_numpy_in_batches(monkeypatch):
    """Chunks mix sections and yawed with level cases: the batch form must not matter."""
    s, y, yaw = _grid()

    def solve(model):
        rigs = model.geometry.solve_many(s, y, yaw)
        return [(r, [c.local for c in r.candidates + r.opposite]) for r in rigs]

    fast, ref = _both(monkeypatch, {}, solve)
    _compare(fast, ref)


def test_batch_error_is_the_same(monkeypatch):
    def solve(model):
        try:
            model.geometry.solve_many([5.8, 5.0, 6.0], [3.0, 20.0, 1.0], [0.0, 0.0, 5.0])
        except Exception as exc:
            return type(exc), str(exc)
        return None

    fast, ref = _both(monkeypatch, {}, solve)
    assert ref is not None and fast == ref


def test_interp_kernel_is_np_interp(monkeypatch):
    monkeypatch.setattr(accel, "_enabled", True)
    from turnout_contact.geometry._kernels import _interp
    rng = np.random.default_rng(1)
    xp = np.cumsum(rng.uniform(0.01, 0.3, 200))
    fp = rng.normal(size=xp.size)
    # beyond both ends, on the samples themselves, and between them
    x = np.sort(np.concatenate([rng.uniform(xp[0] - 1.0, xp[-1] + 1.0, 500), xp[::7], xp[[0, -1]]]))
    assert np.array_equal(_interp(x, xp, fp), np.interp(x, xp, fp))


@pytest.mark.parametrize("kwargs", [{}, {"plain_rail": "60e1", "wheel": "s1002"}], ids=["panel", "plain"])
def test_compiled_case_matches_numpy_dense(monkeypatch, kwargs):
    """The compiled ``_case`` (minima, basins, refinement, spline values, contact angle,
    rail checks) over a dense lateral sweep into flange contact and climbing, with yaw."""
    s, y = (a.ravel() for a in np.meshgrid([0.2, 5.4, 6.0], np.round(np.arange(-12.0, 22.01, 0.7), 6),
                                           indexing="ij"))
    cases = [(a, b, yaw) for a, b in zip(s, y) for yaw in (0.0, 12.0, -15.0)]
    fast, ref = _both(monkeypatch, kwargs, lambda m: _solve_each(m, cases))
    assert any(isinstance(r[0], type) for r in ref)
    _compare(fast, ref)


def test_ppoly_kernel_is_height_at(monkeypatch):
    monkeypatch.setattr(accel, "_enabled", True)
    from turnout_contact.profiles.interpolant_kernels import ppoly_at_point
    model = ContactModel()
    rail = model.geometry.section(5.5).stock
    x, c = rail.pieces
    y0, y1 = rail.domain
    for y in np.concatenate([np.linspace(y0 - 1.0, y1 + 1.0, 777), rail.y[::5], [y0, y1]]):
        a, b = ppoly_at_point(x, c, float(y)), rail.height_at(float(y))
        assert a == b or (np.isnan(a) and np.isnan(b))


def test_compiled_case_matches_numpy_where_the_trace_line_folds(monkeypatch):
    """To 30 mrad with the LMA in flange contact, where its flank's trace line folds (issue 14):
    the fold's samples, the bridged distances, the held steep circles and the separation
    fields without the fold's inside are the same in both paths."""
    from turnout_contact.geometry._kernels import _bridge_hidden, _fold_hidden
    from turnout_contact.geometry.rail_grid import ABSENT_LIMIT
    from turnout_contact.geometry.trace_line import bridge_hidden, fold_hidden, trace_points
    cases = [(s, y, yaw) for s in (0.0, 5.8) for y in (8.0, 9.0, 10.0, 11.0) for yaw in (-30.0, 22.0, 30.0)]
    fast, ref = _both(monkeypatch, {}, lambda m: _solve_each(m, cases))
    _compare(fast, ref)
    monkeypatch.setattr(accel, "_enabled", True)
    w = ContactModel().geometry.right_wheel
    folded = 0
    for psi in (0.02, 0.03, -0.03):
        _, Y, Z = trace_points(w, np.zeros(1), np.array([-0.006]), np.array([psi]))
        want = fold_hidden(Y[0], Z[0])
        got = np.zeros(Y.shape[1], dtype=bool)
        assert _fold_hidden(Y[0], Z[0], got) == (0 if want is None else want.sum())
        if want is not None:
            folded += 1
            assert np.array_equal(got, want)
            g = np.linspace(5.0, -3.0, got.size) ** 2
            g[:50] = 1e6
            a, b = g.copy(), g.copy()
            bridge_hidden(a, want, ABSENT_LIMIT)
            _bridge_hidden(b, got)
            assert np.array_equal(a, b)
    assert folded >= 2
