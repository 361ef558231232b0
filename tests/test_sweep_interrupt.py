"""Ctrl-C on ``turnout-contact sweep --scheduler processes``, for real.

The sweep runs as a subprocess in its own process group; the test sends SIGINT to
the group, as a terminal's Ctrl-C does (workers included), at several moments:
while Python imports the solver, while workers solve chunks, and while the result
table is written. Each time the command must end within a few seconds with one
line and exit code 130, leave no worker and no temporary file behind, and keep
its finished chunks, so that the same command afterwards resumes from them.

For the later moments the group is frozen (SIGSTOP) as soon as the moment is seen
on disk, then interrupted and thawed: the Ctrl-C lands exactly there.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from turnout_contact.sweep import read_csv

pytestmark = pytest.mark.skipif(not hasattr(os, "killpg"), reason="needs POSIX process groups")

REPO = Path(__file__).resolve().parents[1]
#: 9 chunks of 13 x 9 cases: about 2 s of solving on 2 workers
GRID = ["--s", "5.5:5.9:0.05", "--y", "0:12:1", "--load", "60000:100000:5000", "--s-per-chunk", "1"]
N_CHUNKS = 9
N_ROWS = 9 * 13 * 9
#: the command must be gone this long after the Ctrl-C (the brief: "a couple of seconds";
#: the margin is for a loaded machine, the measured time is usually under one second)
EXIT_WITHIN_S = 5.0


_STARTED: list = []


@pytest.fixture(autouse=True)
def _no_stray_groups():
    yield
    for proc in _STARTED:   # a failed assertion must not leave a sweep running
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    _STARTED.clear()


def start(out: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO / "fmu_src"), os.environ.get("PYTHONPATH", "")]))
    argv = [sys.executable, "-m", "turnout_contact", "sweep", *GRID, "--scheduler", "processes",
            "--workers", "2", "--no-progress", "--out", str(out)]
    proc = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    _STARTED.append(proc)
    return proc


def temp_files(out: Path) -> list[Path]:
    return [p for p in out.rglob("*") if ".tmp" in p.name]


def chunk_files(out: Path) -> list[Path]:
    folder = out / "chunks"
    return sorted(folder.glob("*.csv")) if folder.is_dir() else []


def wait_for(condition, proc, timeout=60.0, poll=0.0005) -> bool:
    """Poll until ``condition()`` holds (True) or the process ends first (False)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        if proc.poll() is not None:
            return False
        time.sleep(poll)
    raise AssertionError("the moment to interrupt never came")


def interrupt(proc, frozen: bool = False, twice: bool = False) -> None:
    os.killpg(proc.pid, signal.SIGINT)
    if twice:   # an impatient user: a second Ctrl-C while the first one is handled
        if frozen:
            os.killpg(proc.pid, signal.SIGCONT)
        time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)
    if frozen:
        os.killpg(proc.pid, signal.SIGCONT)


def assert_ended_cleanly(proc, out: Path) -> None:
    t0 = time.monotonic()
    try:
        _, err = proc.communicate(timeout=EXIT_WITHIN_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"the sweep was still running {EXIT_WITHIN_S} s after Ctrl-C")
    elapsed = time.monotonic() - t0
    lines = err.strip().splitlines()
    assert proc.returncode == 130, (proc.returncode, err)
    assert len(lines) == 1 and "interrupted" in lines[0], err
    assert elapsed < EXIT_WITHIN_S
    # no worker left in the command's process group
    time.sleep(0.05)
    with pytest.raises(ProcessLookupError):
        os.killpg(proc.pid, 0)
    assert temp_files(out) == []
    for f in chunk_files(out):   # every chunk kept is complete
        assert len(read_csv(f)) == N_ROWS // N_CHUNKS


def freeze_when(proc, condition) -> bool:
    """Stop the process group the moment ``condition()`` holds; False if the run ended first."""
    if not wait_for(condition, proc):
        return False
    os.killpg(proc.pid, signal.SIGSTOP)
    return True


def finish(out: Path) -> str:
    proc = start(out)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    return err


def test_ctrl_c_early_mid_run_and_while_writing_ends_cleanly_and_resumes(tmp_path):
    runs = 0
    # early: while the solver is imported and the model built (no chunk yet)
    # (the run is over in about 1.5 s on a quiet machine: the last moment must come well before)
    for k, delay in enumerate((0.15, 0.4, 0.6, 0.8)):
        out = tmp_path / f"early{k}"
        proc = start(out)
        time.sleep(delay)
        if proc.poll() is not None:   # ended before the moment came (a very fast machine)
            assert proc.returncode == 0
            continue
        interrupt(proc, twice=(k == 2))
        assert_ended_cleanly(proc, out)
        runs += 1

    # mid-run: workers busy, some chunks written, others not
    out = tmp_path / "mid"
    kept = []
    for k in range(4):
        proc = start(out)
        need = len(chunk_files(out)) + 1
        if not freeze_when(proc, lambda: len(chunk_files(out)) >= need):
            assert proc.wait() == 0   # everything was solved before the moment came
            break
        interrupt(proc, frozen=True, twice=(k % 2 == 1))
        assert_ended_cleanly(proc, out)
        kept.append(len(chunk_files(out)))
        runs += 1
    assert kept and kept == sorted(kept), kept           # each run kept what the last one had
    assert kept[0] < N_CHUNKS
    err = finish(out)
    if len(kept) == 4:   # the resumed run solves only what the interrupted ones left
        assert f"{N_CHUNKS - kept[-1]} solved, {kept[-1]} reused" in err, err
    assert len(read_csv(out / "sweep.csv")) == N_ROWS

    # while sweep.csv (or .parquet, .json) is written: every chunk is reused, so the run goes
    # straight to the table; the group is frozen with the temporary file on disk
    out_w = tmp_path / "mid"
    hits = 0
    for _ in range(12):
        proc = start(out_w)
        if not freeze_when(proc, lambda: bool(temp_files(out_w))):
            assert proc.wait() == 0   # written before the poll saw it: not this time
            continue
        if not temp_files(out_w):   # renamed between the look and the stop: not this time
            os.killpg(proc.pid, signal.SIGCONT)
            assert proc.wait(timeout=30) == 0
            continue
        interrupt(proc, frozen=True)
        assert_ended_cleanly(proc, out_w)
        assert len(chunk_files(out_w)) == N_CHUNKS
        hits += 1
        runs += 1
        if hits == 3:
            break
    assert hits >= 1, "never caught the table being written"
    err = finish(out_w)
    assert f"0 solved, {N_CHUNKS} reused" in err
    assert len(read_csv(out_w / "sweep.csv")) == N_ROWS
    assert runs >= 8


def test_an_interrupted_table_write_leaves_no_temporary_file(tmp_path):
    from turnout_contact.sweep.result_table import write_csv

    def rows():
        yield {"s_m": 5.8, "y_mm": 3.0}
        raise KeyboardInterrupt   # as a Ctrl-C between two rows

    class Rows(list):
        def __iter__(self):
            return rows()

    target = tmp_path / "sweep.csv"
    target.write_text("old\n")
    with pytest.raises(KeyboardInterrupt):
        write_csv(target, Rows([{"s_m": 5.8, "y_mm": 3.0}]), columns=["s_m", "y_mm"], typed=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweep.csv"]
    assert target.read_text() == "old\n"          # the previous file is untouched


def test_interrupt_in_the_parent_ends_every_worker_at_once():
    import multiprocessing

    from turnout_contact.sweep import SweepSpec
    from turnout_contact.sweep.process_runner import run_on_processes

    spec = SweepSpec(s=(5.6, 5.7, 5.8, 5.9), y=tuple(float(v) for v in range(13)), load=(80e3,), modes=(True,),
                     model={"panel": "cn60_18", "wheel": "lma"}, s_per_chunk=1)

    def on_done(chunk, rows):
        raise KeyboardInterrupt   # the Ctrl-C lands while the other worker is still solving

    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        run_on_processes(spec.chunks(), 2, on_done)
    assert time.monotonic() - t0 < 30
    assert multiprocessing.active_children() == []


def _write_slowly(chunk, folder):
    """A worker's job: the first chunk at once, the second one's file written for ever."""
    from turnout_contact.sweep.result_table import atomic_path
    if chunk.index == 0:
        return []
    with atomic_path(folder / "chunk.csv") as tmp:
        tmp.write_text("half a chunk\n")
        time.sleep(60)


def test_a_worker_ended_while_writing_its_chunk_leaves_no_temporary_file(tmp_path):
    """Workers write their chunk files (``runner.stored_chunk``): one ended by the parent mid-write
    (SIGTERM after a Ctrl-C) removes its temporary file on the way out."""
    import functools
    import multiprocessing

    from turnout_contact.sweep import SweepSpec
    from turnout_contact.sweep.process_runner import run_on_processes

    spec = SweepSpec(s=(5.6, 5.8), y=(0.0,), load=(80e3,), modes=(True,), model={"panel": "cn60_18"},
                     s_per_chunk=1)

    def on_done(chunk, rows):
        end = time.monotonic() + 30
        while not list(tmp_path.glob("*.tmp*")) and time.monotonic() < end:
            time.sleep(0.005)
        assert list(tmp_path.glob("*.tmp*")), "the second worker never started writing"
        raise KeyboardInterrupt   # the Ctrl-C lands while the other worker writes

    with pytest.raises(KeyboardInterrupt):
        run_on_processes(spec.chunks(), 2, on_done, job=functools.partial(_write_slowly, folder=tmp_path))
    assert multiprocessing.active_children() == []
    assert list(tmp_path.iterdir()) == []
