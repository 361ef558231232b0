"""Run chunks on a pool of worker processes on this machine (no Dask, no service).

Much of a solve is Python (and numpy on small arrays), so threads would share
one interpreter lock: the cores are used by processes. Each worker
builds its model once (``solve_chunk.model_for``) and keeps it for the chunks
it is given; what it makes of a chunk (a sweep's: the typed rows, its chunk file
written there, ``runner.stored_chunk``) comes back here.

The pool is a few processes, each with its own pipe, rather than a
``ProcessPoolExecutor``: workers share no queue and no lock, so one can be ended
at any moment without leaving another waiting for ever. Workers ignore SIGINT
(a Ctrl-C in a terminal reaches the whole process group); this process, on any
exception including KeyboardInterrupt, terminates them and returns at once.
"""
from __future__ import annotations

import multiprocessing
import os
import signal
import threading
from contextlib import contextmanager
from multiprocessing.connection import wait

from ..errors import TurnoutContactError
from .solve_chunk import solve_chunk

#: seconds a terminated worker gets to end before it is killed
_TERMINATE_GRACE_S = 1.0


def default_workers() -> int:
    """One worker per CPU this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


class WorkerError(TurnoutContactError, RuntimeError):
    """A worker process failed or ended without returning its chunk (killed, out of memory)."""


def run_on_processes(chunks, workers: int, on_done, job=solve_chunk) -> None:
    """Solve every chunk on ``workers`` processes, calling ``on_done(chunk, job(chunk))`` here as
    each finishes (``job``: the rows of ``solve_chunk`` by default; any picklable function of a
    chunk)."""
    todo = list(chunks)
    pool = []   # (process, connection); filled as they start, so cleanup sees every one
    try:
        with _sigint_blocked():
            # a worker forked with SIGINT blocked sets it to ignored before it can arrive
            for _ in range(min(int(workers), len(todo))):
                pool.append(_start_worker(job))
        busy = {}   # connection -> chunk
        for proc, conn in pool:
            if todo:
                busy[conn] = todo.pop(0)
                conn.send(busy[conn])
        while busy:
            for conn in wait(list(busy)):
                try:
                    ok, payload = conn.recv()
                except EOFError:
                    raise WorkerError(f"a sweep worker ended while solving chunk {busy[conn].index}") from None
                if not ok:
                    raise WorkerError(f"a sweep worker failed on chunk {busy[conn].index}: {payload}")
                on_done(busy.pop(conn), payload)
                if todo:
                    busy[conn] = todo.pop(0)
                    conn.send(busy[conn])
    finally:
        with _sigint_ignored():   # a second Ctrl-C must not interrupt the cleanup
            _stop(pool)


def _start_worker(job):
    # fork where there is one: a worker starts in milliseconds with the solver already imported
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else None
    ctx = multiprocessing.get_context(method)
    here, there = ctx.Pipe(duplex=True)
    proc = ctx.Process(target=_worker_main, args=(there, job), daemon=True, name="turnout-sweep-worker")
    proc.start()
    there.close()
    return proc, here


def _worker_main(conn, job) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _leave)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    while True:
        try:
            chunk = conn.recv()
        except EOFError:        # the parent has gone or closed the pipe: nothing more to do
            return
        if chunk is None:
            return
        try:
            reply = (True, job(chunk))
        except Exception as exc:  # noqa: BLE001 - reported by the parent
            # as text: not every exception can be unpickled there
            reply = (False, f"{type(exc).__name__}: {exc}")
        conn.send(reply)


def _leave(signum, frame):
    """A worker's SIGTERM (``_stop`` ending the run): leave by an exception, so that a file the
    job is writing (a sweep's chunk file, ``result_table.atomic_path``) is removed, not left
    under its temporary name."""
    raise SystemExit(128 + signum)


def _stop(pool) -> None:
    """End every worker: ask the idle ones to leave, terminate the rest, kill what remains."""
    for proc, conn in pool:
        try:
            conn.send(None)
        except (OSError, ValueError):
            pass
    for proc, conn in pool:
        proc.join(0.05)
        if proc.is_alive():
            proc.terminate()
    for proc, conn in pool:
        proc.join(_TERMINATE_GRACE_S)
        if proc.is_alive():
            proc.kill()
            proc.join()
        conn.close()


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextmanager
def _sigint_blocked():
    """SIGINT held back (not lost) in this thread while workers are forked from it."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextmanager
def _sigint_ignored():
    if not _in_main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
