"""``turnout-contact figures --quick`` writes readable PNGs and the paper-vs-ours report."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from turnout_contact.cli import main  # noqa: E402

EXPECTED = ("fig07_contact_rigidity", "fig09_rail_profiles", "fig10_contact_points",
            "fig11_patches_considered", "fig12_patches_ignored", "fig13_switch_share")


@pytest.fixture(scope="module")
def figures_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    assert main(["figures", "--out", str(out), "--quick", "--no-progress"]) == 0
    return out


def test_every_figure_is_a_non_empty_png(figures_dir):
    for name in EXPECTED:
        path = figures_dir / f"{name}.png"
        assert path.is_file(), name
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert path.stat().st_size > 20_000, name


def test_fig13_plot_area_is_filled(figures_dir):
    from matplotlib.image import imread
    img = imread(figures_dir / "fig13_switch_share.png")[..., :3]
    h, w = img.shape[:2]
    # the centre of each mode's plot area (left panel ~4-45 %, right ~48-88 % of the width)
    for cx in (0.25, 0.68):
        region = img[int(0.45 * h):int(0.55 * h), int((cx - 0.03) * w):int((cx + 0.03) * w)]
        assert region.mean() < 0.9, f"plot area at x={cx:.2f} looks blank"


def test_fig11_shows_pressure_colours(figures_dir):
    from matplotlib.image import imread
    img = imread(figures_dir / "fig11_patches_considered.png")[..., :3]
    saturated = (img.max(axis=2) - img.min(axis=2)) > 0.4     # jet colours, not grey lines
    assert saturated.mean() > 0.005


def test_report_lists_paper_numbers_against_ours(figures_dir):
    text = (figures_dir / "REPORT.md").read_text()
    for paper_value in ("1082", "3009", "4125", "0.19", "2.00e+05", "9.60e+05"):
        assert paper_value in text
    share_rows = [ln for ln in text.splitlines() if ln.startswith("| considered | 0.19 |")]
    assert len(share_rows) == 1 and share_rows[0].count("|") == 4


def test_core_package_and_cli_do_not_import_matplotlib():
    code = ("import sys, turnout_contact, turnout_contact.sweep, turnout_contact.cli; "
            "turnout_contact.cli.build_parser(); "
            "assert 'matplotlib' not in sys.modules, 'matplotlib imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_unknown_figure_name_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["figures", "--out", str(tmp_path), "--only", "fig99"])
    assert exc.value.code == 2 and "'fig99'" in capsys.readouterr().err


def test_report_state_ranges_join_consecutive_states():
    from turnout_contact.figures.report import state_ranges
    ys = np.arange(0, 3.0, 0.5)
    assert state_ranges(ys, ["both", "both", "stock", "stock", "stock", "switch"]) == \
        "both 0-0.5; stock 1-2; switch 2.5"


def _panels(fig):
    return [a for a in fig.axes if a.get_label() != "<colorbar>"]


@pytest.mark.parametrize("mode", [True, False])
def test_patch_panels_have_a_scale_from_their_own_data_and_none_is_empty(mode):
    from matplotlib.collections import QuadMesh

    from turnout_contact import ContactModel
    from turnout_contact.figures.fig11_12_patches import SECTION_M, SIDES, Y_MM, patch_figure, patch_panels
    sols = ContactModel().solve_many([SECTION_M] * len(Y_MM), list(Y_MM), 80e3, relative_motion=mode)
    rows = patch_panels(sols)
    fig = patch_figure(11 if mode else 12, mode, sols, 80e3)
    panels = _panels(fig)
    assert len(panels) == sum(len(row) for row in rows) < len(Y_MM) * len(SIDES)   # some rail has no contact
    assert len(fig.axes) == 2 * len(panels)                                          # one colour bar each
    vmaxes = []
    for ax in panels:
        meshes = [c for c in ax.collections if isinstance(c, QuadMesh)]
        assert meshes, f"empty panel {ax.get_title()!r}"
        norm = meshes[0].norm
        shown = max(float(m.get_array().max()) for m in meshes)
        assert norm.vmin == 0.0 and 0.9 * norm.vmax <= shown <= norm.vmax
        assert f"p_max = {norm.vmax:.0f} MPa" in ax.get_title()
        vmaxes.append(norm.vmax)
    assert max(vmaxes) > 2 * min(vmaxes)    # the peaks differ: one scale would wash most out
    for sol, row in zip(sols, rows):
        missing = [rail for rail in SIDES if rail not in {r for r, _ in row}]
        titles = [ax.get_title() for ax in panels if f"y = {sol.y_mm:g} mm" in ax.get_title()]
        for rail in missing:
            assert all(f"{rail} rail: no contact" in t for t in titles), titles


def _fmu_like_runs():
    """Two modes as fmpy returns them (SI): the stock rail unloaded past 5.3 m (considered)
    or 5.2 m (ignored), the switch rail loaded from 4.8 m (considered) or 5.2 m (ignored)."""
    s = np.linspace(4.8, 6.8, 41)
    fields = ["section_position", "lateral_displacement", "switch_share"] + [
        f"{r}_{q}" for r in ("stock", "switch") for q in ("vertical_force", "max_pressure", "contact_y")]
    runs = {}
    for mode, stock_end, switch_start in ((True, 5.3, 4.8), (False, 5.2, 5.2)):
        res = np.zeros(s.size, dtype=[(f, float) for f in fields])
        res["section_position"] = s
        res["lateral_displacement"] = 0.009 * np.sin(np.pi * (s - 4.8) / 2.0)
        stock, switch = s < stock_end, s >= switch_start
        res["stock_vertical_force"] = np.where(stock, 40e3, 0.0)
        res["switch_vertical_force"] = np.where(switch, 40e3, 0.0)
        res["switch_share"] = res["switch_vertical_force"] / (res["stock_vertical_force"] + res["switch_vertical_force"])
        res["stock_max_pressure"] = np.where(stock, 1.5e9, 0.0)
        res["switch_max_pressure"] = np.where(switch, 2.5e9, 0.0)
        res["stock_contact_y"] = np.where(stock, -0.001, 0.0)
        res["switch_contact_y"] = np.where(switch, -0.045, 0.0)
        runs[mode] = res
    return runs


def test_fmu_run_plot_leaves_gaps_without_contact_and_shows_both_modes(tmp_path):
    from turnout_contact.figures.fmu_run import fmu_run_figure, plot_fmu_run
    runs = _fmu_like_runs()
    fig = fmu_run_figure(runs)
    pressure_ax, position_ax = fig.axes[2], fig.axes[3]
    for ax, field in ((pressure_ax, "max_pressure"), (position_ax, "contact_y")):
        lines = {ln.get_label(): ln for ln in ax.get_lines()}
        for mode, res in runs.items():
            for rail in ("stock", "switch"):
                (line,) = [ln for lab, ln in lines.items() if lab.startswith(f"{rail} rail")
                           and lab.endswith("considered" if mode else "ignored")]
                y = np.asarray(line.get_ydata(), dtype=float)
                assert np.array_equal(np.isnan(y), res[f"{rail}_vertical_force"] <= 0), (field, rail, mode)
    # where both modes touch the same rail their positions coincide: the ignored crosses are
    # drawn over the considered band, which stays see-through
    lines = position_ax.get_lines()
    considered = [ln for ln in lines if ln.get_label().endswith("considered")]
    ignored = [ln for ln in lines if ln.get_label().endswith("ignored")]
    assert min(ln.get_zorder() for ln in ignored) > max(ln.get_zorder() for ln in considered)
    assert all(ln.get_marker() not in ("None", None, "") for ln in ignored)
    assert all(ln.get_alpha() < 1 for ln in considered)
    png = plot_fmu_run(tmp_path / "fmu_run.png", runs)
    assert png.is_file() and png.stat().st_size > 20_000
