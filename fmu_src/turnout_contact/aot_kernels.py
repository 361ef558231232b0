"""The kernels compiled ahead of time (the FMU's ``accel.use_ahead_of_time``): the extension
module ``_compiled_kernels`` that ``build_fmu.py`` compiled from the ``accel.kernel``
functions (``fmu_support/kernel_export.py``), and the checks in front of its exports.

An export reads its arguments as the types it was compiled for; it does not dispatch, so
an array of another dtype, rank or layout would be misread. Every call is therefore checked
against the argument kinds of the kernel's exports (manifest ``_compiled_kernels.json``:
dtype, rank, contiguity where compiled for C order, writeable, int/float/bool scalars,
tuples item by item), and a call that matches none runs the kernel's plain Python form
(the same formulas, slowly), counted in :attr:`CompiledKernels.fallbacks` and warned about
once per kernel. numba is not needed at run time.
"""
from __future__ import annotations

import functools
import importlib
import importlib.machinery
import json
import os
import platform
import warnings
from collections import Counter

import numpy as np

MODULE = "_compiled_kernels"
MANIFEST = MODULE + ".json"


class Unavailable(Exception):
    """No compiled kernels for this process (the message says why)."""


def load() -> "CompiledKernels":
    """The compiled kernels shipped beside this package; ``Unavailable`` where they cannot run."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), MANIFEST)
    if not os.path.isfile(path):
        raise Unavailable("no ahead-of-time compiled kernels in this build (numba was not installed "
                          "where the FMU was built)")
    with open(path, encoding="utf-8") as f:
        manifest = json.load(f)
    host = importlib.machinery.EXTENSION_SUFFIXES[0]
    if manifest["ext_suffix"] not in importlib.machinery.EXTENSION_SUFFIXES:
        raise Unavailable(f"the compiled kernels are for CPython {manifest['python']} "
                          f"({manifest['ext_suffix']}), this is CPython {platform.python_version()} ({host})")
    if manifest["numpy"].split(".")[0] != np.__version__.split(".")[0]:
        raise Unavailable(f"the compiled kernels were built against numpy {manifest['numpy']}, "
                          f"this is numpy {np.__version__}")
    try:
        module = importlib.import_module("." + MODULE, __package__)
    except ImportError as e:
        raise Unavailable(f"the compiled kernels cannot be loaded: {e}") from None
    return CompiledKernels(module, manifest["exports"])


class CompiledKernels:
    """The exports of one compiled module, by ``accel.kernel_key``."""

    def __init__(self, module, exports: dict):
        self._module = module
        self._exports = exports
        #: calls that matched no export, by kernel (their Python form ran)
        self.fallbacks: Counter = Counter()
        #: calls that ran an export, by kernel
        self.calls: Counter = Counter()

    def exported(self) -> set:
        """The kernels with at least one export."""
        return set(self._exports)

    def wrap(self, key: str, func):
        """``func`` (the kernel ``key``) through its exports, checked; its Python form where none fits."""
        candidates = tuple((_arguments_check(e["args"]), getattr(self._module, e["export"]))
                           for e in self._exports.get(key, ()))
        fallbacks, calls = self.fallbacks, self.calls

        def call(*args, **kwargs):
            if not kwargs:
                for fits, compiled in candidates:
                    if fits(args):
                        calls[key] += 1
                        return compiled(*args)
            if not fallbacks[key]:
                warnings.warn(f"kernel {key}: no compiled form for arguments ({_kinds(args)}); its Python "
                              "form is used (same results, slower)", RuntimeWarning, stacklevel=2)
            fallbacks[key] += 1
            return func(*args, **kwargs)

        return functools.update_wrapper(call, func)


def _arguments_check(kinds: list):
    checks = tuple(_check(k) for k in kinds)
    n = len(checks)

    def fits(args) -> bool:
        if len(args) != n:
            return False
        for check, a in zip(checks, args):
            if not check(a):
                return False
        return True

    return fits


def _check(kind: dict):
    """A test that a value is of the argument kind ``kind`` (a manifest entry)."""
    k = kind["kind"]
    if k == "array":
        dtype, ndim, layout, writeable = np.dtype(kind["dtype"]), kind["ndim"], kind["layout"], kind["writeable"]
        contiguous = {"C": "C_CONTIGUOUS", "F": "F_CONTIGUOUS"}.get(layout)
        return lambda a: (type(a) is np.ndarray and a.dtype == dtype and a.ndim == ndim
                          and (contiguous is None or a.flags[contiguous]) and a.flags.aligned
                          and (a.flags.writeable or not writeable))    # read-only: only where compiled so
    if k == "float":
        dtype = np.dtype(kind["dtype"])
        python = float if dtype == np.float64 else None
        return lambda a: type(a) is python or (isinstance(a, np.floating) and a.dtype == dtype)
    if k == "int":
        dtype = np.dtype(kind["dtype"])
        python = int if dtype == np.int64 else None
        return lambda a: type(a) is python or (isinstance(a, np.integer) and a.dtype == dtype)
    if k == "bool":
        return lambda a: type(a) is bool or type(a) is np.bool_
    if k == "none":
        return lambda a: a is None
    if k == "tuple":
        items = _arguments_check(kind["items"])
        return lambda a: type(a) is tuple and items(a)
    raise ValueError(f"unknown argument kind {k!r} in {MANIFEST}")


def _kinds(args) -> str:
    def kind(a):
        if isinstance(a, np.ndarray):
            return f"array({a.dtype}, {a.ndim}d, {'C' if a.flags.c_contiguous else 'A'})"
        if isinstance(a, tuple):
            return "(" + ", ".join(kind(x) for x in a) + ")"
        return type(a).__name__
    return ", ".join(kind(a) for a in args)
