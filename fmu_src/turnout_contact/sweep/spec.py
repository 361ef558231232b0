"""What a sweep runs: the grid, the modes, the model, and how it is cut into chunks."""
from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

#: a chunk's rigid geometry must fit the model's cache so both modes reuse it
_CASES_PER_CHUNK = 250

MODE_NAMES = {True: "considered", False: "ignored"}

#: most rows of one sweep: the rows are assembled in memory (about 2 kB each)
MAX_SWEEP_ROWS = 2_000_000


@dataclass(frozen=True)
class Chunk:
    """One unit of work: a few sections with all their y, load, yaw and modes, one model."""

    index: int
    model: tuple          # sorted (keyword, value) pairs of ContactModel arguments
    params: tuple         # the --param (keyword, value) pairs, written as columns
    s: tuple
    y: tuple
    load: tuple
    yaw: tuple
    modes: tuple          # relative_motion flags
    inputs: tuple = ()    # (file, content hash) of each file the model is read from

    @property
    def n_rows(self) -> int:
        return len(self.s) * len(self.y) * len(self.load) * len(self.yaw) * len(self.modes)

    @property
    def key(self) -> str:
        """Content hash: the same cases with the same model, the same input file contents and
        package version give the same key (an edited profile or panel file gives a new one)."""
        from .. import __version__
        what = {"version": __version__, "model": self.model, "s": self.s, "y": self.y,
                "load": self.load, "yaw": self.yaw, "modes": self.modes}
        if self.inputs:     # (built-in models read no file: their keys stay as they were)
            what["inputs"] = self.inputs
        return _digest(what)


@dataclass(frozen=True)
class SweepSpec:
    s: tuple
    y: tuple
    load: tuple = (80e3,)
    yaw: tuple = (0.0,)
    modes: tuple = (True,)
    model: dict = field(default_factory=dict)    # fixed ContactModel keywords (panel, wheel, ...)
    params: dict = field(default_factory=dict)   # keyword -> values (each combination is a model)
    s_per_chunk: int | None = None

    def __post_init__(self):
        for name in ("s", "y", "load", "yaw", "modes"):
            vals = tuple(getattr(self, name))
            if not vals:
                raise ValueError(f"sweep {name}: no values")
            object.__setattr__(self, name, vals if name == "modes" else tuple(float(v) for v in vals))
        if self.n_rows > MAX_SWEEP_ROWS:
            from ..errors import InputError
            sizes = " x ".join(str(len(v)) for v in (self.s, self.y, self.load, self.yaw, self.modes,
                                                     *self.params.values()))
            raise InputError("sweep grid", f"{sizes} = {self.n_rows} rows",
                             f"more than {MAX_SWEEP_ROWS} rows (s x y x load x yaw x modes x parameter "
                             "values): split it into several sweeps")

    @property
    def n_rows(self) -> int:
        n = len(self.s) * len(self.y) * len(self.load) * len(self.yaw) * len(self.modes)
        for vals in self.params.values():
            n *= len(vals)
        return n

    def chunk_size_s(self) -> int:
        if self.s_per_chunk:
            return max(1, int(self.s_per_chunk))
        per_s = len(self.y) * len(self.yaw)
        return max(1, _CASES_PER_CHUNK // per_s)

    def chunks(self) -> list[Chunk]:
        """The grid cut by section position (and by parameter combination), in table order."""
        names = sorted(self.params)
        combos = itertools.product(*(self.params[n] for n in names)) if names else [()]
        step = self.chunk_size_s()
        inputs = self.input_digests()
        out = []
        for combo in combos:
            param_items = tuple(zip(names, combo))
            model = tuple(sorted({**self.model, **dict(param_items)}.items()))
            for a in range(0, len(self.s), step):
                out.append(Chunk(index=len(out), model=model, params=param_items,
                                 s=self.s[a:a + step], y=self.y, load=self.load, yaw=self.yaw,
                                 modes=self.modes, inputs=inputs))
        return out

    def input_digests(self) -> tuple:
        """``(file, sha256 of its content)`` of each file the model is read from, in order.

        (``--param`` values are numbers: only the fixed model options name files.)
        """
        from ..model import input_files
        out = []
        for f in input_files(**self.model):
            try:
                digest = hashlib.sha256(Path(f).read_bytes()).hexdigest()
            except OSError as exc:       # reading the model reports it; keep the key defined
                digest = f"unreadable: {exc.strerror or exc}"
            out.append((str(f), digest))
        return tuple(out)

    @property
    def run_id(self) -> str:
        """Hash of the run's inputs: names the run in its metadata."""
        from .. import __version__
        return _digest({"version": __version__, "s": self.s, "y": self.y, "load": self.load,
                        "yaw": self.yaw, "modes": self.modes, "model": sorted(self.model.items()),
                        "inputs": self.input_digests(),
                        "params": sorted(self.params.items()), "chunk": self.chunk_size_s()})

    def to_dict(self) -> dict:
        return {"s_m": list(self.s), "y_mm": list(self.y), "load_N": list(self.load),
                "yaw_mrad": list(self.yaw), "modes": [MODE_NAMES[m] for m in self.modes],
                "model": dict(self.model), "input_files": dict(self.input_digests()),
                "params": {k: list(v) for k, v in self.params.items()},
                "s_per_chunk": self.chunk_size_s(), "n_rows": self.n_rows}


def _digest(obj) -> str:
    text = json.dumps(obj, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]
