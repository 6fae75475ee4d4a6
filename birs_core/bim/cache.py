"""The per-user cache of building models, keyed by the IFC file's content.

Reading a large IFC takes seconds; the building model it yields depends only on the file's
bytes, BIRS's version (and the source of the code that reads it) and the extraction options.
So every model read from IFC is kept as its XML database (:mod:`birs_core.bim.xml_db`, which
reads back exactly) in
``$BIRS_CACHE_DIR/buildings`` (else ``~/.cache/birs/buildings``), named by a SHA-256 of those
three. Editing the file, upgrading BIRS (or, between releases, editing the reading code itself:
:func:`code_digest`) or changing an option makes a new name, so a stale entry is never read;
old entries are simply left behind (delete the folder to reclaim them).

Later stages may keep derived models the same way (``variant``: the metric map's drivability
check stores the building without its undrivable doors). The cache is an optimisation only:
an entry that cannot be written or read is ignored and the model is built again.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
from collections.abc import Callable
from pathlib import Path

from birs_core import __version__
from birs_core.bim.errors import XmlDatabaseError
from birs_core.bim.model import Building
from birs_core.bim.xml_db import XML_DB_VERSION, read_building_xml, write_building
from birs_core.cache_folder import cache_folder

__all__ = ["cached_building", "code_digest", "content_hash", "entry_path"]

_CHUNK = 1 << 20  # bytes hashed per read [B]


def content_hash(path: Path) -> str:
    """SHA-256 of the file's bytes, hex."""
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        while chunk := handle.read(_CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


@functools.cache
def code_digest() -> str:
    """SHA-256 of the source of the stages a cached model depends on (``bim/`` and ``mapping/``).

    Releases carry a version, but a checkout between releases changes the reader without one: a
    model cached by yesterday's reader must not outlive its code.
    """
    digest = hashlib.sha256()
    root = Path(__file__).resolve().parents[1]
    for package in ("bim", "mapping"):
        for source in sorted((root / package).glob("*.py")):
            digest.update(source.name.encode())
            digest.update(source.read_bytes())
    return digest.hexdigest()


def entry_path(file_hash: str, variant: str) -> Path:
    """Where the model of a file with this content hash is cached, for BIRS's version and ``variant``.

    ``variant`` holds whatever else the model depends on (the options' ``repr``).
    """
    key = f"{file_hash}\n{__version__}\n{code_digest()}\n{XML_DB_VERSION}\n{variant}".encode()
    return cache_folder() / "buildings" / f"{hashlib.sha256(key).hexdigest()[:40]}.xml"


def cached_building(path: Path, variant: str, build: Callable[[], Building]) -> Building:
    """The cached model of the file at ``path`` for ``variant``, or ``build()``'s, cached for next time.

    The returned model's ``source`` is ``path`` as given, wherever the cached copy was first read from.
    """
    try:
        entry = entry_path(content_hash(path), variant)
    except OSError:
        return build()
    if entry.is_file():
        try:
            return dataclasses.replace(read_building_xml(entry), source=str(path))
        except XmlDatabaseError:
            pass  # a damaged or foreign entry: build again and overwrite it
    building = build()
    try:
        entry.parent.mkdir(parents=True, exist_ok=True)
        write_building(building, entry)
    except (OSError, XmlDatabaseError):
        pass  # a read-only or full cache, or a name XML cannot hold: run uncached
    return building
