"""The in-process sweep: rows equal single solves, the table round-trips, chunks are reused."""
from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import pytest

from turnout_contact.cli import main
from turnout_contact.model import ContactModel
from turnout_contact.sweep import SweepSpec, read_csv, read_parquet, run_sweep
from turnout_contact.sweep import runner as sweep_runner
from turnout_contact.sweep.result_table import have_parquet


def small_spec(**kw):
    base = dict(s=(5.6, 5.8, 6.0), y=(0.0, 3.0, 8.5, 12.0), load=(60e3, 80e3), modes=(True, False),
                model={"panel": "cn60_18", "wheel": "lma"}, s_per_chunk=1)
    base.update(kw)
    return SweepSpec(**base)


def same(a, b) -> bool:
    """Values equal, NaN equal to NaN."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def assert_rows_equal(rows_a, rows_b):
    assert len(rows_a) == len(rows_b)
    for ra, rb in zip(rows_a, rows_b):
        assert ra.keys() == rb.keys()
        bad = {k: (ra[k], rb[k]) for k in ra if not same(ra[k], rb[k])}
        assert not bad, bad


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    spec = small_spec()
    return spec, out, run_sweep(spec, out=out, progress=False)


def test_one_row_per_case_and_mode_in_grid_order(swept):
    spec, _, result = swept
    rows = result.rows
    assert len(rows) == 3 * 4 * 2 * 2 == spec.n_rows
    keys = [(r["s_m"], r["y_mm"], r["load_N"], r["mode"]) for r in rows]
    expected = [(s, y, q, m) for s in spec.s for y in spec.y for q in spec.load
                for m in ("considered", "ignored")]
    assert keys == expected
    assert {r["state"] for r in rows} <= {"stock", "switch", "both"}


def test_rows_equal_single_solve_calls(swept):
    _, _, result = swept
    model = ContactModel()
    rng = np.random.default_rng(7)
    for k in rng.choice(len(result.rows), size=6, replace=False):
        row = result.rows[k]
        sol = model.solve(row["s_m"], row["y_mm"], row["load_N"], relative_motion=row["relative_motion"])
        for key, value in sol.scalars().items():
            assert same(float(value) if isinstance(value, (float, np.floating)) else value, row[key]), key


def test_csv_round_trips(swept):
    _, out, result = swept
    assert_rows_equal(read_csv(out / "sweep.csv"), result.rows)


@pytest.mark.skipif(not have_parquet(), reason="pyarrow not installed")
def test_parquet_round_trips(swept):
    _, out, result = swept
    assert_rows_equal(read_parquet(out / "sweep.parquet"), result.rows)


def test_run_json_records_inputs_and_versions(swept):
    spec, out, _ = swept
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["run_id"] == spec.run_id
    assert meta["inputs"]["s_m"] == list(spec.s) and meta["inputs"]["modes"] == ["considered", "ignored"]
    assert {"turnout_contact", "numpy", "scipy", "python"} <= set(meta["versions"])
    assert meta["rows"] == spec.n_rows and meta["chunks"]["total"] == 3


def test_rerun_reuses_finished_chunks(tmp_path, monkeypatch):
    spec = small_spec(s=(5.7, 5.9), y=(0.0, 6.0), load=(80e3,))
    first = run_sweep(spec, out=tmp_path, progress=False)
    chunk_files = sorted((tmp_path / "chunks").glob("*.csv"))
    assert len(chunk_files) == 2
    mtimes = [f.stat().st_mtime_ns for f in chunk_files]
    calls = []
    monkeypatch.setattr(sweep_runner, "solve_chunk", lambda *a, **k: calls.append(a) or [])
    again = run_sweep(spec, out=tmp_path, progress=False)
    assert calls == [] and again.reused_chunks == 2 and again.solved_chunks == 0
    assert [f.stat().st_mtime_ns for f in chunk_files] == mtimes
    assert_rows_equal(again.rows, first.rows)


def test_interrupted_run_solves_only_the_missing_chunk(tmp_path, monkeypatch):
    spec = small_spec(s=(5.7, 5.9), y=(0.0, 6.0), load=(80e3,))
    run_sweep(spec, out=tmp_path, progress=False)
    victim = spec.chunks()[1]
    (tmp_path / "chunks" / f"{victim.key}.csv").unlink()
    solved = []
    real = sweep_runner.solve_chunk
    monkeypatch.setattr(sweep_runner, "solve_chunk", lambda c, **k: solved.append(c.index) or real(c, **k))
    result = run_sweep(spec, out=tmp_path, progress=False)
    assert solved == [1] and result.reused_chunks == 1


def test_changed_inputs_do_not_reuse_chunks(tmp_path):
    run_sweep(small_spec(s=(5.8,), y=(0.0,), load=(80e3,)), out=tmp_path, progress=False)
    other = run_sweep(small_spec(s=(5.8,), y=(0.0,), load=(80e3,),
                                 params={"pad_stiffness_N_per_mm": (30e3,)}), out=tmp_path, progress=False)
    assert other.solved_chunks == 1
    assert other.rows[0]["pad_stiffness_N_per_mm"] == 30e3


def test_bad_cases_become_error_rows(tmp_path):
    # y = 100 mm is outside the solver's range: that case errors, its neighbours solve
    result = run_sweep(small_spec(s=(5.8,), y=(0.0, 100.0, 4.0), load=(80e3,)), out=tmp_path, progress=False)
    states = [r["state"] for r in result.rows]
    assert states[2:4] == ["error", "error"]
    assert all(s != "error" for i, s in enumerate(states) if i not in (2, 3))
    assert "y_mm" in result.rows[2]["error"] and math.isnan(result.rows[2]["switch_share"])
    assert_rows_equal(read_csv(tmp_path / "sweep.csv"), result.rows)


def _csv_module_text(rows) -> bytes:
    """The table as the csv module writes the rows, floats as repr: independent of the
    runner's joining of chunk lines."""
    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    w.writerow(list(rows[0]))
    w.writerows([repr(v) if isinstance(v, float) else v for v in r.values()] for r in rows)
    return buf.getvalue().encode()


def test_the_table_joined_from_chunk_lines_is_the_rows_written_afresh(tmp_path):
    # chunks of error rows only (the bad pad stiffness) hold fewer columns: filled in again
    spec = small_spec(s=(5.7, 5.9), y=(0.0, 6.0), load=(80e3,),
                      params={"pad_stiffness_N_per_mm": (-1.0, 30e3)})
    first = run_sweep(spec, out=tmp_path, progress=False)
    assert {r["state"] for r in first.rows[:4]} == {"error"} and first.rows[-1]["state"] != "error"
    assert (tmp_path / "sweep.csv").read_bytes() == _csv_module_text(first.rows)
    # one good chunk solved again, the rest read back from their files
    victim = next(c for c in spec.chunks() if dict(c.params)["pad_stiffness_N_per_mm"] == 30e3)
    (tmp_path / "chunks" / f"{victim.key}.csv").unlink()
    again = run_sweep(spec, out=tmp_path, progress=False)
    assert again.solved_chunks == 1 and again.reused_chunks == len(spec.chunks()) - 1
    assert (tmp_path / "sweep.csv").read_bytes() == _csv_module_text(first.rows)
    assert_rows_equal(again.rows, first.rows)


def test_bad_model_parameter_gives_error_rows_not_a_crash():
    result = run_sweep(small_spec(s=(5.8,), y=(0.0,), load=(80e3,), params={"pad_stiffness_N_per_mm": (-1.0,)}),
                       progress=False)
    assert [r["state"] for r in result.rows] == ["error", "error"]
    assert "pad_stiffness" in result.rows[0]["error"]


def test_parameter_sweep_builds_one_model_per_value():
    result = run_sweep(small_spec(s=(5.8,), y=(3.0,), load=(80e3,), modes=(True,),
                                  params={"pad_stiffness_N_per_mm": (15e3, 60e3)}), progress=False)
    soft, stiff = result.rows
    assert soft["pad_stiffness_N_per_mm"] == 15e3 and stiff["pad_stiffness_N_per_mm"] == 60e3
    assert soft["stock_deflection_mm"] > stiff["stock_deflection_mm"]


def test_cli_sweep_writes_the_table_and_run_record(tmp_path, capsys):
    code = main(["sweep", "--s", "5.8:5.9:0.1", "--y", "0:4:4", "--both-modes", "--param",
                 "pad_stiffness=30000", "--out", str(tmp_path), "--no-progress"])
    assert code == 0
    rows = read_csv(tmp_path / "sweep.csv")
    assert len(rows) == 2 * 2 * 2
    assert {r["mode"] for r in rows} == {"considered", "ignored"}
    assert all(r["pad_stiffness_N_per_mm"] == 30000.0 for r in rows)
    assert (tmp_path / "sweep.json").is_file()
    assert "8 rows" in capsys.readouterr().err


def test_worker_processes_give_the_in_process_rows(swept, tmp_path):
    """``--scheduler processes``: two local worker processes, rows identical to the in-process run."""
    spec, _, result = swept
    code = main(["sweep", "--s", "5.6,5.8,6.0", "--y", "0,3,8.5,12", "--load", "60000,80000",
                 "--both-modes", "--s-per-chunk", "1", "--scheduler", "processes", "--workers", "2",
                 "--out", str(tmp_path), "--no-progress"])
    assert code == 0
    assert_rows_equal(read_csv(tmp_path / "sweep.csv"), read_csv(swept[1] / "sweep.csv"))
    record = json.loads((tmp_path / "sweep.json").read_text())
    assert record["workers"] == 2
    assert len(list((tmp_path / "chunks").glob("*.csv"))) == len(spec.chunks())
    # the workers wrote the chunk files themselves: a second run reuses every one, same table
    first = (tmp_path / "sweep.csv").read_text()
    assert main(["sweep", "--s", "5.6,5.8,6.0", "--y", "0,3,8.5,12", "--load", "60000,80000", "--both-modes",
                 "--s-per-chunk", "1", "--scheduler", "processes", "--out", str(tmp_path), "--no-progress"]) == 0
    assert json.loads((tmp_path / "sweep.json").read_text())["chunks"]["reused"] == len(spec.chunks())
    assert (tmp_path / "sweep.csv").read_text() == first


def test_unknown_scheduler_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["sweep", "--s", "5.8", "--y", "0", "--scheduler", "threads", "--out", str(tmp_path)])
    assert exc.value.code == 2
    assert "'threads'" in capsys.readouterr().err


def test_error_rows_show_plain_numbers(tmp_path):
    spec = SweepSpec(s=(5.8,), y=(2.0,), load=(-5.0, 80e3), model={"panel": "cn60_18", "wheel": "lma"})
    rows = run_sweep(spec, out=None, progress=False).rows
    bad = [r for r in rows if r["state"] == "error"]
    assert len(bad) == 1 and "load_N = -5.0:" in bad[0]["error"] and "np." not in bad[0]["error"]


def _wheel_file(path, profile):
    path.write_text("y,z\n" + "".join(f"{float(y)!r},{float(z)!r}\n" for y, z in zip(profile.y, profile.z)))
    return path


def test_an_edited_profile_file_is_solved_again_not_reused(tmp_path):
    """Issue 18 item 4: the chunk key follows the file's content, not its name."""
    from turnout_contact.profiles import load_profile
    wheel = _wheel_file(tmp_path / "mywheel.csv", load_profile("lma"))
    spec = SweepSpec(s=(5.8,), y=(2.0,), model={"panel": "cn60_18", "wheel": str(wheel)})
    first = run_sweep(spec, out=tmp_path / "out", progress=False)
    assert first.solved_chunks == 1
    same_again = run_sweep(spec, out=tmp_path / "out", progress=False)
    assert same_again.reused_chunks == 1 and same_again.solved_chunks == 0
    import hashlib
    record = json.loads((tmp_path / "out" / "sweep.json").read_text())["inputs"]["input_files"]
    assert record == {str(wheel): hashlib.sha256(wheel.read_bytes()).hexdigest()}
    _wheel_file(wheel, load_profile("s1002"))           # the same name, another wheel
    edited = run_sweep(spec, out=tmp_path / "out", progress=False)
    assert edited.solved_chunks == 1 and edited.reused_chunks == 0
    fresh = ContactModel(wheel=str(wheel)).solve(5.8, 2.0, 80e3).switch_share
    assert edited.rows[0]["switch_share"] == pytest.approx(fresh, abs=1e-12)
    assert edited.rows[0]["switch_share"] != pytest.approx(first.rows[0]["switch_share"], abs=1e-3)


def test_an_edited_file_named_by_a_panel_file_is_solved_again(tmp_path):
    from turnout_contact.panel import load_panel
    panel = load_panel("cn60_18")
    np.savetxt(tmp_path / "stock.txt", np.column_stack((panel.stock_rail(0.0).y, panel.stock_rail(0.0).z)))
    for i, s in enumerate((5.0, 7.0)):
        sec = panel.switch_rail(s).shifted(panel.top_width(s))
        np.savetxt(tmp_path / f"sec{i}.txt", np.column_stack((sec.y, sec.z)))
    panel_file = tmp_path / "p.panel"
    panel_file.write_text("stock stock.txt\n5.0 sec0.txt\n7.0 sec1.txt\n")
    spec = SweepSpec(s=(6.0,), y=(3.0,), model={"panel": str(panel_file), "wheel": "lma"})
    assert run_sweep(spec, out=tmp_path / "out", progress=False).solved_chunks == 1
    assert run_sweep(spec, out=tmp_path / "out", progress=False).reused_chunks == 1
    sec = panel.switch_rail(9.0).shifted(panel.top_width(9.0))   # a wider section, same file name
    np.savetxt(tmp_path / "sec1.txt", np.column_stack((sec.y, sec.z)))
    assert run_sweep(spec, out=tmp_path / "out", progress=False).solved_chunks == 1


def test_solve_of_options_reads_an_edited_profile_file_again(tmp_path):
    from turnout_contact.model import solve
    from turnout_contact.profiles import load_profile
    wheel = _wheel_file(tmp_path / "w.csv", load_profile("lma"))
    first = solve(5.8, 2.0, 80e3, wheel=str(wheel)).switch_share
    _wheel_file(wheel, load_profile("s1002"))
    again = solve(5.8, 2.0, 80e3, wheel=str(wheel)).switch_share
    assert again == pytest.approx(ContactModel(wheel=str(wheel)).solve(5.8, 2.0, 80e3).switch_share, abs=1e-12)
    assert again != pytest.approx(first, abs=1e-3)
