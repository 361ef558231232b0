#!/usr/bin/env python3
"""Build SwitchPanelContact.fmu (FMI 2.0 co-simulation) from fmu_src/.

    python build_fmu.py [--out DIR] [--solver-src DIR] [--bundle-dependencies] [--no-table]

Steps: stage the solver package and requirements.txt as resources, run pythonfmu's
FmuBuilder (the slave stays a pythonfmu Fmi2Slave), give the FMU the project's own
runtime (fmu_support/runtime_build.py: compiled with the system C compiler; the build
fails with the reason if there is none), complete modelDescription.xml (units, ranges,
InitialUnknowns, ...), add the byte code of the shipped Python files (fmu_support/byte_code.py:
a first instance then does not compile them), then validate with fmpy. Where numba is
installed, the solver's kernels are compiled ahead of time into the FMU (fmu_support/kernel_export.py,
cached by their sources in $XDG_CACHE_HOME/turnout-contact/fmu-kernels); else the FMU runs numpy.
With them, the default panel's whole contact table is built for solver_mode 1 (fmu_support/table_export.py:
about 35,000 nodes on all cores, cached in $XDG_CACHE_HOME/turnout-contact/fmu-tables; --no-table leaves
it out, the FMU then fills its tables along the run). Any validation finding fails the build
(exit status 1). --bundle-dependencies also puts the installed run-time packages into
resources/ (fmu_support/dependency_bundle.py): the FMU then needs only a CPython of the
build's minor version with its shared library.
"""
from __future__ import annotations

import argparse
import importlib.metadata as md
import shutil
import sys
import tempfile
import time
import tomllib
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent
FMU_SRC = ROOT / "fmu_src"
SLAVE_SCRIPT = FMU_SRC / "switch_panel_contact_fmu.py"
RUNTIME_PACKAGES = ("numpy", "scipy")   # what the FMU imports from the environment (pythonfmu is shipped)

sys.path.insert(0, str(FMU_SRC))
from fmu_support import (byte_code, dependency_bundle, doc_page, fmu_archive, kernel_export,  # noqa: E402
                         model_description, runtime_build, table_export)
from turnout_contact.contact_table import SHIPPED_TABLE_NAME  # noqa: E402


def _project_meta() -> dict:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    authors = ", ".join(a.get("name", "") for a in project.get("authors", []))
    return {"version": project["version"], "author": authors, "license": project["license"]["text"]}


def _stage(stage: Path, solver_src: Path, with_table: bool = True) -> list[Path]:
    """Files FmuBuilder copies into resources/: the solver package, requirements.txt, the
    section grid and (``with_table``) the default panel's contact table."""
    pkg = stage / "turnout_contact"
    shutil.copytree(solver_src, pkg, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info"))
    req = stage / "requirements.txt"
    req.write_text("".join(f"{p}=={md.version(p)}\n" for p in RUNTIME_PACKAGES))
    grid = _default_section_grid(stage)
    print(f"compiled kernels: {kernel_export.ship(pkg, solver_src, grid)}")
    if not with_table:
        return [pkg, req, grid]
    print(f"contact table: {table_export.ship(stage, solver_src)}", flush=True)
    table = stage / SHIPPED_TABLE_NAME
    return [pkg, req, grid] + ([table] if table.is_file() else [])


def _default_section_grid(stage: Path) -> Path:
    """The default panel's planing depths along s, for the exact solve (slave parameter
    section_grid); the nodes are independent, so two worker processes share them."""
    from concurrent.futures import ProcessPoolExecutor
    from turnout_contact import accel
    from turnout_contact.panel import cn60_18
    from turnout_contact.panel.section_grid import SHIPPED_NAME, SectionGrid
    # numpy: the sections are bit-identical on both paths (tests/test_planing_kernels.py), and a
    # cold numba JIT would compile in each worker for longer than the 0.5 s the grid takes
    accel.disable()
    t0 = time.perf_counter()
    panel = cn60_18()
    with ProcessPoolExecutor(max_workers=2) as pool:
        grid = SectionGrid.build(panel, map_=lambda f, xs: pool.map(f, xs, chunksize=64))
    path = stage / SHIPPED_NAME
    grid.save(path)
    print(f"section grid: {grid.s.size} planing depths of {panel.name} in {time.perf_counter() - t0:.1f} s")
    return path


def _build_with_pythonfmu(out_dir: Path, project_files, doc_dir: Path) -> Path:
    from pythonfmu import FmuBuilder
    return Path(FmuBuilder.build_FMU(SLAVE_SCRIPT, dest=out_dir, project_files=project_files,
                                     documentation_folder=doc_dir, canGetAndSetFMUstate=True,
                                     canSerializeFMUstate=True))


def build(out_dir: Path, solver_src: Path, bundle_dependencies: bool = False, with_table: bool = True) -> Path:
    import switch_panel_contact_fmu as slave
    model_id = slave.SwitchPanelContact.__name__
    meta = _project_meta()
    out_dir.mkdir(parents=True, exist_ok=True)
    rt = runtime_build.python_runtime()      # fails early, with the reason, where the FMU cannot run
    with tempfile.TemporaryDirectory(prefix="build_fmu_") as tmp:
        work = Path(tmp)
        doc_dir = work / "doc"
        doc_dir.mkdir()
        page_meta = {"MODEL": model_id, "VERSION": meta["version"], "DESCRIPTION": slave.SwitchPanelContact.description,
                     "LICENSE": meta["license"], "PYTHON": rt.version, "LIBPYTHON": rt.libpython,
                     "PYTHON_EXE": rt.executable, "ENV_LIBPYTHON": runtime_build.ENV_LIBPYTHON,
                     "ENV_PYTHON": runtime_build.ENV_PYTHON}
        (doc_dir / "index.html").write_text(doc_page.render(slave.VARIABLES, page_meta), encoding="utf-8")

        stage = work / "stage"
        stage.mkdir()
        fmu = _build_with_pythonfmu(out_dir, _stage(stage, solver_src, with_table), doc_dir)
        try:
            runtime_build.install_runtime(fmu)
        except RuntimeError as e:
            fmu.unlink()
            raise SystemExit(f"ERROR: the FMU's runtime cannot be built: {e}")
        print(f"runtime compiled: Python {rt.version} ({rt.libpython}, {rt.executable})")

        with zipfile.ZipFile(fmu) as z:
            xml = z.read("modelDescription.xml")
            # pythonfmu stores the project files as they are; the table (float arrays) deflates to 2/3
            tables = {n: z.read(n) for n in z.namelist() if n == f"resources/{SHIPPED_TABLE_NAME}"}
        fmu_archive.rewrite(fmu, {"modelDescription.xml": model_description.postprocess(
            xml, slave.VARIABLES, {"version": meta["version"], "author": meta["author"], "license": meta["license"]}),
            **byte_code.compiled_members(fmu), **tables})   # before the dependency bundle, which brings its own
        if bundle_dependencies:
            names, size = dependency_bundle.bundle(fmu, RUNTIME_PACKAGES)
            print(f"bundled {', '.join(names)} into {dependency_bundle.folder()}/ ({size / 1e6:.0f} MB unpacked): "
                  f"for CPython {rt.version} on {runtime_build.PLATFORM} only (binary wheels are per minor version)")

    problems = _validate(fmu)
    if problems:
        bad = fmu.with_suffix(".invalid.fmu")
        fmu.replace(bad)
        print(f"ERROR: fmpy validation found {len(problems)} problem(s) in {bad}:", file=sys.stderr)
        for p in problems:
            print(f"  - {p}", file=sys.stderr)
        raise SystemExit(1)
    print(f"fmpy validation: no problems\nbuilt {fmu} ({fmu.stat().st_size / 1e6:.1f} MB)")
    return fmu


def _validate(fmu: Path) -> list[str]:
    from fmpy.validation import validate_fmu
    return list(validate_fmu(str(fmu)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "dist", help="output folder (default: dist/)")
    ap.add_argument("--solver-src", type=Path, default=FMU_SRC / "turnout_contact",
                    help="solver package folder to ship (development use)")
    ap.add_argument("--bundle-dependencies", action="store_true",
                    help=f"ship {' and '.join(RUNTIME_PACKAGES)} (as installed here) inside the FMU, for this "
                         "Python minor version")
    ap.add_argument("--no-table", action="store_true",
                    help="leave out the default panel's contact table (solver_mode 1 then fills its tables along "
                         "the run: slower first steps; a faster cold build)")
    args = ap.parse_args(argv)
    build(args.out.resolve(), args.solver_src.resolve(), args.bundle_dependencies, not args.no_table)


if __name__ == "__main__":
    main()
