"""Rails on the grid (``RailGridSpec.sample``, ``RailCells``): the numba passes give numpy's
numbers exactly.

Cells touching an absent grid point are absent (base ``ABSENT``, no rise), and a rail whose
end cells are present leaves points off the grid open; checked on the panel's rails
(stock, switch, their envelope, no switch rail before the tip) and on heights made to have
absent runs at the ends, inside, and nowhere.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

pytest.importorskip("numba")

from turnout_contact import accel  # noqa: E402
from turnout_contact.geometry.rail_grid import ABSENT, RailCells, RailGridSpec  # noqa: E402
from turnout_contact.panel.parametric import cn60_18  # noqa: E402


def _cells(enabled: bool, z_a, z_b=None) -> RailCells:
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(accel, "_enabled", enabled)
        return RailCells(z_a) if z_b is None else RailCells.envelope(z_a, z_b)


@lru_cache(maxsize=1)
def _heights():
    grid, panel = RailGridSpec(), cn60_18()
    stock = grid.sample(panel.stock_rail(0.0))
    out = [(stock, None)]
    for s in (-0.5, 0.0, 2.9, 5.6, 10.9):
        switch = grid.sample(panel.switch_rail(s))
        out += [(switch, None), (stock, switch)]
    rng = np.random.default_rng(2)
    for absent_ends in ((True, True), (True, False), (False, True), (False, False)):
        z = rng.normal(0.0, 3.0, 400)
        z[rng.random(400) < 0.05] = ABSENT               # single absent points inside
        z[:7] = ABSENT if absent_ends[0] else z[:7]
        z[-5:] = ABSENT if absent_ends[1] else z[-5:]
        out += [(z, None), (z, rng.normal(0.0, 3.0, 400))]
    return out


@pytest.mark.parametrize("case", range(len(_heights())))
def test_compiled_cells_are_numpys(case):
    z_a, z_b = _heights()[case]
    fast, ref = _cells(True, z_a, z_b), _cells(False, z_a, z_b)
    np.testing.assert_array_equal(fast.base, ref.base)
    np.testing.assert_array_equal(fast.rise, ref.rise)
    assert fast.open_ends == ref.open_ends
    if z_b is not None:          # the compiled envelope (no minimum formed) is the cells of the upper envelope
        np.testing.assert_array_equal(fast.base, _cells(False, np.minimum(z_a, z_b)).base)


def test_compiled_grid_sampling_is_numpys():
    from turnout_contact.profiles import BUILTIN_PROFILES
    panel = cn60_18()
    profiles = [panel.stock_rail(0.0), None] + [panel.switch_rail(s) for s in (0.0, 2.9, 10.9)]
    profiles += [f() for f in BUILTIN_PROFILES.values()]          # wheels too: wider than the rail grid
    for grid in (RailGridSpec(), RailGridSpec(-20.0, 10.0, 0.013)):
        for prof in profiles:
            with pytest.MonkeyPatch.context() as mp:
                mp.setattr(accel, "_enabled", True)
                fast = grid.sample(prof)
                mp.setattr(accel, "_enabled", False)
                ref = grid.sample(prof)
            np.testing.assert_array_equal(fast, ref)
