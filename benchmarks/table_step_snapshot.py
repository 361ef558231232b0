#!/usr/bin/env python3
"""A snapshot of table steps between nodes, to check that speed work on the table's step leaves
its results alone.

    python benchmarks/table_step_snapshot.py            # compare against tests/data/table_step_snapshot.npz
    python benchmarks/table_step_snapshot.py --write    # (re)write the snapshot from this tree

Cases: a run over a few cells of the transfer zone (s 5.455 -> 5.63 m, y 0.62 -> 2.8 mm, a new
cell every few steps), loads 20 to 250 kN drawn with a fixed seed, both relative-motion modes,
on a lazy table (the FMU's default, its patch summaries tabulated as the steps reach them) and
on a table saved and loaded (ContactTable.load: every patch summary tabulated). The snapshot was
written by the rail-table step before the step was compiled (commit 2959589);
tests/test_table_rails.py compares them all. Rewrite it (``--write``) only when a change is
meant to change table results (say which and why in its commit).
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SNAPSHOT = ROOT / "tests" / "data" / "table_step_snapshot.npz"
RAILS = ("stock", "switch")
POINT = ("y_rail_mm", "z_rail_mm", "y_wheel_mm", "rolling_radius_mm", "contact_angle_rad", "penetration_mm",
         "x_offset_mm")
#: per solve: the switch share, approach and deflection (mm), then per rail its forces (N), highest
#: pressure (MPa), area (mm2) and dominant contact's POINT (0 where the rail does not touch)
FIELDS = ("share", "approach_mm", "deflection_mm") + tuple(
    f"{r}_{f}" for r in RAILS for f in ("normal_N", "vertical_N", "lateral_N", "max_pressure_MPa", "area_mm2") + POINT)
#: the loaded table's grid (m, mm): the run's cells
S_GRID = np.round(np.arange(5.45, 5.651, 0.05), 10)
Y_GRID = np.round(np.arange(0.5, 3.01, 0.1), 10)


def cases(n: int = 60, seed: int = 7):
    """(s m, y mm, load N) per step of the run."""
    q = np.random.default_rng(seed).uniform(20e3, 250e3, n)
    return [(5.455 + 0.003 * k, 0.62 + 0.037 * k, float(q[k])) for k in range(n)]


def row(sol) -> list[float]:
    out = [sol.switch_share, sol.approach_mm, sol.stock_deflection_mm]
    for r in RAILS:
        t = sol.rail_total(r)
        on = sol.on(r)
        out += [t.normal_N, t.vertical_N, t.lateral_N, max((c.max_pressure_MPa for c in on), default=0.0),
                sum(c.area_mm2 for c in on)]
        out += [float(getattr(t.dominant, f)) if t.dominant is not None else 0.0 for f in POINT]
    return out


def compute() -> dict:
    """``{"lazy": rows, "loaded": rows}``: every case, relative motion on then off, as arrays."""
    from turnout_contact import ContactModel
    from turnout_contact.contact_table import ContactTable
    model = ContactModel()
    K = model.foundation.point_stiffness_N_per_mm
    with tempfile.TemporaryDirectory() as tmp:
        path = ContactTable.build(model, S_GRID, Y_GRID).save(Path(tmp) / "table.npz")
        tables = {"lazy": model.tabulated(), "loaded": ContactTable.load(path, model=model)}
        return {name: np.array([row(t.solve(s, y, q, k)) for s, y, q in cases() for k in (K, None)])
                for name, t in tables.items()}


def differences(ref: dict, new: dict) -> dict:
    """Per table and field, the largest difference: forces per unit load, pressure and area relative."""
    loads = np.repeat([q for _, _, q in cases()], 2)
    out = {}
    for name in ref:
        a, b = ref[name], new[name]
        for i, f in enumerate(FIELDS):
            d = np.abs(a[:, i] - b[:, i])
            if f.endswith("_N"):
                d = d / loads
            elif f.endswith(("_MPa", "_mm2")):
                d = d / np.maximum(np.abs(a[:, i]), 1e-300)
            out[f"{name} {f}"] = float(d.max())
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true")
    args = ap.parse_args(argv)
    new = compute()
    if args.write:
        np.savez_compressed(SNAPSHOT, fields=np.array(FIELDS), **new)
        print(f"wrote {SNAPSHOT}")
        return 0
    with np.load(SNAPSHOT) as f:
        ref = {name: f[name] for name in new}
    for k, v in differences(ref, new).items():
        print(f"{k:40s} {v:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
