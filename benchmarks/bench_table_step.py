#!/usr/bin/env python3
"""The library's table step (the FMU's solver_mode 1 without the FMU) on the issue-13 trajectories.

    python benchmarks/bench_table_step.py [--compare OTHER/fmu_src] [--repeat 2] [--steps 300]
                                          [--trajectory run2.5|run20|all] [--numpy]

Trajectories of ``bench_fmu.inputs``: ``section_position`` advancing 2.5 mm (from 5.0 m) or
20 mm (from 0.3 m, a new cell every 2-3 steps) per step, y drifting 2 -> 6 mm, 80 kN, relative
motion; ``TableMode.solve`` as the slave calls it. Figures (median ms per step):

* ``lazy 2nd pass``: the FMU's default lazy table, its nodes built by a first pass (cells
  gathered anew: a table keeps only the last few);
* ``loaded 1st pass`` / ``loaded 2nd pass``: a table saved and loaded (``ContactTable.load``, the
  FMU's table_file) over the trajectory's nodes: the first pass decodes nodes and gathers cells;
* ``new cell`` / ``same cell``: the loaded table's second pass's steps that gathered a new cell
  (their nodes decoded already; the old tree's nodes keep their rail tables) and the others;
  ``1st pass, new cells``: the first pass's steps that gathered a cell, decoding nodes (the
  table file's format's part) too; ``1st-2nd, per node``: the first pass's total time less the
  second's, per node it met (ms): decoding a node and packing its cell-step arrays.

The loaded table is built once by this tree and kept under ``$XDG_CACHE_HOME/turnout-contact`` (per table format)
(both trees read the same file). ``--compare`` runs another tree's fmu_src in alternating fresh
processes and prints other/this ratios. Prints figures, asserts nothing. Target (issue 13): a
table step of about 0.03 ms, a new cell cheap.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import compare_trees
from bench_fmu import inputs

HERE = Path(__file__).resolve().parent


def _grid_around(lo: float, hi: float, step: float, pad: int = 1) -> list[float]:
    """The default table grid's values (multiples of ``step``) from below ``lo`` to above ``hi``."""
    k0, k1 = int(lo / step) - pad, int(hi / step) + 1 + pad
    return [round(k * step, 10) for k in range(k0, k1 + 1)]


def _trajectory(name: str, steps: int):
    """(s m, y mm, load N) per step."""
    return [(s, 1e3 * y, q) for y, s, q, _ in (inputs(name, k, steps) for k in range(steps))]


def table_file(name: str, steps: int) -> Path:
    """A saved table over the trajectory's nodes (built by this tree once, then kept)."""
    from turnout_contact.contact_table import TABLE_FORMAT
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "turnout-contact" / "bench-tables"
    # (named by the format too: a file of an older one is refused, a new one is built)
    path = root / f"{name}_{steps}_format{TABLE_FORMAT.rpartition('/')[2]}.npz"
    if not path.is_file():
        import numpy as np
        from turnout_contact import ContactModel
        from turnout_contact.contact_table import ContactTable
        points = _trajectory(name, steps)
        s = [p[0] for p in points]
        y = [p[1] for p in points]
        root.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        table = ContactTable.build(ContactModel(), np.array(_grid_around(min(s), max(s), 0.05)),
                                   np.array(_grid_around(min(y), max(y), 0.1)))
        table.save(path.with_suffix(".part.npz"))
        os.replace(path.with_suffix(".part.npz"), path)
        print(f"built {path} ({table.nodes_built} nodes) in {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return path


def _steps(mode, points, new_cells=None) -> list[float]:
    """Each step's time (s); into ``new_cells`` whether it gathered a new cell (a table keeps the
    last few: on these runs a second pass gathers its cells anew)."""
    times = []
    cells = mode.table._cells
    for s, y, q in points:
        before = {id(c) for c in cells.values()}
        t = time.perf_counter()
        mode.solve(s_m=s, y_mm=y, load_N=q, relative_motion=True)
        times.append(time.perf_counter() - t)
        if new_cells is not None:
            new_cells.append(bool(cells) and id(next(reversed(cells.values()))) not in before)
    return times


def _ms(times) -> float:
    return 1e3 * statistics.median(times)


def child(trajectories, steps: int, numpy: bool) -> dict:
    from turnout_contact import ContactModel, accel
    if numpy:
        accel.disable()
    from turnout_contact.contact_table import ContactTable, TableMode
    model = ContactModel()
    out = {}
    for name in trajectories:
        points = _trajectory(name, steps)
        lazy = TableMode(model, model.tabulated())
        _steps(lazy, points)                       # nodes built (and kernels compiled or loaded)
        out[f"{name} lazy 2nd pass"] = _ms(_steps(lazy, points))
        loaded = TableMode(model, ContactTable.load(table_file(name, steps), model=model))
        first = _steps(loaded, points, new_cells := [])
        out[f"{name} loaded 1st pass"] = _ms(first)
        out[f"{name} loaded 1st pass, new cells"] = _ms([t for t, new in zip(first, new_cells) if new])
        second = _steps(loaded, points, new_cells := [])
        out[f"{name} loaded 2nd pass"] = _ms(second)
        # what meeting a node costs (decoding it and packing its arrays): the first pass's
        # total less the second's (which gathers its cells anew too), per node met
        out[f"{name} loaded 1st-2nd, per node"] = 1e3 * (sum(first) - sum(second)) / loaded.table.nodes_kept
        out[f"{name} new cell"] = _ms([t for t, new in zip(second, new_cells) if new])
        out[f"{name} same cell"] = _ms([t for t, new in zip(second, new_cells) if not new])
        out[f"{name} new cells / step"] = sum(new_cells) / len(new_cells)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--trajectory", default="all", choices=("run2.5", "run20", "all"))
    ap.add_argument("--numpy", action="store_true", help="the kernels' plain Python form (numba off)")
    compare_trees.add_options(ap)
    args = ap.parse_args(argv)
    trajectories = ("run2.5", "run20") if args.trajectory == "all" else (args.trajectory,)
    if args.child:
        compare_trees.report(child(trajectories, args.steps, args.numpy))
        return 0
    for name in trajectories:
        table_file(name, args.steps)               # built once, by this tree, before any timing
    extra = ["--steps", str(args.steps), "--trajectory", args.trajectory] + (["--numpy"] if args.numpy else [])
    best = compare_trees.best_of_children(__file__, args.compare, args.repeat, *extra)
    print(f"table step, median ms per step ({args.steps} steps, {'numpy' if args.numpy else 'numba'}; "
          f"best of {args.repeat})")
    compare_trees.table(best, "step", width=28)
    return 0


if __name__ == "__main__":
    sys.exit(main())
