"""Two source trees measured side by side: fresh processes, alternating rounds, best of N.

On this shared machine a figure varies by +-30 % with the others' load, so a "before" and an
"after" mean something only when measured in one run, in turns, under the same load. A
benchmark's ``--compare OTHER/fmu_src`` does that with these pieces:

    compare_trees.add_options(ap)                                # --compare, --repeat, --child
    ...
    if args.child:                                               # the tree first on the path
        compare_trees.report(measure())
        return 0
    best = compare_trees.best_of_children(__file__, args.compare, args.repeat)
    compare_trees.table(best, "part", width=32)                  # with other/this ratios

``best_of`` takes any measurement of a tree (a command timed from outside, say) and any runs.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Callable

#: this checkout's source tree, beside the benchmarks
HERE = Path(__file__).resolve().parents[1] / "fmu_src"


def add_options(ap, note: str = "", child: bool = True) -> None:
    """A benchmark's ``--compare`` and ``--repeat`` (and its hidden ``--child``)."""
    ap.add_argument("--compare", metavar="FMU_SRC", help=f"{note}another tree's fmu_src, measured alongside")
    ap.add_argument("--repeat", type=int, default=1, help=f"{note}alternating rounds (the best of each is kept)")
    if child:
        ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)


def trees(other: str | Path | None) -> dict[str, str]:
    """The source trees to measure by name: "other" (when given) first, then "this"."""
    this = {"this": str(HERE)}
    return this if other is None else {"other": str(Path(other).resolve()), **this}


def env_for(src: str | Path) -> dict:
    """This process's environment with ``src`` on PYTHONPATH (ahead of the installed package)."""
    return dict(os.environ, PYTHONPATH=str(src))


def run_child(script: str | Path, src: str | Path, *args) -> dict:
    """``python SCRIPT ARGS`` in a fresh process on the tree ``src``: the figures it ``report``-ed."""
    r = subprocess.run([sys.executable, str(script), *map(str, args)], check=True, capture_output=True,
                       text=True, env=env_for(src))
    return json.loads(r.stdout.strip().splitlines()[-1])


def report(figures: dict) -> None:
    """The child's side of ``run_child``: its figures as the last line of its output."""
    print(json.dumps(figures))


def best_of(measure: Callable, runs: dict, rounds: int) -> dict:
    """``measure(arg)`` for every run in turn, ``rounds`` times over (the runs alternate, so all
    see the same load); per run the least of each number, inside nested dicts too, as the
    least disturbed. Other values (a flag, a name) are kept as the last round gave them."""
    best: dict = {}
    for _ in range(rounds):
        for name, arg in runs.items():
            best[name] = _least(best.get(name), measure(arg))
    return best


def best_of_children(script: str | Path, other: str | Path | None, rounds: int, *args) -> dict:
    """``script --child ARGS`` on this tree and ``other`` (when given) in turns, best of ``rounds``."""
    return best_of(lambda src: run_child(script, src, "--child", *args), trees(other), rounds)


def _least(old, new):
    if isinstance(new, dict):
        return {k: _least((old or {}).get(k), v) for k, v in new.items()}
    if old is None or isinstance(new, bool) or not isinstance(new, (int, float)):
        return new
    return min(old, new)


def table(best: dict, first: str, width: int, digits: int = 3, keys=None) -> None:
    """The figures (``keys``, default all of "this"'s) by tree side by side, and other/this."""
    names = list(best)
    ratio = "other" in best
    print(f"{first:{width}s} " + " ".join(f"{n:>8s}" for n in names) + (f" {'other/this':>10s}" if ratio else ""))
    for k in best["this"] if keys is None else keys:
        vals = [best[n][k] for n in names]
        print(f"{k:{width}s} " + " ".join(f"{v:8.{digits}f}" for v in vals)
              + (f" {vals[0] / vals[-1]:9.2f}x" if ratio else ""))
