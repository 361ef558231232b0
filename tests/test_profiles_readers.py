"""Profile file readers: Simpack flags, text and CSV, unsorted/duplicate points, errors."""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from turnout_contact.errors import InputError, ProfileFileError
from turnout_contact.profiles import (ProfileUnitWarning, load_profile, read_csv,
                                      read_simpack, read_text, s1002_wheel)

from _profile_tools import write_simpack

# a small asymmetric wheel-like curve, flange at -y (tip at y = -10)
Y = np.linspace(-20.0, 30.0, 51)
Z = 8.0 * np.exp(-((Y + 10.0) / 4.0) ** 2) - 0.02 * Y


def test_simpack_plain(tmp_path):
    p = read_simpack(write_simpack(tmp_path / "w.prw", Y, Z, kind=1))
    assert p.kind == "wheel"
    assert np.allclose(p.y, Y) and np.allclose(p.z, Z)


def test_simpack_mirror_y_and_inversion(tmp_path):
    # stored as the Manchester file stores its wheel: flange at +y, reversed order
    path = write_simpack(tmp_path / "w.prw", -Y[::-1], Z[::-1], kind=1, mirror_y=1, inversion=1)
    p = read_simpack(path)
    assert np.allclose(p.y, Y) and np.allclose(p.z, Z)
    # without the flags honoured the flange would be at +y
    raw = read_simpack(write_simpack(tmp_path / "raw.prw", -Y[::-1], Z[::-1], kind=1))
    assert raw.y[np.argmax(raw.z)] == pytest.approx(10.0)


def test_simpack_mirror_z(tmp_path):
    p = read_simpack(write_simpack(tmp_path / "r.prr", Y, -Z, kind=0, mirror_z=1))
    assert np.allclose(p.z, Z)


def test_simpack_units_factor(tmp_path):
    # units.len.f = l[file] / l[m]: 1 means the points are in metres
    p = read_simpack(write_simpack(tmp_path / "r.prr", Y / 1000, Z / 1000, units_len_f=1.0))
    assert np.allclose(p.y, Y) and np.allclose(p.z, Z)
    p = read_simpack(write_simpack(tmp_path / "r2.prr", Y / 10, Z / 10, units_len_f=100.0))  # cm
    assert np.allclose(p.y, Y) and np.allclose(p.z, Z)


def test_simpack_shift_and_bounds(tmp_path):
    extra = "    shift.y = 5.0\n    shift.z = -1.0\n    bound.y.min = -10.0\n    bound.y.max = 30.0"
    p = read_simpack(write_simpack(tmp_path / "r.prr", Y, Z, extra=extra))
    assert p.domain == pytest.approx((-10.0, 30.0))  # shifted by +5 first, then cut to the bounds
    assert np.allclose(p.height(Y[5:-5] + 5.0), Z[5:-5] - 1.0)


def test_simpack_header_type_decides_the_kind(tmp_path):
    path = write_simpack(tmp_path / "odd.txt", Y, Z, kind=1)
    assert read_simpack(path).kind == "wheel"
    with pytest.raises(ProfileFileError, match="wheel profile, but kind='rail'"):
        read_simpack(path, kind="rail")


def test_simpack_commented_point_is_skipped(reference_dir):
    # the Manchester wheel's first point (y = 70) is commented out with '!'
    p = read_simpack(reference_dir / "MBench_S1002_v3.prw")
    assert len(p) == 399 and p.domain == pytest.approx((-69.612628, 60.0))


def test_manchester_files_after_flags(reference_dir):
    wheel = read_simpack(reference_dir / "MBench_S1002_v3.prw")
    rail = read_simpack(reference_dir / "MBench_UIC60_v3.prr")
    assert wheel.kind == "wheel" and rail.kind == "rail"
    assert wheel.y[np.argmax(wheel.z)] < -50          # flange at -y after mirror.y
    assert wheel.height(0.0) == pytest.approx(0.0, abs=1e-3)  # taping line at y = 0
    assert rail.domain[0] == pytest.approx(-43.705, abs=1e-3)  # gauge face at -y


# ------------------------------------------------------------ text and CSV
def test_text_mm_and_m_agree(tmp_path):
    (tmp_path / "a_mm.txt").write_text("".join(f"{a} {b}\n" for a, b in zip(Y, Z)))
    (tmp_path / "a_m.txt").write_text("# in metres\r\n" + "".join(f"{a / 1e3}\t{b / 1e3}\r\n" for a, b in zip(Y, Z)))
    a = read_text(tmp_path / "a_mm.txt", unit="mm")
    b = read_text(tmp_path / "a_m.txt", unit="m")
    assert np.allclose(a.y, b.y) and np.allclose(a.z, b.z)


def test_text_unsorted_points_are_sorted_and_duplicates_merged(tmp_path):
    rng = np.random.default_rng(1)
    order = rng.permutation(Y.size)
    rows = [(Y[i], Z[i]) for i in order] + [(Y[7], Z[7]), (Y[20], Z[20])]  # two repeats
    (tmp_path / "shuffled.txt").write_text("".join(f"{a:.12g} {b:.12g}\n" for a, b in rows))
    p = read_text(tmp_path / "shuffled.txt", unit="mm", kind="wheel")
    assert len(p) == Y.size
    assert np.all(np.diff(p.y) > 0)
    assert np.allclose(p.y, Y) and np.allclose(p.z, Z)


def test_lma_file_with_its_first_line_out_of_order(reference_dir):
    p = read_text(reference_dir / "LMA_wheel_mm.txt", kind="wheel")
    assert p.domain == (-70.0, 70.0) and p.z[-1] == pytest.approx(-8.1035)


def test_csv_with_header(tmp_path):
    body = "".join(f"{a},{b}\n" for a, b in zip(Y, Z))
    (tmp_path / "p.csv").write_text("X,Z\n" + body)
    p = read_csv(tmp_path / "p.csv", unit="mm")
    assert np.allclose(p.y, Y) and np.allclose(p.z, Z)
    # columns in another order, with units in the header, semicolons
    (tmp_path / "q.csv").write_text("z [m];y [m]\n" + "".join(f"{b / 1e3};{a / 1e3}\n" for a, b in zip(Y, Z)))
    q = read_csv(tmp_path / "q.csv")
    assert np.allclose(q.y, Y) and np.allclose(q.z, Z)


def test_csv_header_must_name_the_columns(tmp_path):
    (tmp_path / "bad.csv").write_text("a,b\n1,2\n2,3\n3,4\n")
    with pytest.raises(ProfileFileError, match=r"bad\.csv, line 1: .*lateral column"):
        read_csv(tmp_path / "bad.csv")


def test_metres_read_as_mm_warn(tmp_path):
    (tmp_path / "in_m.txt").write_text("".join(f"{a / 1e3} {b / 1e3}\n" for a, b in zip(Y, Z)))
    with pytest.warns(ProfileUnitWarning, match="unit='m'"):
        p = read_text(tmp_path / "in_m.txt")
    assert np.ptp(p.y) < 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.ptp(read_text(tmp_path / "in_m.txt", unit="m").y) == pytest.approx(50.0)
    (tmp_path / "in_mm.txt").write_text("".join(f"{a} {b}\n" for a, b in zip(Y, Z)))
    with pytest.warns(ProfileUnitWarning, match="unit='mm'"):  # mm read as metres: 50 m wide
        read_text(tmp_path / "in_mm.txt", unit="m")


def test_unknown_unit():
    with pytest.raises(InputError, match="unit"):
        read_text("whatever.txt", unit="inch")


# ------------------------------------------------------------ unreadable files
@pytest.mark.parametrize("content, line, message", [
    ("", None, "no profile points"),
    ("# only a comment\n\n", None, "no profile points"),
    ("1 2\n2 3\nthree 4\n", 3, "non-numeric"),
    ("1 2\n2 3\n3\n", 3, "two numbers"),
    ("1 2\n2 nan\n3 4\n", 2, "NaN"),
    ("1 2\n2 3\n", None, "at least 3"),
])
def test_text_errors_name_file_and_line(tmp_path, content, line, message):
    path = tmp_path / "broken.txt"
    path.write_text(content)
    with pytest.raises(ProfileFileError, match=message) as err:
        read_text(path)
    assert err.value.path == str(path) and err.value.line == line
    assert "broken.txt" in str(err.value) and (line is None or f"line {line}" in str(err.value))


def test_folded_contour_is_refused(tmp_path):
    # a head outline that turns back under itself is not a z(y) curve
    t = np.linspace(0.2, 2 * math.pi - 0.2, 200)
    (tmp_path / "loop.txt").write_text("".join(f"{20 * math.sin(a)} {10 - 10 * math.cos(a)}\n" for a in t))
    with pytest.raises(ProfileFileError, match="single-valued"):
        read_text(tmp_path / "loop.txt")


def _simpack_text(points="    1 2\n    2 3\n    3 4\n", end="    point.end\n  spline.end\n"):
    return ("  header.begin\n    type = 0\n  header.end\n  spline.begin\n    mirror.y = 0\n"
            "    point.begin\n" + points + end)


@pytest.mark.parametrize("content, line, message", [
    ("", None, "no point.begin"),
    (_simpack_text(end=""), 9, "never closed"),  # truncated: reported at its last line
    (_simpack_text(points="    1 2\n    2 x\n    3 4\n"), 8, "non-numeric"),
    (_simpack_text(points="    1 2 3 4\n    2 3\n    3 4\n"), 7, "found 4 numbers"),
    (_simpack_text(points="    1 2\n"), None, "needs at least 3"),
    (_simpack_text().replace("mirror.y = 0", "mirror.y = yes"), 5, "not a number"),
    (_simpack_text().replace("type = 0", "type = 7"), None, "expected 0 \\(rail\\) or 1"),
])
def test_simpack_errors_name_file_and_line(tmp_path, content, line, message):
    path = tmp_path / "broken.prr"
    path.write_text(content)
    with pytest.raises(ProfileFileError, match=message) as err:
        read_simpack(path)
    assert err.value.path == str(path) and err.value.line == line


def test_missing_and_binary_files(tmp_path):
    for reader in (read_text, read_csv, read_simpack):
        with pytest.raises(ProfileFileError, match="not found") as err:
            reader(tmp_path / "nope.prr")
        assert "nope.prr" in str(err.value)
    (tmp_path / "bin.prw").write_bytes(b"\xff\xfe\x00\x81" * 50)
    with pytest.raises(ProfileFileError, match="not a text file"):
        read_simpack(tmp_path / "bin.prw")


# ------------------------------------------------------------ load_profile
def test_load_profile_dispatch(tmp_path):
    write_simpack(tmp_path / "w.prw", Y, Z, kind=1)
    (tmp_path / "w.csv").write_text("y,z\n" + "".join(f"{a},{b}\n" for a, b in zip(Y, Z)))
    (tmp_path / "w.dat").write_text("".join(f"{a} {b}\n" for a, b in zip(Y, Z)))
    profiles = [load_profile(tmp_path / n) for n in ("w.prw", "w.csv", "w.dat")]
    for p in profiles:
        assert p.kind == "wheel"  # the text files: guessed from the flange tip inside the profile
        assert np.allclose(p.y, Y) and np.allclose(p.z, Z)
    with pytest.raises(ProfileFileError, match="z positive upward.*a wheel profile given as a rail"):
        load_profile(str(tmp_path / "w.dat"), kind="rail")                 # a wheel called a rail


def test_load_profile_errors(tmp_path):
    with pytest.raises(ProfileFileError, match="not a built-in profile name"):
        load_profile("s1003")
    with pytest.raises(InputError, match="kind"):
        load_profile("s1002", kind="rail")
    with pytest.raises(InputError, match="kind"):
        load_profile("s1002", kind="bogie")
    with pytest.raises(InputError, match="source"):
        load_profile(42)


def test_load_profile_passes_a_profile_through():
    wheel = s1002_wheel()
    assert load_profile(wheel) is wheel
