"""The cached sample building's name and place, below both the builder and the quick path to it.

:mod:`birs_core.bim.sample` writes the file and names it in the IFC header;
:mod:`birs_core.bim.sample_path` hands out its path without importing the builder unless the file
is missing. Both need the name and the folder; they live here so that neither module imports
the other for them (the builder never imports ``sample_path``: no import circle).
"""

from __future__ import annotations

from pathlib import Path

from birs_core.cache_folder import cache_folder

__all__ = ["SAMPLE_FILE_NAME", "sample_cache_path"]

SAMPLE_FILE_NAME = "sample-building-v2.ifc"
"""Name of the cached sample; the version suffix changes whenever the building does."""


def sample_cache_path() -> Path:
    """Where the sample is cached (``$BIRS_CACHE_DIR`` or ``~/.cache/birs``), written there or not."""
    return cache_folder() / SAMPLE_FILE_NAME
