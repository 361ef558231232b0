#!/usr/bin/env python3
"""The library's exact step with a new switch rail section at every step (issue 13).

    python benchmarks/bench_new_section.py [--against OTHER_TREE] [--rounds 2] [--steps 300]

The FMU's exact-mode trajectories: ``s`` advancing 2.5 mm per step from 5.0 m and 20 mm
per step from 0.3 m, ``y`` drifting 2 -> 6 mm, 80 kN, relative motion, the panel side
only, on the default panel with its section grid (as the FMU builds it). Per step: the
section for the new ``s`` (``RigidGeometry.section``, the planed switch rail and its
rails on the grid) and then the rest of ``ContactModel.solve``; medians and the largest
step, with the numba kernels and with numpy, each in a fresh process.

``--against`` runs another source tree (its ``fmu_src`` first on the path, e.g. a
``git worktree`` of the commit before) in alternation with this one and prints the
ratios, measured side by side on this noisy shared machine. Prints figures, asserts
nothing. Target: about 1.2-1.5 ms with numba, so that the FMU's exact step, its own
overhead added, stays within 2 ms.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import compare_trees

TRAJECTORIES = {"2.5 mm": (5.0, 0.0025), "20 mm": (0.3, 0.02)}


def _child(mode: str, steps: int) -> dict:
    from turnout_contact import ContactModel, accel
    if mode == "numpy":
        accel.disable()
    from turnout_contact.panel import cn60_18
    from turnout_contact.panel.section_grid import SectionGrid
    model = ContactModel(section_grid=SectionGrid.build(cn60_18()))
    model.solve(5.0, 2.0, 80e3)             # imports, kernels loaded or compiled
    out = {}
    for name, (s0, ds) in TRAJECTORIES.items():
        sec, rest = [], []
        for k in range(steps):
            s, y = s0 + ds * k, 2.0 + 4.0 * k / steps
            t0 = time.perf_counter()
            model.geometry.section(s)
            t1 = time.perf_counter()
            model.solve(s, y, 80e3, relative_motion=True, opposite_wheel=False)
            t2 = time.perf_counter()
            sec.append((t1 - t0) * 1e3)
            rest.append((t2 - t1) * 1e3)
        total = [a + b for a, b in zip(sec, rest)][1:]
        out[name] = {"step": statistics.median(total), "max": max(total),
                     "section": statistics.median(sec[1:]), "rest": statistics.median(rest[1:])}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", type=Path, help="another source tree to measure in alternation")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--child", choices=("numba", "numpy"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        compare_trees.report(_child(args.child, args.steps))
        return 0
    trees = compare_trees.trees(args.against and args.against / "fmu_src")
    runs = {(label, mode): (src, mode) for mode in ("numba", "numpy") for label, src in trees.items()}
    best_runs = compare_trees.best_of(
        lambda run: compare_trees.run_child(__file__, run[0], "--child", run[1], "--steps", args.steps),
        runs, args.rounds)
    print(f"{'tree':6s} {'path':6s} {'trajectory':10s} {'step ms':>8s} {'max ms':>7s} {'section':>8s} {'rest':>6s}")
    best = {}
    for (label, mode), figures in best_runs.items():
        for name in TRAJECTORIES:
            fig = best[label, mode, name] = figures[name]
            print(f"{label:6s} {mode:6s} {name:10s} {fig['step']:8.3f} {fig['max']:7.2f} {fig['section']:8.3f} "
                  f"{fig['rest']:6.3f}")
    if args.against is not None:
        print("this / other (medians, best of the rounds):")
        for mode in ("numba", "numpy"):
            for name in TRAJECTORIES:
                a, b = best["this", mode, name], best["other", mode, name]
                print(f"  {mode:6s} {name:7s} step {a['step'] / b['step']:.2f}  "
                      f"section {a['section'] / b['section']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
