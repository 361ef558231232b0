"""Figure 13: isolines of the switch rail share of the vertical load over section and y, both modes."""
from __future__ import annotations

import numpy as np

from ._canvas import MODE_TITLES, new_figure, save

FULL_GRID = ("5.2:6.2:0.01", "0:12:0.1")     # the paper's grid: 101 sections x 121 displacements
QUICK_GRID = ("5.2:6.2:0.05", "0:12:0.5")
LEVELS = np.linspace(0.0, 1.0, 11)


def share_grids(ctx):
    """(s, y, {mode: share[y, s]}) from one in-memory sweep of both modes."""
    from ..sweep import SweepSpec, parse_values, run_sweep
    s_text, y_text = QUICK_GRID if ctx.quick else FULL_GRID
    s, y = parse_values(s_text, "s"), parse_values(y_text, "y")
    spec = SweepSpec(s=s, y=y, load=(ctx.load_N,), modes=(True, False),
                     model={"panel": "cn60_18", "wheel": "lma"})
    scheduler = "processes" if ctx.workers > 1 else None
    rows = run_sweep(spec, out=None, progress=ctx.progress, scheduler=scheduler, workers=ctx.workers).rows
    grids = {m: np.full((y.size, s.size), np.nan) for m in (True, False)}
    si = {v: k for k, v in enumerate(s)}
    yi = {v: k for k, v in enumerate(y)}
    for r in rows:
        if r["state"] != "error":
            grids[r["relative_motion"]][yi[r["y_mm"]], si[r["s_m"]]] = r["switch_share"]
    return s, y, grids


def draw(out, ctx) -> list:
    s, y, grids = ctx.share_grids()
    fig = new_figure(12, 5)
    axes = fig.subplots(1, 2, sharey=True)
    filled = None
    for ax, mode in zip(axes, (True, False)):
        c = grids[mode]
        filled = ax.contourf(s, y, c, levels=LEVELS, cmap="jet", extend="neither")
        lines = ax.contour(s, y, c, levels=LEVELS[1:-1], colors="k", linewidths=0.6)
        ax.clabel(lines, fmt="%.1f", fontsize=7)
        ax.plot([5.8], [3.0], "w*", ms=10, mec="k")
        ax.set_title(f"{MODE_TITLES[mode]} (star: 5.8 m, 3 mm)", fontsize=10)
        ax.set_xlabel("section position s from the switch rail tip (m)")
    axes[0].set_ylabel("wheelset lateral displacement y (mm)")
    fig.colorbar(filled, ax=axes, label="switch share P_switch / Q")
    grid = f"{s.size} x {y.size} grid"
    fig.suptitle(f"Fig. 13 - distribution coefficient of the vertical force on the switch rail ({grid}, "
                 f"Q = {ctx.load_N / 1e3:g} kN)")
    return [save(fig, out, "fig13_switch_share")]
