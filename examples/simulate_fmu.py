"""The main job on the built-in defaults: build the FMU, simulate it with fmpy, print and plot.

    python examples/simulate_fmu.py [--out out/] [--no-plot]

A wheelset runs through the switch panel of the CN60-1100-1:18 turnout (LMA
wheel, 80 kN) from s = 4.8 m to 6.8 m while its lateral displacement sweeps
from 0 to 9 mm and back, once with the stock/switch rail relative motion
considered and once ignored. Prints a table along the panel and writes the
results (CSV) and a plot (PNG) of switch share, forces and contact positions.
"""
from __future__ import annotations

import argparse
import csv
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUTPUTS = ["contact_state", "switch_share", "stock_vertical_force", "switch_vertical_force",
           "stock_lateral_force", "switch_lateral_force", "stock_contact_y", "switch_contact_y",
           "stock_max_pressure", "switch_max_pressure", "stock_rail_deflection", "wheelset_roll"]
STATES = {0: "none", 1: "stock", 2: "both", 3: "switch"}


def build_fmu(out: Path) -> Path:
    """Build SwitchPanelContact.fmu with build_fmu.py (in a fresh process, as a user would)."""
    subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--out", str(out)], check=True)
    return out / "SwitchPanelContact.fmu"


def input_signal(n: int = 201, duration: float = 2.0):
    """Section position 4.8 -> 6.8 m at 1 m/s, lateral displacement 0 -> 9 -> 0 mm, 80 kN."""
    t = np.linspace(0.0, duration, n)
    s = 4.8 + 1.0 * t
    y = 0.009 * np.sin(math.pi * t / duration)
    q = np.full_like(t, 80e3)
    sig = np.zeros(n, dtype=[("time", float), ("section_position", float),
                             ("lateral_displacement", float), ("wheel_load", float), ("yaw_angle", float)])
    sig["time"], sig["section_position"], sig["lateral_displacement"], sig["wheel_load"] = t, s, y, q
    return sig


def simulate(fmu: Path, signal, relative_motion: bool):
    import fmpy
    dt = float(signal["time"][1] - signal["time"][0])
    return fmpy.simulate_fmu(str(fmu), input=signal, output=OUTPUTS + ["section_position", "lateral_displacement"],
                             start_values={"relative_motion": relative_motion}, step_size=dt,
                             output_interval=dt, stop_time=float(signal["time"][-1]))


def write_csv(path: Path, runs: dict) -> None:
    names = runs[True].dtype.names
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["relative_motion"] + list(names))
        for mode, res in runs.items():
            for row in res:
                w.writerow([int(mode)] + [float(v) for v in row])


def print_summary(runs: dict) -> None:
    on, off = runs[True], runs[False]
    print(f"\n{'s m':>6s} {'y mm':>6s} | {'considered':^27s} | {'ignored':^27s}")
    print(f"{'':6s} {'':6s} | {'state':>7s} {'share':>6s} {'p_st MPa':>8s} | {'state':>7s} {'share':>6s} {'p_st MPa':>8s}")
    for k in range(0, len(on), 10):
        a, b = on[k], off[k]
        print(f"{a['section_position']:6.2f} {a['lateral_displacement'] * 1e3:6.2f} | "
              f"{STATES[int(a['contact_state'])]:>7s} {a['switch_share']:6.3f} {a['stock_max_pressure'] / 1e6:8.0f} | "
              f"{STATES[int(b['contact_state'])]:>7s} {b['switch_share']:6.3f} {b['stock_max_pressure'] / 1e6:8.0f}")
    for mode, res in runs.items():
        both = res["contact_state"] == 2
        span = res["section_position"][both]
        label = "considered" if mode else "ignored"
        if span.size:
            print(f"relative motion {label}: two-point contact over s = {span.min():.2f} .. {span.max():.2f} m "
                  f"({both.mean() * 100:.0f} % of the run)")
        else:
            print(f"relative motion {label}: no two-point contact on this run")


def plot(path: Path, runs: dict) -> None:
    from turnout_contact.figures.fmu_run import plot_fmu_run
    plot_fmu_run(path, runs, "SwitchPanelContact.fmu simulated with fmpy: CN60-1100-1:18 switch panel, "
                             "LMA wheel, 80 kN")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "out", help="output folder (default: out/)")
    ap.add_argument("--no-plot", action="store_true", help="skip the PNG (no matplotlib needed)")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    fmu = build_fmu(args.out)
    signal = input_signal()
    runs = {mode: simulate(fmu, signal, mode) for mode in (True, False)}
    print_summary(runs)
    write_csv(args.out / "fmu_run.csv", runs)
    print(f"\nwrote {args.out / 'fmu_run.csv'}")
    if not args.no_plot:
        plot(args.out / "fmu_run.png", runs)
        print(f"wrote {args.out / 'fmu_run.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
