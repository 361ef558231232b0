"""Contact table files (format 6): ragged patch summaries, float32 force laws and patch logs,
loaded tables equal to the built one within that precision, shared (mapped) loads, older
formats refused."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from turnout_contact import ContactModel, TableFileError
from turnout_contact import contact_table
from turnout_contact.contact_table import FILE_DTYPES, TABLE_FORMAT, ContactTable

from table_file_precision import FILE_FORCE, FILE_MM, FILE_PATCH_REL, FILE_SHARE

FORCES = ("normal_force_N", "vertical_force_N", "lateral_force_N")


def assert_same_within_file_precision(got, want):
    """Two table solutions (a loaded file's and the table it was saved from) within FILE_*."""
    q = want.load_N
    assert got.state == want.state
    assert got.switch_share == pytest.approx(want.switch_share, abs=FILE_SHARE)
    assert got.approach_mm == pytest.approx(want.approach_mm, abs=FILE_MM)
    assert got.stock_deflection_mm == pytest.approx(want.stock_deflection_mm, abs=FILE_MM)
    assert [c.rail for c in got.contacts] == [c.rail for c in want.contacts]
    for a, b in zip(got.contacts, want.contacts):
        for f in FORCES:
            assert getattr(a, f) == pytest.approx(getattr(b, f), abs=FILE_FORCE * q), f
        for f in ("max_pressure_MPa", "area_mm2"):
            assert getattr(a, f) == pytest.approx(getattr(b, f), rel=FILE_PATCH_REL), f
        for f in ("y_rail_mm", "z_rail_mm", "y_wheel_mm", "rolling_radius_mm", "penetration_mm"):
            assert getattr(a, f) == pytest.approx(getattr(b, f), abs=FILE_MM), f


@pytest.fixture(scope="module")
def model():
    return ContactModel()


@pytest.fixture(scope="module")
def table(model):
    # the transfer zone (tread and flange contacts, one and two rails), the paper's cell
    return ContactTable.build(model, [5.6, 5.65, 5.7], np.round(np.arange(-1.0, 10.01, 0.1), 10))


@pytest.fixture(scope="module")
def saved(table, tmp_path_factory):
    d = tmp_path_factory.mktemp("tables")
    return table.save(d / "packed.npz"), table.save(d / "stored.npz", compressed=False)


def test_a_file_holds_the_ragged_patches_and_stores_the_laws_as_float32(table, saved):
    with np.load(saved[0]) as f:
        assert json.loads(str(f["meta"]))["format"] == TABLE_FORMAT
        for key, dtype in FILE_DTYPES.items():
            assert f[key].dtype == dtype
        # no padding: each candidate's columns are its patch summary's points, in order
        start, patch = f["patch_start"], f["patch_log"]
        assert start[-1] == patch.shape[1] and np.isfinite(patch).all()
        laws = [lw for i in range(3) for j in range(table.y_grid.size) for lw in table._node(i, j).laws]
        assert start.size == len(laws) + 1
        for k, lw in enumerate(laws[::17]):
            cols = patch[:, start[17 * k]:start[17 * k + 1]]
            assert np.array_equal(cols, np.asarray(lw.log_patch, dtype=np.float32))
            assert np.all(np.diff(cols[0]) > 0)
        # the positions, gaps and node values as they were
        assert np.array_equal(f["cand_values"], table.arrays["cand_values"])
        assert np.array_equal(f["node_values"], table.arrays["node_values"])
        assert f["cand_values"].dtype == f["node_values"].dtype == np.float64


def test_loaded_tables_solve_as_the_built_one_within_the_file_precision(model, table, saved):
    """Off-node points of the whole strip, loads 30 to 130 kN, both relative-motion modes; both
    files (compressed and not), read and shared: the same within FILE_*."""
    K = model.foundation.point_stiffness_N_per_mm
    loaded = [ContactTable.load(saved[0], model=model), ContactTable.load(saved[1], model=model, shared=True)]
    rng = np.random.default_rng(6)
    for k in range(40):
        s, y, q = rng.uniform(5.6, 5.7), rng.uniform(-1.0, 10.0), rng.uniform(30e3, 130e3)
        want = table.solve(s, y, q, K if k % 2 else None)
        for back in loaded:
            assert_same_within_file_precision(back.solve(s, y, q, K if k % 2 else None), want)


def test_a_shared_load_maps_the_stored_arrays_once_per_process(model, saved, monkeypatch):
    monkeypatch.setattr(contact_table, "_MAP_BYTES", 0)     # this small table's arrays too
    monkeypatch.setattr(contact_table, "_SHARED", type(contact_table._SHARED)())
    a = ContactTable.load(saved[1], model=model, shared=True)
    b = ContactTable.load(saved[1], model=model, shared=True)
    assert isinstance(a.arrays["cand_force23"], np.memmap) and not a.arrays["cand_force23"].flags.writeable
    assert a.arrays["patch_log"] is b.arrays["patch_log"]     # one copy, ...
    assert a._nodes is not b._nodes                           # ... each table its own node cache
    # the same results as a file read into memory, to the bit
    read = ContactTable.load(saved[1], model=model)
    assert a.solve(5.63, 3.07, 80e3, None).to_dict() == read.solve(5.63, 3.07, 80e3, None).to_dict()
    # the laws handed to the kernels are new float64 arrays, not the file's
    law = a._node(1, 40).laws[0]
    assert law.force23.dtype == np.float64 and law.force23.flags.writeable
    # a compressed file cannot be mapped: read
    assert not isinstance(ContactTable.load(saved[0], model=model, shared=True).arrays["cand_force23"], np.memmap)
    # at most SHARED_FILES files kept
    assert len(contact_table._SHARED) <= contact_table.SHARED_FILES


def test_a_file_of_format_5_is_refused_with_the_rebuild_advice(model, table, tmp_path):
    old = tmp_path / "five.npz"
    meta = dict(table.meta, format="turnout-contact-table/5")
    np.savez(old, s_grid=table.s_grid, y_grid=table.y_grid, patch_approach=contact_table.PATCH_APPROACH_MM,
             meta=np.array(json.dumps(meta)), cand_patch=np.full((1, 3, 96), math.nan))
    for shared in (False, True):
        with pytest.raises(TableFileError) as e:
            ContactTable.load(old, model=model, shared=shared)
        assert "five.npz" in str(e.value) and "'turnout-contact-table/5'" in str(e.value)
        assert "rebuild it with turnout-contact table" in str(e.value)


def _packed(node):
    from turnout_contact.table_rails import NodeArrays
    got = NodeArrays(node, contact_table.RAILS)
    return got.blob, got.data.tolist()


def test_a_loaded_node_is_packed_from_the_file_as_from_its_laws(model, table, saved, monkeypatch):
    """A loaded table's node packs its cell-step arrays straight from the file's arrays
    (``node.columns()``); the same packer on its TabulatedLaws (``columns_of_laws``, a lazy
    table's path) gives them to the bit, and a lazy table's node, its patch summaries tabulated
    whole, gives the built table's (a table file rounds its laws and patch logs to float32)."""
    from turnout_contact.table_rails import columns_of_laws
    monkeypatch.setattr(contact_table, "_MAP_BYTES", 0)     # this small table's arrays mapped too
    monkeypatch.setattr(contact_table, "_SHARED", type(contact_table._SHARED)())
    loaded = [ContactTable.load(saved[0], model=model), ContactTable.load(saved[1], model=model, shared=True)]
    lazy = ContactTable.lazy(model, table.s_grid, table.y_grid)
    for i, j in ((0, 3), (1, 40), (1, 92), (2, 105)):       # tread, one and two rails, flange
        for back in loaded:
            node = back._node(i, j)
            blob, data = _packed(node)
            laws_blob, laws_data = _packed(type(node)(ok=True, laws=node.laws, values=node.values,
                                                       rail_gap=node.rail_gap))
            assert len(columns_of_laws(node.laws).rows) == len(node.laws) > 0
            assert np.array_equal(blob, laws_blob) and data == laws_data
        fresh = lazy._node(i, j)
        for lw in fresh.laws:
            lw.cover_patch(0.0, math.inf)
        want_blob, want_data = _packed(table._node(i, j))
        got_blob, got_data = _packed(fresh)
        assert got_data == pytest.approx(want_data, rel=1e-12, abs=1e-12)
        assert got_blob == pytest.approx(want_blob, rel=1e-12, abs=1e-12)
        # against the file: float32 laws and patch logs
        assert _packed(loaded[0]._node(i, j))[0] == pytest.approx(want_blob, rel=1e-7, abs=1e-12)


def test_a_loaded_tables_step_between_nodes_makes_no_law_objects(model, table, saved, monkeypatch):
    """An off-node step on a loaded table (the cell step) reads its nodes' file arrays only; the
    per-candidate TabulatedLaws are made when a step needs the law path (at a node)."""
    made = []
    init = contact_table.TabulatedLaw.__init__
    monkeypatch.setattr(contact_table.TabulatedLaw, "__init__", lambda self, *a, **k: made.append(1) or init(self, *a, **k))
    back = ContactTable.load(saved[1], model=model)
    K = model.foundation.point_stiffness_N_per_mm
    for s, y, q in ((5.63, 3.07, 80e3), (5.67, 9.55, 120e3), (5.61, 0.33, 40e3)):
        assert_same_within_file_precision(back.solve(s, y, q, K), table.solve(s, y, q, K))
    assert made == [] and back.nodes_kept == 12
    at_node = back.solve(5.65, 3.0, 80e3, K)                  # exactly at a node: its laws' own load sharing
    assert len(made) == len(back._node(1, 40).laws) > 0
    assert_same_within_file_precision(at_node, table.solve(5.65, 3.0, 80e3, K))
