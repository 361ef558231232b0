#!/usr/bin/env python3
"""FMU speed: median doStep (with setReal/getReal) in both solver modes and instantiate+initialise,
as ratios to a trivial pythonfmu FMU stepped the same way.

    python benchmarks/bench_fmu.py [--fmu SwitchPanelContact.fmu] [--steps 300] [--table-file T.npz]
                                   [--trajectory sweep|run2.5|run20|all] [--compare OTHER.fmu]
                                   [--lockstep] [--init-rounds N] [--calls N] [--old-floor]

Trajectories: ``sweep`` s 5.2 -> 6.4 m with y 0 -> 12 mm over the steps; ``run2.5`` and
``run20`` a wheelset running along the panel (issue 13), ``section_position`` advancing
2.5 mm (from 5.0 m) or 20 mm (from 0.3 m) per step while y drifts 2 -> 6 mm. Each gives
the median step and the slowest step after the first, and the first step itself.
Instantiate+init is printed beside the solver's scipy imports alone (what any FMU built
on scipy pays in a fresh process). ``--compare`` measures another build (say, the one
before a change) in the same run, trajectory by trajectory, so that the two are compared under the same load. On a shared
machine runs one after the other still see different loads; ``--lockstep`` measures only
the exact step, with the two FMUs and the trivial one each in its own host process, stepped
in turn 10 steps at a time, so that all three see the same load. ``--init-rounds N`` measures
only instantiate+init and the first step, N fresh processes per FMU and mode in a rotated order.
``--calls N`` times each call of a table-mode step (setReal, doStep, getReal, getInteger) on its
own, N fresh processes per FMU, beside the trivial FMU.

The trivial FMU (pythonfmu's own runtime, a do_step that returns at once) has the interface of
the FMU measured: as many Real inputs, Real outputs and Integer outputs, all set and got each step.

Every measurement runs in a fresh process (pythonfmu caches modules by name; the first
instance in a process pays the imports, as a host would).
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: the trivial FMU mirrors the interface of the FMU measured: as many Real inputs, Real outputs
#: and Integer outputs (read from its modelDescription.xml), so that it is stepped the same way
TRIVIAL = textwrap.dedent('''
    from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

    class TrivialBenchSlave(Fmi2Slave):
        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            for i in range({n_in}):
                setattr(self, f"u{{i}}", 0.0)
                self.register_variable(Real(f"u{{i}}", causality=Fmi2Causality.input))
            for i in range({n_out}):
                setattr(self, f"y{{i}}", 0.0)
                self.register_variable(Real(f"y{{i}}", causality=Fmi2Causality.output))
            for i in range({n_int}):
                setattr(self, f"k{{i}}", 0)
                self.register_variable(Integer(f"k{{i}}", causality=Fmi2Causality.output,
                                               variability=Fmi2Variability.discrete))

        def do_step(self, current_time, step_size):
            return True
''')


TRAJECTORIES = ("sweep", "run2.5", "run20")


def inputs(trajectory: str, k: int, steps: int) -> list[float]:
    """``lateral_displacement``, ``section_position``, ``wheel_load``, ``yaw_angle`` at step k (SI)."""
    f = k / steps
    if trajectory == "sweep":
        return [0.012 * f, 5.2 + 1.2 * f, 80e3, 0.0]
    start, ds = {"run2.5": (5.0, 2.5e-3), "run20": (0.3, 20e-3)}[trajectory]
    return [0.002 + 0.004 * f, start + ds * k, 80e3, 0.0]


def padded(u: list[float], n: int) -> list[float]:
    """The first ``n`` Real inputs: the trajectory's, then zeros (our FMU's rolling inputs: a static solve)."""
    return (u + [0.0] * n)[:n]


def _extracted(fmu: str):
    """``fmu`` extracted: its folder, model description, the value references of its Real
    inputs and outputs and Integer outputs, and every variable's by name."""
    from fmpy import extract, read_model_description
    unz = extract(fmu)
    md = read_model_description(unz)
    reals = [v for v in md.modelVariables if v.type == "Real"]
    vin = [v.valueReference for v in reals if v.causality == "input"]
    vout = [v.valueReference for v in reals if v.causality == "output"]
    vint = [v.valueReference for v in md.modelVariables if v.type == "Integer" and v.causality == "output"]
    return unz, md, vin, vout, vint, {v.name: v.valueReference for v in md.modelVariables}


def _stepping(fmu: str, mode: int | None, name: str):
    """``fmu`` extracted, instantiated and initialised in ``mode`` (None: the trivial FMU), ready
    to step: the instance and the value references of its Real inputs and outputs and Integer outputs."""
    from fmpy.fmi2 import FMU2Slave
    unz, md, vin, vout, vint, by_name = _extracted(fmu)
    f = FMU2Slave(guid=md.guid, unzipDirectory=unz, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    if mode is not None:
        f.setInteger([by_name["solver_mode"]], [mode])
    f.exitInitializationMode()
    return f, vin, vout, vint


def _timed_step(fmu_, vin, vout, vint, u, k: int, h: float) -> float:
    """One host step as timed everywhere here: setReal(inputs) + doStep + getReal + getInteger (s)."""
    t = time.perf_counter()
    fmu_.setReal(vin, u)
    fmu_.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
    fmu_.getReal(vout)
    if vint:
        fmu_.getInteger(vint)
    return time.perf_counter() - t


def child(fmu: str, mode: int | None, steps: int, table_file: str | None = None,
          trajectory: str = "sweep") -> dict:
    """Measure one FMU in this (fresh) process."""
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
    unz, md, vin, vout, vint, by_name = _extracted(fmu)

    t0 = time.perf_counter()
    fmu_ = FMU2Slave(guid=md.guid, unzipDirectory=unz, modelIdentifier=md.coSimulation.modelIdentifier,
                     instanceName="bench")
    log = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, name, status, cat, msg: log.append(msg.decode()))
    fmu_.instantiate(callbacks=callbacks)
    fmu_.setupExperiment(startTime=0.0)
    fmu_.enterInitializationMode()
    if mode is not None:
        fmu_.setInteger([by_name["solver_mode"]], [mode])
    if mode == 1 and table_file:
        fmu_.setString([by_name["table_file"]], [table_file])
    fmu_.exitInitializationMode()
    init_s = time.perf_counter() - t0

    # our FMU: the library's own solve at the same points, interleaved step by step so that
    # load changes on the machine hit both alike (the difference is the FMU's overhead)
    library = None
    if mode == 0:
        # this process's own copy, not the FMU's, run as the FMU runs it: compiled kernels (the
        # JIT's here, which are as fast as the FMU's ahead-of-time ones) and the FMU's section
        # grid, so that the difference is the FMU's own overhead
        from turnout_contact.model import ContactModel
        from turnout_contact.panel.section_grid import SHIPPED_NAME, SectionGrid
        grid = Path(unz) / "resources" / SHIPPED_NAME
        library = ContactModel(section_grid=SectionGrid.load(grid) if grid.is_file() else None)
    # mode 1 tables may be lazy (nodes built on first use): sweep twice, report both passes (with
    # no library solves between their steps: an exact solve there evicts the caches a table's
    # steps find warm on their own, doubling their median)
    passes = 2 if mode == 1 else 1
    runs = []
    lib_times = []
    h = 1.0 / steps
    for p in range(passes):
        times = []
        for k in range(steps):
            u = padded(inputs(trajectory, k, steps), len(vin))   # distinct inputs every step (no cache hits)
            times.append(_timed_step(fmu_, vin, vout, vint, u, k, h))
            if library is not None:
                t2 = time.perf_counter()
                library.solve(s_m=u[1], y_mm=u[0] * 1e3, load_N=u[2], yaw_mrad=0.0, relative_motion=True,
                              opposite_wheel=False)
                lib_times.append(time.perf_counter() - t2)
        runs.append(times)
    first_pass, second = runs[0], runs[min(1, passes - 1)]
    medians = [statistics.median(first_pass), statistics.median(second)]
    means = [statistics.mean(first_pass[1:]), statistics.mean(second)]
    fmu_.terminate()
    fmu_.freeInstance()
    fallback = any("tables not available" in m for m in log)
    return {"init_s": init_s, "step_median_s": medians[-1], "first_pass_median_s": medians[0],
            "step_mean_s": means[-1], "first_pass_mean_s": means[0],
            "first_step_s": first_pass[0], "max_after_first_s": max(first_pass[1:]),
            "table_fallback": fallback,
            "library_step_median_s": statistics.median(lib_times) if lib_times else None}


CALLS = ("setReal", "doStep", "getReal", "getInteger")


def calls_child(fmu: str, mode: int | None, steps: int, trajectory: str) -> dict:
    """Each call of a host step timed on its own (this fresh process): the medians over the
    second pass of ``trajectory`` (a lazy table has built its nodes in the first)."""
    f, vin, vout, vint = _stepping(fmu, mode, "calls")
    h = 1.0 / steps
    clock = time.perf_counter
    for _ in range(2):
        times = {c: [] for c in CALLS}
        for k in range(steps):
            u = padded(inputs(trajectory, k, steps), len(vin))
            t0 = clock()
            f.setReal(vin, u)
            t1 = clock()
            f.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            t2 = clock()
            f.getReal(vout)
            t3 = clock()
            f.getInteger(vint)
            t4 = clock()
            for c, t in zip(CALLS, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
                times[c].append(t)
    f.terminate()
    f.freeInstance()
    return {c: statistics.median(t) for c, t in times.items()}


def _calls(fmu: Path | None, other: Path | None, steps: int, rounds: int, trajectory: str) -> None:
    """``--calls``: per call of a table-mode step, this FMU (and ``other``) beside the trivial FMU
    of the same interface, ``rounds`` fresh processes each in a rotated order; medians."""
    with tempfile.TemporaryDirectory(prefix="bench_fmu_") as tmp:
        fmu = fmu or _build_ours(Path(tmp))
        cases = {"trivial": (_build_trivial(Path(tmp), fmu), None), "this": (fmu, 1)}
        if other:
            cases["other"] = (other, 1)
        names = list(cases)
        got = {n: [] for n in names}
        for r in range(rounds):
            for n in names[r % len(names):] + names[:r % len(names)]:
                path, mode = cases[n]
                got[n].append(_measure(path, mode, steps, trajectory=trajectory, calls=True))
    med = {n: {c: statistics.median(x[c] for x in v) for c in CALLS} for n, v in got.items()}
    for n in med:
        med[n]["step"] = sum(med[n][c] for c in CALLS)
    n_in, n_out, n_int = interface(fmu)
    print(f"per call, table mode (solver_mode 1), trajectory {trajectory}: medians of {steps} steps (2nd pass), "
          f"{rounds} fresh processes each, rotated order")
    print(f"setReal({n_in}), getReal({n_out}), getInteger({n_int}); the trivial FMU (pythonfmu's runtime) has "
          f"the same interface; this = {fmu}" + (f", other = {other}" if other else ""))
    head = f"{'call':12s}{'trivial':>10s}" + "".join(f"{n:>10s}{'x triv':>8s}" for n in names[1:])
    print(head + (f"{'this/other':>12s}" if other else ""))
    for c in CALLS + ("step",):
        tr = med["trivial"][c]
        row = f"{c:12s}{tr * 1e6:8.1f}us"
        for n in names[1:]:
            row += f"{med[n][c] * 1e6:8.1f}us{med[n][c] / tr:8.2f}"
        if other:
            row += f"{med['this'][c] / med['other'][c]:12.2f}"
        print(row)


#: the scipy submodules the solver imports (scipy.interpolate alone brings scipy.optimize along)
SCIPY_MODULES = ("scipy.interpolate", "scipy.optimize", "scipy.special", "scipy.fft")


def scipy_child() -> dict:
    """The solver's scipy imports alone, in this (fresh) process after fmpy's, as ``child`` has
    them: the part of instantiate+init that any FMU built on scipy pays."""
    import importlib
    import fmpy.fmi2  # noqa: F401  (numpy comes with it, as in ``child``)
    t0 = time.perf_counter()
    for name in SCIPY_MODULES:
        importlib.import_module(name)
    return {"init_s": time.perf_counter() - t0}


def _measure_scipy() -> dict:
    proc = subprocess.run([sys.executable, __file__, "--scipy-child"], capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        raise SystemExit(f"measurement failed:\n{proc.stdout}\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _measure(fmu: Path, mode: int | None, steps: int, table_file: Path | None = None,
             trajectory: str = "sweep", calls: bool = False) -> dict:
    cmd = [sys.executable, __file__, "--child", str(fmu), "--steps", str(steps), "--trajectory", trajectory]
    if calls:
        cmd.append("--calls-child")
    if table_file:
        cmd += ["--table-file", str(table_file)]
    if mode is not None:
        cmd += ["--mode", str(mode)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    if proc.returncode != 0:
        raise SystemExit(f"measurement failed:\n{proc.stdout}\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def interface(fmu: Path) -> tuple[int, int, int]:
    """The numbers of Real inputs, Real outputs and Integer outputs of ``fmu`` (what a step sets and gets)."""
    from fmpy import read_model_description
    md = read_model_description(str(fmu))

    def count(kind, causality):
        return sum(1 for v in md.modelVariables if v.type == kind and v.causality == causality)
    return count("Real", "input"), count("Real", "output"), count("Integer", "output")


#: the interface this benchmark's trivial FMU had before it mirrored the FMU measured (--old-floor)
OLD_FLOOR = (4, 26, 0)


def _build_trivial(out: Path, like: Path | None, counts: tuple[int, int, int] | None = None) -> Path:
    """A trivial pythonfmu FMU with the interface of ``like`` (or ``counts``: Real inputs, Real
    outputs, Integer outputs), run by pythonfmu's own runtime."""
    from pythonfmu import FmuBuilder
    n_in, n_out, n_int = counts or interface(like)
    folder = out / f"trivial_{n_in}_{n_out}_{n_int}"
    folder.mkdir(exist_ok=True)
    script = folder / "trivial_bench_slave.py"
    script.write_text(TRIVIAL.format(n_in=n_in, n_out=n_out, n_int=n_int))
    return Path(FmuBuilder.build_FMU(script, dest=folder))


def _build_ours(out: Path) -> Path:
    subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--out", str(out)], check=True,
                   capture_output=True, text=True)
    return out / "SwitchPanelContact.fmu"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", type=Path, help="FMU to measure (default: build one into a temp folder)")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--table-file", type=Path, help="contact table for mode 1 (default: the FMU tabulates)")
    ap.add_argument("--trajectory", default="all", choices=TRAJECTORIES + ("all",))
    ap.add_argument("--compare", type=Path, help="another FMU measured alongside (e.g. the build before a change)")
    ap.add_argument("--lockstep", action="store_true",
                    help="with --compare: only the exact step (mode 0), the two FMUs and the trivial one "
                         "each in a host process, stepped in turn 10 steps at a time (the same load for all)")
    ap.add_argument("--init-rounds", type=int, metavar="N",
                    help="only instantiate+init and the first step: N rounds, each a fresh process per FMU and "
                         "mode (with --compare, the other's too), the trivial FMU and the scipy imports, in an "
                         "order rotated every round; medians")
    ap.add_argument("--calls", type=int, metavar="N",
                    help="only the calls of a table-mode step (setReal, doStep, getReal, getInteger) timed one "
                         "by one: N rounds of fresh processes (this FMU, --compare's, the trivial one); medians")
    ap.add_argument("--old-floor", action="store_true",
                    help="also the trivial FMU of the interface this benchmark used before (4 Real inputs, 26 Real "
                         "outputs, no Integer output), as a row beside the mirrored one")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--calls-child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--mode", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--scipy-child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.scipy_child:
        print(json.dumps(scipy_child()))
        return
    if args.child and args.calls_child:
        print(json.dumps(calls_child(args.child, args.mode, args.steps, args.trajectory)))
        return
    if args.child:
        print(json.dumps(child(args.child, args.mode, args.steps, args.table_file and str(args.table_file),
                               args.trajectory)))
        return
    trajectories = TRAJECTORIES if args.trajectory == "all" else (args.trajectory,)
    if args.lockstep and args.compare:
        return _lockstep(args.fmu, args.compare, args.steps, trajectories)
    if args.calls:
        return _calls(args.fmu, args.compare, args.steps, args.calls, trajectories[0])
    if args.init_rounds:
        return _init_rounds(args.fmu, args.compare, args.init_rounds, trajectories[0])

    with tempfile.TemporaryDirectory(prefix="bench_fmu_") as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        fmu = args.fmu or _build_ours(tmp)
        build_s = None if args.fmu else time.perf_counter() - t0
        trivial_fmu = _build_trivial(tmp, fmu)
        old_floor_fmu = _build_trivial(tmp, None, OLD_FLOOR) if args.old_floor else None
        table_file = args.table_file and args.table_file.resolve()
        runs, scipy_floor, old_floor = {}, {}, {}
        for traj in trajectories:   # trivial and ours one after the other, per trajectory
            scipy_floor[traj] = _measure_scipy()
            if old_floor_fmu:
                old_floor[traj] = _measure(old_floor_fmu, None, args.steps, trajectory=traj)
            runs[traj] = (_measure(trivial_fmu, None, args.steps, trajectory=traj),
                          _measure(fmu, 0, args.steps, trajectory=traj),
                          _measure(fmu, 1, args.steps, table_file, trajectory=traj))
            if args.compare:
                runs[traj] += (_measure(args.compare, 0, args.steps, trajectory=traj),
                               _measure(args.compare, 1, args.steps, table_file, trajectory=traj))
        size = fmu.stat().st_size

    n_in, n_out, n_int = interface(fmu)
    print(f"FMU benchmark ({args.steps} steps, setReal({n_in}) + doStep + getReal({n_out}) + getInteger({n_int}); "
          "the trivial FMU has the same interface)")
    print(f"FMU size {size / 1e6:.1f} MB" + (f", built in {build_s:.1f} s" if build_s is not None else ""))
    if args.table_file:
        print(f"mode 1 reads the table {args.table_file}")
    for traj, (trivial, exact, table, *other) in runs.items():
        tr_step, tr_init = trivial["step_median_s"], trivial["init_s"]
        print(f"\ntrajectory {traj}")
        print(f"{'':28s}{'median':>10s}{'x trivial':>10s}{'mean':>10s}{'1st step':>10s}{'max >1st':>10s}")
        rows = [("trivial pythonfmu doStep", trivial)]
        if traj in old_floor:
            rows.append(("trivial, {} in/{} out (old)".format(*OLD_FLOOR), old_floor[traj]))
        rows += [("exact (mode 0) doStep", exact),
                 ("table (mode 1) 1st pass", table), ("table (mode 1) 2nd pass", table)]
        if other:
            rows += [("compared: exact doStep", other[0]), ("compared: table 1st pass", other[1]),
                     ("compared: table 2nd pass", other[1])]
        for name, r in rows:
            second = "2nd" in name or "table" not in name
            med = r["step_median_s"] if second else r["first_pass_median_s"]
            mean = r["step_mean_s"] if second else r["first_pass_mean_s"]
            extra = (f"{r['first_step_s'] * 1e3:8.3f}ms{r['max_after_first_s'] * 1e3:8.3f}ms"
                     if "2nd" not in name else "")
            print(f"{name:28s}{med * 1e3:8.3f}ms{med / tr_step:10.2f}{mean * 1e3:8.3f}ms{extra}")
        print(f"{'library solve (no FMU)':28s}{exact['library_step_median_s'] * 1e3:8.3f}ms"
              f"{exact['library_step_median_s'] / tr_step:10.2f}")
        inits = [("trivial instantiate+init", trivial), ("scipy imports alone", scipy_floor[traj]),
                 ("exact instantiate+init", exact),
                 ("table instantiate+init", table)]
        if other:
            inits += [("compared: exact inst+init", other[0]), ("compared: table inst+init", other[1])]
        for name, r in inits:
            print(f"{name:28s}{r['init_s'] * 1e3:8.1f}ms{r['init_s'] / tr_init:10.2f}")
        if table["table_fallback"]:
            print("note: this solver version has no tables; mode 1 ran the exact solve")
    print("\ntable 1st pass: the trajectory the first time (a lazy table builds its nodes then); "
          "mean: of its steps after the first (a 1st pass's: meeting nodes included); max >1st: the slowest step after the first; scipy imports alone: "
          f"{', '.join(SCIPY_MODULES)} in a fresh process (part of every instantiate+init above)")


def _init_rounds(fmu: Path | None, other: Path | None, rounds: int, trajectory: str) -> None:
    """Instantiate+init and the first step (of ``trajectory``), each FMU and mode in a fresh
    process, ``rounds`` times in an order rotated every round, so that a load change on the
    machine falls on all alike; medians, and the ratios to the trivial FMU and this/other."""
    with tempfile.TemporaryDirectory(prefix="bench_fmu_") as tmp:
        fmu = fmu or _build_ours(Path(tmp))
        cases = {"trivial": (_build_trivial(Path(tmp), fmu), None), "this exact": (fmu, 0), "this table": (fmu, 1)}
        if other:
            cases.update({"other exact": (other, 0), "other table": (other, 1)})
        names = list(cases) + ["scipy imports alone"]
        got = {n: [] for n in names}
        for r in range(rounds):
            order = names[r % len(names):] + names[:r % len(names)]
            for n in order:
                got[n].append(_measure_scipy() if n not in cases else
                              _measure(*cases[n], 3, trajectory=trajectory))
    med = {n: (statistics.median(x["init_s"] for x in v),
               statistics.median(x["first_step_s"] for x in v) if "first_step_s" in v[0] else None)
           for n, v in got.items()}
    print(f"instantiate+init and first step ({trajectory}), medians of {rounds} fresh processes each, "
          f"rotated order: this = {fmu}" + (f", other = {other}" if other else ""))
    print(f"{'':22s}{'inst+init':>11s}{'x trivial':>10s}{'1st step':>10s}")
    for n, (init, first) in med.items():
        step = f"{first * 1e3:8.2f}ms" if first is not None else ""
        print(f"{n:22s}{init * 1e3:9.1f}ms{init / med['trivial'][0]:10.2f}{step}")
    if other:
        for mode in ("exact", "table"):
            print(f"this / other, {mode}: instantiate+init {med[f'this {mode}'][0] / med[f'other {mode}'][0]:.2f}, "
                  f"first step {med[f'this {mode}'][1] / med[f'other {mode}'][1]:.2f}")


def _lockstep_host(fmu: str, mode: int | None, steps: int, trajectory: str, conn) -> None:
    """A host process for ``--lockstep``: instantiates ``fmu`` (mode 0, or the trivial FMU for
    None) and steps it over the ranges of steps it is sent, answering each step's time."""
    f, vin, vout, vint = _stepping(fmu, mode, "lockstep")
    conn.send("ready")
    h = 1.0 / steps
    while (job := conn.recv()) is not None:
        times = []
        for k in range(*job):
            times.append(_timed_step(f, vin, vout, vint, padded(inputs(trajectory, k, steps), len(vin)), k, h))
        conn.send(times)
    f.terminate()
    f.freeInstance()


def _lockstep(fmu: Path | None, other: Path, steps: int, trajectories, chunk: int = 10) -> None:
    """The exact step of two FMUs (and the trivial one), each in its own host process, stepped
    in turn ``chunk`` steps at a time (the order swapped each time): the two see the same load,
    which on a shared machine no pair of runs one after the other does."""
    import multiprocessing
    ctx = multiprocessing.get_context("spawn")
    with tempfile.TemporaryDirectory(prefix="bench_fmu_") as tmp:
        fmu = fmu or _build_ours(Path(tmp))
        hosts = {"trivial": (_build_trivial(Path(tmp), fmu), None), "this": (fmu, 0), "other": (other, 0)}
        print(f"exact step (mode 0) in lockstep, {steps} steps, {chunk} at a time: this = {fmu}, other = {other}")
        for traj in trajectories:
            conns, procs = {}, []
            for name, (path, mode) in hosts.items():
                mine, theirs = ctx.Pipe()
                proc = ctx.Process(target=_lockstep_host, args=(str(path), mode, steps, traj, theirs))
                proc.start()
                conns[name] = mine
                procs.append(proc)
            for c in conns.values():
                c.recv()
            times = {name: [] for name in hosts}
            for n, a in enumerate(range(0, steps, chunk)):
                for name in (list(hosts) if n % 2 == 0 else list(hosts)[::-1]):
                    conns[name].send((a, min(a + chunk, steps)))
                    times[name] += conns[name].recv()
            for c in conns.values():
                c.send(None)
            for proc in procs:
                proc.join()
            tr = statistics.median(times["trivial"])
            print(f"\ntrajectory {traj}")
            print(f"{'':10s}{'median':>10s}{'x trivial':>10s}{'1st step':>10s}{'max >1st':>10s}")
            for name, t in times.items():
                med = statistics.median(t)
                print(f"{name:10s}{med * 1e3:8.3f}ms{med / tr:10.1f}{t[0] * 1e3:8.2f}ms{max(t[1:]) * 1e3:8.2f}ms")
            print(f"other / this (median): {statistics.median(times['other']) / statistics.median(times['this']):.2f}")


if __name__ == "__main__":
    main()
