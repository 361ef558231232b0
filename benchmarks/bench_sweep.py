#!/usr/bin/env python3
"""Sweep speed: cases per second in-process, on two worker processes and on a two-worker Dask LocalCluster.

    python benchmarks/bench_sweep.py                 # 21 x 61 grid, both modes
    python benchmarks/bench_sweep.py --fig13         # the paper's Figure 13 grid (101 x 121, both modes)
    python benchmarks/bench_sweep.py --profile 20    # also a cProfile of the in-process run (top 20)
    python benchmarks/bench_sweep.py --command [--compare OTHER/fmu_src] [--repeat 3]
        # the Figure 13 command as a user runs it (default scheduler), in fresh processes:
        # wall time, the solving seconds it reports and the CPU seconds of it and its workers;
        # with --compare another tree's alongside (alternating rounds, best kept), with ratios

Prints figures and ratios; it is not a timed test. Every run starts cold (fresh
models, no chunk files); the cluster's start-up is timed apart from its run.
"""
from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import sys
import time
from pathlib import Path

import compare_trees

sys.path.insert(0, str(compare_trees.HERE))

from turnout_contact.sweep import SweepSpec, parse_values, run_sweep  # noqa: E402
from turnout_contact.sweep import solve_chunk as chunk_mod  # noqa: E402


def spec_for(fig13: bool) -> SweepSpec:
    s, y = ("5.2:6.2:0.01", "0:12:0.1") if fig13 else ("5.2:6.2:0.05", "0:12:0.2")
    return SweepSpec(s=parse_values(s), y=parse_values(y), load=(80e3,), modes=(True, False),
                     model={"panel": "cn60_18", "wheel": "lma"})


def in_process(spec, profile_top: int):
    chunk_mod._MODELS.clear()
    prof = cProfile.Profile() if profile_top else None
    t0 = time.perf_counter()
    if prof:
        prof.enable()
    result = run_sweep(spec, out=None, progress=False)
    if prof:
        prof.disable()
    dt = time.perf_counter() - t0
    if prof:
        print(f"\n--- cProfile of the in-process run (cumulative, top {profile_top}) ---")
        pstats.Stats(prof).sort_stats("cumulative").print_stats(profile_top)
        print(f"--- by own time (top {profile_top}) ---")
        pstats.Stats(prof).sort_stats("tottime").print_stats(profile_top)
    return result, dt


def on_processes(spec, workers: int):
    t0 = time.perf_counter()
    result = run_sweep(spec, out=None, progress=False, scheduler="processes", workers=workers)
    return result, time.perf_counter() - t0


def same_rows(a, b) -> bool:
    return all(x == y or (x != x and y != y) for ra, rb in zip(a.rows, b.rows) for x, y in
               zip(ra.values(), rb.values()))


def on_local_cluster(spec, workers: int):
    from dask.distributed import Client, LocalCluster
    import logging
    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    client = Client(cluster)
    startup = time.perf_counter() - t0
    try:
        t1 = time.perf_counter()
        result = run_sweep(spec, out=None, progress=False, client=client)
        dt = time.perf_counter() - t1
    finally:
        client.close()
        cluster.close()
    return result, dt, startup


FIG13_COMMAND = ["sweep", "--s", "5.2:6.2:0.01", "--y", "0:12:0.1", "--both-modes", "--no-progress"]
#: issue 13's targets for the Figure 13 command: seconds of solving, seconds of the whole command
TARGET_SOLVING_S, TARGET_COMMAND_S = 3.0, 5.0


def command_run(src: str) -> dict:
    """The Figure 13 command on the tree ``src`` in a fresh process: wall, solving and CPU seconds."""
    import json
    import resource
    import subprocess
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "turnout_contact", *FIG13_COMMAND, "--out", d], check=True,
                       capture_output=True, env=compare_trees.env_for(src))
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        record = json.loads((Path(d) / "sweep.json").read_text())
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"command wall (s)": wall, "solving, as reported (s)": record["seconds"],
            "CPU of command + workers (s)": cpu, "scheduler": record["scheduler"]}


def commands(compare: str | None, repeat: int) -> int:
    best = compare_trees.best_of(command_run, compare_trees.trees(compare), repeat)
    print(f"turnout-contact {' '.join(FIG13_COMMAND)} --out DIR; best of {repeat}; {os.cpu_count()} CPUs; "
          f"scheduler {best['this'].pop('scheduler')}")
    if compare:
        best["other"].pop("scheduler")
    compare_trees.table(best, "figure", width=32, digits=2)
    t = best["this"]
    print(f"targets: solving {TARGET_SOLVING_S} s (ratio {t['solving, as reported (s)'] / TARGET_SOLVING_S:.2f}), "
          f"command {TARGET_COMMAND_S} s (ratio {t['command wall (s)'] / TARGET_COMMAND_S:.2f})")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fig13", action="store_true", help="the paper's Figure 13 grid")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--profile", type=int, default=0, metavar="TOP", help="cProfile the in-process run")
    ap.add_argument("--skip-dask", action="store_true")
    ap.add_argument("--command", action="store_true", help="time the Figure 13 command itself")
    compare_trees.add_options(ap, note="with --command: ", child=False)
    args = ap.parse_args()
    if args.command:
        return commands(args.compare, args.repeat)
    spec = spec_for(args.fig13)
    n = spec.n_rows
    print(f"grid: {len(spec.s)} sections x {len(spec.y)} displacements x 2 modes = {n} rows, "
          f"{len(spec.chunks())} chunks; {os.cpu_count()} CPUs")
    res, dt = in_process(spec, args.profile)
    print(f"in-process:        {dt:8.2f} s   {n / dt:8.0f} rows/s   ({1e3 * dt / n:.2f} ms per row)")
    chunk_mod._MODELS.clear()   # forked workers must start cold too
    res_p, dt_p = on_processes(spec, args.workers)
    print(f"processes x{args.workers}:     {dt_p:8.2f} s   {n / dt_p:8.0f} rows/s   "
          f"speed-up {dt / dt_p:.2f}x (start-up included); rows identical: {same_rows(res, res_p)}")
    if args.skip_dask:
        return 0
    res_d, dt_d, startup = on_local_cluster(spec, args.workers)
    same = same_rows(res, res_d)
    print(f"LocalCluster x{args.workers}:  {dt_d:8.2f} s   {n / dt_d:8.0f} rows/s   "
          f"(+ {startup:.2f} s cluster start-up)")
    print(f"speed-up: {dt / dt_d:.2f}x on {args.workers} workers "
          f"({dt / (dt_d + startup):.2f}x including start-up); rows identical: {same}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
