"""Panel files (``s file`` lines, like CONTACT's .slcs) and data panels from profiles."""
from __future__ import annotations

import numpy as np
import pytest

from turnout_contact.errors import InputError, ProfileFileError
from turnout_contact.panel import DataPanel, load_panel
from turnout_contact.panel.measure import field_side_y


@pytest.fixture(scope="module")
def own_frame_sections():
    """Switch rail sections in their own frame (running edge at the stock gauge face),
    made from the parametric panel, and its stock rail: synthetic data, no reference files."""
    panel = load_panel("cn60_18")
    out = []
    for s in (1.0, 3.0, 6.0, 11.0):
        w = panel.top_width(s)
        out.append((s, panel.switch_rail(s).shifted(w)))
    return panel, out


def _write_profile(path, profile, unit="mm"):
    scale = 1e-3 if unit == "m" else 1.0
    np.savetxt(path, np.column_stack((profile.y, profile.z)) * scale, fmt="%.9f")
    return path


@pytest.fixture()
def panel_dir(tmp_path, own_frame_sections):
    panel, sections = own_frame_sections
    _write_profile(tmp_path / "stock.txt", panel.stock_rail(0.0), unit="m")
    for i, (_, p) in enumerate(sections):
        _write_profile(tmp_path / f"sec{i}.txt", p, unit="m")
    return tmp_path


def _panel_file(directory, body):
    path = directory / "test.panel"
    path.write_text(body)
    return path


GOOD = """% a test panel
name  synthetic        # its name
unit  m
stock stock.txt
1.0   sec0.txt
3.0   sec1.txt
6.0   sec2.txt   % comment after an entry
11.0  sec3.txt
"""


def test_panel_file_loads_and_reproduces_its_sections(panel_dir, own_frame_sections):
    parametric, sections = own_frame_sections
    panel = load_panel(_panel_file(panel_dir, GOOD))
    assert panel.name == "synthetic"
    assert panel.s_range == (1.0, 11.0)
    for s, _ in sections:
        a, b = panel.switch_rail(s), parametric.switch_rail(s)
        y = np.linspace(max(a.domain[0], b.domain[0]), min(a.domain[1], b.domain[1]), 2000)
        assert np.nanmax(np.abs(a.height(y) - b.height(y))) < 0.02  # resampling at corners
        assert panel.top_width(s) == pytest.approx(parametric.top_width(s), abs=0.01)
        assert panel.lowering(s) == pytest.approx(parametric.lowering(s), abs=0.01)
    # between sections: continuous, widths between the neighbours'
    assert parametric.top_width(1.0) < panel.top_width(2.0) < parametric.top_width(3.0)


def test_panel_file_gap_and_options(panel_dir):
    path = _panel_file(panel_dir, GOOD.replace("unit  m", "unit  m\ngap 1.5\ninterpolation pchip"))
    panel = load_panel(path)
    assert panel.gap_mm == 1.5 and panel.interpolation == "pchip"
    sw = panel.switch_rail(6.0)
    assert field_side_y(sw, 16, panel.stock_top_z) == pytest.approx(panel.stock_gauge_face_y() - 1.5, abs=1e-3)
    assert load_panel(path, gap_mm=0.0).gap_mm == 0.0  # keyword options override the file


@pytest.mark.parametrize("body, line, words", [
    (GOOD.replace("3.0   sec1.txt", "0.5   sec1.txt"), 6, "0.5"),           # not increasing
    (GOOD.replace("3.0   sec1.txt", "1.0   sec1.txt"), 6, "1"),             # overlapping s
    (GOOD.replace("3.0   sec1.txt", "3,0   sec1.txt"), 6, "'3,0'"),         # not a number
    (GOOD.replace("3.0   sec1.txt", "3.0"), 6, "expected 's file'"),        # no file
    (GOOD.replace("unit  m", "unit  inch"), 3, "inch"),
    (GOOD.replace("6.0   sec2.txt", "6.0   missing.txt"), 7, "missing.txt"),
    (GOOD.replace("1.0   sec0.txt", "-1.0  sec0.txt"), 5, "before the tip"),
    (GOOD.replace("stock stock.txt", "stock"), 4, "'stock' needs a value"),
])
def test_bad_panel_files_name_the_line_and_value(panel_dir, body, line, words):
    with pytest.raises(ProfileFileError) as err:
        load_panel(_panel_file(panel_dir, body))
    assert err.value.line == line
    assert words in str(err.value)
    assert "test.panel" in str(err.value)


def test_panel_file_without_stock_or_sections(panel_dir):
    with pytest.raises(ProfileFileError, match="stock"):
        load_panel(_panel_file(panel_dir, "unit m\n1.0 sec0.txt\n"))
    with pytest.raises(ProfileFileError, match="no switch rail sections"):
        load_panel(_panel_file(panel_dir, "unit m\nstock stock.txt\n"))


def test_data_panel_from_profiles_validates_positions(own_frame_sections):
    parametric, sections = own_frame_sections
    stock = parametric.stock_rail(0.0)
    with pytest.raises(InputError, match="3"):
        DataPanel([sections[1], sections[0]], stock)
    with pytest.raises(InputError, match="increase"):
        DataPanel([sections[0], (sections[0][0], sections[1][1])], stock)
    with pytest.raises(InputError, match="interpolation"):
        DataPanel(sections, stock, interpolation="spline")
    one = DataPanel(sections[:1], stock)
    assert one.switch_rail(50.0) is one.switch_rail(1.0)


# ------------------------------------------------ CONTACT slices files (.slcs), issue 18 item 14
#: a slices file in CONTACT's layout (header numbers followed by their names, quoted file
#: names, feature lines after the slices), written here: sections in mm, positions in m
SLCS = """% switch rail sections of a synthetic panel, in CONTACT's slices format
% - general parameters and counters
   0.000   1000.0    S_OFFSET, S_SCALE [mm/m]
   4                 NSLC
   3    0    0       NFEAT, NKINK, NACCEL
   1                 S_METHOD (1=intpol, 2=approx)

%  - slice positions S_SLC [m] and profile files
   1.0    'sec0.txt'
   3.0    'sec1.txt'
   6.0    "sec2.txt"    % double quotes are allowed too
  11.0    'sec3.txt'

%  - feature positions per slice (CONTACT's spline surface; not used here)
   1.0    0.0   20.0   999.
   3.0    0.0   20.0   999.
   6.0    0.0   20.0   999.
  11.0    0.0   20.0   999.
"""


@pytest.fixture()
def slcs_dir(tmp_path, own_frame_sections):
    panel, sections = own_frame_sections
    _write_profile(tmp_path / "stock.txt", panel.stock_rail(0.0))
    for i, (_, p) in enumerate(sections):
        _write_profile(tmp_path / f"sec{i}.txt", p)
    (tmp_path / "switch.slcs").write_text(SLCS)
    return tmp_path


def test_panel_file_reads_the_sections_of_a_contact_slices_file(slcs_dir, own_frame_sections):
    from turnout_contact.model import ContactModel
    listed = load_panel(_panel_file(slcs_dir, "stock stock.txt\n1.0 sec0.txt\n3.0 sec1.txt\n"
                                              "6.0 sec2.txt\n11.0 sec3.txt\n"))
    panel_file = _panel_file(slcs_dir, "name from_slcs\nstock stock.txt\nslices switch.slcs\n")
    panel = load_panel(panel_file)
    assert panel.section_s == (1.0, 3.0, 6.0, 11.0) == listed.section_s
    for s in (1.0, 4.5, 9.0):
        a, b = panel.switch_rail(s), listed.switch_rail(s)
        assert np.array_equal(a.y, b.y) and np.array_equal(a.z, b.z)
    sol_a = ContactModel(panel=str(panel_file)).solve(5.8, 3.0, 80e3)
    assert sol_a.switch_share == ContactModel(panel=listed).solve(5.8, 3.0, 80e3).switch_share


def test_contact_slices_file_scaling_and_offset(slcs_dir):
    # positions in mm (S_SCALE 1) shifted by S_OFFSET: s = S_SCALE * (S_OFFSET + S_SLC)
    body = SLCS.replace("0.000   1000.0", "500.0   1.0").replace("\n   1.0    'sec0", "\n  500.0   'sec0") \
        .replace("\n   3.0    'sec1", "\n 2500.0   'sec1").replace("\n   6.0    \"sec2", "\n 5500.0   \"sec2") \
        .replace("\n  11.0    'sec3", "\n10500.0   'sec3")
    (slcs_dir / "mm.slcs").write_text(body)
    panel = load_panel(_panel_file(slcs_dir, "stock stock.txt\nslices mm.slcs\n"))
    assert panel.section_s == (1.0, 3.0, 6.0, 11.0)


def test_a_slices_file_alone_names_what_is_missing_and_python_can_give_the_stock(slcs_dir, own_frame_sections):
    with pytest.raises(ProfileFileError) as e:
        load_panel(slcs_dir / "switch.slcs")
    msg = str(e.value)
    assert "switch.slcs" in msg and "stock" in msg and "does not increase" not in msg
    panel = load_panel(slcs_dir / "switch.slcs", stock=str(slcs_dir / "stock.txt"))
    assert panel.section_s == (1.0, 3.0, 6.0, 11.0)


@pytest.mark.parametrize("edit, line, words", [
    (lambda t: t.replace("   4                 NSLC", "   5                 NSLC"), 15,
     ["slice 5 of NSLC = 5", "S_SLC 'profile file'"]),
    (lambda t: t.replace("   1                 S_METHOD", "   3                 S_METHOD"), 6, ["S_METHOD = 3"]),
    (lambda t: t.replace("   3.0    'sec1.txt'", "   0.5    'sec1.txt'"), 10, ["must increase", "500 mm"]),
    (lambda t: t.replace("   3.0    'sec1.txt'", "   3.0    sec1.txt"), 10, ["S_SLC 'profile file'"]),
    (lambda t: t.replace("   1.0    'sec0.txt'", "  -1.0    'sec0.txt'"), 9, ["before the switch rail tip"]),
    (lambda t: t.replace("   1.0    'sec0.txt'", "   1.0    'nothere.txt'"), 9, ["'nothere.txt' not found"]),
])
def test_bad_slices_files_name_the_file_line_and_value(slcs_dir, edit, line, words):
    (slcs_dir / "switch.slcs").write_text(edit(SLCS))
    with pytest.raises(ProfileFileError) as e:
        load_panel(_panel_file(slcs_dir, "stock stock.txt\nslices switch.slcs\n"))
    msg = str(e.value)
    assert "switch.slcs" in msg, msg
    if line is not None:
        assert f"switch.slcs, line {line}" in msg, msg
    for w in words:
        assert w in msg, msg


def test_cli_panel_with_a_slices_file(slcs_dir, capsys):
    from turnout_contact.cli import main
    panel_file = _panel_file(slcs_dir, "stock stock.txt\nslices switch.slcs\n")
    assert main(["panel", "--s", "5.8", "--panel", str(panel_file)]) == 0
    with pytest.raises(SystemExit) as e:
        main(["panel", "--s", "5.8", "--panel", str(slcs_dir / "switch.slcs")])
    assert e.value.code == 2
    assert "slices switch.slcs" in capsys.readouterr().err


def test_readme_panel_file_example_reads(tmp_path, own_frame_sections):
    """The README's panel-file example is a panel file that loads (its files made here)."""
    import re
    from pathlib import Path
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = readme.split("## Panel files", 1)[1].split("\n## ", 1)[0]
    body = re.search(r"```text\n(.*?)```", section, re.S).group(1)
    parametric, _ = own_frame_sections
    positions = []
    for line in body.splitlines():
        words = line.split("%")[0].split()
        if len(words) == 2 and words[0] == "stock":
            _write_profile(tmp_path / words[1], parametric.stock_rail(0.0), unit="m")
        elif len(words) == 2 and words[0][0].isdigit():
            s = float(words[0])
            positions.append(s)
            _write_profile(tmp_path / words[1], parametric.switch_rail(s).shifted(parametric.top_width(s)), unit="m")
    panel = load_panel(_panel_file(tmp_path, body))
    assert panel.name == "my_panel" and panel.section_s == tuple(positions) and len(positions) >= 2
    assert "slices switch.slcs" in section and "stock stock_rail.txt" in section
