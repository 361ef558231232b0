#!/usr/bin/env python3
"""FMU memory and threads: RSS growth over N instantiate/free cycles and over long runs.

    python benchmarks/bench_fmu_memory.py [--fmu SwitchPanelContact.fmu] [--cycles 500]
                                          [--steps 6000] [--periodic-steps 5000] [--thread-steps 200]

Each measurement runs in a fresh process (the scenarios of tests/test_fmu_reliability.py,
run the same way the tests run them); RSS is VmRSS from /proc/self/status of that
process, read after gc.collect() at each checkpoint.

* bare cycles: fmi2Instantiate and fmi2FreeInstance only, --bare-cycles times (1000: the
  runtime issue's figure, target under 2 MB in all).
* cycles: instantiate, initialise, 2 steps, terminate, free - N times after 20 warm-up
  cycles; also counts the copies of the slave class still alive at the end.
* long run, recurring inputs: a 100-step sweep repeated (everything cached after one sweep).
* long run, new inputs every step: y and s ramps with incommensurate periods (what a host
  sends); shows the case/section caches filling up to their bound (4096 entries).
* threads: two instances with different parameters stepped in two threads vs sequentially.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from test_fmu_reliability import run_here  # noqa: E402


def _mib(kib: float) -> str:
    return f"{kib / 1024:8.1f} MiB"


def build(out: Path) -> Path:
    import subprocess
    proc = subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--out", str(out)],
                          capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        sys.exit(f"build failed:\n{proc.stdout}\n{proc.stderr}")
    return out / "SwitchPanelContact.fmu"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fmu", type=Path, help="an FMU built ahead (default: build one into a temporary folder)")
    p.add_argument("--bare-cycles", type=int, default=1000)
    p.add_argument("--cycles", type=int, default=500)
    p.add_argument("--steps", type=int, default=6000, help="long run with new inputs every step")
    p.add_argument("--periodic-steps", type=int, default=5000, help="long run with recurring inputs")
    p.add_argument("--thread-steps", type=int, default=200)
    args = p.parse_args(argv)

    with tempfile.TemporaryDirectory() as tmp:
        fmu = str(args.fmu or build(Path(tmp)))
        print(f"FMU: {fmu}\n")

        r = run_here("bare_cycles", timeout=3600, fmu=fmu, n=args.bare_cycles, every=max(args.bare_cycles // 4, 1))
        rss = r["rss_kib"]
        print(f"bare instantiate/free cycles: {r['n']} after 20 warm-up, {r['seconds']:.1f} s "
              f"({1e3 * r['seconds'] / r['n']:.1f} ms a cycle)")
        print(f"  RSS start {_mib(rss[0])}, end {_mib(rss[-1])}, growth {_mib(rss[-1] - rss[0])} (target < 2 MB)")
        print(f"  RSS checkpoints (KiB): {rss}\n")

        r = run_here("cycles", timeout=3600, fmu=fmu, n=args.cycles, warmup=20, every=max(args.cycles // 10, 1))
        rss = r["rss_kib"]
        growth = rss[-1] - rss[0]
        print(f"instantiate/free cycles: {r['n']} after 20 warm-up, {r['seconds']:.1f} s "
              f"({1e3 * r['seconds'] / r['n']:.1f} ms a cycle)")
        print(f"  RSS start {_mib(rss[0])}, end {_mib(rss[-1])}, growth {_mib(growth)}, "
              f"{growth / r['n']:.1f} KiB a cycle")
        print(f"  RSS checkpoints (KiB): {rss}")
        print(f"  slave class copies alive after {r['instances']} instances: {r['slave_class_copies']}")
        print(f"  outputs of the last cycle equal the first: {r['same_outputs']}\n")

        r = run_here("long_run", timeout=3600, fmu=fmu, n=args.periodic_steps, pattern="periodic",
                     every=max(args.periodic_steps // 10, 1))
        rss = r["rss_kib"]
        print(f"long run, recurring inputs: {r['n']} steps, {r['seconds']:.1f} s "
              f"({1e3 * r['seconds'] / r['n']:.2f} ms a step), non-OK steps {len(r['bad'])}")
        print(f"  RSS start {_mib(rss[0])}, after the first checkpoint {_mib(rss[1])}, end {_mib(rss[-1])}; "
              f"growth after the first checkpoint {_mib(rss[-1] - rss[1])}")
        print(f"  RSS checkpoints (KiB): {rss}\n")

        r = run_here("long_run", timeout=3600, fmu=fmu, n=args.steps, pattern="sweep", every=500)
        rss = r["rss_kib"]
        steps = [500 * k for k in range(len(rss))]
        print(f"long run, new inputs every step: {r['n']} steps, {r['seconds']:.1f} s "
              f"({1e3 * r['seconds'] / r['n']:.2f} ms a step), non-OK steps {len(r['bad'])}")
        print(f"  RSS start {_mib(rss[0])}, end {_mib(rss[-1])}, growth {_mib(rss[-1] - rss[0])}, "
              f"{(rss[-1] - rss[0]) / r['n']:.1f} KiB a step on average")
        print("  step    RSS            growth since the previous checkpoint")
        for k, (n, v) in enumerate(zip(steps, rss)):
            d = "" if k == 0 else f"{(v - rss[k - 1]) / 500:8.1f} KiB a step"
            print(f"  {n:5d} {_mib(v)}  {d}")
        print()

        r = run_here("threads", timeout=3600, fmu=fmu, n=args.thread_steps)
        same = r["seq"] == r["par"]
        print(f"two instances, {args.thread_steps} steps each: sequential {r['t_seq']:.2f} s, "
              f"parallel threads {r['t_par']:.2f} s; outputs identical: {same}; "
              f"errors: {r['errors'] or 'none'}; unfinished threads: {r['alive'] or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
