"""The build's caches (the compiled kernels, the shipped contact table): one rule for where an
entry is built and how it enters the cache, so that a build interrupted or racing another never
leaves half an entry there."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path


def work_folder(cached: Path, prefix: str) -> tuple[Path | None, Path, str]:
    """``(cached, work, note)``: a new temporary folder to build in, beside the cache entry
    ``cached`` (on its file system, so that :func:`publish` can move the result in whole); where
    the cache cannot be written, a folder elsewhere, ``cached`` None and the note saying why."""
    try:
        cached.parent.mkdir(parents=True, exist_ok=True)
        return cached, Path(tempfile.mkdtemp(dir=cached.parent, prefix=".build_")), ""
    except OSError as e:
        return None, Path(tempfile.mkdtemp(prefix=prefix)), f", not cached ({e})"


def publish(built: Path, cached: Path) -> None:
    """Move ``built`` into the cache as ``cached``: whole or not at all (another build may have
    won the race, then its entry stays)."""
    try:
        os.replace(built, cached)
    except OSError:
        pass
