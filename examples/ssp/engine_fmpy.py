"""Run an .ssp archive with fmpy's SSP master (fmpy.ssp.simulation.simulate_ssp).

fmpy ignores the ParameterBindings of the .ssd, so the bound .ssv is read here and
passed as `parameter_set`. Two details matter for it to arrive:
  * fmpy matches parameter names against the component path ("contact.pad_stiffness"),
    while an .ssv bound to a component names them relative to it ("pad_stiffness");
  * fmpy keeps .ssv values as strings and sets a Boolean as `value != 0.0`, which makes
    "false" true; the values are converted to Python types first.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import ssd_info  # noqa: E402

_TYPES = {"Real": float, "Integer": int, "Enumeration": int, "String": str,
          "Boolean": lambda v: str(v).strip().lower() in ("true", "1")}


def parameter_set(ssp: Path):
    """The archive's bound parameter sets as one fmpy ParameterSet with component-path names."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssv

    merged = ParameterSet(name="bound")
    for component, source in ssd_info.bindings(ssp).items():
        for p in read_ssv(str(ssp), resource=source).parameters:
            merged.parameters.append(Parameter(name=f"{component}.{p.name}", type=p.type,
                                               value=_TYPES[p.type](p.value)))
    return merged


def simulate(ssp: Path, stop: float | None = None, step: float | None = None) -> dict[str, np.ndarray]:
    """Columns 'time' and 'component.connector' for every output connector.

    fmpy stamps a row with the time the step started, but its values are the outputs
    after the step; 'time' here is the end of the step, as libcosim reports it.
    """
    from fmpy.ssp.simulation import simulate_ssp

    start, default_stop, default_step = ssd_info.default_experiment(ssp)
    stop = default_stop if stop is None else stop
    step = default_step if step is None else step
    res = simulate_ssp(str(ssp), start_time=start, stop_time=stop, step_size=step,
                       parameter_set=parameter_set(ssp))
    cols = {"time": np.asarray(res["time"], dtype=float) + step}
    for component, connector, _ in ssd_info.outputs(ssp):
        cols[f"{component}.{connector}"] = np.asarray(res[f"{component}.{connector}"], dtype=float)
    # fmpy adds float steps ("while time < stop"); drop a last row that rounding let past stop
    keep = cols["time"] <= stop + 0.5 * step
    return {k: v[keep] for k, v in cols.items()}


def main(argv=None) -> None:
    from results import write_csv

    ap = argparse.ArgumentParser(description="run an .ssp with fmpy; write the outputs as CSV")
    ap.add_argument("ssp", type=Path)
    ap.add_argument("--csv", type=Path, required=True)
    ap.add_argument("--stop", type=float)
    ap.add_argument("--step", type=float)
    args = ap.parse_args(argv)
    write_csv(args.csv, simulate(args.ssp, args.stop, args.step))


if __name__ == "__main__":
    main()

