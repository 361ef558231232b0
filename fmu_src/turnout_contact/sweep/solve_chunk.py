"""Solve one chunk into table rows; the same function runs in-process and on Dask workers."""
from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np

from .spec import MODE_NAMES, Chunk

#: models built in this process (a Dask worker keeps its own), keyed by their arguments
_MODELS: OrderedDict = OrderedDict()
_MAX_MODELS = 4


def model_for(model_items: tuple, inputs: tuple = ()):
    """The ContactModel of these arguments, built once per process.

    ``inputs`` (a chunk's file contents hashes) is part of the key: a file edited
    between two runs in one process gives a new model, not the one read before.
    """
    key = (model_items, inputs)
    m = _MODELS.get(key)
    if m is None:
        from ..model import ContactModel
        m = ContactModel(**dict(model_items))
        _MODELS[key] = m
        if len(_MODELS) > _MAX_MODELS:
            _MODELS.popitem(last=False)
    else:
        _MODELS.move_to_end(key)
    return m


def warm_up(chunk: Chunk) -> None:
    """Solve the chunk's first case here and forget the result: builds its model and, with
    numba, compiles the kernels once (a bad case or model is left for the chunk to report)."""
    from .. import accel
    if not accel.enabled():
        return
    try:
        model_for(chunk.model, chunk.inputs).solve(chunk.s[0], chunk.y[0], chunk.load[0], yaw_mrad=chunk.yaw[0],
                                     relative_motion=chunk.modes[0], opposite_wheel=False)
    except Exception:  # noqa: BLE001 - reported by solve_chunk in its rows
        pass


def solve_chunk(chunk: Chunk, progress=None) -> list[dict]:
    """Rows of the chunk: for each case (s, y, load, yaw in grid order) one row per mode.

    A case that fails (bad input, no equilibrium) gives a row with ``state = "error"``
    and the message; the chunk goes on. A model that cannot be built makes every row an error.
    """
    S, Y, Q, P = (a.ravel() for a in np.meshgrid(chunk.s, chunk.y, chunk.load, chunk.yaw, indexing="ij"))
    try:
        model = model_for(chunk.model, chunk.inputs)
    except Exception as exc:  # noqa: BLE001 - reported in every row of the chunk
        model, model_error = None, _message(exc)
    per_mode = []
    for mode in chunk.modes:
        if model is None:
            rows = [_error_row(S[k], Y[k], Q[k], P[k], mode, model_error) for k in range(S.size)]
            if progress is not None:
                progress(S.size)
        else:
            rows = _solve_mode(model, S, Y, Q, P, mode, progress)
        per_mode.append(rows)
    params = dict(chunk.params)
    out = []
    for k in range(S.size):
        for rows in per_mode:
            out.append({**rows[k], **params})
    return out


def _solve_mode(model, S, Y, Q, P, mode, progress) -> list[dict]:
    return _solve_batch(model, np.arange(S.size), S, Y, Q, P, mode, progress)


def _solve_batch(model, idx, S, Y, Q, P, mode, progress) -> list[dict]:
    """Solve the cases ``idx`` vectorised; when one fails, halve the batch until it is isolated.

    Halving keeps the rigid geometry vectorised (a case-by-case fallback costs
    several times more), and cases already solved stay in the model's cache.
    """
    ticks = []     # counted only once the batch succeeds, so a retried case is not counted twice
    try:
        # a row holds the panel side only: the opposite wheel's laws and patches are not needed
        sols = model.solve_many(S[idx], Y[idx], Q[idx], P[idx], relative_motion=mode, progress=ticks.append,
                                opposite_wheel=False)
    except Exception as exc:  # noqa: BLE001 - some case is bad: isolate it, the rest still solve
        if idx.size == 1:
            k = int(idx[0])
            if progress is not None:
                progress(1)
            return [_error_row(S[k], Y[k], Q[k], P[k], mode, _message(exc))]
        half = idx.size // 2
        return (_solve_batch(model, idx[:half], S, Y, Q, P, mode, progress)
                + _solve_batch(model, idx[half:], S, Y, Q, P, mode, progress))
    if progress is not None:
        progress(sum(ticks))
    return [_row(sol, mode) for sol in sols]


def _row(sol, mode: bool) -> dict:
    row = sol.scalars()
    row["mode"] = MODE_NAMES[mode]
    row["error"] = ""
    return row


def _error_row(s, y, q, yaw, mode, message) -> dict:
    return {"s_m": float(s), "y_mm": float(y), "yaw_mrad": float(yaw), "load_N": float(q),
            "relative_motion": bool(mode), "state": "error", "switch_share": math.nan,
            "mode": MODE_NAMES[mode], "error": message}


def _message(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}".replace("\n", " ")
