"""Frozen dataclasses that cost what a plain object costs to build.

A frozen dataclass's generated ``__init__`` stores each field through
``object.__setattr__`` (its own ``__setattr__`` refuses): about 0.2 us a field, 2.8 us for a
13-field ``ContactResult``. The results of one solve are a handful of such objects, built at
every FMU step (the table mode's step is tens of microseconds in all), so :func:`frozen`
gives the class an ``__init__`` that writes the fields straight into the new instance's
``__dict__`` (0.7 us): the same signature and defaults, the same instance; the class stays
a frozen dataclass in every other respect (assignment refused, equality, hash, ``replace``).
"""
from __future__ import annotations

from dataclasses import MISSING, dataclass, fields


def frozen(cls):
    """``dataclass(frozen=True)`` with the direct ``__init__``: for classes whose fields are all
    ``__init__`` parameters with plain defaults (no ``default_factory``, no ``__post_init__``,
    no ``__slots__``), which is what it checks."""
    cls = dataclass(frozen=True)(cls)
    fs = fields(cls)
    if (hasattr(cls, "__post_init__") or "__slots__" in vars(cls)
            or any(not f.init or f.kw_only or f.default_factory is not MISSING for f in fs)):
        raise TypeError(f"{cls.__name__}: records.frozen takes plain fields only")
    defaults = {f"_default_{f.name}": f.default for f in fs if f.default is not MISSING}
    params = ", ".join(f.name if f.default is MISSING else f"{f.name}=_default_{f.name}" for f in fs)
    body = "".join(f"\n    d[{f.name!r}] = {f.name}" for f in fs)
    namespace = {}
    exec(f"def __init__(self, {params}):\n    d = self.__dict__{body}\n", defaults, namespace)   # noqa: S102
    init = namespace["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    init.__module__ = cls.__module__
    cls.__init__ = init
    return cls
