"""The per-user cache folder every part of BIRS writes to: ``$BIRS_CACHE_DIR``, else ``~/.cache/birs``.

A module of its own, importing nothing, so that the dashboard's command line can name a file in
it without importing the building model's cache (lxml, shapely).
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_folder"]


def cache_folder() -> Path:
    """``$BIRS_CACHE_DIR`` when set, else ``~/.cache/birs`` (not created here)."""
    folder = os.environ.get("BIRS_CACHE_DIR")
    return Path(folder) if folder else Path.home() / ".cache" / "birs"
