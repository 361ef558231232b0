"""One configured contact model and the static solve (steps 1-4 of the method).

``ContactModel`` binds a panel, a wheelset, the track and the stock rail
support, caches what does not depend on the load (rigid geometry and each
candidate's force-approach law, shared by both relative-motion modes), and
solves cases::

    model = ContactModel()                       # cn60_18 panel, LMA wheel, paper defaults
    sol = model.solve(s_m=5.8, y_mm=3.0, load_N=80e3)
    sol.state, sol.switch_share

``solve(...)`` is the same as a function of keywords.
"""
from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .foundation import WinklerFoundation
from .geometry import CandidateSettings, RigidContact, RigidGeometry
from .contact.normal_models import DEFAULT_NORMAL_MODEL, check_normal_model
from .load_sharing import ForceLaw, LoadShare, SharedContact, share_load
from .rolling.fastsim import DEFAULT_FRICTION
from .solution import ACTIVE_FRACTION, ContactResult, Solution, contact_state
from .validation import check_real
from .wheelset import PlainRail, Track, Wheelset

#: largest wheel load accepted (N); far above any real static wheel load
MAX_LOAD_N = 1.0e6


@dataclass(frozen=True)
class Material:
    """Elastic constants of wheel and rail steel (both bodies alike)."""

    E_MPa: float = 206000.0
    nu: float = 0.3


def _resolve_panel(panel, cant):
    if not isinstance(panel, (str, bytes)) and hasattr(panel, "stock_rail"):
        return panel
    from .panel import load_panel
    if cant is None:
        return load_panel(panel)
    return load_panel(panel, cant=cant)


def _resolve_profile(p, kind, name, unit=None):
    import os
    from .profiles import Profile, load_profile
    if isinstance(p, Profile):
        return p
    if not isinstance(p, (str, os.PathLike)):
        raise InputError(name, p, f"expected a built-in {kind} profile name, a profile file or a Profile")
    if not str(p).strip():
        raise InputError(name, str(p), f"empty {kind} profile name", _builtin_names(kind))
    return load_profile(p, kind=kind, unit=unit)


def _is_file(source) -> bool:
    """A profile given as a file (the readers' rule: a name is a built-in unless such a file exists)."""
    import os
    from pathlib import Path
    return isinstance(source, (str, os.PathLike)) and bool(str(source).strip()) and Path(source).is_file()


def _found_flange_back(wheel) -> float | None:
    """The flange back of a wheel profile file that states none: its vertical inner face (warned);
    None where no wheel could have it there (a file in the wrong unit: its own checks say so)."""
    import warnings
    from .profiles.flange_back import FlangeBackWarning, flange_back_face
    from .wheelset import FLANGE_BACK_RANGE_MM
    y, how = flange_back_face(wheel)
    if not FLANGE_BACK_RANGE_MM[0] <= y <= FLANGE_BACK_RANGE_MM[1]:
        return None
    warnings.warn(f"wheel profile {wheel.name!r}: no flange back position given; taken at y = {y:g} mm, "
                  f"{how} (set it with flange_back_y_mm, on the command line --flange-back, in the FMU "
                  "flange_back_position)", FlangeBackWarning, stacklevel=4)
    return y


def _builtin_names(kind: str) -> str:
    from .profiles import BUILTIN_PROFILES
    names = [n for n, f in BUILTIN_PROFILES.items() if f().kind == kind]
    return ", ".join(names) + " or a profile file"


def input_files(panel="cn60_18", wheel="lma", plain_rail=None, **_other) -> list:
    """The files a :class:`ContactModel` of these options is read from (built-ins read none).

    The same rules as the readers: a name is a built-in unless a file of that name
    exists; a panel file brings the files it names (stock rail, sections, slices).
    Used to key results on what the files hold, not on their names.
    """
    from pathlib import Path
    from .panel import panel_file_sources
    files = [Path(value) for value in (wheel, plain_rail) if _is_file(value)]
    if plain_rail is None and _is_file(panel):
        files += panel_file_sources(panel)
    return files


def _check_not_inclined_twice(rail, rail_cant, cant: float) -> None:
    """A rail drawn inclined already must not get the cant on top without the user saying so.

    With the default cant (``rail_cant=None``) such a rail is refused: its shape says
    it is inclined, but asymmetric wear looks the same, so the choice is the user's
    (0 to use it as drawn, or the cant to add). A cant given explicitly is applied,
    with a warning.
    """
    from .profiles import ProfileOrientationWarning, rail_inclination
    from .profiles.orientation import INCLINED_TAN
    tilt = rail_inclination(rail)
    if not abs(tilt) >= INCLINED_TAN:    # also NaN: no head to measure
        return
    seen = (f"rail profile {rail.name!r} looks drawn inclined already (its crown's symmetry axis is "
            f"tilted 1:{1.0 / abs(tilt):.0f})")
    if rail_cant is None:
        raise InputError("rail_cant", None, f"{seen}; the default 1:40 cant would incline it twice. Give the "
                         "cant: 0 uses it as drawn (rail_cant = 0; command line: --cant 0), another value "
                         "is added to it")
    import warnings
    warnings.warn(f"{seen}; the cant 1:{1.0 / cant:.0f} given is added to it", ProfileOrientationWarning,
                  stacklevel=4)


def _check_flag(name: str, value) -> bool:
    """A yes/no option: bool, numpy bool or the integers 0/1 (FMI Booleans arrive as ints)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)) and value in (0, 1):
        return bool(value)
    raise InputError(name, value, "expected True or False")


class ContactModel:
    """A panel, a wheelset, a track and a stock rail support, ready to solve cases.

    Units: mm, N, MPa; section position in m; yaw in mrad.
    ``panel`` is a panel object, a built-in panel name (``cn60_18``) or a panel
    file. ``plain_rail`` (a profile or name) replaces the panel by a plain rail
    (plain track), inclined by ``rail_cant`` (1:40 by default; 0 keeps an
    already inclined rail file as it is; a rail drawn inclined is refused with
    the default, see :func:`turnout_contact.profiles.rail_inclination`). ``profile_unit`` ('mm' or 'm') is the
    length unit of plain text and CSV files given for ``wheel`` and ``plain_rail``
    (None or '' : mm, with a warning if a profile's size suggests metres).
    ``normal_model`` ('analyn', 'exact' or 'hertz') is the normal-contact model of the force
    laws, pressures and patches (see :mod:`turnout_contact.contact.normal_models`).
    ``section_grid`` (a :class:`turnout_contact.panel.section_grid.SectionGrid` built for
    the panel) gives the parametric panel's planing depths from a grid of ``s`` rather
    than searching them for each new ``s`` (same sections within 4e-5 mm, faster); the
    default None builds every section exactly.
    """

    def __init__(self, panel="cn60_18", wheel="lma", *, back_to_back_mm: float = 1353.0,
                 wheel_radius_mm: float = 430.0, gauge_mm: float = 1435.0,
                 gauge_height_mm: float = 16.0, pad_stiffness_N_per_mm: float = 25.0e3,
                 fastener_spacing_mm: float = 600.0, rail_E_MPa: float = 206000.0,
                 rail_I_mm4: float = 3.217e7, rail_cant: float | None = None,
                 plain_rail=None, profile_unit: str | None = None, material: Material | None = None,
                 candidates: CandidateSettings | None = None, flange_back_y_mm: float | None = None,
                 cache_size: int = 512, normal_model: str = DEFAULT_NORMAL_MODEL, section_grid=None):
        if profile_unit == "":      # an FMU string parameter left empty: not given
            profile_unit = None
        if profile_unit is not None and profile_unit not in ("mm", "m"):
            raise InputError("profile_unit", profile_unit, "unknown length unit", "'mm', 'm' or None")
        self.material = Material() if material is None else material
        #: the normal-contact model of the force laws and patches (contact.normal_models)
        self.normal_model = check_normal_model(normal_model)
        self.foundation = WinklerFoundation(pad_stiffness_N_per_mm, fastener_spacing_mm,
                                            rail_E_MPa, rail_I_mm4)
        self.track = Track(gauge_mm=gauge_mm, gauge_height_mm=gauge_height_mm)
        wheel_profile = _resolve_profile(wheel, "wheel", "wheel", profile_unit)
        if flange_back_y_mm is None and _is_file(wheel):
            flange_back_y_mm = _found_flange_back(wheel_profile)
        self.wheelset = Wheelset(wheel_profile, back_to_back_mm=back_to_back_mm,
                                 radius_mm=wheel_radius_mm, flange_back_y_mm=flange_back_y_mm)
        self._options = dict(panel=panel if isinstance(panel, str) else getattr(panel, "name", str(panel)),
                             wheel=wheel_profile.name, back_to_back_mm=back_to_back_mm,
                             wheel_radius_mm=wheel_radius_mm, gauge_mm=gauge_mm,
                             gauge_height_mm=gauge_height_mm, pad_stiffness_N_per_mm=pad_stiffness_N_per_mm,
                             fastener_spacing_mm=fastener_spacing_mm, rail_E_MPa=rail_E_MPa,
                             rail_I_mm4=rail_I_mm4, rail_cant=rail_cant,
                             plain_rail=None if plain_rail is None else str(getattr(plain_rail, "name", plain_rail)),
                             flange_back_y_mm=flange_back_y_mm, profile_unit=profile_unit,
                             normal_model=self.normal_model,
                             section_grid=None if section_grid is None else section_grid.fingerprint())
        if rail_cant is not None:
            check_real("rail_cant", rail_cant, lo=-0.2, hi=0.2)
        if plain_rail is not None:
            rail = _resolve_profile(plain_rail, "rail", "plain_rail", profile_unit)
            cant = 1.0 / 40.0 if rail_cant is None else rail_cant
            if cant:
                _check_not_inclined_twice(rail, rail_cant, cant)
                rail = rail.rotated(math.atan(cant))
            self.panel = PlainRail(rail, name=f"plain:{rail.name}", gauge_height_mm=gauge_height_mm)
        else:
            self.panel = _resolve_panel(panel, rail_cant)
        if section_grid is not None:
            with_grid = getattr(self.panel, "with_section_grid", None)
            if with_grid is None:
                raise InputError("section_grid", section_grid.fingerprint(),
                                 f"applies to a parametric panel only, not to {self.panel!r}")
            self.panel = with_grid(section_grid)
        self.geometry = RigidGeometry(self.wheelset, self.panel, self.track, candidates)
        self._laws: OrderedDict = OrderedDict()
        self._cache_size = cache_size
        self._noted: set[str] = set()     # section-range notes already warned about

    def describe(self) -> dict:
        """The options this model was built with (JSON-friendly), e.g. for table files."""
        return dict(self._options, E_MPa=self.material.E_MPa, nu=self.material.nu)

    # ------------------------------------------------------------ geometry
    def rigid(self, s_m: float, y_mm: float, yaw_mrad: float = 0.0) -> RigidContact:
        """Rigid contact geometry of one case (step 1)."""
        return self.rigid_and_laws(s_m, y_mm, yaw_mrad)[0]

    def rigid_and_laws(self, s_m, y_mm, yaw_mrad, rigid: RigidContact | None = None):
        """``(rigid, panel_laws, opposite_laws)`` of one case: its rigid contact (``rigid`` if
        given, else solved) and a ``load_sharing.ForceLaw`` per candidate of the panel-side and
        the opposite wheel, built on first use. Cached per case (the last ``cache_size``)."""
        key = (float(s_m), float(y_mm), float(yaw_mrad))
        hit = self._laws.get(key)
        if hit is not None:
            self._laws.move_to_end(key)
            return hit
        if rigid is None:
            rigid = self.geometry.solve(s_m, y_mm, yaw_mrad)
        E, nu = self.material.E_MPa, self.material.nu
        panel_laws = [ForceLaw.of(c, E, nu, self.normal_model) for c in rigid.candidates]
        opp_laws = [ForceLaw.of(c, E, nu, self.normal_model) for c in rigid.opposite]
        entry = _Entry((rigid, panel_laws, opp_laws))
        self._laws[key] = entry
        if len(self._laws) > self._cache_size:
            self._laws.popitem(last=False)
        return entry

    def tabulated(self, s_grid=None, y_grid=None):
        """A lazy contact table of this model (nodes computed on first use).

        Default grid: the panel from its tip to its last section in steps of
        0.05 m, and lateral displacements -12 to 16 mm in steps of 0.1 mm (the
        resolution at which the table reproduces the exact solve within 0.01 on
        the switch share over the paper's grid).
        """
        from .contact_table import ContactTable
        if s_grid is None:
            lo, hi = getattr(self.panel, "s_range", (0.0, 11.0))
            lo = 0.0 if not math.isfinite(lo) else min(lo, 0.0)
            hi = 11.0 if not math.isfinite(hi) else hi
            s_grid = np.round(np.arange(lo, hi + 0.05, 0.05), 10)
        if y_grid is None:
            y_grid = np.round(np.arange(-12.0, 16.0 + 1e-9, 0.1), 10)
        return ContactTable.lazy(self, s_grid, y_grid)

    # --------------------------------------------------------------- solve
    def solve(self, s_m: float, y_mm: float, load_N: float, yaw_mrad: float = 0.0,
              relative_motion: bool = True, opposite_load_N: float | None = None,
              opposite_wheel: bool = True, speed_m_s: float | None = None,
              angular_velocity_rad_s: float | None = None, lateral_velocity_m_s: float = 0.0,
              yaw_rate_rad_s: float = 0.0, friction: float = DEFAULT_FRICTION) -> Solution:
        """Static contact solution of one case (steps 1-4).

        ``opposite_wheel=False`` leaves the opposite wheel's contacts out of the solution
        (its rigid contact still sets the roll): what the panel side gets is the same,
        and its force laws and patches are not computed.

        With ``speed_m_s`` (forward speed, m/s) the solution also carries the rolling
        contact (``Solution.rolling``): creepages from the motion (``angular_velocity_rad_s``
        about the axle, default pure rolling at the nominal radius; ``lateral_velocity_m_s``,
        ``yaw_rate_rad_s``) and FASTSIM's tangential forces with Coulomb ``friction``.
        Without it the solution is the static one.
        """
        from .rolling.creepage import motion_of
        motion = motion_of(speed_m_s, angular_velocity_rad_s, lateral_velocity_m_s, yaw_rate_rad_s)
        s_m, y_mm, yaw_mrad, load_N, opposite_load_N = _check_case(
            s_m, y_mm, yaw_mrad, load_N, opposite_load_N)
        relative_motion = _check_flag("relative_motion", relative_motion)
        opposite_wheel = _check_flag("opposite_wheel", opposite_wheel)
        self.note_range(s_m)
        entry = self.rigid_and_laws(s_m, y_mm, yaw_mrad)
        sol = self._solve_loaded(entry, load_N, relative_motion, opposite_load_N, opposite_wheel)
        return sol if motion is None else self.with_rolling(sol, motion, friction)

    def with_rolling(self, sol: Solution, motion, friction: float = DEFAULT_FRICTION) -> Solution:
        """``sol`` (the exact solve's) with its rolling contact for a ``rolling.WheelsetMotion``."""
        from dataclasses import replace
        from .rolling import rolling_solution
        return replace(sol, rolling=rolling_solution(sol, motion, friction, **self.rolling_constants()))

    def rolling_constants(self) -> dict:
        """What the rolling contact takes from the model, as keywords of ``rolling_solution``
        and ``table_creep.blended_rolling``: the nominal wheel radius, each wheel's taping-line
        offset, and the shear modulus and Poisson's ratio."""
        ws = self.wheelset
        E, nu = self.material.E_MPa, self.material.nu
        offsets = {"panel": ws.taping_line_offset_mm(ws.wheel), "opposite": ws.taping_line_offset_mm(ws.opposite)}
        return {"nominal_radius_mm": ws.radius_mm, "taping_offset_mm": offsets, "G_MPa": E / (2.0 * (1.0 + nu)),
                "nu": nu}

    def solve_many(self, s_m, y_mm, load_N, yaw_mrad=0.0, relative_motion: bool = True,
                   progress=None, opposite_wheel: bool = True) -> list[Solution]:
        """Solve a batch of cases; the rigid geometry is computed vectorised.

        ``opposite_wheel``: as in :meth:`solve` (a sweep's rows need only the panel side).
        """
        s, y, q, psi = (np.ravel(a).astype(float) for a in
                        np.broadcast_arrays(s_m, y_mm, load_N, yaw_mrad))
        relative_motion = _check_flag("relative_motion", relative_motion)
        opposite_wheel = _check_flag("opposite_wheel", opposite_wheel)
        for k in range(s.size):     # the first bad value, named as a single solve names it
            _check_case(s[k], y[k], psi[k], q[k], None)
        if s.size:
            self.note_range(float(s.min()))
            self.note_range(float(s.max()))
        # the batch holds on to its entries (cached ones taken first): a batch larger than
        # the cache would otherwise evict them before use and solve its cases again
        keys = [(float(s[k]), float(y[k]), float(psi[k])) for k in range(s.size)]
        entries = [self._laws.get(key) for key in keys]
        todo = []
        for k, entry in enumerate(entries):
            if entry is None:
                todo.append(k)
            else:
                self._laws.move_to_end(keys[k])
        if todo:
            rigids = self.geometry.solve_many(s[todo], y[todo], psi[todo])
            for k, rc in zip(todo, rigids):
                entries[k] = self.rigid_and_laws(s[k], y[k], psi[k], rigid=rc)
        out = []
        for k in range(s.size):
            entry = entries[k]
            out.append(self._solve_loaded(entry, float(q[k]), relative_motion, None, opposite_wheel))
            if progress is not None:
                progress(1)
        return out

    def note_range(self, s_m: float) -> None:
        """Warn (once per model and kind) where ``s`` is outside the panel's sections."""
        note = getattr(self.panel, "range_note", None)
        found = note(s_m) if note is not None else None
        if found is not None and found[0] not in self._noted:
            import warnings
            from .panel import SectionRangeWarning
            self._noted.add(found[0])
            warnings.warn(found[1], SectionRangeWarning, stacklevel=3)

    def _solve_loaded(self, entry, load_N, relative_motion, opposite_load_N, opposite_wheel=True) -> Solution:
        rigid, panel_laws, opp_laws = entry
        K = self.foundation.point_stiffness_N_per_mm if relative_motion else None
        share = share_load(panel_laws, load_N, K)
        q_opp = load_N if opposite_load_N is None else opposite_load_N
        contacts = loaded_contacts(share, load_N)
        if opp_laws and opposite_wheel:
            # the opposite wheel does not depend on the relative-motion mode: solve it once
            # per rigid case and load (the last load is kept)
            opp_key = float(q_opp)
            cached = entry.opposite_results
            if cached is None or cached[0] != opp_key:
                cached = (opp_key, tuple(loaded_contacts(share_load(opp_laws, q_opp, None), q_opp)))
                entry.opposite_results = cached
            contacts += cached[1]
        state, share_sw = contact_state(share.vertical_on("stock"), share.vertical_on("switch"), load_N,
                                        rigid.primary == "stock")
        return Solution(s_m=rigid.s_m, y_mm=rigid.y_mm, yaw_mrad=rigid.yaw_mrad, load_N=load_N,
                        relative_motion=relative_motion, state=state,
                        switch_share=float(share_sw), roll_rad=rigid.roll_rad,
                        approach_mm=share.approach_mm, stock_deflection_mm=share.stock_deflection_mm,
                        contacts=tuple(contacts), rigid=rigid)


class _Entry(tuple):
    """A cached rigid case ``(rigid, panel_laws, opposite_laws)``; also holds the
    opposite wheel's last results (they do not depend on the relative-motion mode)."""

    opposite_results = None


def loaded_contacts(share: LoadShare, load_N: float) -> list[ContactResult]:
    """The contacts of a load sharing that a solution reports: those carrying more than
    ``ACTIVE_FRACTION`` of the load (at zero load, the rigid primary points)."""
    tiny = ACTIVE_FRACTION * load_N
    out = []
    active = [c for c in share.contacts if c.vertical_force_N > tiny]
    if not active and share.contacts:
        # no load: report the rigid primary point(s) with zero force
        gmin = min(c.law.candidate.gap_mm for c in share.contacts)
        active = [c for c in share.contacts if c.law.candidate.gap_mm <= gmin]
    for c in active:
        out.append(_result(c))
    return out


def _result(c: SharedContact) -> ContactResult:
    cand = c.law.candidate
    # the patch itself is built only if asked for (ContactResult.patch, from the law)
    pmax, area = c.law.patch_summary(c.normal_approach_mm) if c.normal_approach_mm > 0.0 else (0.0, 0.0)
    return ContactResult(rail=cand.rail, y_rail_mm=cand.y_rail_mm, z_rail_mm=cand.z_rail_mm,
                         y_wheel_mm=cand.y_wheel_mm, rolling_radius_mm=cand.rolling_radius_mm,
                         contact_angle_rad=cand.contact_angle_rad, normal_force_N=c.normal_force_N,
                         vertical_force_N=c.vertical_force_N, lateral_force_N=c.lateral_force_N,
                         penetration_mm=c.normal_approach_mm, max_pressure_MPa=pmax, area_mm2=area,
                         x_offset_mm=cand.x_offset_mm, law=c.law)


#: the range of a wheel load (N), closed: both wheels' loads
LOAD_RANGE_N = (0.0, MAX_LOAD_N)


def _check_case(s_m, y_mm, yaw_mrad, load_N, opposite_load_N):
    s_m = check_real("s_m", s_m)
    y_mm = check_real("y_mm", y_mm)
    yaw_mrad = check_real("yaw_mrad", yaw_mrad)
    load_N = check_real("load_N", load_N, *LOAD_RANGE_N)
    if opposite_load_N is not None:
        opposite_load_N = check_real("opposite_load_N", opposite_load_N, *LOAD_RANGE_N)
    return s_m, y_mm, yaw_mrad, load_N, opposite_load_N


def solve(s_m: float, y_mm: float, load_N: float, yaw_mrad: float = 0.0, relative_motion: bool = True,
          *, opposite_load_N: float | None = None, opposite_wheel: bool = True,
          speed_m_s: float | None = None, angular_velocity_rad_s: float | None = None,
          lateral_velocity_m_s: float = 0.0, yaw_rate_rad_s: float = 0.0, friction: float = DEFAULT_FRICTION,
          model: ContactModel | None = None, **model_options) -> Solution:
    """Solve one case; builds a :class:`ContactModel` from ``model_options`` unless given one.

    The case's keywords are those of :meth:`ContactModel.solve`.

    Building the model costs far more than a solve: for repeated solves build a
    ``ContactModel`` once (or pass ``model=``).
    """
    if model is None:
        model = _cached_model(**model_options)
    elif model_options:
        raise InputError("model_options", sorted(model_options), "give either model= or model options, not both")
    return model.solve(s_m, y_mm, load_N, yaw_mrad=yaw_mrad, relative_motion=relative_motion,
                       opposite_load_N=opposite_load_N, opposite_wheel=opposite_wheel, speed_m_s=speed_m_s,
                       angular_velocity_rad_s=angular_velocity_rad_s, lateral_velocity_m_s=lateral_velocity_m_s,
                       yaw_rate_rad_s=yaw_rate_rad_s, friction=friction)


_MODELS: OrderedDict = OrderedDict()


def _files_state(options: dict) -> tuple:
    """Size and modification time of the model's input files: an edited file is read again."""
    out = []
    for f in input_files(**options):
        try:
            st = f.stat()
            out.append((str(f), st.st_size, st.st_mtime_ns))
        except OSError:
            out.append((str(f), None, None))
    return tuple(out)


def _cached_model(**options) -> ContactModel:
    try:
        key = (tuple(sorted(options.items())), _files_state(options))
        hash(key)
    except TypeError:
        return ContactModel(**options)
    m = _MODELS.get(key)
    if m is None:
        m = ContactModel(**options)
        _MODELS[key] = m
        if len(_MODELS) > 8:
            _MODELS.popitem(last=False)
    return m
