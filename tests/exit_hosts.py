"""Hosts that load the FMU, run a few steps and return from main normally.

Used by tests/test_fmu_runtime.py (at least 30 runs per host) and
benchmarks/bench_fmu_exit.py (200 per host). A run fails when the process does not
exit with status 0, prints a heap or signal message, or did not print its result.

Variants per host (what real hosts do at the end of a run):
* fmpy: ``simulate`` (simulate_fmu: terminate, free, unload), ``no_free`` (an FMU2Slave
  left instantiated at exit), ``no_unload`` (freed, library still loaded);
* c: the plain C host (tests/c_host/host.c) freeing its instance, not freeing it, and
  freeing and dlclose-ing the library;
* libcosim: libcosimpy with one local slave; the execution is destroyed at interpreter exit.
"""
from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

TESTS = Path(__file__).resolve().parent
C_HOST_SOURCE = TESTS / "c_host" / "host.c"
BAD_OUTPUT = ("corrupted", "double free", "free():", "Segmentation", "Aborted", "malloc", "Fatal Python",
              "core dumped", "Traceback")
VARIANTS = {"fmpy": ("simulate", "no_free", "no_unload"), "c": ("free", "no_free", "dlclose"),
            "libcosim": ("default",)}
MARK = "@@DONE@@"

_FMPY = r"""
import sys
fmu, variant = sys.argv[1], sys.argv[2]
start = {"lateral_displacement": 0.003, "section_position": 5.8, "wheel_load": 80e3}
if variant == "simulate":
    from fmpy import simulate_fmu
    r = simulate_fmu(fmu, stop_time=0.005, output_interval=0.001, start_values=start, output=["switch_share"])
    share = float(r["switch_share"][-1])
else:
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    unz = extract(fmu)
    md = read_model_description(unz)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=unz, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="exit")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([vr[k] for k in start], list(start.values()))
    s.exitInitializationMode()
    for k in range(3):
        s.doStep(currentCommunicationPoint=0.001 * k, communicationStepSize=0.001)
    share = s.getReal([vr["switch_share"]])[0]
    if variant == "no_unload":
        s.terminate()
        s.fmi2FreeInstance(s.component)
print("@@DONE@@", share)
"""

_LIBCOSIM = r"""
import sys
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave
log_output_level(CosimLogLevel.ERROR)
execution = CosimExecution.from_step_size(step_size=1_000_000)
slave = CosimLocalSlave(fmu_path=sys.argv[1], instance_name="contact")
index = execution.add_local_slave(local_slave=slave)
observer = CosimObserver.create_last_value()
execution.add_observer(observer)
refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
execution.real_initial_value(index, refs["lateral_displacement"], 0.003)
assert execution.step(3), "libcosim step failed"
print("@@DONE@@", observer.last_real_values(index, [refs["switch_share"]])[0])
"""


def build_c_host(work: Path) -> Path:
    host = work / "exit_c_host"
    if not host.exists():
        subprocess.run(["gcc", "-O1", "-Wall", "-o", str(host), str(C_HOST_SOURCE), "-ldl"], check=True,
                       capture_output=True)
    return host


def prepare(fmu: Path, work: Path) -> dict:
    """What the C host needs: the extracted FMU, its GUID and value references, an input file."""
    from fmpy import read_model_description
    unz = work / "exit_fmu"
    if not unz.exists():
        with zipfile.ZipFile(fmu) as z:
            z.extractall(unz)
    md = read_model_description(str(unz))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    inputs = work / "exit_inputs.txt"
    inputs.write_text("0.003 5.8 80000\n0.004 5.81 80000\n0.005 5.82 80000\n")
    return {"fmu": str(fmu), "dir": str(unz), "guid": md.guid, "vr": vr, "inputs": str(inputs),
            "host": str(build_c_host(work)), "model": md.coSimulation.modelIdentifier}


def command(kind: str, variant: str, p: dict) -> tuple[list[str], dict | None]:
    if kind == "fmpy":
        return [sys.executable, "-c", _FMPY, p["fmu"], variant], None
    if kind == "libcosim":
        return [sys.executable, "-c", _LIBCOSIM, p["fmu"]], None
    vr = p["vr"]
    cmd = [p["host"], p["dir"], p["model"], p["guid"], p["inputs"], "0.001",
           ",".join(str(vr[n]) for n in ("lateral_displacement", "section_position", "wheel_load")),
           str(vr["contact_state"]), str(vr["switch_share"])]
    env = {"HOST_END": variant}          # nothing else: no PATH, no PYTHONHOME, no LD_PRELOAD
    return cmd, env


def run_once(kind: str, variant: str, p: dict, timeout: float = 120) -> str | None:
    """None if the host ran and exited cleanly, else what went wrong."""
    cmd, env = command(kind, variant, p)
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return f"{kind}/{variant}: no exit within {timeout} s"
    bad = [b for b in BAD_OUTPUT if b in proc.stderr]
    done = MARK in proc.stdout if kind != "c" else proc.stdout.rstrip().endswith("done 3")
    if proc.returncode != 0 or bad or not done:
        return (f"{kind}/{variant}: exit status {proc.returncode}, {bad or 'no heap message'}, "
                f"result printed: {done}\n{proc.stderr[-1500:]}")
    return None


def run_many(kind: str, n: int, p: dict, workers: int = 2) -> list[str]:
    """n runs spread over the host's variants, `workers` at a time; the failures."""
    from concurrent.futures import ThreadPoolExecutor
    variants = VARIANTS[kind]
    jobs = [variants[k % len(variants)] for k in range(n)]
    with ThreadPoolExecutor(workers) as pool:
        results = list(pool.map(lambda v: run_once(kind, v, p), jobs))
    return [r for r in results if r is not None]
