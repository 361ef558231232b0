"""Run a sweep: chunks in order, finished chunks reused, rows assembled in grid order."""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

from .. import interrupts
from .process_runner import default_workers, run_on_processes
from .progress import progress_bar
from .solve_chunk import solve_chunk, warm_up
from .spec import SweepSpec
from .store import ChunkStore, NoStore
from .result_table import columns_of, csv_lines, have_parquet, normalised, write_csv_lines, write_parquet

TABLE_NAME = "sweep"
#: rows from which a sweep on a machine of several CPUs goes to worker processes by default:
#: a worker costs about 0.3 s to start (its model, its first sections), a row about 0.5 ms
AUTO_PROCESSES_MIN_ROWS = 4000


def auto_scheduler(spec: SweepSpec, workers: int | None = None) -> str | None:
    """The scheduler a sweep gets when none is asked for: worker processes for a grid large
    enough to pay for starting them, on more than one CPU (``workers``, default one per
    CPU); else this process (None)."""
    workers = default_workers() if workers is None else workers
    if workers > 1 and spec.n_rows >= AUTO_PROCESSES_MIN_ROWS and len(spec.chunks()) > 1:
        return "processes"
    return None


@dataclass
class SweepResult:
    rows: list
    n_chunks: int = 0
    reused_chunks: int = 0
    solved_chunks: int = 0
    seconds: float = 0.0
    files: list = field(default_factory=list)

    @property
    def columns(self) -> list[str]:
        return columns_of(self.rows)


def run_sweep(spec: SweepSpec, out=None, scheduler: str | None = None, workers: int | None = None,
              progress: bool = True, client=None) -> SweepResult:
    """Solve every case of ``spec``.

    ``out``: folder for chunk files and the result table (None: in memory only).
    ``scheduler``: None in-process; ``processes`` (a pool of ``workers`` processes
    here); ``local`` (a Dask LocalCluster of ``workers``) or ``tcp://HOST:PORT``; or
    pass a Dask ``client`` directly. ``workers`` defaults to one per CPU.
    """
    if workers is None:
        workers = default_workers()
    t0 = time.perf_counter()
    chunks = spec.chunks()
    store = ChunkStore(Path(out) / "chunks") if out is not None else NoStore()
    done: dict[int, list] = {}
    lines: dict[int, str] = {}     # chunk index -> the CSV lines its file was written with
    bar = progress_bar(spec.n_rows, enabled=progress)
    try:
        todo = []
        for c in chunks:
            if store.has(c.key):
                done[c.index] = store.load(c.key)
                bar.update(c.n_rows)
            else:
                todo.append(c)

        def finished(chunk, rows):
            interrupts.check()      # a Ctrl-C whose exception an import callback swallowed
            done[chunk.index], lines[chunk.index] = saved(chunk, rows, store)

        def arrived(chunk, rows):
            """A chunk solved by a Dask worker: its rows come all at once."""
            finished(chunk, rows)
            bar.update(chunk.n_rows)

        def stored(chunk, payload):
            """A chunk a worker process solved, typed and saved (``stored_chunk``)."""
            interrupts.check()
            done[chunk.index], lines[chunk.index] = payload
            bar.update(chunk.n_rows)

        if todo and client is None and scheduler in ("processes", "local"):
            # workers forked or started here find the numba kernels compiled (in memory or
            # in the disk cache) instead of each compiling them for seconds
            warm_up(todo[0])
        if todo and client is None and scheduler == "processes":
            run_on_processes(todo, workers, stored, job=partial(stored_chunk, store=store))
        elif todo and (scheduler or client is not None):
            _run_distributed(todo, scheduler, workers, client, arrived)
        else:
            for c in todo:
                finished(c, solve_chunk(c, progress=bar.update))
    finally:
        bar.close()
    columns, parts = _assembled([done[c.index] for c in chunks])
    rows = [r for part in parts for r in part]
    result = SweepResult(rows=rows, n_chunks=len(chunks),
                         reused_chunks=len(chunks) - len(todo), solved_chunks=len(todo))
    result.seconds = time.perf_counter() - t0
    if out is not None:
        from .metadata import write_run_json
        # a chunk solved now goes to the table as the lines of its chunk file; a reused one,
        # or one filled to more columns, is formatted again
        csv_parts = [lines[c.index] if c.index in lines and part is done[c.index]
                     else csv_lines(part, columns, typed=True) for c, part in zip(chunks, parts)]
        result.files = write_tables(Path(out), result.rows, typed=True, columns=columns, csv_parts=csv_parts)
        sched = scheduler if scheduler else ("client" if client is not None else None)
        result.files.append(Path(out) / f"{TABLE_NAME}.json")
        write_run_json(result.files[-1], spec, result, sched, workers)
    return result


def stored_chunk(chunk, store) -> tuple[list[dict], str | None]:
    """``(rows, csv_lines)`` of a chunk solved, typed and written to ``store``: what a worker
    process does with its chunk, so that this process only gathers the rows (typing them and
    formatting their CSV lines here would take a core from the workers)."""
    return saved(chunk, solve_chunk(chunk), store)


def saved(chunk, rows, store) -> tuple[list[dict], str | None]:
    """``(rows, csv_lines)``: a chunk's solved rows typed, and written to ``store``."""
    rows = normalised(rows)
    return rows, store.save(chunk.key, rows)


def _run_distributed(todo, scheduler, workers, client, on_done):
    from .dask_runner import dask_client, run_on_dask

    if client is not None:
        run_on_dask(todo, client, on_done)
    else:
        with dask_client(scheduler, workers) as c:
            run_on_dask(todo, c, on_done)


def _assembled(parts: list[list[dict]]) -> tuple[list[str], list[list[dict]]]:
    """The table's columns and the chunks' rows in order, all with those columns.

    Each chunk is typed already (normalised when solved, parsed when reused); only a
    chunk whose columns differ from the union (all error rows, say) is filled in again
    (a new list; the others are returned as they are).
    """
    columns = columns_of(part[0] for part in parts if part)
    return columns, [normalised(part, columns) if part and list(part[0]) != columns else part
                     for part in parts]


def write_tables(out: Path, rows, typed: bool = False, columns=None, csv_parts=None) -> list[Path]:
    """The table as CSV, and as Parquet when pyarrow is installed.

    ``typed``: the rows are normalised already, all with the same columns.
    ``csv_parts``: the rows' CSV lines already formatted (``csv_lines`` texts, in order).
    """
    out.mkdir(parents=True, exist_ok=True)
    if columns is None:
        columns = list(rows[0]) if typed and rows else columns_of(rows)
    if csv_parts is None:
        csv_parts = [csv_lines(rows, columns, typed=typed)]
    files = [write_csv_lines(out / f"{TABLE_NAME}.csv", columns, csv_parts)]
    if have_parquet():
        files.append(write_parquet(out / f"{TABLE_NAME}.parquet", rows, columns, typed=typed))
    return files
