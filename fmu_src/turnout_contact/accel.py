"""Optional compiled kernels: numba's JIT, an ahead-of-time build of the same kernels, or numpy.

The solver is numpy code throughout; its inner loops (the rigid geometry's roll
iteration, candidate search and separation fields, the ANALYN set-up, force law and
pressures, the load sharing's root find) also have loop forms, the functions decorated
with :func:`kernel`, that give the same results (to rounding, about 1e-13) several times
faster when compiled. They are compiled

* by numba's JIT when numba can be imported (``pip install "turnout-contact[fast]"``), the
  environment variable ``TURNOUT_CONTACT_NUMBA`` is not ``0`` and neither :func:`disable`
  nor :func:`use_ahead_of_time` was called. Compiled code is cached on disk next to the
  sources (numba's ``cache=True``), so the compile cost is paid once per installation;
* ahead of time (:func:`use_ahead_of_time`, the FMU: its instances must start in well
  under a second, and the JIT would compile for seconds in every new extraction folder):
  an extension module that ``build_fmu.py`` compiled from these same kernel sources
  (``fmu_support/kernel_export.py``), loaded by ``aot_kernels.py``; numba is not imported.

Either way the kernels keep one implementation, their Python source. Every decorated
function is recorded in :data:`registry` by :func:`kernel_key`, the name the
ahead-of-time module exports it under.
"""
from __future__ import annotations

import importlib.util
import os

_ENV = "TURNOUT_CONTACT_NUMBA"
_enabled: bool | None = None
_OFF = ("0", "false", "no", "off")
#: the ahead-of-time module's exports (``aot_kernels.CompiledKernels``) when that backend is in use
_compiled = None
_refused: str | None = None      # why use_ahead_of_time could not
#: every function decorated with :func:`kernel` so far, by :func:`kernel_key`
registry: dict = {}


def enabled() -> bool:
    """True when compiled kernels are used (decided on the first call)."""
    global _enabled
    if _enabled is None:
        _enabled = not _switched_off() and _have_numba()
    return _enabled


def _switched_off() -> bool:
    return os.environ.get(_ENV, "1").strip().lower() in _OFF


def disable() -> None:
    """Use the numpy implementation from now on, in this process."""
    global _enabled
    _enabled = False


def use_ahead_of_time() -> str | None:
    """Use the ahead-of-time compiled kernels shipped beside this package (``aot_kernels``) from
    now on, in this process; None when they are in use, else why not (numpy is used then).

    Must be called before any kernel module is imported (they are imported on first use,
    :func:`lazy_module`): a kernel already defined keeps the backend it was defined with.
    """
    global _enabled, _refused
    if _compiled is None and _refused is None:
        if registry:
            _refused = f"kernels already defined for the {'JIT' if _enabled else 'numpy'} backend"
        elif _switched_off():
            _refused = f"switched off by the environment ({_ENV}={os.environ[_ENV]})"
        else:
            from . import aot_kernels
            try:
                use_exports(aot_kernels.load())
            except aot_kernels.Unavailable as e:
                _refused = str(e)
        if _refused is not None:
            _enabled = False            # numpy from now on, never the JIT's compile pause
    return _refused


def use_exports(exports) -> None:
    """Every kernel defined from now on is ``exports.wrap(kernel_key(func), func)``: the
    ahead-of-time module's (``aot_kernels.CompiledKernels``), or the recorder of the argument
    kinds they are compiled for (``fmu_support/kernel_export.py``). Kernels enabled."""
    global _enabled, _compiled
    _compiled, _enabled = exports, True


def ahead_of_time():
    """The exports in use (``aot_kernels.CompiledKernels``, see :func:`use_exports`), or None."""
    return _compiled


def _have_numba() -> bool:
    # found, not imported: importing numba costs a few tenths of a second
    return importlib.util.find_spec("numba") is not None


def lazy_module(name: str, package: str):
    """A function returning the module ``name`` (relative to ``package``, e.g. ``"._kernels"``),
    imported on its first call: a kernel module imports numba (slow) and often constants of the
    module that uses it (which must have finished loading). Later calls return it at once."""
    module = None

    def get():
        nonlocal module
        if module is None:
            module = importlib.import_module(name, package)
        return module

    return get


def kernel_key(func) -> str:
    """``func``'s name independent of where the package is imported from: its module relative to
    this package (the FMU imports it under a private name) and its qualified name,
    e.g. ``geometry._kernels:_case``."""
    module = func.__module__
    root = __name__.rpartition(".")[0]
    if module.startswith(root + "."):
        module = module[len(root) + 1:]
    return f"{module}:{func.__qualname__}"


def kernel(func):
    """``func`` compiled: by numba's JIT (nopython, cached on disk, compiled on the first call),
    or the ahead-of-time module's exports of it, when the kernels are enabled.

    Otherwise the plain function is returned, and numba is not even imported; callers
    check :func:`enabled` and take their numpy path then.
    """
    registry[kernel_key(func)] = func
    if _compiled is not None:
        return _compiled.wrap(kernel_key(func), func)
    if not enabled():
        return func
    import numba
    return numba.njit(cache=True, nogil=True)(func)
