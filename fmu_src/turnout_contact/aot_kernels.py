"""The kernels compiled ahead of time (the FMU's ``accel.use_ahead_of_time``): the extension
module ``_compiled_kernels`` that ``build_fmu.py`` compiled from the ``accel.kernel``
functions (``fmu_support/kernel_export.py``), and the checks in front of its exports.

An export reads its arguments as the types it was compiled for; it does not dispatch, so
an array of another dtype, rank or layout would be misread. Every call is therefore checked
against the argument kinds of the kernel's exports (manifest ``_compiled_kernels.json``:
dtype, rank, contiguity where compiled for C order, writeable, int/float/bool scalars,
tuples item by item), and a call that matches none runs the kernel's plain Python form
(the same formulas, slowly), counted in :attr:`CompiledKernels.fallbacks` and warned about
(RuntimeWarning, at every such call: Python's filters show it once per place, and the FMU
runtime logs it once per instance, at warning status; the kernels that Python form calls in
turn are counted, not warned about). numba is not needed at run time.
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
        # a kernel's Python form is running (its inner calls are not told again); one flag, as the
        # FMU runtime makes one call at a time
        self._in_python_form = False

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
            fallbacks[key] += 1
            if self._in_python_form:    # inside another kernel's Python form: that one was warned about
                return func(*args, **kwargs)
            # every time, not once per process: the filters keep it from flooding, and each FMU
            # instance (its own log; one after fmi2Reset too) is told about its slow steps
            warnings.warn(f"kernel {key}: no compiled form for arguments ({_kinds(args)}); its Python "
                          "form is used (same results, slower)", RuntimeWarning, stacklevel=2)
            self._in_python_form = True
            try:
                return func(*args, **kwargs)
            finally:
                self._in_python_form = False

        return functools.update_wrapper(call, func)


def _arguments_check(kinds: list):
    """``fits(args)``: whether ``args`` are of the argument kinds ``kinds`` (manifest entries).

    One generated expression over all arguments: ``_case`` takes 23 arguments, tuples of arrays
    among them, and a test function per argument cost 30 us a call, this 8 us."""
    constants = {"ndarray": np.ndarray, "floating": np.floating, "integer": np.integer, "bool_": np.bool_}
    terms = [f"len(args) == {len(kinds)}"] + [_condition(k, f"args[{i}]", constants) for i, k in enumerate(kinds)]
    return eval("lambda args: " + " and ".join(terms), constants)   # noqa: S307 (text built here from the manifest's kinds)


def _condition(kind: dict, x: str, constants: dict) -> str:
    """A Python condition that ``x`` is of the argument kind ``kind`` (constants it names go into ``constants``)."""
    k = kind["kind"]
    if k == "array":
        d = f"D{len(constants)}"
        constants[d] = np.dtype(kind["dtype"])
        flags = ["f.aligned"]
        if kind["layout"] in ("C", "F"):
            flags.append(f"f.{'c' if kind['layout'] == 'C' else 'f'}_contiguous")
        if kind["writeable"]:           # read-only arrays fit both (an export compiled read-only only reads)
            flags.append("f.writeable")
        return (f"(type({x}) is ndarray and ({x}.dtype is {d} or {x}.dtype == {d}) and {x}.ndim == {int(kind['ndim'])}"
                f" and (f := {x}.flags).{' and f.'.join(f[2:] for f in flags)})")
    if k in ("float", "int"):
        d = f"D{len(constants)}"
        constants[d] = np.dtype(kind["dtype"])
        python = {"float": ("float", "float64"), "int": ("int", "int64")}[k]
        own = f"type({x}) is {python[0]} or " if constants[d] == np.dtype(python[1]) else ""
        return f"({own}(isinstance({x}, {'floating' if k == 'float' else 'integer'}) and {x}.dtype == {d}))"
    if k == "bool":
        return f"(type({x}) is bool or type({x}) is bool_)"
    if k == "none":
        return f"({x} is None)"
    if k == "tuple":
        items = [_condition(item, f"{x}[{i}]", constants) for i, item in enumerate(kind["items"])]
        return f"(type({x}) is tuple and len({x}) == {len(items)}" + "".join(f" and {c}" for c in items) + ")"
    raise ValueError(f"unknown argument kind {k!r} in {MANIFEST}")


def _kinds(args) -> str:
    def kind(a):
        if isinstance(a, np.ndarray):
            return f"array({a.dtype}, {a.ndim}d, {'C' if a.flags.c_contiguous else 'A'})"
        if isinstance(a, tuple):
            return "(" + ", ".join(kind(x) for x in a) + ")"
        return type(a).__name__
    return ", ".join(kind(a) for a in args)
