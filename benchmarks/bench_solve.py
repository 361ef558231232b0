"""Benchmark of the static solve: median time of one full solve (both modes) and of a batch.

    python benchmarks/bench_solve.py [--profile]
    python benchmarks/bench_solve.py --compare OTHER/fmu_src --repeat 3   # side by side, with ratios

Prints figures and ratios; it asserts nothing (speed targets live here, not in tests).
Targets (issue 13): one solve of a new case, both modes, 0.3 ms with numba, 1 ms without
(``TURNOUT_CONTACT_NUMBA=0``). ``--compare`` runs each tree in its own fresh process,
alternating, and keeps the best of the rounds (the machine is shared: numbers vary by
+-30 %; the batch is also timed in CPU seconds, which other processes disturb less).
"""
from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import sys
import time

import numpy as np

import compare_trees

TARGET_MS = {True: 0.3, False: 1.0}      # per new case, both modes: numba, numpy
SINGLE_CASES = 400


def _cases(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    return rng.uniform(5.2, 6.2, n), rng.uniform(0.0, 9.0, n)


def measure(n_batch: int) -> dict:
    """The figures (ms) of this process's tree."""
    from turnout_contact import ContactModel, accel
    model = ContactModel()
    for s in np.arange(5.2, 6.21, 0.01):  # panel sections built once (cached per s in real use too)
        model.geometry.section(round(s, 2))
    s, y = _cases(max(n_batch, SINGLE_CASES))
    s = np.round(s, 2)
    model.solve(5.5, 3.0, 80e3)   # kernels loaded
    # one full solve: new geometry + force laws + both modes (nothing cached for the case)
    singles = []
    for k in range(200):
        t = time.perf_counter()
        model.solve(s[k], y[k], 80e3, relative_motion=True)
        model.solve(s[k], y[k], 80e3, relative_motion=False)
        singles.append((time.perf_counter() - t) * 1e3)
    # one mode of a new case, panel side only: what the FMU's exact mode does per step
    panel_side = []
    for k in range(200, 400):
        t = time.perf_counter()
        model.solve(s[k], y[k], 80e3, relative_motion=True, opposite_wheel=False)
        panel_side.append((time.perf_counter() - t) * 1e3)
    # the load-dependent part alone (geometry and laws cached: what a load sweep costs)
    loaded = []
    for k in range(200):
        t = time.perf_counter()
        model.solve(s[k], y[k], 60e3, relative_motion=True)
        loaded.append((time.perf_counter() - t) * 1e3)
    fresh = ContactModel()
    for v in np.unique(s):
        fresh.geometry.section(v)
    fresh.solve(5.5, 3.0, 80e3)
    s, y = s[:n_batch], y[:n_batch]
    t, c = time.perf_counter(), time.process_time()
    fresh.solve_many(s, y, 80e3, relative_motion=True, opposite_wheel=False)
    fresh.solve_many(s, y, 80e3, relative_motion=False, opposite_wheel=False)
    batch_ms, batch_cpu_ms = (time.perf_counter() - t) * 1e3, (time.process_time() - c) * 1e3
    return {"numba": accel.enabled(),
            "one full solve, both modes": statistics.median(singles),
            "one new case, one mode, panel side (FMU step)": statistics.median(panel_side),
            "load sharing only (laws cached)": statistics.median(loaded),
            f"batch of {n_batch}, both modes, per case (sweep)": batch_ms / n_batch,
            f"batch of {n_batch}, both modes, per case, CPU": batch_cpu_ms / n_batch}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=1000, help="batch size (default 1000)")
    ap.add_argument("--profile", action="store_true", help="print where the time goes")
    compare_trees.add_options(ap)
    args = ap.parse_args()
    if args.child:
        compare_trees.report(measure(args.n))
        return
    if args.compare:
        best = compare_trees.best_of_children(__file__, args.compare, args.repeat, "--n", args.n)
        numba = best["this"].pop("numba")
        best["other"].pop("numba")
        print(f"ms, best of {args.repeat} alternating rounds; numba {'on' if numba else 'off'}")
        compare_trees.table(best, "figure", width=50)
        full = best["this"]["one full solve, both modes"]
        print(f"target: one new case, both modes, {TARGET_MS[numba]} ms: {full:.3f} ms, "
              f"ratio {full / TARGET_MS[numba]:.1f}")
        return
    sys.path.insert(0, str(compare_trees.HERE))
    res = measure(args.n)
    numba = res.pop("numba")
    for k, v in res.items():
        print(f"{k:50s} {v:8.3f} ms")
    full = res["one full solve, both modes"]
    print(f"target (numba {'on' if numba else 'off'}): {TARGET_MS[numba]} ms per new case, both modes; "
          f"ratio {full / TARGET_MS[numba]:.1f}")
    if args.profile:
        from turnout_contact import ContactModel
        s, y = _cases(300, seed=1)
        s = np.round(s, 2)
        prof = cProfile.Profile()
        m = ContactModel()
        for v in np.unique(s):
            m.geometry.section(v)
        m.solve(5.5, 3.0, 80e3)
        prof.enable()
        for k in range(300):
            m.solve(s[k], y[k], 80e3)
            m.solve(s[k], y[k], 80e3, relative_motion=False)
        prof.disable()
        pstats.Stats(prof).sort_stats("tottime").print_stats(20)


if __name__ == "__main__":
    main()
