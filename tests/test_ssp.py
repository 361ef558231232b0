"""The SSP example (examples/ssp): archive validity, two engines, relative motion.

Both masters are fixed-step Jacobi masters (every FMU steps from the same exchanged
values, then outputs are passed on), the example's models start from a state in which
both present the same inputs to every FMU, and every model is deterministic. So the
two engines do the same arithmetic; the only difference is the clock: fmpy adds the
float step to the time at each step, libcosim counts integer nanoseconds, so the
section position differs in the last bits (~1e-15 m). The contact solver's iterations
(roll equilibrium, load sharing) stop at a tolerance, which turns such input
differences into output differences of up to ~1e-9 of the signal (measured: 6e-10 on
the lateral forces); the loop is damped and does not grow them. The tolerance, 1e-6 of
each signal's largest magnitude (0.08 N on an 80 kN load, 6 nm on a 6 mm displacement),
leaves three orders of margin over that and is far below anything a user reads off a
plot. Any modelling or exchange difference between the masters (a step of lag, a
missed parameter, another initial value) shows up at 1e-3 or more. The contact state
must match exactly.

The simulations run in child processes (run.run_engine): pythonfmu imports each FMU's
script by module name and caches it per process.

TC_SSP_CONTACT=standin runs against the stand-in contact FMU (wiring only).
"""
from __future__ import annotations

import os
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "ssp"
sys.path.insert(0, str(EXAMPLE))

import build_models  # noqa: E402
import results  # noqa: E402
import ssd_info  # noqa: E402
from make_ssp import make_ssp  # noqa: E402
from run import run_engine  # noqa: E402
from ssp_schema import SSD_XSD, SSV_XSD, schema_dir, validate_archive  # noqa: E402

pytestmark = pytest.mark.slow

CONTACT = os.environ.get("TC_SSP_CONTACT") or ("real" if build_models.contact_available() else "standin")
STEP = 1e-3          # s, the same for both engines
REL_TOL = 1e-6       # of each signal's largest magnitude (see the module docstring)
TRANSFER_ZONE = (5.2, 6.4)   # m, where the switch rail takes over the load
SMALL_Y = 2e-3       # m


@pytest.fixture(scope="module")
def archives() -> dict[str, Path]:
    return {rm: make_ssp(f"relative_motion_{rm}", CONTACT) for rm in ("on", "off")}


@pytest.fixture(scope="module")
def runs(archives, tmp_path_factory) -> dict[tuple[str, str], dict]:
    out = tmp_path_factory.mktemp("ssp_runs")
    found, walls = {}, {}
    for rm, ssp in archives.items():
        for engine in ("fmpy", "libcosim"):
            csv = out / f"{engine}_{rm}.csv"
            walls[engine, rm] = run_engine(engine, ssp, csv, step=STEP)
            found[engine, rm] = results.read_csv(csv)
    print("\nwall times (s, child process incl. start-up):",
          {f"{e}/{rm}": round(w, 2) for (e, rm), w in walls.items()})
    return found


# -- the archive ----------------------------------------------------------------------------

def test_fmpy_ships_the_ssp_10_schemas():
    assert (schema_dir() / SSD_XSD).is_file() and (schema_dir() / SSV_XSD).is_file()


def test_archive_validates_against_ssp_10_schemas(archives):
    for ssp in archives.values():
        with zipfile.ZipFile(ssp) as z:
            names = set(z.namelist())
        assert "SystemStructure.ssd" in names
        assert {"resources/relative_motion_on.ssv", "resources/relative_motion_off.ssv"} <= names
        assert sum(n.startswith("resources/") and n.endswith(".fmu") for n in names) == 4
        assert validate_archive(ssp) == []


def test_schema_validation_catches_a_broken_ssd(archives, tmp_path):
    # the check above must be able to fail: an unknown connector kind is not SSP 1.0
    bad = tmp_path / "bad.ssp"
    with zipfile.ZipFile(archives["on"]) as src, zipfile.ZipFile(bad, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                data = data.replace(b'kind="output"', b'kind="sideways"', 1)
            dst.writestr(item, data)
    assert any("sideways" in p for p in validate_archive(bad))


def test_archive_binds_the_chosen_parameter_set(archives):
    for rm, ssp in archives.items():
        assert ssd_info.bindings(ssp) == {"contact": f"resources/relative_motion_{rm}.ssv"}


def test_example_fmus_pass_fmpy_validate_and_carry_units(archives):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    for name in build_models.MODELS.values():
        fmu = build_models.BUILD / name
        assert validate_fmu(str(fmu)) == [], name
        md = read_model_description(str(fmu))
        for v in md.modelVariables:   # every Real states its unit; dimensionless ones say [-]
            if v.type == "Real":
                assert v.description.endswith("]"), (name, v.name)
                assert v.unit == (None if v.description.endswith("[-]") else v.description.rsplit("[", 1)[1][:-1])


# -- parameters reach the FMU -----------------------------------------------------------------

_READ_BACK = r"""
import sys
sys.path.insert(0, sys.argv[2])
from fmpy.ssp.ssd import read_ssd
from fmpy.ssp.simulation import add_path, find_components, instantiate_fmu, get_value, free_fmu
from fmpy import extract
import engine_fmpy
ssp = sys.argv[1]
ssd = read_ssd(ssp)
add_path(ssd.system)
contact = next(c for c in find_components(ssd.system) if c.name == "contact")
unzipdir = extract(ssp)
# the same call simulate_ssp makes, with the parameter set engine_fmpy builds
instantiate_fmu(contact, unzipdir, 0.0, 1.0, engine_fmpy.parameter_set(ssp))
print(get_value(contact, "relative_motion"), get_value(contact, "pad_stiffness"), flush=True)
free_fmu(contact)
"""


def test_fmpy_parameter_set_reaches_the_fmu(archives):
    for rm, ssp in archives.items():
        out = subprocess.run([sys.executable, "-c", _READ_BACK, str(ssp), str(EXAMPLE)],
                             capture_output=True, text=True, check=True).stdout.split()
        assert out[-2:] == [str(rm == "on"), "25000000.0"], (rm, out)


def test_fmpy_parameter_set_fixes_types_and_names(archives):
    # fmpy would set "false" as True (value != 0.0 on the string) and would not match
    # component-relative names; engine_fmpy hands it Python values under "contact.<name>"
    import engine_fmpy

    params = {p.name: p.value for p in engine_fmpy.parameter_set(archives["off"]).parameters}
    assert params == {"contact.relative_motion": False, "contact.pad_stiffness": 2.5e7}


def test_libcosim_applies_the_bound_parameter_set(archives, tmp_path):
    for rm, ssp in archives.items():
        csv = tmp_path / f"{rm}.csv"
        subprocess.run([sys.executable, str(EXAMPLE / "engine_libcosim.py"), str(ssp), "--csv", str(csv),
                        "--stop", "0.005", "--step", repr(STEP), "--record", "contact.relative_motion",
                        "--record", "contact.pad_stiffness"], check=True, capture_output=True)
        cols = results.read_csv(csv)
        assert np.all(cols["contact.relative_motion"] == (1.0 if rm == "on" else 0.0))
        assert np.all(cols["contact.pad_stiffness"] == 2.5e7)


# -- the two engines ----------------------------------------------------------------------------

@pytest.mark.parametrize("rm", ["on", "off"])
def test_engines_agree(runs, rm):
    a, b = runs["fmpy", rm], runs["libcosim", rm]
    assert len(a["time"]) == len(b["time"]) == round(ssd_info.default_experiment(
        make_ssp(f"relative_motion_{rm}", CONTACT))[1] / STEP)
    agree = results.agreement(a, b)
    worst = {k: d / s for k, (d, s) in agree.items() if s > 0}
    print(f"\nrelative motion {rm}: largest relative difference per signal "
          f"(max |fmpy - libcosim| / max |libcosim|): "
          + ", ".join(f"{k.split('.')[-1]} {v:.1e}" for k, v in sorted(worst.items(), key=lambda kv: -kv[1])[:4]))
    assert agree["contact.contact_state"][0] == 0.0
    bad = {k: v for k, v in worst.items() if v > REL_TOL}
    assert not bad, bad


def test_the_loop_is_closed(runs):
    # the contact's lateral forces reach the wheelset and move it: its net force is
    # not just the opposite wheel's share, and the displacement is not the track shift
    c = runs["libcosim", "on"]
    panel = c["contact.stock_lateral_force"] + c["contact.switch_lateral_force"]
    assert np.max(np.abs(panel)) > 1e3
    assert np.max(np.abs(c["wheelset.wheelset_position"])) > 1e-5
    assert np.max(np.abs(c["wheelset.net_lateral_force"])) > 0.0


def test_relative_motion_raises_the_switch_share_in_the_transfer_zone(runs):
    on, off = runs["libcosim", "on"], runs["libcosim", "off"]
    s, y = on["vehicle.section_position"], on["wheelset.lateral_displacement"]
    pick = (s >= TRANSFER_ZONE[0]) & (s <= TRANSFER_ZONE[1]) & (np.abs(y) < SMALL_Y) \
        & (np.abs(off["wheelset.lateral_displacement"]) < SMALL_Y)
    assert pick.sum() >= 20, "the scenario must cross the transfer zone at small y"
    d = on["contact.switch_share"][pick] - off["contact.switch_share"][pick]
    print(f"\nswitch share on - off over the transfer zone at |y| < {SMALL_Y * 1e3:g} mm: "
          f"mean {d.mean():.3f}, max {d.max():.3f}, min {d.min():.3f} ({pick.sum()} steps)")
    assert d.mean() > 0.01
    assert d.min() > -0.02   # nowhere clearly smaller


def test_run_script_writes_csv_plot_and_summary(tmp_path):
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, str(EXAMPLE / "run.py"), "--engine", "libcosim", "--out", str(tmp_path),
                           "--contact", CONTACT, "--relative-motion", "off"],
                          capture_output=True, text=True, check=True)
    assert "switch" in proc.stdout and "plot:" in proc.stdout
    assert list(tmp_path.glob("results_libcosim_relative_motion_off*.csv"))
    png = list(tmp_path.glob("*.png"))
    assert png and png[0].stat().st_size > 10_000
    print(f"\nrun.py --engine libcosim: {time.perf_counter() - t0:.1f} s")


# -- the wheelset model alone -------------------------------------------------------------------

def test_wheelset_integration_is_stable_and_settles_to_the_static_deflection(archives):
    # a long communication step against a stiff suspension: the trapezoidal sub-steps
    # stay stable and the wheelset settles at F/k
    from fmpy import simulate_fmu

    fmu = build_models.BUILD / "TcWheelsetLateral.fmu"
    force, k = -1500.0, 2.0e7   # force on the rail toward the field side: pushes the wheelset back
    res = simulate_fmu(str(fmu), stop_time=3.0, output_interval=0.02, step_size=0.02,
                       start_values={"stock_lateral_force": force, "suspension_stiffness": k,
                                     "irregularity_amplitude": 0.0, "opposite_contact_tangent": 0.0},
                       output=["wheelset_position", "lateral_velocity"])
    assert np.all(np.isfinite(res["wheelset_position"]))
    assert res["wheelset_position"][-1] == pytest.approx(-force / k, rel=1e-4)
    assert abs(res["lateral_velocity"][-1]) < 1e-6


def test_example_fmus_run_in_a_plain_c_host(archives, tmp_path):
    # the project's FMU runtime makes our own FMUs load where there is no Python (a C/C++ master):
    # a small C host dlopens the binary with an empty environment and matches fmpy
    import shutil

    from fmpy import extract, read_model_description, simulate_fmu

    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    host = tmp_path / "c_host_step"
    subprocess.run([cc, "-O1", "-o", str(host), str(EXAMPLE / "testing" / "c_host_step.c"), "-ldl"], check=True)
    fmu = build_models.BUILD / "TcWheelsetLateral.fmu"
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(fmu), unzipdir=str(tmp_path / "fmu"))
    proc = subprocess.run([str(host), unzipped, md.coSimulation.modelIdentifier, md.guid, "0.001", "50",
                           str(vr["stock_lateral_force"]), "-1500", str(vr["wheelset_position"])],
                          capture_output=True, text=True, env={}, check=True)
    c_values = np.array([float(v) for v in proc.stdout.split()])
    ref = simulate_fmu(str(fmu), stop_time=0.05, output_interval=0.001, step_size=0.001,
                       start_values={"stock_lateral_force": -1500.0}, output=["wheelset_position"])
    assert c_values.size == 50
    np.testing.assert_allclose(c_values, ref["wheelset_position"][1:51], rtol=1e-12, atol=0.0)
