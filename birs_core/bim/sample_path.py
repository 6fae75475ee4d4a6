"""Where the bundled sample building is cached; it is written there on first use.

Kept apart from :mod:`birs_core.bim.sample`, which builds the file with ``ifcopenshell.api`` and
takes half a second to import (networkx among it): a command on the default building (``birs
plan --from … --to …``) needs only the path of the file already written, so it imports the
builder only when the file is missing. The name and folder are :mod:`birs_core.bim.sample_cache`'s.
"""

from __future__ import annotations

from pathlib import Path

from birs_core.bim.sample_cache import SAMPLE_FILE_NAME, sample_cache_path

__all__ = ["SAMPLE_FILE_NAME", "default_sample_path"]


def default_sample_path() -> Path:
    """The cached sample, written on first use: ``$BIRS_CACHE_DIR`` or ``~/.cache/birs``.

    Later calls reuse the file. Two processes racing on a cold cache each write a complete file
    and the last rename wins; both files are identical.
    """
    path = sample_cache_path()
    if not path.is_file():
        from birs_core.bim.sample import write_sample_building  # the slow import, only when needed

        write_sample_building(path)
    return path
