"""FMI 2.0 co-simulation slave: a thin SI adapter over turnout_contact.ContactModel.

Inside the FMU the runtime (fmu_support/fmi2_runtime.py) loads this module under a
package name private to the FMU build; its imports of ``turnout_contact`` and
``pythonfmu`` then reach the copies shipped in the FMU's resources, never a host's own.

Units: SI at the FMU boundary; the solver works in mm, N, MPa, mrad (yaw).
"""
from __future__ import annotations

import math
import operator
import os
from typing import NamedTuple, Optional

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status
from turnout_contact.errors import TurnoutContactError
from turnout_contact.geometry import MAX_YAW_MRAD
from turnout_contact.solution import dominant

FMU_VERSION = "0.1.0"

_IN, _PAR, _OUT = Fmi2Causality.input, Fmi2Causality.parameter, Fmi2Causality.output
_CONT, _TUN, _FIX, _DISC = (Fmi2Variability.continuous, Fmi2Variability.tunable,
                            Fmi2Variability.fixed, Fmi2Variability.discrete)


class Var(NamedTuple):
    """One FMU variable: the single source for the slave, the XML post-processing and the docs."""
    name: str
    type: str                      # Real | Integer | Boolean | String
    causality: Fmi2Causality
    variability: Fmi2Variability
    start: object                  # start value (inputs/parameters) or initial output value
    unit: Optional[str]
    description: str
    min: Optional[float] = None
    max: Optional[float] = None
    display_unit: Optional[str] = None


_SUM = " Sum over the contacts on this rail."
_MAX = " Highest over the contacts on this rail; 0 if the rail carries no contact."
_DOM = " At the dominant (largest normal force) contact on this rail; 0 if the rail carries no contact."

VARIABLES: tuple[Var, ...] = (
    # inputs
    Var("lateral_displacement", "Real", _IN, _CONT, 0.0, "m",
        "Wheelset lateral displacement, positive toward the panel side (the panel-side flange approaches the switch rail)",
        display_unit="mm"),
    Var("section_position", "Real", _IN, _CONT, 5.8, "m",
        "Section position s along the panel from the switch rail tip; before the tip the plain stock rail is used, past the panel the last section (warning once)"),
    Var("wheel_load", "Real", _IN, _CONT, 80e3, "N",
        "Vertical wheel load Q on the panel-side wheel", min=0.0, display_unit="kN"),
    Var("yaw_angle", "Real", _IN, _CONT, 0.0, "rad", "Wheelset yaw angle", min=-1e-3 * MAX_YAW_MRAD,
        max=1e-3 * MAX_YAW_MRAD, display_unit="mrad"),
    # parameters
    Var("relative_motion", "Boolean", _PAR, _TUN, True, None,
        "Account for the relative motion between the switch rail and the stock rail"),
    Var("pad_stiffness", "Real", _PAR, _TUN, 25e6, "N/m", "Rail pad vertical stiffness per fastener", min=0.0),
    Var("fastener_spacing", "Real", _PAR, _TUN, 0.6, "m", "Fastener (sleeper) spacing", min=0.0),
    Var("rail_youngs_modulus", "Real", _PAR, _TUN, 206e9, "Pa", "Young's modulus of the rail steel", min=0.0),
    Var("rail_second_moment", "Real", _PAR, _TUN, 3.217e-5, "m4",
        "Second moment of area of the stock rail about its horizontal axis", min=0.0),
    Var("wheel_radius", "Real", _PAR, _TUN, 0.43, "m", "Nominal wheel rolling radius at the taping line", min=0.0),
    Var("back_to_back", "Real", _PAR, _TUN, 1.353, "m", "Wheelset back-to-back distance", min=0.0),
    Var("track_gauge", "Real", _PAR, _TUN, 1.435, "m", "Track gauge", min=0.0),
    Var("rail_cant", "Real", _PAR, _TUN, 1.0 / 40.0, None, "Rail cant (inclination, tan of the angle)"),
    Var("panel", "String", _PAR, _FIX, "cn60_18", None,
        "Switch panel: a built-in name (cn60_18) or a panel file (absolute, or relative to the FMU resources)"),
    Var("wheel_profile", "String", _PAR, _FIX, "lma", None,
        "Wheel profile: a built-in name (lma, s1002) or a profile file (absolute, or relative to the FMU resources)"),
    Var("solver_mode", "Integer", _PAR, _FIX, 0, None,
        "0: exact solve every step; 1: precomputed tables, only the load sharing solved per step", min=0, max=1),
    Var("table_file", "String", _PAR, _FIX, "", None,
        "solver_mode 1: a contact table file built ahead (turnout-contact table; absolute, or relative to the "
        "FMU resources); empty: the default panel's tables shipped in the FMU where the parameters are the "
        "defaults they were built for (y -2 to 14 mm), else (and beyond them) tables filled along the run"),
    # outputs
    Var("contact_state", "Integer", _OUT, _DISC, 0, None,
        "0 no contact, 1 stock rail only, 2 both rails, 3 switch rail only", min=0, max=3),
    Var("switch_share", "Real", _OUT, _CONT, 0.0, None,
        "Share of the vertical wheel load carried by the switch rail", min=0.0, max=1.0),
    Var("stock_vertical_force", "Real", _OUT, _CONT, 0.0, "N", "Vertical force on the stock rail (downward)." + _SUM,
        min=0.0, display_unit="kN"),
    Var("switch_vertical_force", "Real", _OUT, _CONT, 0.0, "N", "Vertical force on the switch rail (downward)." + _SUM,
        min=0.0, display_unit="kN"),
    Var("stock_lateral_force", "Real", _OUT, _CONT, 0.0, "N",
        "Lateral force on the stock rail, positive toward its field side." + _SUM, display_unit="kN"),
    Var("switch_lateral_force", "Real", _OUT, _CONT, 0.0, "N",
        "Lateral force on the switch rail, positive toward the stock rail field side." + _SUM, display_unit="kN"),
    Var("stock_normal_force", "Real", _OUT, _CONT, 0.0, "N", "Normal contact force on the stock rail." + _SUM,
        min=0.0, display_unit="kN"),
    Var("switch_normal_force", "Real", _OUT, _CONT, 0.0, "N", "Normal contact force on the switch rail." + _SUM,
        min=0.0, display_unit="kN"),
    Var("stock_contact_y", "Real", _OUT, _CONT, 0.0, "m", "Lateral contact position, stock rail frame." + _DOM,
        display_unit="mm"),
    Var("stock_contact_z", "Real", _OUT, _CONT, 0.0, "m", "Vertical contact position (down), stock rail frame." + _DOM,
        display_unit="mm"),
    Var("switch_contact_y", "Real", _OUT, _CONT, 0.0, "m", "Lateral contact position, stock rail frame." + _DOM,
        display_unit="mm"),
    Var("switch_contact_z", "Real", _OUT, _CONT, 0.0, "m", "Vertical contact position (down), stock rail frame." + _DOM,
        display_unit="mm"),
    Var("stock_contact_wheel_y", "Real", _OUT, _CONT, 0.0, "m",
        "Lateral contact position on the wheel profile (from the taping line)." + _DOM, display_unit="mm"),
    Var("switch_contact_wheel_y", "Real", _OUT, _CONT, 0.0, "m",
        "Lateral contact position on the wheel profile (from the taping line)." + _DOM, display_unit="mm"),
    Var("stock_rolling_radius", "Real", _OUT, _CONT, 0.0, "m", "Wheel rolling radius." + _DOM, min=0.0,
        display_unit="mm"),
    Var("switch_rolling_radius", "Real", _OUT, _CONT, 0.0, "m", "Wheel rolling radius." + _DOM, min=0.0,
        display_unit="mm"),
    Var("stock_contact_angle", "Real", _OUT, _CONT, 0.0, "rad",
        "Contact angle atan(-dz/dy) of the rail surface, positive where it rises toward the field side (the contact normal leans toward the track centre): a 1:40 tread about +0.025 rad, flange contact about +1.1 rad." + _DOM),
    Var("switch_contact_angle", "Real", _OUT, _CONT, 0.0, "rad",
        "Contact angle atan(-dz/dy) of the rail surface, positive where it rises toward the field side (the contact normal leans toward the track centre): a 1:40 tread about +0.025 rad, flange contact about +1.1 rad." + _DOM),
    Var("stock_max_pressure", "Real", _OUT, _CONT, 0.0, "Pa", "Maximum contact pressure." + _MAX, min=0.0,
        display_unit="MPa"),
    Var("switch_max_pressure", "Real", _OUT, _CONT, 0.0, "Pa", "Maximum contact pressure." + _MAX, min=0.0,
        display_unit="MPa"),
    Var("stock_contact_area", "Real", _OUT, _CONT, 0.0, "m2", "Contact patch area." + _SUM, min=0.0,
        display_unit="mm2"),
    Var("switch_contact_area", "Real", _OUT, _CONT, 0.0, "m2", "Contact patch area." + _SUM, min=0.0,
        display_unit="mm2"),
    Var("stock_rail_deflection", "Real", _OUT, _CONT, 0.0, "m", "Vertical stock rail deflection on its foundation",
        display_unit="mm"),
    Var("wheel_approach", "Real", _OUT, _CONT, 0.0, "m", "Normal approach of wheel and rail (elastic)",
        display_unit="mm"),
    Var("wheelset_roll", "Real", _OUT, _CONT, 0.0, "rad", "Wheelset roll angle at equilibrium"),
    # added later: at the end, so that the value references above stay as they were
    Var("gauge_height", "Real", _PAR, _TUN, 0.016, "m",
        "Depth below the rail top at which the track gauge is measured (CN: 16 mm, UIC/EN: 14 mm)", min=0.0,
        display_unit="mm"),
    Var("profile_unit", "String", _PAR, _FIX, "", None,
        "Length unit of plain text/CSV profile files named by panel or wheel_profile: mm or m; empty: mm, "
        "warned if the profile's size looks like metres"),
    Var("stock_in_contact", "Boolean", _OUT, _DISC, False, None,
        "True while the stock rail carries a contact; its position, radius and angle outputs are 0 otherwise"),
    Var("switch_in_contact", "Boolean", _OUT, _DISC, False, None,
        "True while the switch rail carries a contact; its position, radius and angle outputs are 0 otherwise"),
    Var("opposite_rolling_radius", "Real", _OUT, _CONT, 0.0, "m",
        "Rolling radius of the opposite wheel on its plain rail (rigid contact point)", min=0.0, display_unit="mm"),
    Var("rolling_radius_difference", "Real", _OUT, _CONT, 0.0, "m",
        "Rolling radius of the panel-side wheel at its dominant contact minus the opposite wheel's: the basis "
        "of the equivalent conicity; 0 without contact", display_unit="mm"),
    Var("flange_back_position", "Real", _PAR, _TUN, 0.0, "m",
        "Flange back position: its lateral position in the wheel profile's frame (taping line at 0, flange "
        "toward negative values), as CONTACT's FBPOS (e.g. -0.070); 0: the wheel profile's own (a built-in's, "
        "or a profile file's vertical inner face, warned)", min=-0.2, max=0.0, display_unit="mm"),
    Var("normal_model", "String", _PAR, _FIX, "analyn", None,
        "Normal contact model of the exact solve (solver_mode 0): analyn (strip method), exact (half-space "
        "solution, slower: a few tenths of a second per new case), hertz (ellipse of the local curvatures); "
        "solver_mode 1 tables hold analyn laws (warned)"),
    # rolling contact (creep forces): FASTSIM on the patch strips; forward_speed 0 keeps the static solve
    Var("forward_speed", "Real", _IN, _CONT, 0.0, "m/s",
        "Wheelset forward speed (direction of travel +x); 0: static solve, no tangential forces", min=0.0,
        display_unit="km/h"),
    Var("wheelset_angular_velocity", "Real", _IN, _CONT, 0.0, "rad/s",
        "Wheelset angular velocity about its axle, positive rolling forward; used only with "
        "use_angular_velocity, else pure rolling at the nominal radius (forward_speed / wheel_radius)"),
    Var("lateral_velocity", "Real", _IN, _CONT, 0.0, "m/s", "Wheelset lateral velocity toward the panel side"),
    Var("yaw_rate", "Real", _IN, _CONT, 0.0, "rad/s", "Wheelset yaw rate (the yaw angle's sense)"),
    Var("friction_coefficient", "Real", _PAR, _TUN, 0.3, None, "Coulomb friction coefficient wheel-rail",
        min=0.0),
    Var("use_angular_velocity", "Boolean", _PAR, _TUN, False, None,
        "True: the input wheelset_angular_velocity gives the rotation; False: pure rolling at the nominal radius"),
    Var("stock_tangential_force_long", "Real", _OUT, _CONT, 0.0, "N",
        "Longitudinal tangential (creep) force on the stock rail, forward, in the contact plane." + _SUM,
        display_unit="kN"),
    Var("stock_tangential_force_lat", "Real", _OUT, _CONT, 0.0, "N",
        "Lateral tangential (creep) force on the stock rail in the contact plane, toward its field side." + _SUM,
        display_unit="kN"),
    Var("stock_spin_moment", "Real", _OUT, _CONT, 0.0, "N.m",
        "Spin moment on the stock rail about the contact normal (into the rail)." + _SUM),
    Var("switch_tangential_force_long", "Real", _OUT, _CONT, 0.0, "N",
        "Longitudinal tangential (creep) force on the switch rail, forward, in the contact plane." + _SUM,
        display_unit="kN"),
    Var("switch_tangential_force_lat", "Real", _OUT, _CONT, 0.0, "N",
        "Lateral tangential (creep) force on the switch rail in the contact plane, toward the stock rail field "
        "side." + _SUM, display_unit="kN"),
    Var("switch_spin_moment", "Real", _OUT, _CONT, 0.0, "N.m",
        "Spin moment on the switch rail about the contact normal (into the rail)." + _SUM),
    Var("rail_force_x", "Real", _OUT, _CONT, 0.0, "N",
        "Total force of the panel-side wheel on the panel-side rails, track x (forward)", display_unit="kN"),
    Var("rail_force_y", "Real", _OUT, _CONT, 0.0, "N",
        "Total force of the panel-side wheel on the panel-side rails, track y (toward the field side)",
        display_unit="kN"),
    Var("rail_force_z", "Real", _OUT, _CONT, 0.0, "N",
        "Total force of the panel-side wheel on the panel-side rails, track z (down)", display_unit="kN"),
    # the opposite (plain-rail) wheel's creep forces, for a wheelset model with yaw: in the opposite
    # rail's mirrored frame (lateral toward its own field side); 0 at forward_speed 0
    Var("opposite_tangential_force_long", "Real", _OUT, _CONT, 0.0, "N",
        "Longitudinal tangential (creep) force on the opposite (plain) rail, forward, in the contact plane; "
        "0 at forward_speed 0", display_unit="kN"),
    Var("opposite_tangential_force_lat", "Real", _OUT, _CONT, 0.0, "N",
        "Lateral tangential (creep) force on the opposite rail in the contact plane, toward that rail's field "
        "side (away from the panel); 0 at forward_speed 0", display_unit="kN"),
    Var("opposite_spin_moment", "Real", _OUT, _CONT, 0.0, "N.m",
        "Spin moment on the opposite rail about the contact normal (into the rail); 0 at forward_speed 0"),
    Var("opposite_rail_force_x", "Real", _OUT, _CONT, 0.0, "N",
        "Total force of the opposite wheel on its rail, track x (forward); 0 at forward_speed 0",
        display_unit="kN"),
    Var("opposite_rail_force_y", "Real", _OUT, _CONT, 0.0, "N",
        "Total force of the opposite wheel on its rail, toward that rail's field side (away from the panel); "
        "0 at forward_speed 0", display_unit="kN"),
    Var("opposite_rail_force_z", "Real", _OUT, _CONT, 0.0, "N",
        "Total force of the opposite wheel on its rail, track z (down); 0 at forward_speed 0", display_unit="kN"),
    Var("section_grid", "Boolean", _PAR, _FIX, True, None,
        "Exact solve (solver_mode 0) on the default panel: planing depths of the switch rail sections from the "
        "grid shipped in the FMU (sections within 4e-5 mm of the exact ones, faster); false: every section "
        "searched exactly. Other panels always build exact sections"),
)

_STATE_CODE = {"none": 0, "stock": 1, "both": 2, "switch": 3}
# solver keyword -> (FMU variable, factor from FMU SI value to solver unit)
_INPUT_MAP = {"s_m": ("section_position", 1.0), "y_mm": ("lateral_displacement", 1e3),
              "load_N": ("wheel_load", 1.0), "yaw_mrad": ("yaw_angle", 1e3)}
# ContactModel keyword -> (FMU parameter, factor)
_MODEL_MAP = {"back_to_back_mm": ("back_to_back", 1e3), "wheel_radius_mm": ("wheel_radius", 1e3),
              "gauge_mm": ("track_gauge", 1e3), "gauge_height_mm": ("gauge_height", 1e3), "pad_stiffness_N_per_mm": ("pad_stiffness", 1e-3),
              "fastener_spacing_mm": ("fastener_spacing", 1e3), "rail_E_MPa": ("rail_youngs_modulus", 1e-6),
              "rail_I_mm4": ("rail_second_moment", 1e12)}
# per-rail outputs from a ContactResult: (suffix, attribute, factor to SI)
_POINT_MAP = (("contact_y", "y_rail_mm", 1e-3), ("contact_z", "z_rail_mm", 1e-3),
              ("contact_wheel_y", "y_wheel_mm", 1e-3), ("rolling_radius", "rolling_radius_mm", 1e-3),
              ("contact_angle", "contact_angle_rad", 1.0))
# the outputs _publish and _publish_rolling write, in the order they compute them
_RAIL_OUTPUTS = (("normal_force", "vertical_force", "lateral_force", "in_contact")
                 + tuple(suffix for suffix, _, _ in _POINT_MAP) + ("max_pressure", "contact_area"))
_PUBLISHED = (("contact_state", "switch_share")
              + tuple(f"{rail}_{n}" for rail in ("stock", "switch") for n in _RAIL_OUTPUTS)
              + ("stock_rail_deflection", "wheel_approach", "wheelset_roll", "opposite_rolling_radius",
                 "rolling_radius_difference"))
_PUBLISHED_ROLLING = (tuple(f"{rail}_{n}" for rail in ("stock", "switch", "opposite")
                            for n in ("tangential_force_long", "tangential_force_lat", "spin_moment"))
                      + ("rail_force_x", "rail_force_y", "rail_force_z",
                         "opposite_rail_force_x", "opposite_rail_force_y", "opposite_rail_force_z"))
_NO_CREEP = (0.0,) * 9      # the three rails' tangential forces and spin moments
# solver argument names (as InputError.name) -> FMU parameter
_PARAM_OF_SOLVER_NAME = {k: n for k, (n, _) in _MODEL_MAP.items()}
_PARAM_OF_SOLVER_NAME.update({"radius_mm": "wheel_radius", "rail_cant": "rail_cant", "panel": "panel",
                              "wheel": "wheel_profile", "profile_unit": "profile_unit",
                              "flange_back_y_mm": "flange_back_position",
                              "normal_model": "normal_model"})
#: parameters that may be zero or negative (the others must be positive)
_SIGNED_PARAMS = ("rail_cant", "flange_back_position")
_DEFAULT_CANT = 1.0 / 40.0
#: exact cases the slave keeps: a host sends new inputs nearly every step, so a case is
#: rarely met again after a few steps, and each one holds its force laws (about 0.1 MB)
FMU_CASE_CACHE = 64
_UNITS = {v.name: v.unit or "" for v in VARIABLES}
#: parameters read per step, not what the model is built from
_STEP_PARAMS = ("friction_coefficient", "use_angular_velocity")
_REAL_PARAMS = tuple(v.name for v in VARIABLES if v.causality is _PAR and v.type == "Real"
                     and v.name not in _STEP_PARAMS)
_MODEL_PARAMS = _REAL_PARAMS + ("panel", "wheel_profile", "profile_unit", "solver_mode", "table_file",
                                 "normal_model", "section_grid")
#: the values of _MODEL_PARAMS, read in one call each step
_model_params_of = operator.attrgetter(*_MODEL_PARAMS)
#: the variables the rolling keywords come from, read in one call each step
_ROLLING_VARS = ("forward_speed", "wheelset_angular_velocity", "lateral_velocity", "yaw_rate", "friction_coefficient")
_rolling_of = operator.attrgetter(*_ROLLING_VARS)
#: a Solution's dominant contact's values published (_POINT_MAP), read in one call, and their factors to SI
_point_of = operator.attrgetter(*(attr for _, attr, _ in _POINT_MAP))
_POINT_FACTORS = tuple(f for _, _, f in _POINT_MAP)
#: a rail's published values without contacts: zero sums, not in contact, no point, pressure, area
_NO_RAIL = (0.0, 0.0, 0.0, False) + (0.0,) * len(_POINT_MAP) + (0.0, 0.0)


class _BadInput(Exception):
    """An FMU input outside its domain; named with the FMU variable and its SI value."""


class SwitchPanelContact(Fmi2Slave):

    author = "turnout-contact developers"
    description = ("Static wheel-rail contact in the switch panel of a railway turnout: "
                   "load sharing between stock and switch rail, contact points, forces and pressures")
    license = "Apache-2.0"
    version = FMU_VERSION
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=0.01)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for v in VARIABLES:
            setattr(self, v.name, v.start)
            cls = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}[v.type]
            self.register_variable(cls(v.name, causality=v.causality, variability=v.variability,
                                       description=v.description))
        self._model = None          # ContactModel, built at exit_initialization_mode
        self._solver = None         # the object whose .solve() runs each step (model or its table)
        self._model_key = None      # parameter values the model was built from
        self._warned: set[str] = set()   # warnings already logged once

    # -- FMI life cycle -------------------------------------------------------------------
    def exit_initialization_mode(self):
        # Parameters are known now; a bad one is logged and every step is discarded,
        # rather than raising (pythonfmu would turn that into fmi2Fatal).
        if not self._ensure_model():
            return
        try:
            self._solve_and_publish()   # outputs valid before the first step
        except (TurnoutContactError, _BadInput) as e:
            self._warn_once("init", f"initial outputs not computed: {e}")

    def do_step(self, current_time, step_size):
        if not self._ensure_model():
            return False
        try:
            self._solve_and_publish()
            return True
        except _BadInput as e:
            self._error(str(e))
        except TurnoutContactError as e:   # a bad input or a case without equilibrium: this step is discarded
            self._error(self._describe_solver_error(e))
        # anything else is a defect: the FMU runtime logs it and answers fmi2Error
        return False

    # -- model --------------------------------------------------------------------------
    def _params_key(self):
        return _model_params_of(self)

    def _ensure_model(self) -> bool:
        """(Re)build the model when a parameter changed; False (and logged) if it cannot be built."""
        key = self._params_key()
        if key == self._model_key:
            return self._solver is not None
        self._model_key = key
        self._model = self._solver = None
        try:
            self._model = self._build_model()
            self._solver = self._pick_solver(self._model)
        except (TurnoutContactError, _BadInput, OSError) as e:   # bad panel/profile/parameter/file
            self._error(f"model not built from the parameters: {self._describe_parameter_error(e)}")
            return False
        return True

    def _build_model(self):
        for n in _REAL_PARAMS:
            v = float(getattr(self, n))
            if not math.isfinite(v) or (n not in _SIGNED_PARAMS and v <= 0.0):
                need = "finite" if n in _SIGNED_PARAMS else "finite and positive"
                raise _BadInput(f"parameter {n} = {v!r}{_unit_text(n)}: must be {need}")
        from turnout_contact import accel
        from turnout_contact.model import ContactModel
        # the kernels build_fmu.py compiled ahead of time (numba's JIT would compile in every new
        # extraction folder); numpy where they do not fit this Python
        why = accel.use_ahead_of_time()
        if why:
            self._warn_once("kernels", f"the solver runs its numpy form (slower): {why}",
                            status=Fmi2Status.ok, category="logAll")
        kw = {k: float(getattr(self, n)) * f for k, (n, f) in _MODEL_MAP.items()}
        kw["panel"] = self._resource_path(self.panel)
        kw["wheel"] = self._resource_path(self.wheel_profile)
        kw["profile_unit"] = self.profile_unit
        if float(self.flange_back_position) != 0.0:
            kw["flange_back_y_mm"] = float(self.flange_back_position) * 1e3
        cant = float(self.rail_cant)
        if abs(cant - _DEFAULT_CANT) > 1e-15:
            kw["rail_cant"] = cant    # else the solver's own default: panel files and built-ins as they define it
        kw["cache_size"] = FMU_CASE_CACHE
        from turnout_contact.contact.normal_models import DEFAULT_NORMAL_MODEL
        normal_model = self.normal_model or DEFAULT_NORMAL_MODEL   # (an empty string parameter: the default)
        if int(self.solver_mode) == 1:
            from turnout_contact.contact_table import TABLE_NORMAL_MODEL   # (the exact mode never loads it)
            if normal_model != TABLE_NORMAL_MODEL:
                self._warn_once("normal_model_table", f"parameter normal_model = {normal_model!r} applies to the "
                                "exact solve (solver_mode 0); the tables of solver_mode 1 hold analyn laws")
                normal_model = TABLE_NORMAL_MODEL
        kw["normal_model"] = normal_model
        grid = self._shipped_section_grid() if int(self.solver_mode) == 0 and self.section_grid else None
        if grid is not None:
            from turnout_contact.errors import InputError
            try:
                return ContactModel(**kw, section_grid=grid)
            except InputError as e:     # not the panel the grid was built for: exact sections
                if e.name != "section_grid":
                    raise
        return ContactModel(**kw)

    def _shipped_section_grid(self):
        from turnout_contact.panel.section_grid import SHIPPED_NAME, SectionGrid
        path = os.path.join(self.resources, SHIPPED_NAME) if self.resources else None
        return SectionGrid.load(path) if path and os.path.isfile(path) else None

    def _pick_solver(self, model):
        mode = int(self.solver_mode)
        if mode not in (0, 1):
            raise _BadInput(f"parameter solver_mode = {mode!r} must be 0 or 1")
        if mode == 0:
            return _ExactSolver(model)
        from turnout_contact.contact_table import TableMode
        shipped = None if self.table_file else self._shipped_table(model)
        if shipped is not None:     # the lazy table for the steps it cannot serve (creep, y beyond it)
            return TableMode(model, shipped, model.tabulated())
        return TableMode(model, self._table(model))

    def _shipped_table(self, model):
        """The default panel's whole table shipped in the FMU (build_fmu.py), if it was built for
        this model; else None, logged with the parameters that differ (the lazy table serves)."""
        from turnout_contact.contact_table import SHIPPED_TABLE_NAME, ContactTable
        from turnout_contact.errors import TableFileError, TableMismatchError
        path = os.path.join(self.resources, SHIPPED_TABLE_NAME) if self.resources else None
        if not path or not os.path.isfile(path):
            return None
        try:
            table = ContactTable.load(path, model=model, shared=True)
        except TableMismatchError as e:
            self._warn_once("shipped_table", "solver_mode = 1: the tables shipped in the FMU were built for the "
                            f"default parameters, this model differs ({'; '.join(e.differences)}); its tables are "
                            "filled along the run instead (slower first steps)", status=Fmi2Status.ok,
                            category="logAll")
            return None
        except TableFileError as e:
            self._warn_once("shipped_table", f"solver_mode = 1: the tables shipped in the FMU cannot be used ({e}); "
                            "they are filled along the run instead")
            return None
        self._warn_once("shipped_table", f"solver_mode = 1: the tables shipped in the FMU ({table.s_grid.size} x "
                        f"{table.y_grid.size} nodes, y {table.y_grid[0]:g} to {table.y_grid[-1]:g} mm); steps beyond "
                        "them or with forward_speed > 0 from tables filled along the run", status=Fmi2Status.ok,
                        category="logAll")
        return table

    def _table(self, model):
        """The contact table: from the table_file parameter (refused if it was built for another
        model), else filled lazily by the model along the run."""
        if not self.table_file:
            return model.tabulated()
        from turnout_contact.errors import TableFileError, TableMismatchError
        from turnout_contact.contact_table import ContactTable
        try:
            return ContactTable.load(self._resource_path(self.table_file), model=model)
        except (TableFileError, TableMismatchError) as e:
            raise _BadInput(f"parameter table_file = {self.table_file!r}: {e}") from None

    def _resource_path(self, name: str) -> str:
        # A relative file name shipped in the FMU resources wins over a built-in of that name only
        # if the file exists there.
        if self.resources and not os.path.isabs(name):
            candidate = os.path.join(self.resources, name)
            if os.path.isfile(candidate):
                return candidate
        return name

    # -- one solve ----------------------------------------------------------------------
    def _solver_inputs(self) -> dict:
        kw = {}
        for k, (n, f) in _INPUT_MAP.items():
            v = float(getattr(self, n))
            if not math.isfinite(v):
                raise _BadInput(f"input {n} = {v!r} is not finite")
            kw[k] = v * f
        if kw["load_N"] < 0.0:
            raise _BadInput(f"input wheel_load = {self.wheel_load!r} N is negative")
        kw["relative_motion"] = bool(self.relative_motion)
        kw.update(self._rolling_inputs())
        return kw

    def _rolling_inputs(self) -> dict:
        """The solver's rolling keywords (none at forward_speed 0: the static solve)."""
        v = dict(zip(_ROLLING_VARS, map(float, _rolling_of(self))))
        for n, x in v.items():
            if not math.isfinite(x):
                raise _BadInput(f"{'parameter' if n == 'friction_coefficient' else 'input'} {n} = {x!r} is not finite")
        if v["forward_speed"] < 0.0:
            raise _BadInput(f"input forward_speed = {v['forward_speed']!r} m/s is negative (the wheelset rolls in +x)")
        if v["friction_coefficient"] < 0.0:
            raise _BadInput(f"parameter friction_coefficient = {v['friction_coefficient']!r} is negative")
        if v["forward_speed"] == 0.0:
            return {}
        return dict(speed_m_s=v["forward_speed"],
                    angular_velocity_rad_s=v["wheelset_angular_velocity"] if self.use_angular_velocity else None,
                    lateral_velocity_m_s=v["lateral_velocity"], yaw_rate_rad_s=v["yaw_rate"],
                    friction=v["friction_coefficient"])

    def _solve_and_publish(self):
        # Python warnings raised here reach the host's log through the FMU runtime, once per place.
        kw = self._solver_inputs()
        # the opposite wheel is solved only for the creep forces (no static output describes it)
        sol, fallback = self._solver.solve(**kw, opposite_wheel="speed_m_s" in kw)
        if fallback is not None:
            self._warn_once(f"table_{fallback}", self._fallback_text(fallback, kw))
        self._publish(sol)

    def _fallback_text(self, why: str, kw: dict) -> str:
        """The table mode's fallback (contact_table.TableMode) in the FMU's words."""
        if why == "rolling":
            return (f"solver_mode = 1: the table file {self.table_file!r} holds no contact patches; steps with "
                    "forward_speed > 0 (creep forces) use the exact solve (a lazy table, table_file empty, has them)")
        if why == "yaw":
            return "solver_mode = 1: the tables hold zero yaw only; steps with yaw_angle != 0 use the exact solve"
        return (f"solver_mode = 1: section_position = {self.section_position!r} m, lateral_displacement = "
                f"{self.lateral_displacement!r} m is outside the table; the exact solve is used there")

    def _publish(self, sol):
        """Outputs from a Solution (the exact solve's or the table's): each rail's sums, dominant
        contact, highest pressure and total area as Solution.rail_total and Solution.scalars()
        give them, from one list of the rail's contacts."""
        values = [_STATE_CODE[sol.state], float(sol.switch_share)]
        rail_sums = []
        contacts = sol.contacts
        for rail in ("stock", "switch"):
            on_rail = [c for c in contacts if c.rail == rail]
            if not on_rail:
                values += _NO_RAIL
                rail_sums.append(_NO_RAIL[:3])
                continue
            if len(on_rail) == 1:       # (most steps: the sums, maximum and dominant of one contact)
                dom = on_rail[0]
                # 0.0 + x: the sum from 0 below (-0.0 becomes 0.0)
                normal, vertical, lateral = 0.0 + dom.normal_force_N, 0.0 + dom.vertical_force_N, 0.0 + dom.lateral_force_N
                area, p_max = 0.0 + dom.area_mm2, dom.max_pressure_MPa
            else:
                # the sums from 0 in the contacts' order (as sum()), the first highest pressure (as max())
                normal = vertical = lateral = area = 0
                p_max = None
                for c in on_rail:
                    normal += c.normal_force_N
                    vertical += c.vertical_force_N
                    lateral += c.lateral_force_N
                    area += c.area_mm2
                    if p_max is None or c.max_pressure_MPa > p_max:
                        p_max = c.max_pressure_MPa
                dom = dominant(on_rail)
            sums = (float(normal), float(vertical), float(lateral))
            values += sums
            values.append(True)
            values += [float(v) * f for v, f in zip(_point_of(dom), _POINT_FACTORS)]
            values += (float(p_max) * 1e6, float(area) * 1e-6)
            rail_sums.append(sums)
        values += (float(sol.stock_deflection_mm) * 1e-3, float(sol.approach_mm) * 1e-3, float(sol.roll_rad),
                   _si_or_zero(sol.opposite_rolling_radius_mm), _si_or_zero(sol.rolling_radius_difference_mm))
        # plain attributes of this object (pythonfmu's accessors read them): one update
        self.__dict__.update(zip(_PUBLISHED, values))
        self._publish_rolling(sol, rail_sums)

    def _publish_rolling(self, sol, rail_sums):
        """Tangential outputs (0 in the static solve) and the total force on the panel-side rails
        (``rail_sums``: the stock and switch rail's normal, vertical and lateral sums)."""
        r = sol.rolling
        if r is None:       # the static solve: no creep forces, the rail force is the rails' totals
            y = sum([lateral for _, _, lateral in rail_sums])
            z = sum([vertical for _, vertical, _ in rail_sums])
            values = _NO_CREEP + (0.0, float(y), float(z), 0.0, 0.0, 0.0)
        else:
            values = []
            for rail in ("stock", "switch", "opposite"):
                f = r.on_rail(sol.contacts, rail)
                values += (0.0, 0.0, 0.0) if f is None else (float(f.long_N), float(f.lat_N),
                                                             float(f.spin_moment_Nmm) * 1e-3)
            x, y, z = r.rail_force_N
            xo, yo, zo = r.opposite_rail_force_N if r.opposite_rail_force_N is not None else (0.0, 0.0, 0.0)
            values += (float(x), float(y), float(z), float(xo), float(yo), float(zo))
        self.__dict__.update(zip(_PUBLISHED_ROLLING, values))

    # -- logging ------------------------------------------------------------------------
    def _error(self, msg: str):
        self.log(msg, status=Fmi2Status.error, category="logStatusError")

    def _warn_once(self, key: str, msg: str, status=Fmi2Status.warning, category: str = "logStatusWarning"):
        if key not in self._warned:
            self._warned.add(key)
            self.log(msg, status=status, category=category)

    def _describe_solver_error(self, e: Exception) -> str:
        # Name the FMU variable and its SI value, not the solver's mm keyword.
        name = getattr(e, "name", None)
        if name in _INPUT_MAP:
            var = _INPUT_MAP[name][0]
            return f"input {var} = {getattr(self, var)!r}{_unit_text(var)}: {getattr(e, 'reason', e)} (solver: {e})"
        from turnout_contact.errors import NoContactError
        if isinstance(e, NoContactError):
            return (f"no equilibrium at lateral_displacement = {self.lateral_displacement!r} m, "
                    f"section_position = {self.section_position!r} m: {e}")
        return f"{type(e).__name__}: {e}"

    def _describe_parameter_error(self, e: Exception) -> str:
        # The solver names its own keyword in mm (wheel_radius_mm = 100.0): name the FMU parameter in SI.
        var = _PARAM_OF_SOLVER_NAME.get(getattr(e, "name", None))
        if var is None:
            return str(e)
        valid = f"; solver: {e}" if getattr(e, "valid", None) else ""
        return f"parameter {var} = {getattr(self, var)!r}{_unit_text(var)}: {getattr(e, 'reason', e)}{valid}"

    # -- FMU state (canGetAndSetFMUstate) ---------------------------------------------
    def _get_fmu_state(self):
        # Every variable plus the log-once memory; the model itself is rebuilt from the parameters.
        return {"vars": {v.name: getattr(self, v.name) for v in VARIABLES},
                "warned": sorted(self._warned)}

    def _set_fmu_state(self, state):
        for name, value in state["vars"].items():
            setattr(self, name, value)
        self._warned = set(state["warned"])


class _ExactSolver:
    """solver_mode 0: the exact solve; the opposite wheel only with creep (its creep forces are
    outputs; in a static step no output describes it, so its patches are not computed)."""

    def __init__(self, model):
        self.model = model

    def solve(self, **kw):
        return self.model.solve(**kw), None


def _si_or_zero(mm: float) -> float:
    """mm -> m; 0 where the solver has no value (nan: no contact)."""
    return float(mm) * 1e-3 if math.isfinite(mm) else 0.0


def _unit_text(name: str) -> str:
    return f" {_UNITS[name]}" if _UNITS[name] else ""
