"""Side convention: files stored the other way round land with gauge face / flange at -y."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from turnout_contact.errors import ProfileFileError
from turnout_contact.profiles import (ProfileOrientationWarning, canted, chn60, flange_side, gauge_side,
                                      lma_wheel, load_profile, rail_60e1, read_simpack, s1002_wheel)
from turnout_contact.profiles.text import read_text

from _profile_tools import write_simpack


def _write_text(path, profile, scale=1.0):
    path.write_text("".join(f"{a * scale:.10g} {b * scale:.10g}\n" for a, b in zip(profile.y, profile.z)))
    return path


def _load_quietly(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any orientation warning fails the test
        return load_profile(path, **kw)


def test_detection_on_builtins():
    assert gauge_side(canted(chn60())) == -1
    assert gauge_side(canted(chn60()).mirrored()) == +1
    assert gauge_side(chn60()) == 0  # an uncanted new head is symmetric: left alone
    for wheel in (s1002_wheel(), lma_wheel()):
        assert flange_side(wheel) == -1 and flange_side(wheel.mirrored()) == +1


@pytest.mark.parametrize("make", [s1002_wheel, lma_wheel])
def test_mirrored_wheel_file_is_put_back(tmp_path, make):
    wheel = make()
    path = _write_text(tmp_path / "wheel_flange_right.txt", wheel.mirrored())
    with pytest.warns(ProfileOrientationWarning, match="flange found at \\+y; mirrored"):
        back = load_profile(path)
    assert back.kind == "wheel"
    assert np.allclose(back.y, wheel.y) and np.allclose(back.z, wheel.z)
    assert back.height(0.0) == pytest.approx(0.0, abs=1e-9)  # the taping line stays at y = 0


def test_mirrored_rail_file_is_put_back(tmp_path):
    rail = canted(chn60()).cropped(-40, 40)
    path = _write_text(tmp_path / "rail_gauge_right_m.txt", rail.mirrored(), scale=1e-3)
    with pytest.warns(ProfileOrientationWarning, match="gauge face found at \\+y"):
        back = load_profile(path, unit="m")
    assert back.kind == "rail"
    assert back.top()[0] > 0  # crown top on the field side again, gauge face at -y
    assert np.allclose(back.height(rail.y[5:-5]), rail.z[5:-5], atol=1e-6)


def test_mirrored_simpack_rail_is_put_back(tmp_path, reference_dir):
    uic60 = read_simpack(reference_dir / "MBench_UIC60_v3.prr")
    path = write_simpack(tmp_path / "uic60_flipped.prr", -uic60.y[::-1], uic60.z[::-1], kind=0)
    with pytest.warns(ProfileOrientationWarning):
        back = load_profile(path)
    assert back.domain[0] == pytest.approx(-43.705, abs=1e-3)


def test_reference_files_are_left_alone(reference_dir):
    # each is already (after its flags) in the project convention: no mirroring, no warning
    rail = _load_quietly(reference_dir / "MBench_UIC60_v3.prr")
    assert rail.domain[0] == pytest.approx(-43.705, abs=1e-3)  # gauge face near -43.5
    wheel = _load_quietly(reference_dir / "MBench_S1002_v3.prw")
    assert wheel.y[np.argmax(wheel.z)] < -50
    lma = _load_quietly(reference_dir / "LMA_wheel_mm.txt")
    assert lma.kind == "wheel" and lma.y[np.argmax(lma.z)] == pytest.approx(-53.643, abs=1e-3)
    stock = _load_quietly(reference_dir / "07009_stock_rail_m.txt", unit="m")
    assert stock.kind == "rail" and stock.top()[0] == pytest.approx(6.89, abs=0.01)


def test_switch_rail_sections_are_not_mirrored(reference_dir):
    # a planed switch rail has two near-equal flanks; the detector must not flip any
    # of the 31 sections (W70 and W72.2 are recognised, the narrower ones left alone)
    paths = sorted(reference_dir.glob("07009_switch_rail_w*_m.txt"))
    assert len(paths) == 31
    for path in paths:
        section = _load_quietly(path, unit="m")
        assert section.kind == "rail"
        assert np.array_equal(section.y, read_text(path, unit="m").y), path.name


def test_z_up_rail_is_refused_not_flipped(tmp_path):
    rail = canted(chn60()).cropped(-36, 36)
    path = tmp_path / "rail_z_up.txt"
    path.write_text("".join(f"{a} {-b}\n" for a, b in zip(rail.y, rail.z)))
    with pytest.raises(ProfileFileError, match="z positive upward") as e:
        load_profile(path)                      # not guessed into a wheel, not flipped
    assert "rail_z_up.txt" in str(e.value) and "negate z" in str(e.value)


@pytest.mark.parametrize("wheel", [lma_wheel, s1002_wheel])
@pytest.mark.parametrize("suffix", [".txt", ".csv"])
def test_z_up_wheel_is_refused_like_a_z_up_rail(tmp_path, wheel, suffix):
    """Issue 18 item 5: a wheel with z up was read as a wheel (share 1.0, 'flange height 8.1 mm')."""
    w = wheel()
    path = tmp_path / f"wheel_z_up{suffix}"
    rows = "".join(f"{float(a)!r}{',' if suffix == '.csv' else ' '}{-float(b)!r}\n" for a, b in zip(w.y, w.z))
    path.write_text(("y,z\n" if suffix == ".csv" else "") + rows)
    with pytest.raises(ProfileFileError, match="flange tip points up"):
        load_profile(path, kind="wheel")
    from turnout_contact import ContactModel
    with pytest.raises(ProfileFileError, match="z positive upward"):
        ContactModel(wheel=str(path))
    mirrored = tmp_path / f"wheel_mirrored_z_up{suffix}"  # flange at +y as well: still refused
    rows = "".join(f"{-float(a)!r}{',' if suffix == '.csv' else ' '}{-float(b)!r}\n" for a, b in zip(w.y, w.z))
    mirrored.write_text(("y,z\n" if suffix == ".csv" else "") + rows)
    with pytest.raises(ProfileFileError, match="flange tip points up"):
        load_profile(mirrored, kind="wheel")


def test_upright_wheels_and_rails_are_not_taken_as_z_up(tmp_path):
    from turnout_contact.profiles import looks_upside_down
    for p in (lma_wheel(), s1002_wheel(), chn60(), canted(chn60()), rail_60e1()):
        assert not looks_upside_down(p), p.name


def test_rail_inclination_of_upright_and_inclined_heads():
    from turnout_contact.profiles import rail_inclination
    for head in (chn60(), rail_60e1()):
        assert abs(rail_inclination(head)) < 1e-3
        assert rail_inclination(canted(head)) == pytest.approx(1 / 40, abs=1e-3)
        assert rail_inclination(canted(head, 1 / 20)) == pytest.approx(1 / 20, abs=2e-3)


def test_rail_file_drawn_inclined_is_not_inclined_twice_silently(tmp_path):
    """Issue 18 item 5: an inclined rail file got a second 1:40 cant by default."""
    from turnout_contact import ContactModel, InputError
    inclined = canted(chn60())
    path = _write_text(tmp_path / "inclined_rail.txt", inclined)
    with pytest.raises(InputError, match="inclined already") as e:
        ContactModel(plain_rail=str(path))
    assert e.value.name == "rail_cant" and "1:40" in str(e.value)
    as_drawn = ContactModel(plain_rail=str(path), rail_cant=0.0).solve(0.0, 0.0, 80e3)
    builtin = ContactModel(plain_rail="chn60").solve(0.0, 0.0, 80e3)      # chn60 canted 1:40 by the model
    assert as_drawn.contacts[0].contact_angle_rad == pytest.approx(builtin.contacts[0].contact_angle_rad, abs=1e-3)
    with pytest.warns(ProfileOrientationWarning, match="inclined already"):
        ContactModel(plain_rail=str(path), rail_cant=1 / 40)
    upright = _write_text(tmp_path / "upright_rail.txt", chn60())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ContactModel(plain_rail=str(upright))                                # upright: canted, no word


def test_manchester_benchmark_rail_is_not_inclined_twice(reference_dir, capsys):
    from turnout_contact.cli import main
    prr = str(reference_dir / "MBench_UIC60_v3.prr")
    argv = ["solve", "--s", "0", "--y", "0", "--load", "80000", "--plain", "--rail-profile", prr]
    with pytest.raises(SystemExit) as e:
        main(argv)
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert e.value.code == 2 and err.startswith("turnout-contact solve: error: --cant") and "--cant 0" in err
    assert main(argv + ["--cant", "0"]) == 0


def test_kind_is_guessed_from_the_shape(tmp_path):
    for profile in (s1002_wheel(), lma_wheel(), canted(chn60())):
        path = _write_text(tmp_path / f"{profile.name}.txt", profile)
        assert _load_quietly(path).kind == profile.kind
