"""Run chunks on a pool of worker processes on this machine (no Dask, no service).

Much of a solve is Python (and numpy on small arrays), so threads would share
one interpreter lock: the cores are used by processes. Each worker
builds its model once (``solve_chunk.model_for``) and keeps it for the chunks
it is given; the rows come back here, where the chunk files are written.
"""
from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from .solve_chunk import solve_chunk


def default_workers() -> int:
    """One worker per CPU this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def run_on_processes(chunks, workers: int, on_done) -> None:
    """Solve every chunk on ``workers`` processes, calling ``on_done(chunk, rows)`` as each finishes."""
    # fork where there is one: a worker starts in milliseconds with the solver already imported
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else None
    with ProcessPoolExecutor(max_workers=int(workers), mp_context=multiprocessing.get_context(method)) as pool:
        pending = {pool.submit(solve_chunk, c): c for c in chunks}
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                on_done(pending.pop(fut), fut.result())
