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


def test_compiled_kernels_give_the_numpy_outputs(runs):
    compiled, plain = runs["compiled"], runs["numpy"]
    assert compiled["compiled"] is not None and plain["compiled"] is None
    assert sorted(compiled["rows"]) == sorted(plain["rows"]) and len(compiled["rows"]) == 2 * len(RUNS)
    for key, rows in compiled["rows"].items():
        a, b = np.array(rows), np.array(plain["rows"][key])
        assert np.any(b != 0.0)
        # relative to each output's size over the run (an output at 0 in one step is not compared to 0 * 1e-12)
        tol = 1e-12 * np.abs(b).max(axis=0)
        worst = np.abs(a - b) - tol
        assert worst.max() <= 0.0, f"{key}: {compiled['outputs'][int(np.argmax(worst.max(axis=0)))]} differs"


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
    assert sum("kernel load_sharing_kernels:share: no compiled form" in w for w in r["warnings"]) == 1   # once
    assert "CPython 3.99.0" in r["refused"] and "this is CPython" in r["refused"]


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
