"""Open a building from whatever the user points at: an IFC file or a BIRS XML database."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from birs_core.bim.errors import IfcImportError
from birs_core.bim.model import Building
from birs_core.bim.options import ExtractOptions

XML_SUFFIXES = frozenset({".xml"})


def load_building(
    path: Path | str,
    options: ExtractOptions | None = None,
    progress: Callable[[int, int], None] | None = None,
    *,
    cache: bool = True,
) -> Building:
    """Read ``path`` as a BIRS XML database (``.xml``) or else as IFC.

    An IFC model comes from the per-user cache (:mod:`birs_core.bim.cache`) when this file's
    content was read before by this version of BIRS with these options, unless ``cache`` is
    False. ``progress(done, total)`` is called while IFC geometry is processed.
    """
    path = Path(path)
    if not path.exists():
        raise IfcImportError(f"{path}: no such file")
    if path.is_dir():
        raise IfcImportError(f"{path}: is a directory, not a building model")
    if path.suffix.lower() in XML_SUFFIXES:
        from birs_core.bim.xml_db import read_building_xml

        return read_building_xml(path)
    options = options or ExtractOptions()

    def extract() -> Building:
        from birs_core.bim.ifc_io import read_building  # ifcopenshell: 0.2 s to import, not on a cache hit

        return read_building(path, options=options, progress=progress)

    if not cache:
        return extract()
    from birs_core.bim.cache import cached_building

    return cached_building(path, repr(options), extract)
