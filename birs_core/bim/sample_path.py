"""Where the bundled sample building is cached; it is written there on first use.

Kept apart from :mod:`birs_core.bim.sample`, which builds the file with ``ifcopenshell.api`` and
takes half a second to import (networkx among it): a command on the default building (``birs
plan --from … --to …``) needs only the path of the file already written, so it imports the
builder only when the file is missing.
"""

from __future__ import annotations

from pathlib import Path

from birs_core.cache_folder import cache_folder

__all__ = ["SAMPLE_FILE_NAME", "default_sample_path"]

SAMPLE_FILE_NAME = "sample-building-v2.ifc"
"""Name of the cached sample; the version suffix changes whenever the building does."""


def default_sample_path() -> Path:
    """The cached sample, written on first use: ``$BIRS_CACHE_DIR`` or ``~/.cache/birs``.

    Later calls reuse the file. Two processes racing on a cold cache each write a complete file
    and the last rename wins; both files are identical.
    """
    path = cache_folder() / SAMPLE_FILE_NAME
    if not path.is_file():
        from birs_core.bim.sample import write_sample_building  # the slow import, only when needed

        write_sample_building(path)
    return path
