"""Build side of the FMU's shipped contact table: the default panel's whole table (the
FMU's solver_mode 1 then builds no node along a run), built once and cached.

    python table_export.py build PACKAGE_ROOT OUT.npz     (build_fmu.py runs it: ship)

``PACKAGE_ROOT`` holds the staged ``turnout_contact`` package with its ahead-of-time kernels
(kernel_export.py): the build runs them, so no worker pays numba's JIT (the numpy kernels
would take 10.6 ms a node, 6 minutes of CPU for the 35,581 nodes). The grid, the file name and its format are
contact_table's (``shipped_grids``, ``SHIPPED_TABLE_NAME``); the nodes are independent, so
the rows of ``s`` are shared among worker processes (forked from the build process, with the
model and its compiled kernels loaded).

The cache (``$XDG_CACHE_HOME/turnout-contact/fmu-tables``) is keyed by a hash of everything the
table depends on: the solver package's sources and data (but its command line, figures,
studies and sweeps), this file, numpy's and scipy's versions and the Python's.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

#: solver sub-packages no table value depends on (left out of the cache key)
_NOT_IN_TABLES = ("cli", "figures", "studies", "sweep")
#: rows of s per task of a worker (a row is 161 nodes, about 0.25 s)
_ROWS_PER_TASK = 2
#: tables the cache keeps (about 50 MB each), the most recently used: a new one evicts the oldest
CACHE_KEEP = 3


def ship(stage: Path, solver_src: Path) -> str:
    """Put the default panel's table for the solver ``solver_src`` into ``stage`` (the FMU's
    resources being staged, with the compiled package ``stage/turnout_contact``), from the
    cache or built now; returns what happened, for the build output."""
    from turnout_contact.contact_table import SHIPPED_TABLE_NAME
    from fmu_support.build_cache import publish, work_folder
    from fmu_support.kernel_export import cache_dir
    out = stage / SHIPPED_TABLE_NAME
    cached = cache_dir().parent / "fmu-tables" / f"{cache_key(solver_src)}.npz"
    if cached.is_file():
        shutil.copy2(cached, out)
        os.utime(cached)            # recently used (the cache keeps the last CACHE_KEEP)
        return f"{out.name} ({out.stat().st_size / 1e6:.0f} MB) from the cache ({cached})"
    cached, work, note = work_folder(cached, "fmu_table_")
    try:
        t0 = time.perf_counter()
        built = work / SHIPPED_TABLE_NAME
        # progress on stderr (shown as it goes), the report on stdout
        proc = subprocess.run([sys.executable, __file__, "build", str(stage), str(built)], stdout=subprocess.PIPE,
                              text=True, env=dict(os.environ, PYTHONDONTWRITEBYTECODE="1"))
        if proc.returncode != 0 or not built.is_file():
            return (f"WARNING: not built (exit status {proc.returncode}, reason above); the FMU fills its "
                    "tables along the run")
        report = json.loads(proc.stdout.strip().splitlines()[-1])
        if cached is not None:
            publish(built, cached)
            built, note = cached, f", cached in {cached}"
            _prune(cached.parent)
        shutil.copy2(built, out)
        return (f"{out.name} ({out.stat().st_size / 1e6:.0f} MB) built in {time.perf_counter() - t0:.0f} s "
                f"({report['nodes']} nodes, {report['workers']} workers){note}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _prune(folder: Path) -> None:
    """Keep the CACHE_KEEP most recently used tables of the cache."""
    tables = sorted(folder.glob("*.npz"), key=lambda f: f.stat().st_mtime, reverse=True)
    for f in tables[CACHE_KEEP:]:
        f.unlink(missing_ok=True)


def cache_key(solver_src: Path) -> str:
    """A hash of what the shipped table depends on (see the module's docstring)."""
    import numpy
    import scipy
    h = hashlib.sha256()
    for f in sorted(p for p in solver_src.rglob("*") if p.is_file() and _in_tables(p.relative_to(solver_src))):
        h.update(f.relative_to(solver_src).as_posix().encode())
        h.update(f.read_bytes())
    h.update(Path(__file__).read_bytes())
    h.update(f"{numpy.__version__} {scipy.__version__} {sys.version}".encode())
    return h.hexdigest()[:24]


def _in_tables(rel: Path) -> bool:
    parts = rel.parts
    return (parts[0] not in _NOT_IN_TABLES and "__pycache__" not in parts and rel.suffix not in (".pyc", ".so")
            and not rel.name.startswith("_compiled_kernels"))


# ------------------------------------------------------------------ the build process
_MODEL = _GRID = None        # the build's model and grid, inherited by the forked workers


def _rows(i: int):
    from turnout_contact.contact_table import node_rows
    s, y = _GRID
    return i, node_rows(_MODEL, s[i:i + _ROWS_PER_TASK], y)


def _build(out: Path) -> dict:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from turnout_contact import accel
    why = accel.use_ahead_of_time()
    if why:
        raise SystemExit(f"the compiled kernels are not available ({why})")
    from turnout_contact.contact_table import ContactTable, shipped_grids
    from turnout_contact.model import ContactModel
    global _MODEL, _GRID
    t0 = time.perf_counter()
    _MODEL = ContactModel()         # the FMU's default parameters (the FMU checks its model against it)
    _GRID = s, y = shipped_grids(_MODEL)
    ContactTable.build(_MODEL, s[:2], y[:2])     # every kernel loaded before the workers fork
    workers = max(1, min(len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1, 8))
    blocks, done, shown = {}, 0, 0
    starts = range(0, s.size, _ROWS_PER_TASK)
    print(f"contact table: {s.size} x {y.size} nodes (s {s[0]:g}..{s[-1]:g} m, y {y[0]:g}..{y[-1]:g} mm), "
          f"{workers} workers", file=sys.stderr, flush=True)
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
        for i, block in pool.map(_rows, starts):
            blocks[i] = block
            done += min(_ROWS_PER_TASK, s.size - i)
            if done * 10 // s.size > shown:
                shown = done * 10 // s.size
                print(f"  {10 * shown:3d} % ({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)
    table = ContactTable.from_rows(_MODEL, s, y, [blocks[i] for i in starts])
    table.save(out, compressed=False)       # the FMU archive compresses it; uncompressed it can be mapped
    return {"nodes": s.size * y.size, "workers": workers, "seconds": round(time.perf_counter() - t0, 1)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("step", choices=("build",))
    ap.add_argument("package_root", type=Path)
    ap.add_argument("out", type=Path)
    args = ap.parse_args(argv)
    sys.path.insert(0, str(args.package_root.resolve()))
    print(json.dumps(_build(args.out)))


if __name__ == "__main__":
    main()
