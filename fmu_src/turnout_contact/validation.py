"""Small checks shared by the library, the CLI and the FMU adapter."""
from __future__ import annotations

import math

import numpy as np

from .errors import InputError


def check_real(name: str, value, lo: float | None = None, hi: float | None = None,
               lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``value`` as float, or raise InputError naming it.

    ``lo``/``hi`` bound the valid range (closed unless ``*_open``).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(name, value, f"expected a real number, got {type(value).__name__}")
    v = float(value)
    if math.isnan(v):
        raise InputError(name, value, "is NaN")
    if math.isinf(v):
        raise InputError(name, value, "is infinite")
    # (the range text only for the message: building it costs more than the checks)
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise InputError(name, value, "is below the valid range", _range_text(lo, hi, lo_open, hi_open))
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise InputError(name, value, "is above the valid range", _range_text(lo, hi, lo_open, hi_open))
    return v


def check_positive(name: str, value) -> float:
    """A strictly positive finite real."""
    return check_real(name, value, lo=0.0, lo_open=True)


def check_real_array(name: str, value) -> np.ndarray:
    """A finite float array (scalars become 0-d arrays)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(name, value, "expected real numbers") from None
    if arr.size and not np.isfinite(arr).all():    # (the method: np.all's wrapper costs more on small arrays)
        bad = arr[~np.isfinite(arr)].flat[0]
        raise InputError(name, float(bad), "contains a non-finite value")
    return arr


def _range_text(lo, hi, lo_open, hi_open) -> str | None:
    if lo is None and hi is None:
        return None
    left = "(" if lo_open else "["
    right = ")" if hi_open else "]"
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    if lo is None:
        left = "("
    if hi is None:
        right = ")"
    return f"{left}{lo_s}, {hi_s}{right}"
