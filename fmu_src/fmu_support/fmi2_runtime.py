"""Python half of the FMU's own runtime: the FMI 2.0 co-simulation rules around a pythonfmu slave.

The C half (``runtime/fmi2_api.c``, the FMU's binary) checks the C arguments, takes the
GIL and calls the functions and ``Instance`` methods here; they answer with an FMI
status and queue the log messages the C half passes to the host's logger.

This file is loaded once per process and FMU build, as the root of a package whose name
is private to the build (``_fmu_<model>_<guid>``), with the FMU's ``resources`` folder as
its ``__path__``. The slave module and the solver package beside it are imported as its
submodules, so that

* a host's own modules of the same names (another ``turnout_contact``, another
  ``pythonfmu``) are never used or touched, and another build of the FMU in the same
  process has its own package. The slave module keeps its plain imports
  (``from pythonfmu import Fmi2Slave``, ``from turnout_contact.model import ...``): its
  ``__import__`` maps the names of the packages shipped in ``resources/`` to their
  private copies (``bundled_import``);
* the slave module runs once per process, not once per instance;
* the solver's compiled kernels (``turnout_contact/_compiled_kernels.*.so``, built by
  ``kernel_export.py``) load the same way, as a submodule of the private package: once per
  process and build, never again for a later extraction folder;
* a later extraction of the same build (fmpy unpacks every ``simulate_fmu`` into a new
  temporary folder and deletes it afterwards) keeps the loaded modules and points their
  packages' ``__path__`` at the folders that still exist, so lazy imports keep working.

Nothing here calls back into C and nothing is registered with the host's interpreter
(no atexit handler, no thread): the host may unload the binary and exit at any time.
"""
import builtins
import importlib.util
import math
import operator
import os
import struct
import sys
import threading
import types
import warnings
from enum import IntEnum


class Status(IntEnum):
    OK = 0
    WARNING = 1
    DISCARD = 2
    ERROR = 3
    FATAL = 4


class Mode(IntEnum):
    """The FMI 2.0 co-simulation states an instance moves through."""
    INSTANTIATED = 0
    INITIALIZATION = 1
    STEPPING = 2          # slaveInitialized
    TERMINATED = 3


# pythonfmu's variable classes by name (this module imports nothing of pythonfmu: the
# slave's own copy is used) and the memoryview formats of their C arrays
_TYPES = {"R": ("Real", "d"), "I": ("Integer", "i"), "B": ("Boolean", "i"), "S": ("String", None)}
#: categories of modelDescription.xml's LogCategories for each status (pythonfmu's names)
_CATEGORY = {Status.OK: "logAll", Status.WARNING: "logStatusWarning", Status.DISCARD: "logStatusDiscard",
             Status.ERROR: "logStatusError", Status.FATAL: "logStatusFatal"}
#: One call at a time into this build's slaves. The GIL serialises their Python code anyway;
#: the lock keeps a call whole (warnings capture, log queue) when a master steps instances
#: from several threads. A threading lock releases the GIL while it waits.
_lock = threading.RLock()
#: Python warnings logged per instance at most (a warning whose text changed every step would flood)
MAX_PYTHON_WARNINGS = 50
#: value-reference arrays an instance keeps resolved (hosts pass the same few arrays every step)
MAX_RESOLVED_ARRAYS = 64
_resource_dirs: list = []      # extraction folders of this build, newest first


def instantiate(instance_name: str, resources: str, visible: int, logging_on: int) -> "Instance":
    with _lock:
        _use_resources(resources)
        return Instance(instance_name, resources, bool(visible), bool(logging_on))


# ------------------------------------------------------------------ the build's private package
def _use_resources(resources: str) -> None:
    """Make ``resources`` the first place this build's packages import from."""
    resources = os.path.abspath(resources)
    keep = [d for d in _resource_dirs if d != resources and os.path.isdir(d)]
    _resource_dirs[:] = [resources] + keep
    prefix = __name__ + "."
    for name, module in list(sys.modules.items()):
        if name == __name__ or name.startswith(prefix):
            if isinstance(getattr(module, "__path__", None), list):
                sub = name[len(__name__):].lstrip(".").split(".") if name != __name__ else []
                module.__path__[:] = [os.path.join(d, *sub) for d in _resource_dirs]


_slave_class = None
_bundled: set = set()          # top-level packages and modules shipped in resources/


def bundled_import(name, globals=None, locals=None, fromlist=(), level=0):
    """``__import__`` for the slave module: a name shipped in resources/ is this build's copy."""
    top = name.partition(".")[0]
    if level != 0 or top not in _bundled:
        return builtins.__import__(name, globals, locals, fromlist, level)
    module = builtins.__import__(f"{__name__}.{name}", globals, locals, fromlist, 0)
    return module if fromlist else sys.modules[f"{__name__}.{top}"]


def _shipped(resources: str, slave_module: str) -> set:
    """Packages and modules in resources/ but the slave's own module and this file."""
    own = {slave_module, os.path.splitext(os.path.basename(__file__))[0]}
    names = set()
    for entry in os.listdir(resources):
        if os.path.isfile(os.path.join(resources, entry, "__init__.py")):
            names.add(entry)
        elif entry.endswith(".py") and entry[:-3] not in own:
            names.add(entry[:-3])
    return names


def slave_class():
    """The Fmi2Slave subclass of the module named in resources/slavemodule.txt (pythonfmu's file)."""
    global _slave_class
    if _slave_class is None:
        resources = _resource_dirs[0]
        with open(os.path.join(resources, "slavemodule.txt"), encoding="utf-8") as f:
            module_name = f.readline().strip()
        _bundled.update(_shipped(resources, module_name))
        full = f"{__name__}.{module_name}"
        spec = importlib.util.spec_from_file_location(full, os.path.join(resources, module_name + ".py"))
        module = importlib.util.module_from_spec(spec)
        module.__builtins__ = dict(vars(builtins), __import__=bundled_import)
        sys.modules[full] = module
        try:
            spec.loader.exec_module(module)
        except BaseException:
            del sys.modules[full]
            raise
        classes = [c for c in vars(module).values() if isinstance(c, type) and c.__module__ == full
                   and any(b.__name__ == "Fmi2Slave" for b in c.__mro__[1:])]
        if not classes:
            raise ImportError(f"no Fmi2Slave subclass defined in {module_name}")
        deepest = max(len(c.__mro__) for c in classes)
        chosen = [c for c in classes if len(c.__mro__) == deepest]
        if len(chosen) > 1:
            raise ImportError(f"several Fmi2Slave subclasses in {module_name}: {[c.__name__ for c in chosen]}")
        _slave_class = chosen[0]
    return _slave_class


# ------------------------------------------------------------------ the FMI rules
def may_set(var, mode: Mode):
    """None if ``var`` may be set in ``mode``, else the reason (FMI 2.0, section 4.2.4)."""
    # pythonfmu leaves both unset (None) where the XML takes FMI's defaults
    causality = var.causality.name if var.causality is not None else "local"
    variability = var.variability.name if var.variability is not None else "continuous"
    if variability == "constant":
        return "it is a constant"
    if causality not in ("input", "parameter"):
        return f"it is {'an' if causality[0] in 'aeiou' else 'a'} {causality} variable"
    if mode in (Mode.INSTANTIATED, Mode.INITIALIZATION):
        return None
    if mode == Mode.STEPPING:
        if causality == "input" or variability == "tunable":
            return None
        return f"it is a {variability} parameter, which can only be set before fmi2ExitInitializationMode"
    return "the instance is terminated (only fmi2Reset or fmi2FreeInstance may follow)"


# ------------------------------------------------------------------ value access
_accessor_codes: dict = {}     # slave class -> {code of pythonfmu's own accessor: "get" | "set"}


def _plain_accessor_codes(cls) -> dict:
    """The code of pythonfmu's own getter and setter (the lambdas ``Fmi2Slave.register_variable``
    gives a variable without its own): ``getattr``/``setattr`` of the owner's attribute named
    ``var.local_name``. Empty if this pythonfmu has no such lambdas (then every access calls
    the variable's getter or setter)."""
    codes = _accessor_codes.get(cls)
    if codes is None:
        base = next((b for b in cls.__mro__ if b.__name__ == "Fmi2Slave"), None)
        register = getattr(getattr(base, "register_variable", None), "__code__", None)
        codes = {}
        for c in (register.co_consts if register else ()):
            if isinstance(c, types.CodeType) and set(c.co_freevars) == {"owner", "var"}:
                if c.co_names == ("getattr", "local_name") and c.co_argcount == 0:
                    codes[c] = "get"
                elif c.co_names == ("setattr", "local_name") and c.co_argcount == 1:
                    codes[c] = "set"
        _accessor_codes[cls] = codes
    return codes


def _plain_attribute(slave, accessor, role: str):
    """The name of the slave's attribute that ``accessor`` (a variable's getter or setter) reads
    or writes if it is pythonfmu's own accessor of an attribute of the slave itself, else None."""
    code = getattr(accessor, "__code__", None)
    if _plain_accessor_codes(type(slave)).get(code) != role:
        return None
    cells = dict(zip(code.co_freevars, (c.cell_contents for c in accessor.__closure__)))
    return cells["var"].local_name if cells["owner"] is slave else None


class _Access:
    """A value-reference array of one type, resolved for one slave: its variables, the FMI
    rules' verdict on setting them in each mode, and the fastest equivalent way to read and
    write them. Kept per instance and array (``Instance._resolve``), dropped with the slave."""

    def __init__(self, slave, kind: str, variables):
        self.variables = variables
        self.refusals = {}                      # Mode -> the refusal message, or None
        fmt = _TYPES[kind][1]
        # pythonfmu's own getters are getattr(slave, name): all of them in one attrgetter call
        names = [_plain_attribute(slave, v.getter, "get") for v in variables]
        self.read = None
        if variables and fmt and None not in names:
            many = operator.attrgetter(*names)
            self.read = many if len(names) > 1 else (lambda obj: (many(obj),))
        self.pack = struct.Struct(f"{len(variables)}{fmt}").pack_into if fmt else None
        # pythonfmu's own setters are setattr(slave, name, v); where that can only store into the
        # instance's __dict__ (no property or slot of that name, no __setattr__ of the class),
        # nothing can raise or warn: one dict update
        names = [_plain_attribute(slave, v.setter, "set") if v.setter is not None else None for v in variables]
        cls = type(slave)
        plain = (None not in names and cls.__setattr__ is object.__setattr__ and hasattr(slave, "__dict__")
                 and not any(hasattr(cls, n) for n in names))
        self.store = names if plain else None

    def refusal(self, mode: Mode):
        """Why these variables cannot be set in ``mode`` (the first that cannot), or None."""
        if mode not in self.refusals:
            why = None
            for var in self.variables:
                why = may_set(var, mode)
                if why is None and var.setter is None:
                    why = "it has no setter"
                if why:
                    why = f"{var.name} cannot be set: {why}"
                    break
            self.refusals[mode] = why
        return self.refusals[mode]


class Instance:
    """One FMU instance: the slave object, the FMI state and the queued log messages."""

    def __init__(self, instance_name, resources, visible, logging_on):
        self.instance_name, self.resources, self.visible = instance_name, resources, visible
        self.logging_on = logging_on
        self.categories = None          # None: all categories
        self._log = []                  # (status, category, message, selectable)
        self._new_slave()

    def _new_slave(self):
        self.slave = slave_class()(instance_name=self.instance_name, resources=self.resources,
                                   visible=self.visible)
        self.vars = self.slave.vars
        self.mode = Mode.INSTANTIATED
        self.time = 0.0
        self.terminate_requested = False
        self._warned = set()            # Python warnings already logged
        self._resolved = {}             # (kind, value-reference bytes) -> _Access of this slave

    # ---- logging -----------------------------------------------------------------------
    def log(self, status: Status, message: str, category=None, selectable: bool = False):
        """Queue a message. Only ``selectable`` ones (the slave's) obey the categories chosen
        with fmi2SetDebugLogging; what the runtime says about a call always reaches the host."""
        self._log.append((int(status), category or _CATEGORY[Status(status)], message, selectable))

    def error(self, message: str) -> Status:
        self.log(Status.ERROR, message)
        return Status.ERROR

    def _take_slave_messages(self):
        """Move what the slave logged (pythonfmu's log_queue) into this instance's queue."""
        if self.slave is not None and self.slave.log_queue:
            for m in self.slave.log_queue:
                self.log(int(m.status), str(m.msg), m.category, selectable=True)
            self.slave.log_queue.clear()

    def take_log(self) -> bytes:
        """The queued messages the host should see, as records for the C half."""
        self._take_slave_messages()
        if not self._log:
            return b""
        out = []
        for status, category, message, selectable in self._log:
            if status < Status.WARNING and not self.logging_on:
                continue
            if selectable and self.logging_on and self.categories is not None and category not in self.categories \
                    and status < Status.ERROR:
                continue
            out.append(b"%c%s\0%s\0" % (48 + status, category.encode(), message.replace("\0", " ").encode(
                "utf-8", "replace")))
        self._log.clear()
        return b"".join(out)

    def _slave_call(self, function: str, method, *args):
        """Run a slave method: its Python warnings go to the log (once each), an exception
        becomes fmi2Error with its message. Returns (ok, result)."""
        with warnings.catch_warnings(record=True) as caught:
            # only "always" (the host's filters are back on exit): on the emptied list
            # simplefilter appends without first looking for a duplicate to remove (a raised
            # ValueError each step, half a microsecond)
            warnings.resetwarnings()
            warnings.simplefilter("always", append=True)
            try:
                result = method(*args)
                ok = True
            except Exception as e:      # the host keeps running; the message says what failed
                result, ok = None, False
                self.error(f"{function}: {type(e).__name__}: {e}")
        for w in caught:        # each text once per place, and not more than a bounded number in all
            key = (w.category.__name__, w.filename, w.lineno, str(w.message))
            if key in self._warned or len(self._warned) > MAX_PYTHON_WARNINGS:
                continue
            self._warned.add(key)
            if len(self._warned) > MAX_PYTHON_WARNINGS:
                self.log(Status.WARNING, f"more than {MAX_PYTHON_WARNINGS} different Python warnings: "
                                         "no more are logged for this instance")
            else:
                self.log(Status.WARNING, f"{w.category.__name__}: {w.message}", selectable=True)
        return ok, result

    def _errors_since(self, n_before: int) -> bool:
        return any(m.status >= Status.ERROR for m in self.slave.log_queue[n_before:]) or \
            any(m[0] >= Status.ERROR for m in self._log)

    def _in_mode(self, function: str, *modes: Mode):
        if self.mode in modes:
            return None
        allowed = " or ".join(m.name.lower() for m in modes)
        return self.error(f"{function} is not allowed now: the instance is {self.mode.name.lower()}, "
                          f"{function} needs {allowed}")

    # ---- life cycle ----------------------------------------------------------------------
    def set_debug_logging(self, on: int, categories: bytes) -> Status:
        with _lock:
            names = [c.decode("utf-8", "replace") for c in categories.split(b"\0")[:-1]]
            known = set(self.slave.log_categories)
            unknown = [c for c in names if c not in known]
            self.logging_on = bool(on)
            self.categories = set(names) if names else None
            if unknown:
                self.log(Status.WARNING, f"fmi2SetDebugLogging: unknown log categories {unknown} "
                                         f"(known: {sorted(known)})")
                return Status.WARNING
            return Status.OK

    def setup_experiment(self, tol_defined, tol, start, stop_defined, stop) -> Status:
        with _lock:
            refused = self._in_mode("fmi2SetupExperiment", Mode.INSTANTIATED)
            if refused:
                return refused
            if not math.isfinite(start) or (stop_defined and not (math.isfinite(stop) and stop >= start)):
                return self.error(f"fmi2SetupExperiment: startTime = {start!r}, stopTime = {stop!r}: start must be "
                                  "finite and stop finite and not before start")
            self.time = start
            ok, _ = self._slave_call("fmi2SetupExperiment", self.slave.setup_experiment, start,
                                     stop if stop_defined else None, tol if tol_defined else None)
            return Status.OK if ok else Status.ERROR

    def enter_initialization_mode(self) -> Status:
        with _lock:
            refused = self._in_mode("fmi2EnterInitializationMode", Mode.INSTANTIATED)
            if refused:
                return refused
            self.mode = Mode.INITIALIZATION
            ok, _ = self._slave_call("fmi2EnterInitializationMode", self.slave.enter_initialization_mode)
            return Status.OK if ok else Status.ERROR

    def exit_initialization_mode(self) -> Status:
        # pythonfmu's exit_initialization_mode returns nothing: an error the slave logs (a
        # model that cannot be built from the parameters) makes the call fmi2Error.
        with _lock:
            refused = self._in_mode("fmi2ExitInitializationMode", Mode.INITIALIZATION)
            if refused:
                return refused
            n_before = len(self.slave.log_queue)
            self.mode = Mode.STEPPING
            ok, _ = self._slave_call("fmi2ExitInitializationMode", self.slave.exit_initialization_mode)
            return Status.ERROR if not ok or self._errors_since(n_before) else Status.OK

    def do_step(self, t: float, h: float, no_prior: int) -> Status:
        with _lock:
            refused = self._in_mode("fmi2DoStep", Mode.STEPPING)
            if refused:
                return refused
            if not (math.isfinite(h) and h > 0.0) or not math.isfinite(t):
                return self.error(f"fmi2DoStep: communicationStepSize = {h!r} at currentCommunicationPoint = "
                                  f"{t!r}: the step size must be finite and positive, the time finite")
            ok, result = self._slave_call("fmi2DoStep", self.slave.do_step, t, h)
            if not ok:
                return Status.ERROR
            # A discarded step asks the master to end the run (fmi2GetBooleanStatus(fmi2Terminated)),
            # as pythonfmu does: fmpy's simulate_fmu then stops cleanly instead of retrying the
            # same step for ever; a master that steps on by itself may continue.
            self.terminate_requested = not result
            if not result:
                return Status.DISCARD
            self.time = t + h
            return Status.OK

    def terminate(self) -> Status:
        with _lock:
            refused = self._in_mode("fmi2Terminate", Mode.STEPPING)
            if refused:
                return refused
            self.mode = Mode.TERMINATED
            ok, _ = self._slave_call("fmi2Terminate", self.slave.terminate)
            return Status.OK if ok else Status.ERROR

    def reset(self) -> Status:
        with _lock:
            ok, _ = self._slave_call("fmi2Reset", self._new_slave)
            return Status.OK if ok else Status.ERROR

    def free(self) -> None:
        with _lock:
            self._take_slave_messages()     # the C half passes them on after this call
            self.slave = self.vars = None
            self._resolved = {}

    def last_successful_time(self) -> float:
        return float(self.time)

    def wants_to_terminate(self) -> int:
        return int(self.terminate_requested)

    # ---- values ------------------------------------------------------------------------------
    def _variables(self, function: str, kind: str, vrs):
        """The variables behind the value references, or a Status if one is unknown or of another type."""
        type_name = _TYPES[kind][0]
        out = []
        for vr in vrs:
            var = self.vars.get(vr)
            if var is None:
                return self.error(f"{function}: unknown value reference {vr} (this FMU has 0 to {len(self.vars) - 1})")
            if type(var).__name__ != type_name:
                return self.error(f"{function}: value reference {vr} ({var.name}) is of type "
                                  f"{type(var).__name__}, not {type_name}")
            out.append(var)
        return out

    def _resolve(self, function: str, kind: str, vrs: memoryview):
        """The _Access of a value-reference array (resolved on its first use by this slave), or a
        Status if a reference is unknown or of another type (refused every time, never kept)."""
        key = (kind, vrs.tobytes())
        access = self._resolved.get(key)
        if access is None:
            variables = self._variables(function, kind, vrs.cast("I"))
            if isinstance(variables, Status):
                return variables
            if len(self._resolved) >= MAX_RESOLVED_ARRAYS:
                self._resolved.clear()
            access = self._resolved[key] = _Access(self.slave, kind, variables)
        return access

    def get(self, function: str, kind: str, vrs: memoryview, values: memoryview) -> Status:
        with _lock:
            access = self._resolve(function, kind, vrs)
            if isinstance(access, Status):
                return access
            try:
                if access.read is not None:
                    got = access.read(self.slave)
                    try:
                        access.pack(values, 0, *(map(bool, got) if kind == "B" else got))
                        return Status.OK
                    except struct.error:   # a value struct does not take as it is: converted one by one
                        pass
                else:
                    got = [var.getter() for var in access.variables]
                out = values.cast(_TYPES[kind][1])
                convert = float if kind == "R" else int
                for i, value in enumerate(got):
                    out[i] = convert(bool(value) if kind == "B" else value)
            except Exception as e:
                return self.error(f"{function}: {type(e).__name__}: {e}")
            return Status.OK

    def set(self, function: str, kind: str, vrs: memoryview, values: memoryview) -> Status:
        with _lock:
            access = self._resolve(function, kind, vrs)
            if isinstance(access, Status):
                return access
            new = values.cast(_TYPES[kind][1]).tolist()
            if kind == "B":
                new = [bool(v) for v in new]
            return self._assign(function, access, new)

    def get_string(self, vrs: memoryview):
        with _lock:
            access = self._resolve("fmi2GetString", "S", vrs)
            if isinstance(access, Status):
                return int(access)
            try:
                return b"".join(str(var.getter()).replace("\0", " ").encode("utf-8") + b"\0"
                                for var in access.variables)
            except Exception as e:
                return int(self.error(f"fmi2GetString: {type(e).__name__}: {e}"))

    def set_string(self, vrs: memoryview, values: bytes) -> Status:
        with _lock:
            access = self._resolve("fmi2SetString", "S", vrs)
            if isinstance(access, Status):
                return access
            new = [v.decode("utf-8", "replace") for v in values.split(b"\0")[:-1]]
            return self._assign("fmi2SetString", access, new)

    def _assign(self, function: str, access: _Access, new) -> Status:
        why = access.refusal(self.mode)     # all or nothing: refused before anything is set
        if why:
            return self.error(f"{function}: {why}")
        if access.store is not None:
            vars(self.slave).update(zip(access.store, new))
            return Status.OK
        ok, _ = self._slave_call(function, self._set_each, access.variables, new)
        return Status.OK if ok else Status.ERROR

    @staticmethod
    def _set_each(variables, new):
        for var, value in zip(variables, new):
            var.setter(value)

    # ---- FMU state ---------------------------------------------------------------------------
    # _get_fmu_state and friends are pythonfmu's hooks for a runtime (its own C++ one calls them)
    def get_state(self):
        with _lock:
            ok, state = self._slave_call("fmi2GetFMUstate", self.slave._get_fmu_state)
            if not ok:
                raise RuntimeError("the slave could not save its state")
            return state

    def set_state(self, state) -> Status:
        with _lock:
            ok, _ = self._slave_call("fmi2SetFMUstate", self.slave._set_fmu_state, state)
            return Status.OK if ok else Status.ERROR

    def state_to_bytes(self, state) -> bytes:
        with _lock:
            return type(self.slave)._fmu_state_to_bytes(state)

    def state_from_bytes(self, data: bytes):
        with _lock:
            return type(self.slave)._fmu_state_from_bytes(data)
