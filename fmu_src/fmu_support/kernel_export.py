"""Build side of the FMU's ahead-of-time kernels: record the argument kinds the solver calls its
kernels with, compile them with numba's AOT compiler (``numba.pycc``), cache the result.

    python kernel_export.py record PACKAGE_ROOT KINDS.json [--section-grid FILE]
    python kernel_export.py compile PACKAGE_ROOT KINDS.json OUT_DIR        (build_fmu.py runs both: ship)

``PACKAGE_ROOT`` holds the ``turnout_contact`` package to compile. The kernels keep their one
implementation, the Python functions decorated with ``accel.kernel``:

* ``record`` runs a workload like the FMU's steps (both solver modes, the opposite wheel on and
  off, yaw, rolling, every normal model) with each kernel in its Python form and notes the
  argument kinds (``numba.typeof``, what numba's dispatcher would compile for) of every call
  from Python, not from another kernel (those are compiled into their caller); nothing is compiled;
* ``compile`` exports one function per kernel and argument kinds (a kernel called with several
  has several exports) into the module ``_compiled_kernels<EXT_SUFFIX>`` (its file name carries
  the CPython version and platform it is for), and writes its manifest
  ``_compiled_kernels.json``: per kernel (``accel.kernel_key``) its exports and their argument
  kinds, which ``turnout_contact/aot_kernels.py`` checks before every call (an export reads its
  arguments as declared, it does not dispatch).

Each runs in its own process: recording needs kernels in their Python form, compiling needs
them as numba's JIT dispatchers (a kernel calls others through them).
"""
from __future__ import annotations

import argparse
import hashlib
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import time
from pathlib import Path

# the module's and manifest's names: turnout_contact.aot_kernels.MODULE and .MANIFEST, imported
# where used (the steps run as scripts put the package to compile on the path first)


def ship(package: Path, solver_src: Path, section_grid: Path | None) -> str:
    """Put the compiled kernels of ``solver_src`` (the package folder) into ``package`` (its
    staged copy), from the cache or compiled now; returns what happened, for the build output."""
    from turnout_contact.aot_kernels import MANIFEST
    if importlib.util.find_spec("numba") is None:
        return "numba is not installed here: the FMU runs the numpy kernels (pip install numba, then rebuild)"
    import numba
    cached = cache_dir() / _cache_key(solver_src, numba.__version__)
    if (cached / MANIFEST).is_file():
        return _copy(cached, package, f"from the cache ({cached})")
    from fmu_support.build_cache import publish, work_folder
    cached, work, note = work_folder(cached, "fmu_kernels_")
    try:
        t0 = time.perf_counter()
        steps = _compile(package, solver_src, section_grid, work)
        if isinstance(steps, str):
            return f"WARNING: not compiled ({steps}), the FMU runs the numpy kernels"
        module = work / "module"
        if cached is not None:
            publish(module, cached)
            module, note = cached, f", cached in {cached}"
        c = steps["compile"]
        return _copy(module, package,
                     f"compiled in {time.perf_counter() - t0:.0f} s ({c['exports']} exports of {c['kernels']} kernels; "
                     f"recording {steps['record']['seconds']} s, numba.pycc {c['seconds']} s)"
                     + (f", not exported: {c['not_exported']}" if c["not_exported"] else "") + note)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _compile(package: Path, solver_src: Path, section_grid: Path | None, work: Path):
    """``record`` and ``compile`` into ``work/module``: their reports, or what failed."""
    env = dict(os.environ)
    env.pop("TURNOUT_CONTACT_NUMBA", None)      # compiling needs the kernels as JIT dispatchers
    if solver_src.name == package.name:
        root = solver_src.parent        # numba's cache of its kernels is there
    else:                               # the staged copy: nothing written into it
        root = package.parent
        env.update(NUMBA_CACHE_DIR=str(work / "numba_cache"), PYTHONDONTWRITEBYTECODE="1")
    kinds = work / "kinds.json"
    grid = ["--section-grid", str(section_grid)] if section_grid is not None else []
    steps = {}
    for step, args in (("record", [str(kinds), *grid]), ("compile", [str(kinds), str(work / "module")])):
        proc = subprocess.run([sys.executable, __file__, step, str(root), *args], capture_output=True, text=True, env=env)
        if proc.returncode != 0:
            return f"{step} failed: {proc.stderr.strip()[-2000:]}"
        steps[step] = json.loads(proc.stdout.strip().splitlines()[-1])
    return steps


def _copy(module: Path, package: Path, how: str) -> str:
    from turnout_contact.aot_kernels import MANIFEST
    size = 0
    for f in module.iterdir():
        shutil.copy2(f, package / f.name)
        size += f.stat().st_size
    manifest = json.loads((module / MANIFEST).read_text())
    return f"{manifest['module']} ({size / 1e6:.1f} MB) {how}"


def cache_dir() -> Path:
    """Where built kernels are kept between builds: ``$XDG_CACHE_HOME/turnout-contact/fmu-kernels``."""
    root = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(root) / "turnout-contact" / "fmu-kernels"


def _cache_key(solver_src: Path, numba_version: str) -> str:
    """A hash of all that goes into the module: the sources of the kernels, their callers and what
    they import (``compiled_sources``), this file, numba, numpy, the Python and platform."""
    import numpy
    h = hashlib.sha256()
    for f in compiled_sources(solver_src):
        h.update(f.relative_to(solver_src).as_posix().encode())
        h.update(f.read_bytes())
    h.update(Path(__file__).read_bytes())
    h.update(f"{numba_version} {numpy.__version__} {sys.version} {sysconfig.get_config_var('EXT_SUFFIX')} "
             f"{sysconfig.get_platform()}".encode())
    return h.hexdigest()[:24]


_DEFINES_KERNELS = re.compile(r"@(accel\.)?kernel\b|\bkernel\(")


def compiled_sources(package: Path) -> list[Path]:
    """The package's files that go into the module or decide its argument kinds: those that use
    ``accel`` (the kernels and the code calling them) and, transitively from the kernels' own
    modules, the modules they import from (constants and functions compiled into the kernels).
    An edit elsewhere (say model.py) keeps the cached module; should it change an argument kind
    after all, that call runs the kernel's Python form (checked and warned about, aot_kernels.py)."""
    import ast
    users = [f for f in package.rglob("*.py") if "accel" in f.read_text(encoding="utf-8")]
    seen = set(users) | {package / "accel.py"}
    todo = [f for f in users if _DEFINES_KERNELS.search(f.read_text(encoding="utf-8"))]
    followed = set(todo)
    while todo:
        f = todo.pop()
        here = f.parent.relative_to(package).parts
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = package.joinpath(*here[:len(here) - node.level + 1], *(node.module or "").split("."))
                for m in [base] + [base / a.name for a in node.names]:
                    m = m.with_suffix(".py")
                    if m.is_file() and m not in followed:
                        followed.add(m)
                        todo.append(m)
    return sorted(seen | followed)


def _workload(section_grid: str | None) -> int:
    """Solve steps as the FMU does (``switch_panel_contact_fmu``): every path that calls a kernel.
    Returns how many solves.

    The FMU's file parameters (table_file, a panel file, a profile file) need no solves here:
    what reads them hands the kernels the built-ins' argument kinds (``Profile`` copies its
    samples to float64 C arrays, ``ForceLaw`` a table's laws, the load sharing packs them anew),
    which tests/test_fmu_compiled_kernels.py checks on FMU runs with such files."""
    import warnings
    warnings.simplefilter("ignore")     # the range notes of cases past the panel's ends
    import numpy as np
    from turnout_contact.contact.normal_models import NORMAL_MODELS
    from turnout_contact.contact_table import TableMode
    from turnout_contact.model import ContactModel
    from turnout_contact.panel.section_grid import SectionGrid
    grid = SectionGrid.load(section_grid) if section_grid else None
    rolling = dict(speed_m_s=10.0, angular_velocity_rad_s=None, lateral_velocity_m_s=0.01, yaw_rate_rad_s=0.001,
                   friction=0.3)
    s_values = np.linspace(0.3, 11.5, 5)      # the tip to past the panel's end
    y_values = (-2.0, 4.0, 14.0)
    n = 0
    with_grid = {"section_grid": grid} if grid is not None else {}
    for model_kw, normal_models in ((with_grid, NORMAL_MODELS), ({}, ("analyn",))):
        for normal_model in normal_models:
            model = ContactModel(normal_model=normal_model, cache_size=64, **model_kw)
            for k, s in enumerate(s_values if normal_model == "analyn" else s_values[1::2]):
                for y in y_values:
                    for opposite in (False, True):
                        model.solve(s_m=float(s), y_mm=y, load_N=80e3, yaw_mrad=3.0 if k % 2 else 0.0,
                                    relative_motion=bool(k % 3), opposite_wheel=opposite)
                    model.solve(s_m=float(s) + 0.0025, y_mm=y, load_N=60e3, opposite_wheel=True, **rolling)
                    n += 3
    model = ContactModel(normal_model="analyn", cache_size=64)
    mode = TableMode(model, model.tabulated())
    for s, y in ((5.5, 3.0), (8.0, 6.0)):
        mode.solve(s_m=s, y_mm=y, load_N=80e3, opposite_wheel=False)
        mode.solve(s_m=s, y_mm=y, load_N=80e3, opposite_wheel=True, **rolling)
        n += 2
    # between nodes: the cell step (table_rails.TableCell) in both relative-motion modes on the
    # lazy table and on a table file's (ContactTable.load: the FMU's table_file), and the law path
    # (rolling) that blends the same gaps and values
    import tempfile
    from pathlib import Path
    from turnout_contact.contact_table import ContactTable
    with tempfile.TemporaryDirectory() as tmp:
        path = ContactTable.build(model, np.array([5.5, 5.55]), np.array([3.0, 3.1])).save(Path(tmp) / "table.npz")
        loaded = TableMode(model, ContactTable.load(path, model=model))
    for table_mode in (mode, loaded):
        for relative_motion in (True, False):
            table_mode.solve(s_m=5.52, y_mm=3.04, load_N=80e3, relative_motion=relative_motion, opposite_wheel=False)
            n += 1
    mode.solve(s_m=5.52, y_mm=3.04, load_N=60e3, opposite_wheel=True, **rolling)
    return n + 1


class _Recorder:
    """The ``accel.use_exports`` backend of ``record``: each kernel in its Python form, the
    argument kinds of its calls from Python noted (calls from another kernel are not)."""

    def __init__(self):
        self.kinds: dict = {}
        self.unsupported: set = set()
        self._depth = 0

    def wrap(self, key, func):
        import numba
        from numba.core.typing.typeof import Purpose

        def call(*args):
            if self._depth == 0:
                types = [numba.typeof(a, Purpose.argument) for a in args]
                kinds = [describe(t) for t in types]
                if any(k is None for k in kinds):
                    self.unsupported.add(f"{key}{tuple(types)}")
                elif kinds not in self.kinds.setdefault(key, []):
                    self.kinds[key].append(kinds)
            self._depth += 1
            try:
                return func(*args)
            finally:
                self._depth -= 1

        return call


def describe(t):
    """The argument kind ``aot_kernels`` checks for the numba type ``t``, or None (not exported)."""
    from numba.core import types
    from numba.np.numpy_support import as_dtype
    if isinstance(t, types.Array):
        return {"kind": "array", "dtype": as_dtype(t.dtype).str, "ndim": t.ndim, "layout": t.layout,
                "writeable": bool(t.mutable)}
    if isinstance(t, types.Boolean):
        return {"kind": "bool"}
    if isinstance(t, types.Integer):
        return {"kind": "int", "dtype": as_dtype(t).str}
    if isinstance(t, types.Float):
        return {"kind": "float", "dtype": as_dtype(t).str}
    if isinstance(t, types.BaseTuple) and not isinstance(t, types.BaseNamedTuple):
        items = [describe(x) for x in t.types]
        return None if any(i is None for i in items) else {"kind": "tuple", "items": items}
    if isinstance(t, (types.NoneType, types.Omitted)):
        return {"kind": "none"}
    return None


def numba_type(kind: dict):
    """The numba type of the argument kind ``kind`` (``describe``'s inverse)."""
    import numpy as np
    from numba.core import types
    from numba.np.numpy_support import from_dtype
    k = kind["kind"]
    if k == "array":
        return types.Array(from_dtype(np.dtype(kind["dtype"])), kind["ndim"], kind["layout"],
                           readonly=not kind["writeable"])
    if k in ("int", "float"):
        return from_dtype(np.dtype(kind["dtype"]))
    if k == "bool":
        return types.boolean
    if k == "none":
        return types.none
    if k == "tuple":
        return types.Tuple([numba_type(i) for i in kind["items"]])
    raise ValueError(f"unknown argument kind {k!r}")


def compile_module(recorded: dict, out_dir: Path) -> tuple[Path, dict]:
    """The AOT module of the ``record``ed kinds in ``out_dir``; returns its path and the manifest."""
    import importlib
    from numba.pycc import CC
    from turnout_contact import accel
    from turnout_contact.aot_kernels import MODULE
    for name in recorded["modules"]:      # every module the workload imported (kernels defined)
        importlib.import_module(name)
    cc = CC(MODULE)
    cc.output_dir = str(out_dir)
    cc.verbose = False
    exports = {}
    for i, (key, calls) in enumerate(sorted(recorded["kinds"].items())):
        for j, kinds in enumerate(calls):
            name = f"k{i}_{j}"
            cc.export(name, tuple(numba_type(k) for k in kinds))(accel.registry[key])
            exports.setdefault(key, []).append({"export": name, "args": kinds})
    cc.compile()
    path = out_dir / (MODULE + sysconfig.get_config_var("EXT_SUFFIX"))
    if not path.exists():
        raise RuntimeError(f"numba.pycc wrote no {path.name} in {out_dir}")
    strip = shutil.which("strip")
    if strip:       # the symbol tables are half the file; the exports are Python's, not the linker's
        subprocess.run([strip, "--strip-unneeded", str(path)], check=False, capture_output=True)
    return path, {"exports": exports}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("step", choices=("record", "compile"))
    ap.add_argument("package_root", type=Path)
    ap.add_argument("kinds", type=Path)
    ap.add_argument("out_dir", type=Path, nargs="?")
    ap.add_argument("--section-grid")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(args.package_root.resolve()))
    t0 = time.perf_counter()
    if args.step == "record":
        from turnout_contact import accel
        recorder = _Recorder()
        accel.use_exports(recorder)
        n = _workload(args.section_grid)
        modules = sorted(n for n in sys.modules if n.startswith("turnout_contact."))
        args.kinds.write_text(json.dumps({"kinds": recorder.kinds, "modules": modules,
                                          "unsupported": sorted(recorder.unsupported)}))
        print(json.dumps({"solves": n, "seconds": round(time.perf_counter() - t0, 1)}))
        return
    import numba
    import numpy
    from turnout_contact.aot_kernels import MANIFEST
    recorded = json.loads(args.kinds.read_text())
    args.out_dir.mkdir(parents=True, exist_ok=True)
    path, manifest = compile_module(recorded, args.out_dir)
    manifest.update(numba=numba.__version__, numpy=numpy.__version__, python=sys.version.split()[0],
                    ext_suffix=sysconfig.get_config_var("EXT_SUFFIX"), module=path.name,
                    not_exported=recorded["unsupported"])
    (args.out_dir / MANIFEST).write_text(json.dumps(manifest, indent=1))
    print(json.dumps({"kernels": len(manifest["exports"]), "exports": sum(map(len, manifest["exports"].values())),
                      "not_exported": recorded["unsupported"], "seconds": round(time.perf_counter() - t0, 1)}))


if __name__ == "__main__":
    main()
