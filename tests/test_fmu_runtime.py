"""The FMU's own runtime as a guest in other people's processes.

Every scenario runs in a fresh process that ends normally (no os._exit anywhere):
repeated simulate_fmu in one process, a host with its own ``turnout_contact``, a rebuilt
FMU beside the first, normal exits of fmpy, libcosim and a plain C host, and the FMI
rules at the C boundary (calls out of order, NULL arrays, unknown references).
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import exit_hosts
from fmu_util import PY, REPO, SOLVER_SRC, run_fresh, session_fmu

pytestmark = pytest.mark.slow
EXIT_RUNS = int(os.environ.get("TURNOUT_CONTACT_EXIT_RUNS", "30"))   # per host; the benchmark runs 200


@pytest.fixture(scope="session")
def fmu(tmp_path_factory):
    return str(session_fmu(tmp_path_factory))


def _scenario(func, **kwargs):
    return run_fresh(func, script="fmu_runtime_scenarios.py", timeout=600, **kwargs)


# ------------------------------------------------------------------ one process, many runs
def test_repeated_simulate_fmu_in_one_process_in_both_modes(fmu):
    """fmpy extracts every run into a new folder and deletes it afterwards: the second, third
    ... run still imports lazily what it needs (table mode's modules first appear in run 2)."""
    modes = [0, 1, 0, 1, 0, 1]
    r = _scenario("repeated_runs", fmu=fmu, modes=modes)
    runs = r["runs"]
    assert [x["mode"] for x in runs] == modes
    for mode in (0, 1):
        same = [{k: v for k, v in x.items() if k != "mode"} for x in runs if x["mode"] == mode]
        assert all(x == same[0] for x in same), same          # every run of a mode gives the same
        assert 0.0 < same[0]["switch_share"] <= 1.0
    exact, table = runs[0], runs[1]
    assert table["switch_share"] == pytest.approx(exact["switch_share"], abs=0.01)
    assert len(r["private_packages"]) == 1                      # one build: one private package
    assert r["public_modules"] == []            # neither turnout_contact nor pythonfmu under the public name


def _standin(tmp_path: Path) -> Path:
    """A host's own package called turnout_contact whose solver must never run."""
    pkg = tmp_path / "host_site" / "turnout_contact"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text('MARK = "the host\'s own"\nCALLS = []\n__version__ = "0.0.0+host"\n')
    refuse = ("from . import CALLS\n"
              "def __getattr__(name):\n"
              "    CALLS.append(__name__ + '.' + name)\n"
              "    raise AttributeError(f'the host stand-in {__name__} was used for {name}')\n")
    for module in ("model", "accel", "table"):
        (pkg / f"{module}.py").write_text(refuse)
    return pkg.parent


def test_a_host_with_its_own_turnout_contact_keeps_it_and_the_fmu_runs_its_own(fmu, tmp_path):
    r = _scenario("host_with_own_package", fmu=fmu, standin_parent=str(_standin(tmp_path)))
    assert r["before"] == r["after"]                 # same module object, attributes, sys.path, filters
    assert r["after"]["calls"] == []                 # the FMU never reached into the host's package
    ref = _scenario("host_with_the_library", fmu=fmu, solver_parent=str(SOLVER_SRC.parent))["result"]
    assert r["result"] == ref                        # and computed with its own solver


def test_the_fmu_leaves_the_hosts_own_library_settings_alone(fmu):
    """The FMU runs its own compiled kernels (numba not imported); the host's own turnout_contact keeps its numba kernels."""
    pytest.importorskip("numba")
    r = _scenario("host_with_the_library", fmu=fmu, solver_parent=str(SOLVER_SRC.parent))
    assert r["before"] is True and r["after"] is True


#: appended to the solver's model.py: every solve reports the roll -0.042 rad
_MARK_ROLL = ("\n\nimport dataclasses as _dc\n_unchanged_solve = ContactModel.solve\n\n\n"
              "def _marked_solve(self, *args, **kwargs):\n"
              "    return _dc.replace(_unchanged_solve(self, *args, **kwargs), roll_rad=-0.042)\n\n\n"
              "ContactModel.solve = _marked_solve\n")


def test_a_rebuilt_fmu_in_the_same_process_runs_the_new_code(fmu, tmp_path):
    """Build B from changed solver code (the roll output marked): A, B, A in one process."""
    changed = tmp_path / "solver_b" / "turnout_contact"
    shutil.copytree(SOLVER_SRC, changed, ignore=shutil.ignore_patterns("__pycache__"))
    with open(changed / "model.py", "a") as f:
        f.write(_MARK_ROLL)
    out = tmp_path / "b"
    proc = _build_from(changed, out)
    assert proc.returncode == 0, proc.stderr
    r = _scenario("rebuilt", fmu_a=fmu, fmu_b=str(out / "SwitchPanelContact.fmu"))
    assert r["b"]["wheelset_roll"] == -0.042
    assert r["a1"] == r["a2"] and r["a1"]["wheelset_roll"] != -0.042
    assert {k: v for k, v in r["b"].items() if k != "wheelset_roll"} == \
        {k: v for k, v in r["a1"].items() if k != "wheelset_roll"}
    assert len(r["private_packages"]) == 2


def test_a_source_edited_in_the_extraction_runs_not_its_shipped_byte_code(fmu, tmp_path):
    """The FMU ships byte code beside its Python files (fmu_support/byte_code.py); a host that
    edits a file in the unpacked FMU runs the edited file (the byte code is checked against it)."""
    folder = tmp_path / "unpacked"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    model_py = folder / "resources" / "turnout_contact" / "model.py"
    assert (model_py.parent / "__pycache__" / f"model.{sys.implementation.cache_tag}.pyc").is_file()
    shipped = _scenario("last_outputs", fmu=str(folder))
    with open(model_py, "a") as f:
        f.write(_MARK_ROLL)
    edited = _scenario("last_outputs", fmu=str(folder))
    assert shipped["wheelset_roll"] != -0.042 and edited["wheelset_roll"] == -0.042
    assert {k: v for k, v in edited.items() if k != "wheelset_roll"} == \
        {k: v for k, v in shipped.items() if k != "wheelset_roll"}


def _build_from(solver_src: Path, out: Path) -> subprocess.CompletedProcess:
    # (no contact table: edited sources would build one of their own, 40-60 s)
    return subprocess.run([PY, str(REPO / "build_fmu.py"), "--out", str(out), "--solver-src",
                           str(solver_src), "--no-table"], capture_output=True, text=True, timeout=300)


# ------------------------------------------------------------------ normal exit, every host
@pytest.fixture(scope="module")
def exit_setup(fmu, tmp_path_factory):
    if not shutil.which("gcc"):
        pytest.skip("gcc missing")
    return exit_hosts.prepare(Path(fmu), tmp_path_factory.mktemp("exit"))


@pytest.mark.parametrize("kind", ["fmpy", "c", "libcosim"])
def test_hosts_exit_cleanly_every_time(exit_setup, kind):
    """Load, simulate, return from main: status 0, no heap message, every run. With pythonfmu's
    binary about 1 run in 60 aborted at exit (a read after free in finalizePythonInterpreter)."""
    if kind == "libcosim":
        pytest.importorskip("libcosimpy")
    failures = exit_hosts.run_many(kind, EXIT_RUNS, exit_setup)
    assert not failures, f"{len(failures)} of {EXIT_RUNS} runs failed:\n" + "\n".join(failures[:3])


# ------------------------------------------------------------------ the FMI rules at the boundary
@pytest.fixture(scope="module")
def rules(fmu, tmp_path_factory):
    import sys
    sys.path.insert(0, str(SOLVER_SRC.parent))
    from turnout_contact.profiles import lma_wheel
    wheel = lma_wheel().mirrored()          # flange at +y: read with a warning, mirrored back
    path = tmp_path_factory.mktemp("wheel") / "mirrored_lma.csv"
    path.write_text("y_mm,z_mm\n" + "".join(f"{y:.6f},{z:.6f}\n" for y, z in zip(wheel.y, wheel.z)))
    return _scenario("fmi_rules", fmu=fmu, mirrored_wheel=str(path))


def _errors(case):
    return [m for s, _, m in case["log"] if s >= 3]


@pytest.mark.parametrize("key, words", [
    ("step_before_init", ["fmi2DoStep", "instantiated"]),
    ("set_output_instantiated", ["switch_share", "output"]),
    ("unknown_vr", ["unknown value reference 99999"]),
    ("wrong_type", ["contact_state", "Integer"]),
    ("null_vr", ["NULL"]),
    ("null_values", ["NULL"]),
    ("setup_after_init", ["fmi2SetupExperiment"]),
    ("set_fixed_string_running", ["panel", "fixed parameter"]),
    ("set_fixed_int_running", ["solver_mode", "fixed parameter"]),
    ("set_output_running", ["switch_share", "output"]),
    ("step_negative", ["-0.01"]),
    ("step_nan", ["nan"]),
    ("step_zero", ["0.0"]),
    ("directional_derivative", ["not supported"]),
    ("set_after_terminate", ["lateral_displacement", "terminated"]),
    ("step_after_terminate", ["fmi2DoStep", "terminated"]),
])
def test_refused_calls_return_error_with_a_message_naming_the_cause(rules, key, words):
    case = rules[key]
    assert case["status"] == 3, case
    errors = _errors(case)
    assert len(errors) == 1, case["log"]
    assert all(w in errors[0] for w in words), errors[0]


@pytest.mark.parametrize("key", ["null_n0", "debug_logging_all", "panel_before_init", "set_tunable_running", "set_input_running",
                                 "step_ok", "get_after_step", "terminate", "get_after_terminate", "reset",
                                 "panel_after_reset"])
def test_allowed_calls_are_ok(rules, key):
    assert rules[key]["status"] == 0, rules[key]
    assert not _errors(rules[key])


def test_debug_logging_names_an_unknown_category(rules):
    case = rules["debug_logging_unknown_category"]
    assert case["status"] == 1
    assert any(s == 1 and "logNoSuchCategory" in m for s, _, m in case["log"]), case["log"]
    assert rules["debug_logging_all"]["status"] == 0


def test_initialisation_and_strings(rules):
    assert rules["init"]["status"] == [0, 0, 0]
    assert 0.0 < rules["share"] <= 1.0
    status, values = rules["strings"]["status"]
    assert status == 0 and values == ["cn60_18", "lma", ""]


def test_null_component_wrong_guid_and_model_exchange_are_refused(rules):
    assert rules["null_component"] == 3
    assert rules["wrong_guid"]["instance"] is None
    assert any("does not match this FMU" in m for _, _, m in rules["wrong_guid"]["log"])
    assert rules["model_exchange"]["instance"] is None
    assert any("co-simulation only" in m for _, _, m in rules["model_exchange"]["log"])


def test_warnings_raised_while_the_model_is_built_reach_the_fmi_logger(rules):
    case = rules["build_warning"]
    assert case["status"] == 0
    warnings = [(c, m) for s, c, m in case["log"] if s == 1]
    assert any(c == "logStatusWarning" and "ProfileOrientationWarning" in m and "mirrored" in m
               for c, m in warnings), case["log"]
