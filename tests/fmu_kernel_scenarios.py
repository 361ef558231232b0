"""Scenarios of the FMU's ahead-of-time compiled kernels, run in fresh processes
(tests/test_fmu_compiled_kernels.py, through fmu_util.run_fresh)."""
from __future__ import annotations

import sys

from fmu_scenarios import Driver, unzip


def _fmu_accel():
    """The FMU's own ``accel`` module (its private package, fmu_support/fmi2_runtime.py)."""
    names = [n for n in sys.modules if n.endswith(".turnout_contact.accel")]
    assert len(names) == 1, names
    return sys.modules[names[0]]


def moving_run(fmu: str, steps: int, runs, cases=({"solver_mode": 0}, {"solver_mode": 1})):
    """The FMU with each parameter set of ``cases`` (both solver modes by default) on wheelsets
    running along the panel, ``runs`` of (start s, advance per step) (a new section_position
    every step, y drifting 2 -> 6 mm; yaw on every 5th step, rolling on the second half, so
    that the opposite wheel is solved there): every output of every step (rows by
    ``"<case index> <start> <advance>"``), the log, and the kernels' calls (in all and by case)."""
    from collections import Counter
    unzipped = unzip(fmu)
    rows, log, case_calls, before = {}, [], [], Counter()
    for i, params in enumerate(cases):
        for start, ds in runs:
            d = Driver(unzipped, f"case{i}")
            d.set(**params)
            d.init(section_position=start, lateral_displacement=0.002, wheel_load=80e3)
            out = []
            for k in range(steps):
                status = d.step(1e-3, section_position=start + ds * (k + 1),
                                lateral_displacement=0.002 + 0.004 * k / steps, yaw_angle=2e-3 if k % 5 == 4 else 0.0,
                                forward_speed=20.0 if 2 * k >= steps else 0.0)
                assert status == 0, (params, k, status, d.log[-3:])
                values = d.outputs()
                outputs = list(values)
                out.append([float(v) for v in values.values()])
            d.close()
            rows[f"{i} {start} {ds}"] = out
            log += [m for _, _, m in d.log]
        compiled = _fmu_accel().ahead_of_time()
        if compiled is not None:
            case_calls.append(dict(compiled.calls - before))
            before = Counter(compiled.calls)
    return {"outputs": outputs, "rows": rows, "numba_imported": "numba" in sys.modules,
            "compiled": None if compiled is None else {"exported": sorted(compiled.exported()),
                                                       "calls": dict(compiled.calls),
                                                       "fallbacks": dict(compiled.fallbacks),
                                                       "by_case": case_calls},
            "log": log}


def mismatched_arguments(fmu: str):
    """The FMU's compiled ``load_sharing_kernels.share`` (imported from the FMU's resources, numba
    blocked) called with the arguments of a real solve, then with arguments of other kinds: the
    results, which call ran the compiled export, and the raw export given a strided array."""
    import importlib
    import json
    import os
    import warnings

    import numpy as np
    sys.modules["numba"] = None          # the FMU's kernels run without numba
    resources = os.path.join(unzip(fmu), "resources")
    sys.path.insert(0, resources)
    from turnout_contact import accel, aot_kernels
    assert accel.use_ahead_of_time() is None
    from turnout_contact import load_sharing_kernels as S
    from turnout_contact.model import ContactModel
    seen = []
    compiled_share = S.share

    def recording(*args):
        seen.append(args)
        return compiled_share(*args)

    S.share = recording
    ContactModel(cache_size=4).solve(s_m=5.6, y_mm=4.0, load_N=80e3, opposite_wheel=False)
    S.share = compiled_share
    load, K, rel_tol, info, a, f, out = seen[-1]      # (the first calls ask for the laws' tables)

    def share(*args):
        out = args[-1].copy()       # share writes into out
        return list(compiled_share(*args[:-1], out)), out.tolist()

    args = [load, K, rel_tol, info, a, f, out]
    i = 3                                   # the laws' parameters, read through a strided view
    strided = np.full((info.shape[0], 2 * info.shape[1]), 1e3)
    strided[:, ::2] = info
    strided = strided[:, ::2]
    kinds = {"strided": args[:i] + [strided] + args[i + 1:],
             "float32": args[:i] + [args[i].astype(np.float32)] + args[i + 1:],
             "int load": [int(load)] + args[1:]}
    counters = accel.ahead_of_time()
    results = {"same": share(*args)}
    calls_after_same = counters.calls["load_sharing_kernels:share"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for name, args in kinds.items():
            results[name] = share(*args)
    manifest = json.load(open(os.path.join(resources, "turnout_contact", aot_kernels.MANIFEST)))
    export = manifest["exports"]["load_sharing_kernels:share"][0]["export"]
    raw = getattr(importlib.import_module("turnout_contact." + aot_kernels.MODULE), export)
    o = out.copy()
    raw_strided = list(raw(*kinds["strided"][:-1], o)), o.tolist()
    # the same module on another CPython: refused before it is loaded
    manifest["ext_suffix"], manifest["python"] = ".cpython-399-x86_64-linux-gnu.so", "3.99.0"
    with open(os.path.join(resources, "turnout_contact", aot_kernels.MANIFEST), "w") as fh:
        json.dump(manifest, fh)
    try:
        aot_kernels.load()
        refused = None
    except aot_kernels.Unavailable as e:
        refused = str(e)
    return {"results": results, "raw_strided": raw_strided, "strided_size": int(strided.size), "calls_after_same": calls_after_same,
            "calls": counters.calls["load_sharing_kernels:share"], "fallbacks": dict(counters.fallbacks),
            "warnings": [str(w.message) for w in caught], "refused": refused}


def fallback_in_two_instances(fmu: str):
    """The FMU with its manifest edited so that no call fits ``load_sharing_kernels.share``'s
    export (its first argument, the load, declared float32): instance ``a`` steps 3 times, is
    reset and steps twice more, ``b`` steps 3 times in between. Step statuses, every log record
    of each instance, the last outputs, the fallback counts."""
    import json
    import os
    from turnout_contact.aot_kernels import MANIFEST
    unzipped = unzip(fmu)
    path = os.path.join(unzipped, "resources", "turnout_contact", MANIFEST)
    with open(path) as f:
        manifest = json.load(f)
    for export in manifest["exports"]["load_sharing_kernels:share"]:
        export["args"][0] = {"kind": "float", "dtype": "<f4"}
    with open(path, "w") as f:
        json.dump(manifest, f)
    a, b = Driver(unzipped, "a"), Driver(unzipped, "b")
    statuses = {"a": [], "b": []}
    inputs = dict(section_position=5.8, lateral_displacement=0.003, wheel_load=80e3)

    def steps(name, d, n):
        d.init(**inputs)
        statuses[name] += [d.step(1e-3, **inputs) for _ in range(n)]

    steps("a", a, 3)
    steps("b", b, 3)
    a.fmu.reset()
    steps("a", a, 2)
    outputs = {name: [float(v) for v in d.outputs().values()] for name, d in (("a", a), ("b", b))}
    a.close()
    b.close()
    return {"statuses": statuses, "logs": {"a": a.log, "b": b.log}, "outputs": outputs,
            "fallbacks": dict(_fmu_accel().ahead_of_time().fallbacks)}


if __name__ == "__main__":
    import json
    func = globals()[sys.argv[1]]
    result = func(**json.loads(sys.argv[2]))
    sys.stdout.write("\n@@RESULT@@" + json.dumps(result) + "\n")
