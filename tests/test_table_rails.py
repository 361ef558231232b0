"""Table steps between nodes from the cell's rails (table_rails, compiled: table_cell_kernels): the
law path's solution without its per-candidate work, within the table's accuracy of the exact
solve over the whole panel, off-node, with the wheel load changing from step to step; and what
the rail tables tabulated over the whole closure grid gave, to rounding."""
from __future__ import annotations

import math

import numpy as np
import pytest

from turnout_contact import ContactModel
from turnout_contact.contact_table import CANDIDATE_FIELDS, ContactTable, TableCandidate, TabulatedLaw
from turnout_contact.load_sharing import ForceLaw

RAILS = ("stock", "switch")
#: a contact steeper than this (rad, about 34 deg) is on a flange
FLANGE_ANGLE_RAD = 0.6


@pytest.fixture(scope="module")
def model():
    return ContactModel()


@pytest.fixture(scope="module")
def table(model):
    return model.tabulated()     # the FMU's lazy table: 0.05 m x 0.1 mm over the whole panel


def _points(n, seed):
    """Off-node (s m, y mm, load N, relative motion) over the whole panel, tip to the end."""
    rng = np.random.default_rng(seed)
    return [(float(rng.uniform(0.05, 10.9)), float(rng.uniform(-2.0, 14.0)), float(rng.uniform(20e3, 250e3)),
             bool(rng.integers(2))) for _ in range(n)]


def _K(model, rel):
    return model.foundation.point_stiffness_N_per_mm if rel else None


def _diff(a, b, q):
    """Largest differences of b against a: share, vertical / normal and lateral forces per unit
    load, approach (mm), dominant position and angle (mm, rad); whether the states differ."""
    d = dict(share=abs(a.switch_share - b.switch_share), vertical=0.0, normal_lateral=0.0,
             approach=abs(a.approach_mm - b.approach_mm), point=0.0, state=a.state != b.state)
    for r in RAILS:
        ta, tb = a.rail_total(r), b.rail_total(r)
        d["vertical"] = max(d["vertical"], abs(ta.vertical_N - tb.vertical_N) / q)
        d["normal_lateral"] = max(d["normal_lateral"], abs(ta.normal_N - tb.normal_N) / q,
                                  abs(ta.lateral_N - tb.lateral_N) / q)
        assert (ta.dominant is None) == (tb.dominant is None), r
        if ta.dominant is not None:
            d["point"] = max([d["point"]] + [abs(getattr(ta.dominant, f) - getattr(tb.dominant, f))
                                             for f in ("y_rail_mm", "y_wheel_mm", "contact_angle_rad")])
    return d


def test_rail_tables_give_the_law_paths_solution_off_node_over_the_whole_panel(model, table, monkeypatch):
    """The cell step solves the law path's equation on its laws, read on the closure grid: the
    two agree far inside the table's accuracy, everywhere on the panel, loads 20 to 250 kN."""
    points = _points(24, seed=3)
    fast = [table.solve(s, y, q, _K(model, rel)) for s, y, q, rel in points]
    monkeypatch.setattr(ContactTable, "_from_cell", lambda *a, **k: None)   # the law path alone
    law = [table.solve(s, y, q, _K(model, rel)) for s, y, q, rel in points]
    for (s, y, q, rel), a, b in zip(points, law, fast):
        d = _diff(a, b, q)
        where = (s, y, q, rel, d)
        assert not d["state"], where
        assert d["share"] < 5e-4 and d["vertical"] < 5e-4 and d["normal_lateral"] < 5e-4, where
        assert d["approach"] < 5e-4 and d["point"] < 1e-6, where
        assert sum(b.rail_total(r).vertical_N for r in RAILS) == pytest.approx(q, rel=1e-8)
        # max pressure and area: the cell step's patch summaries, tabulated only over the
        # approaches steps reached, are the law path's
        for r in RAILS:
            pa, pb = (_patch_of(sol, r) for sol in (a, b))
            assert pb == pytest.approx(pa, rel=PATCH_REL, abs=1e-9), (where, r)


#: cell steps against the law path: max pressure and area (relative; the closure grid's interpolation)
PATCH_REL = 2e-3


def _patch_of(sol, rail):
    on = [c for c in sol.contacts if c.rail == rail]
    return (max((c.max_pressure_MPa for c in on), default=0.0), sum(c.area_mm2 for c in on))


def test_table_steps_agree_with_the_exact_solve_over_the_whole_panel(model, table):
    """The table's stated accuracy between nodes (contact_table docstring), off-node from the
    tip to the panel end: switch share within 0.01, vertical forces within 1 % of the load,
    the same state; normal and lateral forces within 1 % where the contacts are on the
    tread, within 3 % on a flange (a contact angle above FLANGE_ANGLE_RAD: there the angle
    changes fastest with y, and a force of the load's size leans with it)."""
    for s, y, q, rel in _points(24, seed=11):
        ex = model.solve(s, y, q, relative_motion=rel, opposite_wheel=False)
        d = _diff(ex, table.solve(s, y, q, _K(model, rel)), q)
        where = (s, y, q, rel, d)
        assert not d["state"] and d["share"] < 0.01 and d["vertical"] < 0.01, where
        flange = max(c.contact_angle_rad for c in ex.contacts) > FLANGE_ANGLE_RAD
        assert d["normal_lateral"] < (0.03 if flange else 0.01), where
        assert d["approach"] < 0.02, where


def test_the_wheel_load_may_change_at_every_step(model, table):
    """A run along the transfer zone with the load swinging 20 to 250 kN from step to step
    (a vertical dynamics co-simulation): every step within the table's accuracy, the load
    carried in full."""
    K = _K(model, True)
    for k in range(40):
        s, y = 5.3 + 0.0125 * k, 1.0 + 0.1 * k + 0.013
        q = 135e3 + 115e3 * math.sin(1.7 * k)
        tb = table.solve(s, y, q, K)
        ex = model.solve(s, y, q, relative_motion=True, opposite_wheel=False)
        d = _diff(ex, tb, q)
        assert not d["state"] and d["share"] < 0.01 and d["vertical"] < 0.01, (s, y, q, d)
        assert sum(tb.rail_total(r).vertical_N for r in RAILS) == pytest.approx(q, rel=1e-8)


def test_light_and_zero_loads_between_nodes(model, table):
    """1 N is carried as the exact solve carries it; at zero load the rigid primary point is
    reported (the law path's rule), with no force."""
    s, y = 5.6213, 2.0437
    for q in (1.0, 0.0):
        ex = model.solve(s, y, q, relative_motion=True, opposite_wheel=False)
        tb = table.solve(s, y, q, _K(model, True))
        assert tb.state == ex.state and tb.switch_share == pytest.approx(ex.switch_share, abs=0.01)
        total = sum(tb.rail_total(r).vertical_N for r in RAILS)
        assert total == pytest.approx(q, rel=1e-8, abs=0.0)
    assert {c.rail for c in tb.contacts} == {c.rail for c in ex.contacts}


def test_patch_summary_reads_its_table_log_log_with_hertzian_ends(model):
    """A candidate's max pressure and area as the table steps read them (table_cell_kernels.patch_at,
    through patch_summary): ANALYN's tabulated values at its approaches, the geometric mean at a
    log-midpoint, below the first approach a Hertz ellipse's scaling (p ~ delta^1/2, area ~
    delta), beyond the last its last segment extended."""
    c = model.geometry.solve(5.62, 1.85, 0.0).candidates[0]
    lw = ForceLaw.of(c, model.material.E_MPa, model.material.nu)
    law = TabulatedLaw(TableCandidate(**{f: getattr(c, f) for f in CANDIDATE_FIELDS}), lw.approach_mm,
                       lw.force23, source=lw)
    xs, lp, la = law.log_patch
    for x, p, a in zip(xs, lp, la):
        assert law.patch_summary(math.exp(x)) == pytest.approx((math.exp(p), math.exp(a)), rel=1e-12)
    for k in (0, len(xs) // 2, len(xs) - 2):
        mid = law.patch_summary(math.exp(0.5 * (xs[k] + xs[k + 1])))
        assert mid == pytest.approx((math.exp(0.5 * (lp[k] + lp[k + 1])), math.exp(0.5 * (la[k] + la[k + 1]))),
                                    rel=1e-12)
    p0, a0 = law.patch_summary(math.exp(xs[0]))
    assert law.patch_summary(math.exp(xs[0]) / 100.0) == pytest.approx((p0 / 10.0, a0 / 100.0), rel=1e-12)
    beyond = law.patch_summary(math.exp(xs[-1] + 1.0))
    slope = [(v[-1] - v[-2]) / (xs[-1] - xs[-2]) for v in (lp, la)]
    assert beyond == pytest.approx((math.exp(lp[-1] + slope[0]), math.exp(la[-1] + slope[1])), rel=1e-12)


def test_patch_table_built_where_the_steps_reach(model):
    """A lazy table's candidate tabulates its ANALYN patch summary only over the approaches
    its steps reach: fewer ANALYN evaluations, and there the table built at once. Where the
    steps then go further, it extends to that same table."""
    E, nu = model.material.E_MPa, model.material.nu
    for s, y in ((5.62, 1.85), (5.8, 10.2), (0.5, 2.0)):
        for c in model.geometry.solve(s, y, 0.0).candidates:
            def law():
                lw = ForceLaw.of(c, E, nu)
                return TabulatedLaw(TableCandidate(**{f: getattr(c, f) for f in CANDIDATE_FIELDS}),
                                    lw.approach_mm, lw.force23, source=lw)
            whole, part = law(), law()
            full = whole.log_patch
            lo, hi = part.cover_patch(0.08, 0.1)
            assert 0.02 < lo < 0.08 and 0.1 < hi < 0.5   # the tabulated approaches around them
            n = len(part._log_patch[0])
            assert n < len(full[0]) / 2
            # the part is the whole table's points between those approaches
            assert part._log_patch[0] == [x for x in full[0] if math.log(lo) - 1e-12 <= x <= math.log(hi) + 1e-12]
            for d in np.geomspace(lo * (1.0 + 1e-9), hi * (1.0 - 1e-9), 40):
                assert part.patch_summary(float(d)) == pytest.approx(whole.patch_summary(float(d)), rel=1e-14)
            # the tabulated points are ANALYN's own max pressure and area
            for x, lp, la in zip(*part._log_patch):
                p, a = ForceLaw.of(c, E, nu).patch_summary(math.exp(x))
                assert (math.log(p), math.log(a)) == pytest.approx((lp, la), rel=1e-12)
            assert len(part._log_patch[0]) == n          # reading inside the covered part adds nothing
            assert part.patch_summary(1e-5) == whole.patch_summary(1e-5)   # below it: extended
            assert part.patch_summary(1.5) == whole.patch_summary(1.5)     # beyond it
            assert part.log_patch == full


def test_the_compiled_cell_step_gives_the_rail_table_steps_results():
    """The cell step compiled (table_cell_kernels: forces at grid closures evaluated on demand,
    rows only around the root) gives what the rail tables tabulated over the whole closure grid
    gave (tests/data/table_step_snapshot.npz, written at commit 2959589 by
    benchmarks/table_step_snapshot.py): a run over a few cells, loads 20 to 250 kN, both
    relative-motion modes, on a lazy table (patch summaries tabulated as steps reach them) and a
    saved and loaded one; to rounding (the loaded one: to its file's float32 rounding, as the
    snapshot's was written in format 5, all float64)."""
    from table_file_precision import FILE_FORCE, FILE_MM, FILE_PATCH_REL, FILE_SHARE
    import importlib.util
    from pathlib import Path
    script = Path(__file__).resolve().parents[1] / "benchmarks" / "table_step_snapshot.py"
    spec = importlib.util.spec_from_file_location("table_step_snapshot", script)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    with np.load(tool.SNAPSHOT) as f:
        assert tuple(f["fields"]) == tool.FIELDS
        ref = {name: f[name] for name in ("lazy", "loaded")}
    new = tool.compute()
    assert new["lazy"].shape == ref["lazy"].shape == (2 * len(tool.cases()), len(tool.FIELDS))
    # the run meets both rails' contacts and a state change
    assert (ref["lazy"][:, tool.FIELDS.index("share")] > 0.0).any() and (ref["lazy"][:, 0] < 1e-9).any()
    worst = tool.differences(ref, new)
    lazy = {k: v for k, v in worst.items() if k.startswith("lazy")}
    assert max(lazy.values()) < 1e-9, {k: v for k, v in lazy.items() if v >= 1e-9}

    def bound(field):
        if field.endswith("_N"):
            return FILE_FORCE
        if field.endswith(("_MPa", "_mm2")):
            return FILE_PATCH_REL
        return FILE_SHARE if field == "share" else FILE_MM
    loaded = {k: (v, bound(k.split()[1])) for k, v in worst.items() if k.startswith("loaded")}
    assert all(v < b for v, b in loaded.values()), {k: v for k, (v, b) in loaded.items() if v >= b}
