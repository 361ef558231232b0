"""The SSP example's plot tells the parameter settings apart (no FMU needed: the plot of
results in the example's own column names)."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples" / "ssp"))
import results  # noqa: E402


def _columns(rm_on: bool, engine_offset: float = 0.0) -> dict:
    """A run crossing the transfer zone; relative motion moves load to the switch rail earlier."""
    s = np.linspace(0.0, 8.0, 161)
    start = 2.7 if rm_on else 3.4
    share = np.clip((s - start) / 2.5, 0.0, 1.0) + engine_offset
    q = 80e3
    return {"time": s / 5.0, "vehicle.section_position": s, "contact.switch_share": share,
            "contact.stock_vertical_force": (1 - share) * q, "contact.switch_vertical_force": share * q,
            "contact.stock_lateral_force": (1 - share) * 2e3, "contact.switch_lateral_force": share * 6e3,
            "contact.stock_contact_y": np.where(share < 1, -0.001, 0.0),
            "contact.switch_contact_y": np.where(share > 0, -0.045, 0.0),
            "contact.contact_state": np.where(share <= 0, 1, np.where(share >= 1, 3, 2)).astype(float),
            "wheelset.lateral_displacement": 0.003 * np.sin(s), "wheelset.wheelset_position": 0.002 * np.sin(s)}


@pytest.fixture(scope="module")
def runs():
    return {f"{engine}, relative motion {rm}": _columns(rm == "on", 1e-12 * k)
            for rm in ("on", "off") for k, engine in enumerate(("fmpy", "libcosim"))}


def test_on_and_off_have_their_own_opaque_colour_and_every_legend_names_them(runs):
    import matplotlib.pyplot as plt
    fig = results.figure(runs)
    try:
        colours = {}
        for ax in fig.axes:
            texts = [t.get_text() for t in ax.get_legend().get_texts()]
            assert "relative motion on" in texts and "relative motion off" in texts, texts
            for line in ax.get_lines():
                assert line.get_alpha() in (None, 1.0)     # opaque: overlaid settings never blend
        for label, style in results.run_styles(runs).items():
            colours.setdefault(results.run_label_parts(label)[1], set()).add(style["color"])
        assert all(len(c) == 1 for c in colours.values())            # one colour per setting
        assert colours["relative motion on"] != colours["relative motion off"]
        # the second engine is drawn as markers on the first engine's lines, so both show
        shares = fig.axes[0].get_lines()
        assert sum(ln.get_linestyle() == "None" and ln.get_marker() == "o" for ln in shares) == 2
    finally:
        plt.close(fig)


def test_plot_writes_the_png(runs, tmp_path):
    png = tmp_path / "plot.png"
    results.plot(runs, png)
    assert png.stat().st_size > 20_000
