"""The main job's plot (``examples/simulate_fmu.py``): an FMU run along the panel, both modes.

``runs`` maps ``relative_motion`` (True, False) to the structured array fmpy returns,
with the FMU's output names as fields. A rail without contact reports force,
pressure and position 0, which are valid values too: they are drawn as gaps.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ._canvas import MODE_TITLES, RAIL_COLOURS, new_figure, save

RAILS = ("stock", "switch")
#: how each mode draws the contact positions, which coincide wherever both modes touch the
#: same rail (the rigid geometry does not depend on the mode): the considered one as a wide
#: light band, the ignored one as crosses over it, so both show
POSITION_STYLES = {True: dict(ls="-", lw=5.0, alpha=0.35, zorder=2),
                   False: dict(ls="none", marker="x", ms=3.5, mew=1.0, zorder=3)}
MODE_LINES = {True: "-", False: "--"}


def in_contact(res, rail: str) -> np.ndarray:
    """Steps where ``rail`` carries load."""
    return np.asarray(res[f"{rail}_vertical_force"]) > 0.0


def gapped(values, mask) -> np.ndarray:
    """``values`` where ``mask`` holds, NaN elsewhere (a line plot leaves a gap there)."""
    return np.where(mask, np.asarray(values, dtype=float), np.nan)


def fmu_run_figure(runs: dict, title: str | None = None):
    """Switch share, vertical force, maximum pressure and contact position against ``s``."""
    fig = new_figure(9, 11)
    ax = fig.subplots(4, 1, sharex=True)
    for mode, res in runs.items():
        lab = MODE_TITLES[bool(mode)]
        s = np.asarray(res["section_position"])
        ls = MODE_LINES[bool(mode)]
        ax[0].plot(s, res["switch_share"], ls, color="k", label=lab)
        for rail in RAILS:
            on = in_contact(res, rail)
            kw = dict(color=RAIL_COLOURS[rail], label=f"{rail} rail, {lab}")
            ax[1].plot(s, np.asarray(res[f"{rail}_vertical_force"]) / 1e3, ls, **kw)
            ax[2].plot(s, gapped(res[f"{rail}_max_pressure"], on) / 1e6, ls, **kw)
            ax[3].plot(s, gapped(res[f"{rail}_contact_y"], on) * 1e3, **POSITION_STYLES[bool(mode)], **kw)
    first = next(iter(runs.values()))
    ax2 = ax[0].twinx()
    ax2.plot(first["section_position"], np.asarray(first["lateral_displacement"]) * 1e3, ":", color="grey")
    ax2.set_ylabel("lateral displacement (mm)", color="grey")
    ax[0].set_ylabel("switch share P_sw / Q")
    ax[1].set_ylabel("vertical force (kN)")
    ax[2].set_ylabel("max pressure (MPa)\n(gap: no contact)")
    ax[3].set_ylabel("contact y on rail (mm)")
    ax[3].set_xlabel("section position from the switch rail tip (m)")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="best")
    if title:
        fig.suptitle(title)
    return fig


def plot_fmu_run(path, runs: dict, title: str | None = None) -> Path:
    """Write :func:`fmu_run_figure` as a PNG at ``path``."""
    path = Path(path)
    return save(fmu_run_figure(runs, title), path.parent, path.stem)
