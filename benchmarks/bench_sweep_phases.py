#!/usr/bin/env python3
"""Where a Figure 13 sweep case's time goes: CPU ms per case, both modes, by part.

    python benchmarks/bench_sweep_phases.py
    python benchmarks/bench_sweep_phases.py --compare OTHER/fmu_src --repeat 2   # side by side

16 sections spread over the Figure 13 grid (5.2 to 6.2 m) x its 121 displacements, solved in
chunks of two sections as the sweep solves them (panel side, both modes, sections built
beforehand), each part timed apart in CPU seconds (``time.process_time``: other processes on a
shared machine disturb it less than the wall clock), best of 3 in each fresh process:

* rigid geometry: ``RigidGeometry.solve_many`` alone (a second model, so nothing is shared);
* first mode: ``solve_many`` with the relative motion considered (rigid, force laws, sharing);
* second mode: ``solve_many`` ignored (laws cached: load sharing and solution only);
* rows: ``Solution.scalars`` of both modes' solutions (a chunk's row is these and two short
  text columns, mode and error); typing + CSV lines: ``normalised`` and ``csv_lines`` of
  those rows, what a worker does to write its chunk file;
* force laws = first mode - rigid geometry - second mode.

Prints figures and ratios; it is not a timed test.
"""
from __future__ import annotations

import argparse
import sys
import time

import compare_trees

PARTS = ("rigid geometry", "first mode (rigid + laws + sharing)", "second mode (sharing + solution)",
         "rows (scalars)", "typing + CSV lines")


def measure() -> dict:
    import numpy as np

    from turnout_contact import ContactModel
    from turnout_contact.sweep.result_table import csv_lines, normalised

    s_all = np.round(np.arange(5.2, 6.21, 0.01), 2)
    y = np.round(np.arange(0.0, 12.01, 0.1), 1)
    picks = s_all[5:101:6]
    best: dict = {}
    for _ in range(3):
        model, geometry_only = ContactModel(), ContactModel()
        for s in picks:
            model.geometry.section(s)
            geometry_only.geometry.section(s)
        model.solve(5.5, 3.0, 80e3)
        geometry_only.solve(5.5, 3.0, 80e3)
        spent = dict.fromkeys(PARTS, 0.0)
        n = 0
        for a in range(0, picks.size, 2):
            S, Y = np.repeat(picks[a:a + 2], y.size), np.tile(y, 2)
            n += S.size

            def timed(part, f):
                c = time.process_time()
                out = f()
                spent[part] += time.process_time() - c
                return out

            timed(PARTS[0], lambda: geometry_only.geometry.solve_many(S, Y, 0.0 * S))
            first = timed(PARTS[1], lambda: model.solve_many(S, Y, 80e3, relative_motion=True, opposite_wheel=False))
            second = timed(PARTS[2], lambda: model.solve_many(S, Y, 80e3, relative_motion=False,
                                                              opposite_wheel=False))
            rows = timed(PARTS[3], lambda: [x.scalars() for x in first] + [x.scalars() for x in second])
            timed(PARTS[4], lambda: csv_lines(normalised(rows), list(rows[0]), typed=True))
        for part, v in spent.items():
            best[part] = min(best.get(part, float("inf")), 1e3 * v / n)
    best["force laws (first mode - rigid - second mode)"] = best[PARTS[1]] - best[PARTS[0]] - best[PARTS[2]]
    best["total per case, both modes"] = sum(best[p] for p in PARTS[1:])
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    compare_trees.add_options(ap)
    args = ap.parse_args()
    if args.child:
        compare_trees.report(measure())
        return 0
    best = compare_trees.best_of_children(__file__, args.compare, args.repeat)
    print(f"CPU ms per case, both modes; best of 3 x {args.repeat}")
    compare_trees.table(best, "part", width=48)
    return 0


if __name__ == "__main__":
    sys.exit(main())
