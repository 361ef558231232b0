"""Every command and snippet of README.md (and docs/ARCHITECTURE.md) runs as written.

A doctest-like runner: the fenced ``sh`` and ``python`` blocks are extracted and
run in one temporary folder, as a user following the README would, with the
virtual environment active (``. .venv/bin/activate``, the venv these tests run in)
and this checkout's package first on the path. Skipped, each with its reason: the
two set-up lines (they create the venv) and the commands that build the FMU or
need its artefacts. The "## The FMU" section's Python block runs on a built FMU
(slow). A block may carry a marker comment on the line before it,

    <!-- readme-test: "as written" -> "under test"; ... -->

to run a smaller grid under test; the text replaced must be in the block.
"""
from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DOCUMENTS = ("README.md", "docs/ARCHITECTURE.md")
FMU_SECTION = "## The FMU"
_MARKER = re.compile(r"<!--\s*readme-test:(.*?)-->")
_REPLACEMENT = re.compile(r'"([^"]*)"\s*->\s*"([^"]*)"')
#: commands whose cost is a Dask cluster or all the paper's figures
_SLOW = ("--scheduler local", "turnout-contact figures")


@dataclass(frozen=True)
class Block:
    document: str
    line: int           # line of the opening fence
    section: str        # the "## " title above it
    lang: str
    text: str           # as written
    replacements: tuple  # (as written, under test) pairs of its marker

    def under_test(self) -> str:
        text = self.text
        for old, new in self.replacements:
            assert old in text, f"{self.document}:{self.line}: marker text {old!r} is not in the block"
            text = text.replace(old, new)
        return text


def blocks(document: str) -> list[Block]:
    lines = (REPO / document).read_text().splitlines()
    out, section, k = [], "", 0
    while k < len(lines):
        line = lines[k]
        if line.startswith("## "):
            section = line.strip()
        if line.startswith("```") and line[3:].strip():
            lang = line[3:].strip()
            marker = _MARKER.search(lines[k - 1]) if k else None
            end = k + 1
            while not lines[end].startswith("```"):
                end += 1
            replacements = tuple(_REPLACEMENT.findall(marker.group(1))) if marker else ()
            out.append(Block(document, k + 1, section, lang, "\n".join(lines[k + 1:end]), replacements))
            k = end
        elif line.startswith("```"):   # a block without a language (a layout sketch): not code
            k += 1
            while not lines[k].startswith("```"):
                k += 1
        k += 1
    return out


def skip_reason(command: str) -> str | None:
    """Why a README command is not run here (None: it is)."""
    if "python3 -m venv" in command:
        return "set-up line: creates the virtual environment these tests run in"
    if re.search(r"\bbuild_fmu\.py\b|examples/simulate_fmu\.py|examples/ssp/", command):
        return "builds the FMU or needs its artefacts (tests/test_fmu_*.py and tests/test_ssp.py run them)"
    return None


def cases():
    for document in DOCUMENTS:
        for block in blocks(document):
            if block.lang == "sh":
                for offset, raw in enumerate(block.under_test().splitlines(), start=1):
                    command = raw.strip()
                    if not command or command.startswith("#"):
                        continue
                    marks = [pytest.mark.slow] if any(s in command for s in _SLOW) else []
                    reason = skip_reason(command)
                    if reason:
                        marks.append(pytest.mark.skip(reason=reason))
                    yield pytest.param(block, command, marks=marks,
                                       id=f"{document}:{block.line + offset} {command.split('#')[0].strip()[:60]}")
            elif block.lang == "python":
                marks = [pytest.mark.slow] if block.section == FMU_SECTION else []   # builds the FMU
                yield pytest.param(block, None, marks=marks, id=f"{document}:{block.line} python")


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    """The user's folder: the venv as ``.venv`` beside the commands' outputs."""
    folder = tmp_path_factory.mktemp("readme")
    if (Path(sys.prefix) / "bin" / "activate").is_file():
        (folder / ".venv").symlink_to(sys.prefix)
    return folder


def environment() -> dict:
    env = dict(os.environ)
    # this checkout's package before the one the venv may have installed
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO / "fmu_src"), env.get("PYTHONPATH")) if p)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    return env


def run_shell(command: str, cwd: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    activate = ". .venv/bin/activate && " if (cwd / ".venv").exists() else ""
    return subprocess.run(["bash", "-c", f"set -o pipefail; {activate}{command}"], cwd=cwd, env=environment(),
                          capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("block, command", list(cases()))
def test_documented_code_runs_as_written(block, command, workdir, request):
    if command is not None:
        if ".venv/bin/activate" in command and not (workdir / ".venv").exists():
            pytest.skip("these tests do not run in a virtual environment: nothing to activate")
        proc = run_shell(command, workdir)
        what = command
    else:
        script = workdir / f"snippet_{Path(block.document).stem}_{block.line}.py"
        script.write_text(block.under_test() + "\n")
        if block.section == FMU_SECTION:
            fmu_for_snippet(request, workdir)
        proc = subprocess.run([sys.executable, script.name], cwd=workdir, env=environment(),
                              capture_output=True, text=True, timeout=600)
        what = f"the python block at {block.document}:{block.line}"
    assert proc.returncode == 0, f"{what}\nexit {proc.returncode}\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]


def fmu_for_snippet(request, workdir: Path) -> None:
    """The README's FMU path (``out/SwitchPanelContact.fmu``) holding the session's build."""
    sys.path.insert(0, str(REPO / "tests"))
    from fmu_util import session_fmu
    fmu = session_fmu(request.getfixturevalue("tmp_path_factory"))
    (workdir / "out").mkdir(exist_ok=True)
    target = workdir / "out" / "SwitchPanelContact.fmu"
    if not target.exists():
        target.symlink_to(fmu)


def test_the_runner_finds_the_documented_commands():
    """The runner itself: it sees the README's commands and skips only what it says."""
    params = list(cases())
    commands = [p.values[1] for p in params if p.values[1] is not None]
    skipped = [p.values[1] for p in params if p.values[1] is not None
               and any(m.name == "skip" for m in p.marks)]
    assert any(c.startswith("turnout-contact table") and "--y -2:" in c for c in commands)
    assert any("--plain" in c for c in commands)
    assert sum("python3 -m venv" in c for c in skipped) == 2
    assert all(skip_reason(c) for c in skipped)
    assert len(commands) - len(skipped) >= 10
    pythons = [p.values[0] for p in params if p.values[1] is None]
    assert {b.document for b in pythons} == set(DOCUMENTS)


def _shared_options() -> list[str]:
    text = (REPO / "README.md").read_text()
    start = text.index("Model options shared by")
    paragraph = text[start:text.index("\n\n", start)]
    intro, _, listed = paragraph.partition(":")
    return re.findall(r"`(--[a-zA-Z-]+)`", listed.split("`sweep` also")[0])


@pytest.mark.parametrize("command", ["solve", "table", "sweep"])
def test_every_shared_model_option_is_accepted(command):
    options = _shared_options()
    assert len(options) >= 13
    proc = run_shell(f"{shlex.quote(sys.executable)} -m turnout_contact {command} --help", REPO)
    assert proc.returncode == 0, proc.stderr
    missing = [o for o in options if not re.search(rf"{re.escape(o)}\b", proc.stdout)]
    assert not missing, f"turnout-contact {command} lacks {missing}"
