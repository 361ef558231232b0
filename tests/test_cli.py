"""The turnout-contact command: readable output, JSON, and one-line errors with exit code 2."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from turnout_contact.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_solve_json_has_the_documented_keys(capsys):
    code, out, _ = run(capsys, "solve", "--s", "5.8", "--y", "3", "--load", "80000", "--json")
    assert code == 0
    d = json.loads(out)
    assert set(d) == {"state", "switch_share", "roll_rad", "approach_mm", "stock_deflection_mm", "contacts"}
    assert 0.0 <= d["switch_share"] <= 1.0


def test_solve_summary_and_options(capsys):
    code, out, _ = run(capsys, "solve", "--s", "5.8", "--y", "3", "--load", "80000", "--ignore-relative-motion",
                       "--pad-stiffness", "30000")
    assert code == 0 and "relative motion ignored" in out and "switch share" in out


def test_plain_track_solve(capsys):
    code, out, _ = run(capsys, "solve", "--s", "0", "--y", "2", "--load", "50000", "--plain", "--json")
    d = json.loads(out)
    assert d["state"] == "stock" and d["switch_share"] == 0.0


@pytest.mark.parametrize("argv, option", [
    (["solve", "--s", "5.8", "--y", "3", "--load", "-5"], "--load"),
    (["solve", "--s", "nan", "--y", "3", "--load", "5"], "--s"),
    (["solve", "--s", "5.8", "--y", "3"], "--load"),
    (["solve", "--s", "5.8", "--y", "3", "--load", "80000", "--wheel-profile", "/no/such/file.txt"], "file.txt"),
    (["solve", "--s", "5.8", "--y", "99", "--load", "80000"], "y_mm"),
    (["panel", "--s", "5.8", "--panel", "nonesuch"], "nonesuch"),
])
def test_bad_values_give_a_one_line_error_and_exit_2(capsys, argv, option):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert option in err[-1]


def test_profile_and_panel_commands(capsys):
    code, out, _ = run(capsys, "profile", "lma")
    assert code == 0 and "flange tip" in out
    code, out, _ = run(capsys, "profile", "chn60", "--csv")
    lines = out.strip().splitlines()
    assert lines[0] == "y_mm,z_mm" and len(lines) > 50
    code, out, _ = run(capsys, "panel", "--s", "5.8", "--csv")
    rails = {line.split(",")[0] for line in out.strip().splitlines()[1:]}
    assert rails == {"stock", "switch"}


def test_table_command_writes_a_loadable_table(capsys, tmp_path):
    out_file = tmp_path / "t.npz"
    code, out, _ = run(capsys, "table", "--s", "5.7:5.8:0.05", "--y", "0:1:0.5", "--out", str(out_file), "--quiet")
    assert code == 0 and out_file.exists()
    from turnout_contact.table import ContactTable
    from turnout_contact import ContactModel
    assert ContactTable.load(out_file, model=ContactModel()).s_grid.size == 3


def test_console_script_entry_point():
    r = subprocess.run([sys.executable, "-m", "turnout_contact.cli", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and "turnout-contact" in r.stdout
