"""What the figures share: one model, the load, and cached solves (Figs 10-12 and the report reuse them)."""
from __future__ import annotations

from functools import cached_property


class FigureContext:
    def __init__(self, load_N: float = 80e3, quick: bool = False, progress: bool = False, model=None,
                 workers: int | None = None):
        from ..model import ContactModel
        from ..sweep.process_runner import default_workers
        self.model = ContactModel() if model is None else model
        self.workers = default_workers() if workers is None else int(workers)
        self.load_N = float(load_N)
        self.quick = bool(quick)
        self.progress = bool(progress)
        self._solved: dict = {}
        self._shares = None

    def solve_many(self, s, y, relative_motion: bool = True):
        key = (tuple(map(float, s)), tuple(map(float, y)), bool(relative_motion))
        if key not in self._solved:
            self._solved[key] = self.model.solve_many(list(key[0]), list(key[1]), self.load_N,
                                                      relative_motion=relative_motion)
        return self._solved[key]

    def solve(self, s, y, relative_motion: bool = True):
        return self.solve_many([s], [y], relative_motion)[0]

    @cached_property
    def _rigidity(self):
        from ..studies.rigidity import contact_rigidity
        return contact_rigidity()

    def rigidity(self):
        return self._rigidity

    @property
    def has_share_grids(self) -> bool:
        return self._shares is not None

    def share_grids(self):
        if self._shares is None:
            from .fig13_switch_share import share_grids
            self._shares = share_grids(self)
        return self._shares
