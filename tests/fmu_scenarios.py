"""FMU scenarios run in fresh Python processes by the FMU tests (see fmu_util.run_fresh).

Fresh processes because pythonfmu imports the slave and the solver by module name:
a second FMU (or the library itself) in the same process would reuse cached modules.
Every function takes and returns JSON-able values.
"""
from __future__ import annotations

import math
import sys

INPUTS = ("lateral_displacement", "section_position", "wheel_load", "yaw_angle")


def sweep(n: int = 60, y_max: float = 0.012, s0: float = 5.2, s1: float = 6.4, load: float = 80e3):
    """Input rows (t, y, s, Q): lateral sweep 0 -> y_max while s runs s0 -> s1."""
    return [(k / n, y_max * k / n, s0 + (s1 - s0) * k / n, load) for k in range(n + 1)]


# -- fmpy's simulate_fmu ------------------------------------------------------------------
def simulate(fmu: str, rows, outputs, start_values=None):
    """simulate_fmu with an input signal; returns {name: [values]} incl. the applied inputs."""
    import numpy as np
    import fmpy
    dtype = [("time", float), ("lateral_displacement", float), ("section_position", float), ("wheel_load", float)]
    signal = np.array([tuple(r) for r in rows], dtype=dtype)
    dt = rows[1][0] - rows[0][0]
    names = list(INPUTS) + [o for o in outputs if o not in INPUTS]
    res = fmpy.simulate_fmu(fmu, input=signal, output=names, start_values=start_values or {},
                            output_interval=dt, stop_time=rows[-1][0])
    return {name: [float(x) for x in res[name]] for name in ["time"] + names}


def section_grid_runs(fmu: str, rows, outputs):
    """simulate() with the slave parameter section_grid on and off, in one process."""
    return {str(flag): simulate(fmu, rows, outputs, {"section_grid": flag}) for flag in (True, False)}


# -- direct library solve ----------------------------------------------------------------
def reference(solver_parent: str, points, params=None, section_grid=None):
    """ContactModel.solve at SI points (y, s, Q, yaw), converted to FMU outputs (SI); with the
    FMU's shipped ``section_grid`` (a file) where the FMU uses it (its default panel)."""
    sys.path.insert(0, solver_parent)
    from turnout_contact.model import ContactModel
    p = dict(pad_stiffness=25e6, fastener_spacing=0.6, rail_youngs_modulus=206e9, rail_second_moment=3.217e-5,
             wheel_radius=0.43, back_to_back=1.353, track_gauge=1.435, gauge_height=0.016, relative_motion=True)
    p.update(params or {})
    model = ContactModel(panel="cn60_18", wheel="lma", back_to_back_mm=p["back_to_back"] * 1e3,
                         wheel_radius_mm=p["wheel_radius"] * 1e3, gauge_mm=p["track_gauge"] * 1e3,
                         gauge_height_mm=p["gauge_height"] * 1e3,
                         pad_stiffness_N_per_mm=p["pad_stiffness"] / 1e3,
                         fastener_spacing_mm=p["fastener_spacing"] * 1e3,
                         rail_E_MPa=p["rail_youngs_modulus"] / 1e6, rail_I_mm4=p["rail_second_moment"] * 1e12,
                         flange_back_y_mm=p["flange_back_position"] * 1e3 if p.get("flange_back_position") else None,
                         normal_model=p.get("normal_model", "analyn"),
                         section_grid=library_section_grid(section_grid, p))
    out = []
    for y, s, q, yaw in points:
        sol = model.solve(s_m=s, y_mm=y * 1e3, load_N=q, yaw_mrad=yaw * 1e3, relative_motion=p["relative_motion"])
        row = {"contact_state": {"none": 0, "stock": 1, "both": 2, "switch": 3}[sol.state],
               "switch_share": sol.switch_share, "stock_rail_deflection": sol.stock_deflection_mm / 1e3,
               "wheel_approach": sol.approach_mm / 1e3, "wheelset_roll": sol.roll_rad}
        for rail in ("stock", "switch"):
            t = sol.rail_total(rail)
            row.update({f"{rail}_normal_force": t.normal_N, f"{rail}_vertical_force": t.vertical_N,
                        f"{rail}_lateral_force": t.lateral_N})
            d = t.dominant
            for key, attr, f in (("contact_y", "y_rail_mm", 1e-3), ("contact_z", "z_rail_mm", 1e-3),
                                 ("contact_wheel_y", "y_wheel_mm", 1e-3),
                                 ("rolling_radius", "rolling_radius_mm", 1e-3),
                                 ("contact_angle", "contact_angle_rad", 1.0)):
                row[f"{rail}_{key}"] = 0.0 if d is None else getattr(d, attr) * f
            on_rail = [c for c in sol.contacts if c.rail == rail]
            row[f"{rail}_max_pressure"] = max([c.max_pressure_MPa for c in on_rail] + [0.0]) * 1e6
            row[f"{rail}_contact_area"] = sum(c.area_mm2 for c in on_rail) * 1e-6
            row[f"{rail}_in_contact"] = bool(on_rail)
        # static solve (forward_speed 0): no tangential forces; the rail force is the normal part
        for rail in ("stock", "switch"):
            for key in ("tangential_force_long", "tangential_force_lat", "spin_moment"):
                row[f"{rail}_{key}"] = 0.0
        row["rail_force_x"] = 0.0
        row["rail_force_y"] = row["stock_lateral_force"] + row["switch_lateral_force"]
        row["rail_force_z"] = row["stock_vertical_force"] + row["switch_vertical_force"]
        # the opposite wheel's creep outputs: 0 in the static solve
        for key in ("tangential_force_long", "tangential_force_lat", "spin_moment", "rail_force_x",
                    "rail_force_y", "rail_force_z"):
            row[f"opposite_{key}"] = 0.0
        for key, mm in (("opposite_rolling_radius", sol.opposite_rolling_radius_mm),
                        ("rolling_radius_difference", sol.rolling_radius_difference_mm)):
            row[key] = mm * 1e-3 if math.isfinite(mm) else 0.0
        out.append({k: float(v) for k, v in row.items()})
    return out


def library_section_grid(path, params):
    """The grid the FMU's exact mode uses with these parameters, or None (the slave's rule:
    solver_mode 0, parameter section_grid on, the panel the grid was built for)."""
    from turnout_contact.panel import cn60_18
    from turnout_contact.panel.section_grid import SectionGrid
    if path is None or not params.get("section_grid", True) or params.get("solver_mode", 0) != 0:
        return None
    grid = SectionGrid.load(path)
    cant = params.get("rail_cant")
    panel = cn60_18() if cant is None or abs(cant - 1 / 40) <= 1e-15 else cn60_18(cant=cant)
    return grid if grid.panel_fingerprint == panel.design_fingerprint() else None


# -- low-level driving with fmpy.fmi2 ----------------------------------------------------
class Driver:
    """One FMU instance driven call by call; collects the log messages."""

    def __init__(self, unzipdir: str, name: str = "inst", logging_on: bool = True):
        from fmpy import read_model_description
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
        self.md = read_model_description(unzipdir)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.log = []

        def logger(env, inst, status, category, message):
            self.log.append((int(status), (category or b"").decode(), (message or b"").decode()))

        self._cb = fmi2CallbackFunctions()
        self._cb.logger = fmi2CallbackLoggerTYPE(logger)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self._cb, loggingOn=logging_on)
        self.t = 0.0

    def vr(self, name):
        return self.vars[name].valueReference

    def set(self, **values):
        for name, v in values.items():
            kind = self.vars[name].type
            getattr(self.fmu, f"set{kind}")([self.vr(name)], [v])

    def get(self, *names):
        out = {}
        for name in names:
            kind = self.vars[name].type
            value = getattr(self.fmu, f"get{kind}")([self.vr(name)])[0]
            out[name] = value.decode() if isinstance(value, bytes) else value
        return out

    def all_values(self):
        return self.get(*self.vars)

    def outputs(self):
        return self.get(*[n for n, v in self.vars.items() if v.causality == "output"])

    def init(self, **values):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.set(**values)
        self.fmu.exitInitializationMode()
        self.t = 0.0

    def step(self, h=0.01, **inputs):
        """doStep; returns the status (0 ok, 2 discard, ...)."""
        from fmpy.fmi1 import FMICallException
        self.set(**inputs)
        try:
            self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
            status = 0
        except FMICallException as e:
            status = e.status
        self.t += h
        return status

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def unzip(fmu: str) -> str:
    from fmpy import extract
    return extract(fmu)


def bad_inputs(fmu: str):
    """NaN, infinite, negative load, no-equilibrium displacement; each followed by a valid step."""
    d = Driver(unzip(fmu))
    d.init(lateral_displacement=0.003, section_position=5.8, wheel_load=80e3)
    good = {"lateral_displacement": 0.003, "section_position": 5.8, "wheel_load": 80e3}
    result = {"first": d.step(**good), "first_outputs": d.outputs(), "cases": []}
    for name, value in (("lateral_displacement", math.nan), ("section_position", math.inf),
                        ("wheel_load", -1.0), ("lateral_displacement", 0.1)):
        n_log = len(d.log)
        bad = dict(good, **{name: value})
        status = d.step(**bad)
        after = d.step(**good)
        result["cases"].append({"name": name, "value": value, "status": status, "log": d.log[n_log:],
                                "after": after, "after_outputs": d.outputs()})
    d.close()
    return result


def quiet_errors(fmu: str):
    """Logging off (as many tools instantiate): errors must still reach the host."""
    d = Driver(unzip(fmu), logging_on=False)
    d.init()
    status = d.step(lateral_displacement=math.nan)
    d.close()
    return {"status": status, "log": d.log}


def tunable_change(fmu: str, params: dict, point):
    """Tunable parameters changed between steps: the model is rebuilt with them."""
    d = Driver(unzip(fmu))
    d.init()
    inputs = dict(zip(INPUTS, point))
    d.step(**inputs)
    before = d.outputs()
    d.set(**params)
    status = d.step(**inputs)
    after = d.outputs()
    d.close()
    return {"before": before, "after": after, "status": status}


def bad_parameters(fmu: str):
    """A parameter the model cannot be built from: logged at initialisation, steps discarded."""
    from fmpy.fmi1 import FMICallException
    unz = unzip(fmu)
    out = []
    for name, value in (("pad_stiffness", -1.0), ("panel", "no_such_panel"), ("wheel_radius", 0.1),
                        ("normal_model", "kalker")):
        d = Driver(unz, name)
        d.fmu.setupExperiment(startTime=0.0)
        d.fmu.enterInitializationMode()
        d.set(**{name: value})
        try:
            d.fmu.exitInitializationMode()
            init = 0
        except FMICallException as e:
            init = e.status
        out.append({"name": name, "value": value, "init": init, "status": d.step(), "log": d.log})
        d.close()
    return out


def make_table(solver_parent: str, path: str, s_grid, y_grid, model=None):
    """A contact table built ahead with the library (as `turnout-contact table` does)."""
    sys.path.insert(0, solver_parent)
    from turnout_contact.model import ContactModel
    from turnout_contact.contact_table import ContactTable
    table = ContactTable.build(ContactModel(**(model or {})), s_grid, y_grid)
    return {"path": str(table.save(path))}


def table_file_init(fmu: str, table_file: str):
    """solver_mode 1 with a table file: the status of exitInitializationMode and the log."""
    from fmpy.fmi1 import FMICallException
    d = Driver(unzip(fmu))
    d.fmu.setupExperiment(startTime=0.0)
    d.fmu.enterInitializationMode()
    d.set(solver_mode=1, table_file=table_file)
    try:
        d.fmu.exitInitializationMode()
        init = 0
    except FMICallException as e:
        init = e.status
    step = d.step()
    d.close()
    return {"init": init, "step": step, "log": d.log}


def table_file_run(fmu: str, table_file: str, points):
    """solver_mode 1 from a table file; also a point outside the table and one with yaw."""
    d = Driver(unzip(fmu))
    d.init(solver_mode=1, table_file=table_file)
    out = []
    for y, s, q, yaw in points:
        status = d.step(lateral_displacement=y, section_position=s, wheel_load=q, yaw_angle=yaw)
        out.append(dict(d.outputs(), status=status))
    d.close()
    return {"rows": out, "log": d.log}


def two_instances(fmu: str, params_a: dict, params_b: dict, points):
    """Two instances, different parameters, stepped interleaved at the same inputs."""
    unz = unzip(fmu)
    a, b = Driver(unz, "a"), Driver(unz, "b")
    a.init(**params_a)
    b.init(**params_b)
    ra, rb = [], []
    for y, s, q, yaw in points:
        inputs = dict(lateral_displacement=y, section_position=s, wheel_load=q, yaw_angle=yaw)
        assert a.step(**inputs) == 0 and b.step(**inputs) == 0
        ra.append(a.outputs())
        rb.append(b.outputs())
    a.close()
    b.close()
    return {"a": ra, "b": rb}


def reset_scenario(fmu: str, params_b: dict, point):
    """Steps with defaults, reset, re-initialise with params_b; vs a fresh instance with params_b."""
    unz = unzip(fmu)
    inputs = dict(zip(INPUTS, point))
    d = Driver(unz, "r")
    d.init(section_position=-0.5)           # before the tip: warning once
    d.step(**dict(inputs, section_position=-0.5))
    warn_before = [m for m in d.log if m[0] == 1]
    d.fmu.reset()
    n_log = len(d.log)
    after_reset_defaults = d.all_values()
    d.init(**params_b)
    d.step(**inputs)
    out_reset = d.outputs()
    d.step(**dict(inputs, section_position=-0.5))
    warn_after = [m for m in d.log[n_log:] if m[0] == 1]
    d.close()
    f = Driver(unz, "fresh")
    fresh_defaults = f.all_values()
    f.init(**params_b)
    f.step(**inputs)
    out_fresh = f.outputs()
    f.close()
    return {"reset": out_reset, "fresh": out_fresh, "warn_before": warn_before, "warn_after": warn_after,
            "after_reset_defaults": after_reset_defaults, "fresh_defaults": fresh_defaults}


def same_arrays_across_reset(fmu: str, runs):
    """As hosts call: one array of every Real input set and one of every Real output got each step,
    the same arrays throughout; a run, fmi2Reset, another run (solver_mode 1, the table), against a
    fresh instance given the second run. ``runs``: two lists of steps, each the Real inputs."""
    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave
    unz = unzip(fmu)
    md = read_model_description(unz)
    reals = [v for v in md.modelVariables if v.type == "Real"]
    vin = [v.valueReference for v in reals if v.causality == "input"]
    vout = [v.valueReference for v in reals if v.causality == "output"]
    mode = [v.valueReference for v in md.modelVariables if v.name == "solver_mode"]

    def new(name):
        f = FMU2Slave(guid=md.guid, unzipDirectory=unz, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=name)
        f.instantiate()
        return f

    def run(f, steps):
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.setInteger(mode, [1])
        f.exitInitializationMode()
        rows = []
        for k, u in enumerate(steps):
            f.setReal(vin, u)
            f.doStep(currentCommunicationPoint=0.01 * k, communicationStepSize=0.01)
            rows.append(f.getReal(vout))
        return rows

    a = new("reset")
    first = run(a, runs[0])
    a.reset()
    out = {"first": first, "after_reset": a.getReal(vout), "second": run(a, runs[1])}
    a.terminate()
    a.freeInstance()
    b = new("fresh")
    out.update(fresh_start=b.getReal(vout), fresh=run(b, runs[1]))
    b.terminate()
    b.freeInstance()
    out["names"] = [v.name for v in reals if v.causality == "output"]
    return out


def state_roundtrip(fmu: str, points):
    """get/set and serialise/deserialise FMU state; replay after restoring must be identical."""
    d = Driver(unzip(fmu))
    d.init()

    def run(pts):
        out = []
        for y, s, q, yaw in pts:
            d.step(lateral_displacement=y, section_position=s, wheel_load=q, yaw_angle=yaw)
            out.append(d.all_values())
        return out

    half = len(points) // 2
    run(points[:half])
    saved_values = d.all_values()
    state = d.fmu.getFMUstate()
    blob = d.fmu.serializeFMUstate(state)
    t_saved = d.t
    first = run(points[half:])
    d.set(pad_stiffness=60e6, relative_motion=False)     # disturb tunable parameters too
    run(points[:2])
    d.fmu.setFMUstate(state)
    d.t = t_saved
    restored_values = d.all_values()
    second = run(points[half:])
    state2 = d.fmu.deSerializeFMUstate(blob)
    d.fmu.setFMUstate(state2)
    d.t = t_saved
    deser_values = d.all_values()
    third = run(points[half:])
    d.fmu.freeFMUstate(state)
    d.fmu.freeFMUstate(state2)
    d.close()
    return {"saved": saved_values, "restored": restored_values, "deserialized": deser_values,
            "first": first, "second": second, "third": third}


def warn_once(fmu: str):
    d = Driver(unzip(fmu))
    d.init()
    statuses = [d.step(lateral_displacement=0.0, section_position=s, wheel_load=80e3)
                for s in (-0.5, -0.2, -1.0, 5.8, 1e3, 2e3)]
    d.close()
    return {"statuses": statuses, "log": d.log}


def drive_rows(fmu_dir: str, rows, h: float, outputs):
    """Low-level loop mirroring tests/c_host/host.c: rows of (y, s, Q)."""
    d = Driver(fmu_dir, "fmpy_host")
    d.init(lateral_displacement=rows[0][0], section_position=rows[0][1], wheel_load=rows[0][2])
    res = [[-1, d.get("contact_state")["contact_state"]] + [d.get(o)[o] for o in outputs]]
    for k, (y, s, q) in enumerate(rows):
        st = d.step(h, lateral_displacement=y, section_position=s, wheel_load=q)
        res.append([st, d.get("contact_state")["contact_state"]] + [d.get(o)[o] for o in outputs])
    d.close()
    return res


if __name__ == "__main__":
    import json
    func = globals()[sys.argv[1]]
    result = func(**json.loads(sys.argv[2]))
    sys.stdout.write("\n@@RESULT@@" + json.dumps(result) + "\n")
