#!/usr/bin/env python3
"""Normal process exit after loading the FMU: N runs per host, failures counted.

    python benchmarks/bench_fmu_exit.py [--fmu SwitchPanelContact.fmu] [--runs 200]
                                        [--hosts fmpy,c,libcosim] [--workers 2]

Each run is a fresh process that loads the FMU, simulates a few steps and returns from
main normally (tests/exit_hosts.py: fmpy with and without freeing or unloading, the plain
C host with and without fmi2FreeInstance and dlclose, libcosim). A run fails when it does
not exit with status 0, prints a heap or signal message, or did not print its result.
Give --fmu an FMU built by an older version to measure it side by side.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import exit_hosts  # noqa: E402


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fmu", type=Path, action="append",
                   help="FMU(s) to measure (default: build the current one); repeat to compare")
    p.add_argument("--runs", type=int, default=200, help="runs per host")
    p.add_argument("--hosts", default="fmpy,c,libcosim")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        fmus = args.fmu
        if not fmus:
            from bench_fmu_memory import build
            fmus = [build(Path(tmp))]
        print(f"{'FMU':<48} {'host':<9} {'runs':>5} {'failed':>7} {'s/run':>6}")
        for k, fmu in enumerate(fmus):
            setup = exit_hosts.prepare(fmu, Path(tmp) / f"fmu{k}")
            for kind in args.hosts.split(","):
                t0 = time.perf_counter()
                failures = exit_hosts.run_many(kind, args.runs, setup, workers=args.workers)
                dt = (time.perf_counter() - t0) * args.workers / args.runs
                print(f"{str(fmu)[-48:]:<48} {kind:<9} {args.runs:>5} {len(failures):>7} {dt:>6.2f}", flush=True)
                for f in failures[:3]:
                    print("    " + f.replace("\n", "\n    ")[:800])
    return 0


if __name__ == "__main__":
    sys.exit(main())
