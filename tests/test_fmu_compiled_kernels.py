"""The FMU's solver kernels compiled ahead of time (build_fmu.py, fmu_support/kernel_export.py,
turnout_contact/aot_kernels.py): on real FMU runs with a new section position every step they
give the numpy form's outputs, every kernel the solver calls from Python is compiled (no call
falls back), and an argument of another kind runs the Python form instead of being misread."""
from __future__ import annotations

import importlib.util
import os

import numpy as np
import pytest

from fmu_util import run_fresh, session_fmu

pytestmark = pytest.mark.skipif(importlib.util.find_spec("numba") is None,
                                reason="numba not installed: the FMU is built without compiled kernels")
SCRIPT = "fmu_kernel_scenarios.py"
#: the issue's moving trajectories: 2.5 mm per step from 5.0 m, 20 mm per step from 0.3 m (the tip)
RUNS = [(5.0, 0.0025), (0.3, 0.02)]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    fmu = str(session_fmu(tmp_path_factory))
    numpy_env = dict(os.environ, TURNOUT_CONTACT_NUMBA="0")
    return {name: run_fresh("moving_run", script=SCRIPT, env=env, fmu=fmu, steps=30, runs=RUNS)
            for name, env in (("compiled", None), ("numpy", numpy_env))}


def _assert_same_outputs(compiled: dict, plain: dict, n_rows: int):
    """Every output of every step of the compiled run equals the numpy run's, to 1e-12 of that
    output's size over the run (an output at 0 in one step is not compared to 0 * 1e-12)."""
    assert compiled["compiled"] is not None and plain["compiled"] is None
    assert sorted(compiled["rows"]) == sorted(plain["rows"]) and len(compiled["rows"]) == n_rows
    for key, rows in compiled["rows"].items():
        a, b = np.array(rows), np.array(plain["rows"][key])
        assert np.any(b != 0.0)
        tol = 1e-12 * np.abs(b).max(axis=0)
        worst = np.abs(a - b) - tol
        assert worst.max() <= 0.0, f"{key}: {compiled['outputs'][int(np.argmax(worst.max(axis=0)))]} differs"


def test_compiled_kernels_give_the_numpy_outputs(runs):
    _assert_same_outputs(runs["compiled"], runs["numpy"], 2 * len(RUNS))


def test_every_kernel_called_is_compiled_and_none_falls_back(runs):
    c = runs["compiled"]["compiled"]
    assert c["fallbacks"] == {}
    # each export ran, so the workload build_fmu.py records on covers what these runs call, no more;
    # but ANALYN's force at a list of approaches (well_forces), which the FMU's normal_model "exact"
    # calls to place its law's nodes (AnalynContact.approach): the default model's force laws take
    # their table from law_force23 in one call, and these runs use the default model
    assert set(c["calls"]) <= set(c["exported"])
    assert set(c["exported"]) - set(c["calls"]) <= {"contact._kernels:well_forces"}
    assert "contact._kernels:law_force23" in c["calls"]
    assert {"geometry._kernels:_roll_batch", "contact._kernels:setup_field", "load_sharing_kernels:share"} <= set(c["exported"])
    assert not runs["compiled"]["numba_imported"] and not runs["numpy"]["numba_imported"]
    assert not any("numpy form" in m for m in runs["compiled"]["log"])
    assert any("numpy form" in m and "TURNOUT_CONTACT_NUMBA=0" in m for m in runs["numpy"]["log"])


def test_argument_of_another_kind_runs_the_python_form(tmp_path_factory):
    r = run_fresh("mismatched_arguments", script=SCRIPT, fmu=str(session_fmu(tmp_path_factory)))
    same = r["results"]["same"]
    assert same[0][0] == 0      # the root find converged (a real call, not an early "tables needed")
    # the raw export reads a strided array as if contiguous: a wrong answer the checks prevent
    assert r["raw_strided"] != same
    for kind in ("strided", "int load"):     # the same values: the Python form gives the same result
        np.testing.assert_allclose(r["results"][kind][0], same[0], rtol=1e-12, err_msg=kind)
        np.testing.assert_allclose(r["results"][kind][1], same[1], rtol=1e-12, err_msg=kind)
    np.testing.assert_allclose(r["results"]["float32"][1], same[1], rtol=1e-6)   # float32-rounded inputs
    assert r["calls"] == r["calls_after_same"]           # none of the three ran the export
    assert r["fallbacks"]["load_sharing_kernels:share"] == 3
    # a warning at each call (the filters, or the FMU runtime, keep one per place), naming the kinds given
    told = [w for w in r["warnings"] if "kernel load_sharing_kernels:share: no compiled form" in w]
    assert len(told) == 3 and any("array(float64, 2d, A)" in w for w in told) and any("float32" in w for w in told)
    assert "CPython 3.99.0" in r["refused"] and "this is CPython" in r["refused"]


def test_a_fallback_is_logged_at_warning_status_by_every_instance(tmp_path_factory):
    """A call that no export fits, inside the FMU (its manifest edited so that no call fits the
    load sharing's export): each instance logs it once at warning status, also after fmi2Reset;
    the steps succeed (the Python form gives the same results)."""
    r = run_fresh("fallback_in_two_instances", script=SCRIPT, fmu=str(session_fmu(tmp_path_factory)))
    assert r["statuses"] == {"a": [0, 0, 0, 0, 0], "b": [0, 0, 0]}
    for name, log in r["logs"].items():
        # share's Python form calls other kernels (not exported: compiled into share): not told again
        told = [(status, category, m.startswith("RuntimeWarning: kernel load_sharing_kernels:share: no compiled form"))
                for status, category, m in log if "no compiled form" in m]
        assert told == [(1, "logStatusWarning", True)] * (2 if name == "a" else 1), (name, log)
    np.testing.assert_allclose(r["outputs"]["a"], r["outputs"]["b"], rtol=1e-12)
    assert r["fallbacks"]["load_sharing_kernels:share"] >= 5
    assert len(r["fallbacks"]) > 1          # the inner kernels ran their Python form, counted


def test_a_rebuild_takes_the_compiled_kernels_from_the_cache(tmp_path_factory, tmp_path):
    """Only the first build compiles: another build of the same kernels (here with model.py edited,
    which compiles nothing in) copies the cached module (fmu_support/kernel_export.py)."""
    import shutil
    from fmu_util import SOLVER_SRC
    session_fmu(tmp_path_factory)                 # built (and cached) once
    changed = tmp_path / "solver" / "turnout_contact"
    shutil.copytree(SOLVER_SRC, changed, ignore=shutil.ignore_patterns("__pycache__"))
    with open(changed / "model.py", "a") as f:
        f.write("\n# edited\n")
    staged = tmp_path / "staged"
    staged.mkdir()
    from fmu_support import kernel_export
    how = kernel_export.ship(staged, changed, None)
    assert "from the cache" in how, how
    assert any(f.suffix == ".so" for f in staged.iterdir())


# -- the FMU on files: the kernels get the arrays of a table file, a panel file's sections and a
# profile file's samples as the same kinds as the built-in data's (the constructors that read
# them make float64 C arrays: Profile, ForceLaw), so the exports recorded on the built-ins fit
#: one run inside the table file's grid: s 5.01 -> 5.16 m, y 2 -> 5.75 mm
FILE_RUN = [(5.0, 0.01)]
FILE_STEPS = 16


@pytest.fixture(scope="module")
def file_runs(tmp_path_factory):
    """The FMU with a table file (solver_mode 1) and, where the reference files are, the 07(009)
    panel file and the MBench S1002 Simpack wheel profile (solver_mode 0); compiled and numpy."""
    from conftest import REFERENCE_DIR
    from fmu_util import SOLVER_SRC
    fmu = str(session_fmu(tmp_path_factory))
    folder = tmp_path_factory.mktemp("file_inputs")
    numpy_env = dict(os.environ, TURNOUT_CONTACT_NUMBA="0")     # (the JIT might compile for a minute)
    made = run_fresh("make_table", env=numpy_env, solver_parent=str(SOLVER_SRC.parent), path=str(folder / "table.npz"),
                     s_grid=[5.0 + 0.1 * k for k in range(4)], y_grid=[1.0 + k for k in range(6)])
    cases = {"table_file": {"solver_mode": 1, "table_file": made["path"]}}
    if REFERENCE_DIR.is_dir():
        from reference_sections import write_panel_file
        cases["panel"] = {"panel": str(write_panel_file(REFERENCE_DIR, folder))}
        cases["wheel_profile"] = {"wheel_profile": str(REFERENCE_DIR / "MBench_S1002_v3.prw")}
    out = {name: run_fresh("moving_run", script=SCRIPT, env=env, fmu=fmu, steps=FILE_STEPS, runs=FILE_RUN,
                           cases=list(cases.values()))
           for name, env in (("compiled", None), ("numpy", numpy_env))}
    return {"cases": list(cases), "table_file": made["path"], **out}


def test_file_inputs_give_the_numpy_outputs_and_never_fall_back(file_runs):
    _assert_same_outputs(file_runs["compiled"], file_runs["numpy"], len(file_runs["cases"]))
    assert file_runs["compiled"]["compiled"]["fallbacks"] == {}


def test_the_table_file_is_what_runs_compiled(file_runs):
    table = file_runs["compiled"]["compiled"]["by_case"][file_runs["cases"].index("table_file")]
    # the table's load sharing ran compiled; the steps with yaw or rolling ran the exact solve (the
    # file holds zero yaw and no patches: the slave says so, naming the file)
    assert table["load_sharing_kernels:share"] > 0 and table["geometry._kernels:_case"] > 0
    log = file_runs["compiled"]["log"]
    assert any(file_runs["table_file"] in m and "no contact patches" in m for m in log)
    assert not any("outside the table" in m for m in log)


def test_the_panel_and_profile_files_are_what_runs_compiled(file_runs, reference_dir):
    assert file_runs["cases"] == ["table_file", "panel", "wheel_profile"]
    panel, wheel = file_runs["compiled"]["compiled"]["by_case"][1:]
    # the data panel interpolates its sections (no planing kernel); the Simpack wheel runs on the
    # built-in panel, whose sections are planed
    assert "panel._kernels:section_heights" not in panel and panel["geometry._kernels:_roll_batch"] > 0
    assert wheel["panel._kernels:section_heights"] > 0
    assert any("MBench_S1002_v3" in m for m in file_runs["compiled"]["log"])     # the file was read
