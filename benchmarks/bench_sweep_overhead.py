#!/usr/bin/env python3
"""What the sweep command spends besides solving, on the Figure 13 grid (24,442 rows).

    python benchmarks/bench_sweep_overhead.py                     # this tree
    python benchmarks/bench_sweep_overhead.py --compare OTHER/fmu_src --repeat 3

Each tree runs in its own fresh process, alternating (``--compare``: the same
measurements of another source tree, side by side in one run, with ratios):

* ``run_sweep overhead``: ``run_sweep(spec, out=DIR)`` with the solve replaced by a
  replay of rows solved once for real (the first chunk's, one copy per chunk): typing the
  rows, the chunk files, assembling, the CSV + Parquet table and the JSON record;
* its parts, timed alone on the same rows: ``normalised``, ``store.save`` of every chunk,
  the final tables (``write_tables``, given the chunk lines where the tree can take them);
* ``start-up``: ``turnout-contact sweep`` of one case in a fresh process (imports, model,
  one solve, the files), wall time.

Prints figures and ratios; it is not a timed test (numbers vary by ±30 % with load).
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import compare_trees


def measure() -> dict:
    """Runs inside the child process, its tree first on the path."""
    import inspect

    from turnout_contact.sweep import SweepSpec, parse_values, result_table, runner
    from turnout_contact.sweep.solve_chunk import solve_chunk
    from turnout_contact.sweep.store import ChunkStore

    spec = SweepSpec(s=parse_values("5.2:6.2:0.01"), y=parse_values("0:12:0.1"), load=(80e3,),
                     modes=(True, False), model={"panel": "cn60_18", "wheel": "lma"})
    chunks = spec.chunks()
    solved = solve_chunk(chunks[0])

    def replay(chunk, progress=None):
        rows = [dict(r) for r in (solved * (chunk.n_rows // len(solved) + 1))[:chunk.n_rows]]
        if progress is not None:
            progress(len(rows))
        return rows

    out = {}
    runner.solve_chunk = replay
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        runner.run_sweep(spec, out=Path(d) / "run", progress=False)
        out["run_sweep overhead"] = time.perf_counter() - t

        raw = [replay(c) for c in chunks]
        t = time.perf_counter()
        typed = [result_table.normalised(p) for p in raw]
        out["normalised"] = time.perf_counter() - t
        store = ChunkStore(Path(d) / "chunks")
        t = time.perf_counter()
        lines = [store.save(c.key, p) for c, p in zip(chunks, typed)]
        out["store.save (51 chunk files)"] = time.perf_counter() - t
        rows = [r for p in typed for r in p]
        kwargs = {}
        if "csv_parts" in inspect.signature(runner.write_tables).parameters:
            kwargs = {"columns": list(rows[0]), "csv_parts": lines}
        t = time.perf_counter()
        runner.write_tables(Path(d) / "tables", rows, typed=True, **kwargs)
        out["final CSV + Parquet"] = time.perf_counter() - t
        out["rows"] = len(rows)
    return out


def startup(src: str) -> float:
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "turnout_contact", "sweep", "--s", "5.6", "--y", "3",
                        "--out", d, "--no-progress"], check=True, capture_output=True, env=compare_trees.env_for(src))
        return time.perf_counter() - t


def child(src: str) -> dict:
    res = compare_trees.run_child(__file__, src, "--child")
    res["start-up (one-case command)"] = startup(src)
    return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    compare_trees.add_options(ap)
    args = ap.parse_args()
    if args.child:
        compare_trees.report(measure())
        return 0
    best = compare_trees.best_of(child, compare_trees.trees(args.compare), args.repeat)
    print(f"Figure 13 grid, {best['this']['rows']} rows; seconds, best of {args.repeat}")
    compare_trees.table(best, "part", width=32, keys=[k for k in best["this"] if k != "rows"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
