"""Run chunks on a Dask cluster: a LocalCluster here (``local``) or a scheduler address.

Each chunk is one task calling :func:`solve_chunk`; a worker process builds its
model once and keeps it (``solve_chunk.model_for``). Results come back to this
process, which writes the chunk files, so workers need no shared disk.
"""
from __future__ import annotations

import logging
from contextlib import contextmanager

from .solve_chunk import solve_chunk


@contextmanager
def dask_client(scheduler: str, workers: int = 2):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:
        raise ValueError("--scheduler needs dask[distributed] (pip install 'dask[distributed]')") from exc
    if scheduler == "local":
        cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
            cluster.close()
    elif scheduler.startswith(("tcp://", "tls://", "ws://", "wss://", "inproc://", "ucx://")):
        client = Client(scheduler, timeout="20s")
        try:
            yield client
        finally:
            client.close()
    else:
        raise ValueError(f"--scheduler {scheduler!r}: expected 'processes', 'local' or an address like tcp://HOST:PORT")


def run_on_dask(chunks, client, on_done) -> None:
    """Submit every chunk, call ``on_done(chunk, rows)`` as each finishes (any order)."""
    from dask.distributed import as_completed
    futures = {client.submit(solve_chunk, c, key=f"turnout-chunk-{c.key}-{c.index}", pure=False): c
               for c in chunks}
    for fut in as_completed(futures):
        on_done(futures[fut], fut.result())
        fut.release()
