"""Run an .ssp archive with libcosim (C++ master) through libcosimpy.

libcosim reads the .ssd itself, ParameterBindings included. Its clock is integer
nanoseconds, so the step is converted once and the run is a whole number of steps.
Values are read after each step with a last-value observer.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import ssd_info  # noqa: E402

NS_PER_S = 1_000_000_000


def _reader(execution, observer, slave: int, names: list[str]):
    """A function returning the named variables' current values (in `names` order)."""
    from libcosimpy.CosimEnums import CosimVariableType

    by_name = {v.name.decode(): v for v in execution.slave_variables(slave)}
    missing = [n for n in names if n not in by_name]
    if missing:
        raise KeyError(f"slave {slave} has no variables {missing}")
    getters = {CosimVariableType.REAL.value: observer.last_real_values,
               CosimVariableType.INTEGER.value: observer.last_integer_values,
               CosimVariableType.BOOLEAN.value: observer.last_boolean_values}
    groups = {}
    for i, n in enumerate(names):
        groups.setdefault(by_name[n].type, []).append((i, by_name[n].reference))

    def read():
        out = [0.0] * len(names)
        for vtype, items in groups.items():
            values = getters[vtype](slave, [ref for _, ref in items])
            for (i, _), value in zip(items, values):
                out[i] = float(value)
        return out

    return read


def open_execution(ssp: Path, step: float):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)  # its debug log narrates every FMI call
    return CosimExecution.from_ssp_file(str(ssp), step_size=round(step * NS_PER_S))


def simulate(ssp: Path, stop: float | None = None, step: float | None = None,
             extra: dict[str, list[str]] | None = None) -> dict[str, np.ndarray]:
    """Columns 'time' and 'component.connector' for every output connector.

    `extra` names further variables to record ({component: [names]}), e.g. parameters
    to show that a binding reached the FMU.
    """
    from libcosimpy.CosimObserver import CosimObserver

    start, default_stop, default_step = ssd_info.default_experiment(ssp)
    stop = default_stop if stop is None else stop
    step = default_step if step is None else step
    step_ns = round(step * NS_PER_S)
    n_steps = round((stop - start) * NS_PER_S) // step_ns

    execution = open_execution(ssp, step)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    index = {info.name.decode(): info.index for info in execution.slave_infos()}

    wanted: dict[str, list[str]] = {}
    for component, connector, _ in ssd_info.outputs(ssp):
        wanted.setdefault(component, []).append(connector)
    for component, names in (extra or {}).items():
        wanted.setdefault(component, []).extend(names)
    readers = [(c, names, _reader(execution, observer, index[c], names)) for c, names in wanted.items()]

    times, rows = [], []
    for k in range(1, n_steps + 1):
        if not execution.step():
            raise RuntimeError(f"libcosim step {k} (t = {k * step_ns / NS_PER_S:g} s) failed")
        times.append(start + k * step_ns / NS_PER_S)
        rows.append([v for _, _, read in readers for v in read()])
    keys = [f"{c}.{n}" for c, names, _ in readers for n in names]
    data = np.array(rows, dtype=float).reshape(len(rows), len(keys))
    cols = {"time": np.array(times)}
    cols.update({key: data[:, j] for j, key in enumerate(keys)})
    return cols


def main(argv=None) -> None:
    from results import write_csv

    ap = argparse.ArgumentParser(description="run an .ssp with libcosim; write the outputs as CSV")
    ap.add_argument("ssp", type=Path)
    ap.add_argument("--csv", type=Path, required=True)
    ap.add_argument("--stop", type=float)
    ap.add_argument("--step", type=float)
    ap.add_argument("--record", action="append", default=[],
                    help="also record COMPONENT.VARIABLE (e.g. contact.relative_motion)")
    args = ap.parse_args(argv)
    extra = {}
    for item in args.record:
        component, name = item.split(".", 1)
        extra.setdefault(component, []).append(name)
    write_csv(args.csv, simulate(args.ssp, args.stop, args.step, extra))


if __name__ == "__main__":
    main()
