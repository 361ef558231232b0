"""The paper's figures as PNG files and a paper-vs-ours report (needs matplotlib).

Import this package only when drawing: the solver itself never needs matplotlib.
Each figure is its own module with ``draw(out, ctx) -> [paths]``.
"""
from __future__ import annotations

import importlib
from pathlib import Path

#: name -> module (relative) and its function; run in this order
FIGURES = {
    "fig07": ("fig07_rigidity", "draw"),
    "fig09": ("fig09_profiles", "draw"),
    "fig10": ("fig10_contact_points", "draw"),
    "fig11_12": ("fig11_12_patches", "draw"),
    "fig13": ("fig13_switch_share", "draw"),
    "report": ("report", "write"),
}
FIGURE_NAMES = tuple(FIGURES)


def make_figures(out, quick: bool = False, load_N: float = 80e3, only=None, progress: bool = False,
                 model=None, workers: int | None = None) -> list[Path]:
    """Draw the figures (all, or the names in ``only``) into ``out``; returns the files written.

    ``workers``: processes for the Figure 13 sweep (default one per CPU; 1 solves it here).
    """
    import matplotlib  # noqa: F401 - fail here, with a clear ImportError, when it is missing

    from .context import FigureContext
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ctx = FigureContext(load_N=load_N, quick=quick, progress=progress, model=model, workers=workers)
    files: list[Path] = []
    for name, (module, func) in FIGURES.items():
        if only and name not in only:
            continue
        mod = importlib.import_module(f".{module}", __name__)
        files.extend(getattr(mod, func)(out, ctx))
    return files
