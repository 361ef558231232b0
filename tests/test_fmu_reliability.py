"""FMU reliability (issue 8): instantiate/free cycles, long runs, threads, bad inputs mid-run,
out-of-range parameters. fmpy drives the FMU in fresh processes.

The scenario functions below run in a child process started by :func:`run_here`
(``python tests/test_fmu_reliability.py <scenario> <json kwargs>``, the same protocol as
``fmu_scenarios.py``, whose ``Driver`` they use); ``benchmarks/bench_fmu_memory.py``
runs the same scenarios with heavier settings and prints the figures.

Not repeated here (``test_fmu_simulate.py`` has them): NaN lateral displacement, infinite
section position, negative load and lateral displacement 0.1 m mid-run, a negative pad
stiffness or an unknown panel discarding the steps, logging off, two interleaved instances.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path

TESTS = Path(__file__).resolve().parent
if str(TESTS) not in sys.path:
    sys.path.insert(0, str(TESTS))

MARKER = "@@RESULT@@"
INPUTS = ("lateral_displacement", "section_position", "wheel_load", "yaw_angle")
GOOD = {"lateral_displacement": 0.003, "section_position": 5.8, "wheel_load": 80e3, "yaw_angle": 0.0}


# =================================================================== child-process scenarios
def rss_kib() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


def _driver(unz, name="inst", logging_on=True):
    from fmu_scenarios import Driver
    return Driver(unz, name, logging_on=logging_on)


def _unz(fmu):
    from fmu_scenarios import unzip
    return unzip(fmu)


def _gc_rss():
    import gc
    gc.collect()
    return rss_kib()


def cycles(fmu: str, n: int = 200, warmup: int = 20, every: int = 50, steps: int = 2):
    """n instantiate/initialise/step/terminate/free cycles after a warm-up; RSS (KiB) at checkpoints."""
    unz = _unz(fmu)

    def one(k):
        d = _driver(unz, f"cycle{k}", logging_on=(k % 2 == 0))
        d.init(**GOOD)
        for j in range(steps):
            assert d.step(**dict(GOOD, lateral_displacement=0.001 * j)) == 0
        out = d.outputs()
        d.close()
        return out

    first = one(-1)
    for k in range(warmup):
        one(k)
    rss = [_gc_rss()]
    t0 = time.perf_counter()
    last = None
    for k in range(n):
        last = one(warmup + k)
        if (k + 1) % every == 0:
            rss.append(_gc_rss())
    import gc
    gc.collect()
    copies = sum(1 for o in gc.get_objects() if isinstance(o, type) and o.__name__ == "SwitchPanelContact")
    return {"rss_kib": rss, "seconds": time.perf_counter() - t0, "n": n, "same_outputs": last == first,
            "slave_class_copies": copies, "instances": n + warmup + 1}


def bare_cycles(fmu: str, n: int = 1000, warmup: int = 20, every: int = 250):
    """n fmi2Instantiate/fmi2FreeInstance cycles (what a master that probes FMUs does); RSS (KiB)."""
    unz = _unz(fmu)

    def one(k):
        d = _driver(unz, f"bare{k}", logging_on=(k % 2 == 0))
        d.fmu.freeInstance()

    for k in range(warmup):
        one(k)
    rss = [_gc_rss()]
    t0 = time.perf_counter()
    for k in range(n):
        one(warmup + k)
        if (k + 1) % every == 0:
            rss.append(_gc_rss())
    return {"rss_kib": rss, "seconds": time.perf_counter() - t0, "n": n}


def long_run(fmu: str, n: int = 5000, pattern: str = "sweep", every: int = 500):
    """One instance, n steps. pattern 'periodic': a 100-step sweep repeated (inputs recur);
    'sweep': every step new inputs (y and s ramps with incommensurate periods, as a host gives)."""
    d = _driver(_unz(fmu), "long")
    d.init(**GOOD)
    rss = [_gc_rss()]
    bad = []
    t0 = time.perf_counter()
    for k in range(n):
        if pattern == "periodic":
            y, s = 0.010 * (k % 100) / 100, 5.2 + 1.2 * (k % 100) / 100
        else:
            y, s = 0.010 * (0.5 + 0.5 * math.sin(0.01 * k)), 5.2 + 1.2 * (0.5 + 0.5 * math.sin(0.0037 * k + 1.0))
        status = d.step(lateral_displacement=y, section_position=s, wheel_load=80e3 + 1e3 * math.sin(0.05 * k))
        if status != 0:
            bad.append((k, status))
        if (k + 1) % every == 0:
            rss.append(_gc_rss())
            share = d.get("switch_share")["switch_share"]
            if not (0.0 <= share <= 1.0):
                bad.append((k, share))
    seconds = time.perf_counter() - t0
    d.close()
    return {"rss_kib": rss, "seconds": seconds, "n": n, "bad": bad[:10], "log": d.log[:10]}


def _points(n):
    return [(0.012 * k / n, 5.2 + 1.2 * k / n, 60e3 + 40e3 * k / n, 0.004 * math.sin(k)) for k in range(n)]


def threads(fmu: str, n: int = 100, timeout: float = 120.0):
    """Two instances stepped in parallel threads vs the same two sequentially (fresh instances each)."""
    import threading
    unz = _unz(fmu)
    points = _points(n)
    params = [{}, {"pad_stiffness": 60e6, "relative_motion": False}]

    def run(name, p, out, errors):
        try:
            d = _driver(unz, name)
            d.init(**p)
            rows = []
            for y, s, q, yaw in points:
                st = d.step(lateral_displacement=y, section_position=s, wheel_load=q, yaw_angle=yaw)
                rows.append(dict(d.outputs(), status=st))
            d.close()
            out[name] = rows
        except BaseException as e:     # reported to the test, not lost in the thread
            errors.append(f"{name}: {type(e).__name__}: {e}")

    seq, errors = {}, []
    t0 = time.perf_counter()
    for i, p in enumerate(params):
        run(f"seq{i}", p, seq, errors)
    t_seq = time.perf_counter() - t0
    par = {}
    ts = [threading.Thread(target=run, args=(f"par{i}", p, par, errors), daemon=True) for i, p in enumerate(params)]
    t0 = time.perf_counter()
    for t in ts:
        t.start()
    for t in ts:
        t.join(timeout)
    t_par = time.perf_counter() - t0
    alive = [t.name for t in ts if t.is_alive()]
    return {"seq": [seq.get("seq0"), seq.get("seq1")], "par": [par.get("par0"), par.get("par1")],
            "errors": errors, "alive": alive, "t_seq": t_seq, "t_par": t_par}


BAD_INPUTS = [(name, v) for name in INPUTS for v in (math.nan, math.inf, -math.inf)] + [
    ("wheel_load", -1e-9), ("wheel_load", 2e6),            # below 0, above the solver's 1 MN
    ("yaw_angle", 0.5),                                    # 500 mrad: outside +-100 mrad
    ("lateral_displacement", 0.045),                       # no equilibrium: flange past its tip
    ("lateral_displacement", -0.07),                       # outside the solver's +-60 mm
]


def bad_inputs_mid_run(fmu: str):
    """Each bad input after valid steps: status, the log since, then three valid steps."""
    d = _driver(_unz(fmu))
    d.init(**GOOD)
    first = d.step(**GOOD)
    ref = d.outputs()
    cases = []
    for name, value in BAD_INPUTS:
        n_log = len(d.log)
        status = d.step(**dict(GOOD, **{name: value}))
        again = d.step(**dict(GOOD, **{name: value}))        # the same bad value twice in a row
        log = d.log[n_log:]
        after = [d.step(**GOOD) for _ in range(3)]
        cases.append({"name": name, "value": value, "status": status, "again": again, "log": log,
                      "after": after, "after_outputs": d.outputs()})
    d.close()
    return {"first": first, "ref": ref, "cases": cases}


BAD_PARAMETERS = [
    ("pad_stiffness", -25e6), ("pad_stiffness", 0.0), ("wheel_radius", 0.0), ("wheel_radius", -0.43),
    ("fastener_spacing", 0.0), ("rail_youngs_modulus", math.nan), ("rail_second_moment", math.inf),
    ("back_to_back", -1.353), ("track_gauge", 0.0), ("rail_cant", math.nan),
    ("wheel_radius", 0.1), ("track_gauge", 2.0), ("back_to_back", 0.9), ("rail_cant", 0.5),   # solver ranges
    ("solver_mode", 5), ("wheel_profile", "no_such_wheel"),
]


def _init_status(d, values):
    from fmpy.fmi1 import FMICallException
    d.fmu.setupExperiment(startTime=0.0)
    d.fmu.enterInitializationMode()
    d.set(**values)
    try:
        d.fmu.exitInitializationMode()
        return 0
    except FMICallException as e:
        return e.status


def bad_parameters_at_init(fmu: str):
    """A parameter out of range set before exitInitializationMode: statuses and log, then a fresh instance."""
    unz = _unz(fmu)
    out = []
    for name, value in BAD_PARAMETERS:
        d = _driver(unz, f"bad_{name}")
        init = _init_status(d, {name: value})
        n_init = len(d.log)
        steps = [d.step(**GOOD) for _ in range(2)]
        out.append({"name": name, "value": value, "init": init, "init_log": d.log[:n_init], "steps": steps,
                    "log": d.log})
        d.close()
    fresh = _driver(unz, "fresh_after")
    init = _init_status(fresh, {})
    ok = fresh.step(**GOOD)
    share = fresh.get("switch_share")["switch_share"]
    fresh.close()
    return {"cases": out, "fresh": {"init": init, "step": ok, "share": share}}


def tunable_out_of_range_mid_run(fmu: str):
    """A tunable parameter set out of range between steps, then back: discard, then OK again."""
    d = _driver(_unz(fmu))
    d.init(**GOOD)
    ok = d.step(**GOOD)
    ref = d.outputs()
    d.set(pad_stiffness=-1.0)
    n_log = len(d.log)
    bad = [d.step(**GOOD) for _ in range(2)]
    bad_log = d.log[n_log:]
    d.set(pad_stiffness=25e6)
    back = [d.step(**GOOD) for _ in range(2)]
    out = d.outputs()
    d.close()
    return {"ok": ok, "bad": bad, "bad_log": bad_log, "back": back, "ref": ref, "out": out}


def run_here(func: str, timeout: float = 300, **kwargs):
    """Run one scenario of this module in a new Python process; return its JSON result."""
    proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), func, json.dumps(kwargs)],
                          capture_output=True, text=True, timeout=timeout, cwd=str(TESTS))
    if proc.returncode != 0 or MARKER not in proc.stdout:
        raise AssertionError(f"{func} failed (rc {proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.rsplit(MARKER, 1)[1])


if __name__ == "__main__":
    result = globals()[sys.argv[1]](**json.loads(sys.argv[2]))
    sys.stdout.write("\n" + MARKER + json.dumps(result) + "\n")


# ========================================================================== the tests
import pytest  # noqa: E402  (the child processes above do not need pytest)

from fmu_util import session_fmu  # noqa: E402

pytestmark = pytest.mark.slow


@pytest.fixture(scope="session")
def fmu(tmp_path_factory):
    return str(session_fmu(tmp_path_factory))


def _shown(value):
    return "nan" if isinstance(value, float) and math.isnan(value) else repr(value)


@pytest.fixture(scope="module")
def cycled(fmu):
    # caches, the allocator and the heap's high-water mark of the cyclic garbage between two full
    # collections (about 4 MiB once, within 50-100 cycles; flat for 600 cycles after it, and flat
    # from the first cycles when the collector runs every 5) settle in ~100 cycles
    r = run_here("cycles", fmu=fmu, n=200, warmup=100)
    rss = r["rss_kib"]
    print(f"cycles: RSS {rss} KiB, growth {rss[-1] - rss[0]} KiB over {r['n']} cycles, {r['seconds']:.1f} s, "
          f"{r['slave_class_copies']} SwitchPanelContact classes alive after {r['instances']} instances")
    return r


def test_instantiate_free_cycles_work_and_memory_stays_within_a_generous_bound(cycled):
    """200 instantiate/initialise/2 steps/terminate/free cycles after 20 warm-up cycles.

    With pythonfmu's binary RSS grew by about 80 KiB a cycle (+15.5 MiB over 200 cycles):
    every instantiation re-executed the slave module and kept the copy. The project's
    runtime runs it once per process (see the tests below and benchmarks/bench_fmu_memory.py).
    """
    rss = cycled["rss_kib"]
    assert cycled["same_outputs"]
    assert rss[-1] - rss[0] < 200 * cycled["n"], rss


def test_instantiate_free_cycles_do_not_grow_memory(cycled):
    """Full cycles (initialise and steps too): flat within the allocator's noise (about 1 MiB
    here); pythonfmu's binary grew by 16 MiB over the same 200 cycles."""
    rss = cycled["rss_kib"]
    assert rss[-1] - rss[0] < 4 * 1024, rss          # under 20 KiB a cycle


def test_freed_instances_leave_no_copies_of_the_slave_class(cycled):
    """The runtime runs the slave module once per process: one class, however many instances."""
    assert cycled["slave_class_copies"] == 1, cycled["slave_class_copies"]


def test_a_thousand_bare_instantiate_free_cycles_grow_memory_by_under_2_mib(fmu):
    # Counted after 250 warm-up cycles: the first ones fill the allocator's pools, by an amount
    # that depends on what the first import left free (measured: +1.7-1.9 MiB over cycles 20-270
    # with the sources compiled there, +1.9-2.1 MiB with the shipped byte code, from a 0.8 MiB
    # lower RSS; then +0.3 MiB over the next 250 cycles and flat, with or without).
    r = run_here("bare_cycles", fmu=fmu, n=1000, warmup=250)
    rss = r["rss_kib"]
    print(f"bare cycles: RSS {rss} KiB, growth {rss[-1] - rss[0]} KiB over {r['n']} cycles, {r['seconds']:.1f} s")
    assert rss[-1] - rss[0] < 2 * 1024, rss


def test_long_run_with_recurring_inputs_does_not_grow_memory(fmu):
    """5000 steps of a 100-step sweep repeated: after the first sweep everything is cached.

    Measured: 0.8 ms a step on average; RSS +33 MiB over the first sweep (100 new section
    positions, see the next test), then flat: +0 KiB from step 500 to 5000; bound 10 MiB.
    """
    r = run_here("long_run", fmu=fmu, n=5000, pattern="periodic")
    rss = r["rss_kib"]
    print(f"long periodic run: RSS {rss} KiB, {r['seconds']:.1f} s")
    assert not r["bad"], r
    assert rss[-1] - rss[1] < 10 * 1024, rss


def test_long_run_with_new_inputs_every_step_does_not_grow_memory(fmu):
    """1500 steps with new inputs at every step (y and s ramps, as a host sends them).

    Before the section caches were bounded: +476 MiB over 1500 steps (320-340 KiB a step, to
    a 1.4 GB plateau). Now the caches hold at most 128 sections and the slave's 64 cases
    (``FMU_CASE_CACHE``; with the library's 512 the run grew by about 97 MiB); the
    benchmark prints the curve.
    """
    r = run_here("long_run", fmu=fmu, n=1500, pattern="sweep", every=500)
    rss = r["rss_kib"]
    print(f"long sweep run: RSS {rss} KiB, {(rss[-1] - rss[0]) / r['n']:.1f} KiB/step, {r['seconds']:.1f} s")
    assert not r["bad"], r
    assert rss[-1] - rss[0] < 100 * 1024, rss


def test_two_instances_in_parallel_threads_match_sequential(fmu):
    """Two instances (different parameters) stepped in two threads give what they give one after the other.

    Measured: 100 steps each, no deadlock, outputs bit for bit equal; sequential 2.2 s,
    parallel 3.3 s here (200 steps in the benchmark: 4.3 s and 3.9 s) - the GIL
    serialises the Python slaves.
    """
    r = run_here("threads", fmu=fmu, n=100)
    print(f"threads: sequential {r['t_seq']:.2f} s, parallel {r['t_par']:.2f} s")
    assert not r["alive"], "a thread did not finish (deadlock?)"
    assert not r["errors"], r["errors"]
    for seq, par in zip(r["seq"], r["par"]):
        assert seq and par and len(seq) == len(par) == 100
        assert all(row["status"] == 0 for row in seq + par)
        assert seq == par                       # bit for bit
    assert r["seq"][0] != r["seq"][1]           # the parameters really differ


@pytest.fixture(scope="module")
def bad_inputs(fmu):
    return run_here("bad_inputs_mid_run", fmu=fmu)


@pytest.mark.parametrize("k", range(len(BAD_INPUTS)), ids=[f"{n}={v!r}" for n, v in BAD_INPUTS])
def test_invalid_input_mid_run_is_discarded_logged_and_recovered(bad_inputs, k):
    case = bad_inputs["cases"][k]
    assert bad_inputs["first"] == 0
    assert case["status"] == 2 and case["again"] == 2, case          # fmi2Discard, twice
    errors = [m for m in case["log"] if m[0] == 3]                     # fmi2Error messages
    assert len(errors) == 2, case["log"]                               # one per discarded step
    msg = errors[0][2]
    assert case["name"] in msg and _shown(case["value"]) in msg, msg
    assert case["after"] == [0, 0, 0], case                            # valid steps work again
    for name, want in bad_inputs["ref"].items():
        assert case["after_outputs"][name] == want, name               # and give the same outputs


@pytest.fixture(scope="module")
def bad_parameters(fmu):
    return run_here("bad_parameters_at_init", fmu=fmu)


@pytest.mark.parametrize("k", range(len(BAD_PARAMETERS)), ids=[f"{n}={v!r}" for n, v in BAD_PARAMETERS])
def test_out_of_range_parameter_is_logged_at_initialisation_and_steps_discard(bad_parameters, k):
    case = bad_parameters["cases"][k]
    errors = [m[2] for m in case["init_log"] if m[0] >= 3]
    assert errors, case                                    # logged at exitInitializationMode
    value = case["value"]
    shown = [str(value)] if isinstance(value, str) else [_shown(value), repr(value * 1e3)]   # SI or solver mm
    assert case["name"] in errors[0] or any(x in errors[0] for x in shown), errors
    assert any(x in errors[0] for x in shown), errors
    assert case["steps"] == [2, 2] or case["init"] != 0, case   # discarded (not fatal, no crash)
    assert case["init"] in (0, 3), case                    # OK (today) or fmi2Error; never fatal


def test_a_fresh_instance_works_after_bad_parameters(bad_parameters):
    fresh = bad_parameters["fresh"]
    assert fresh["init"] == 0 and fresh["step"] == 0 and 0.0 <= fresh["share"] <= 1.0


def test_out_of_range_parameter_gives_a_non_ok_status_at_initialisation(bad_parameters):
    assert all(case["init"] != 0 for case in bad_parameters["cases"]), \
        [(c["name"], c["value"], c["init"]) for c in bad_parameters["cases"]]


@pytest.mark.parametrize("name, value", [("wheel_radius", 0.1), ("track_gauge", 2.0), ("back_to_back", 0.9)])
def test_solver_refused_parameters_are_named_as_fmu_variables(bad_parameters, name, value):
    case = next(c for c in bad_parameters["cases"] if c["name"] == name and c["value"] == value)
    msg = [m[2] for m in case["init_log"] if m[0] >= 3][0]
    assert f"{name} = {value!r}" in msg, msg


def test_tunable_parameter_out_of_range_mid_run_then_back(fmu):
    r = run_here("tunable_out_of_range_mid_run", fmu=fmu)
    assert r["ok"] == 0
    assert r["bad"] == [2, 2]
    assert any(m[0] == 3 and "pad_stiffness" in m[2] and "-1.0" in m[2] for m in r["bad_log"]), r["bad_log"]
    assert r["back"] == [0, 0]
    assert r["out"] == r["ref"]
