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
) -> Building:
    """Read ``path`` as a BIRS XML database (``.xml``) or else as IFC.

    ``progress(done, total)`` is called while IFC geometry is processed.
    """
    path = Path(path)
    if not path.exists():
        raise IfcImportError(f"{path}: no such file")
    if path.is_dir():
        raise IfcImportError(f"{path}: is a directory, not a building model")
    if path.suffix.lower() in XML_SUFFIXES:
        from birs_core.bim.xml_db import read_building_xml

        return read_building_xml(path)
    from birs_core.bim.ifc_io import read_building

    return read_building(path, options=options, progress=progress)
