"""Write the site status back into the IFC, as the ``BIRS_SiteStatus`` set of each IfcSpace.

The site file is the supervisor's working copy; writing it back puts the scan dates and the
hazards where the rest of the project team sees them, in the model, so that the next
``birs extract`` (and any other IFC tool) reads them from the BIM. The set and its properties
are described in ``bim.site_pset`` and ``docs/xml-database.md``.

Only the spaces in ``status`` are touched. A space that already carries ``BIRS_SiteStatus`` has
its set edited, never a second one added, so writing back twice gives the same model; a set
shared with other elements is first copied for this space alone. The model is saved
atomically: a failed save leaves the old file.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import ifcopenshell
import ifcopenshell.api.pset
import ifcopenshell.util.element

from birs_core.atomic import atomic_output
from birs_core.bim.errors import IfcImportError, IfcWriteBackError, SiteStatusError
from birs_core.bim.malformed import ifcopenshell_failures
from birs_core.bim.model import SpaceStatus
from birs_core.bim.site_pset import CONSTRUCTION_ACTIVITY, HAZARD_ACTIVE, LAST_SCAN_DATE, PSET_NAME
from birs_core.bim.spf import open_spf

__all__ = ["write_back"]


def _open(ifc_path: Path) -> ifcopenshell.file:
    """The model, refused when truncated or corrupt: writing it back would make the damage look whole."""
    if not ifc_path.is_file():
        raise IfcImportError(f"{ifc_path}: no such IFC file")
    return open_spf(ifc_path)


def _own_pset(
    model: ifcopenshell.file, space: ifcopenshell.entity_instance
) -> ifcopenshell.entity_instance | None:
    """The space's own ``BIRS_SiteStatus`` set, unshared if other elements use it too."""
    found = ifcopenshell.util.element.get_psets(space, psets_only=True, should_inherit=False).get(PSET_NAME)
    if found is None:
        return None
    pset = model.by_id(int(found["id"]))
    if len(ifcopenshell.util.element.get_elements_by_pset(pset)) > 1:
        return ifcopenshell.api.pset.unshare_pset(model, products=[space], pset=pset)[0]
    return pset


def _properties(model: ifcopenshell.file, status: SpaceStatus) -> dict[str, object]:
    """The set's new values, typed explicitly; ``None`` removes ``LastScanDate`` (never scanned)."""
    scan = status.last_scan_date
    date_type = "IfcLabel" if model.schema == "IFC2X3" else "IfcDate"  # IFC2X3 has no IfcDate
    return {
        LAST_SCAN_DATE: None if scan is None else model.create_entity(date_type, scan.isoformat()),
        CONSTRUCTION_ACTIVITY: model.create_entity("IfcText", status.hazard_description),
        HAZARD_ACTIVE: model.create_entity("IfcBoolean", status.hazard),
    }


def write_back(ifc_path: Path, status: Mapping[str, SpaceStatus], out_path: Path | None = None) -> Path:
    """Write ``status`` (GlobalId to status) into the IFC at ``ifc_path``; returns the file written.

    The result goes to ``out_path``, or over ``ifc_path`` when it is None. Every GlobalId must
    be an IfcSpace of the model (:class:`SiteStatusError` lists the others, before anything is
    written).
    """
    ifc_path = Path(ifc_path)
    target = ifc_path if out_path is None else Path(out_path)
    model = _open(ifc_path)
    spaces = {str(s.GlobalId): s for s in model.by_type("IfcSpace")}
    unknown = sorted(set(status) - set(spaces))
    if unknown:
        raise SiteStatusError(f"{ifc_path}: no IfcSpace with GlobalId {', '.join(unknown)}")
    # ifcopenshell's pset helpers assume what the schema requires (a `$` RelatingPropertyDefinition
    # is an AttributeError inside get_psets): one line naming the file, before anything is written
    with ifcopenshell_failures(ifc_path):
        for gid, st in status.items():
            space = spaces[gid]
            pset = _own_pset(model, space)
            if pset is None:
                pset = ifcopenshell.api.pset.add_pset(model, product=space, name=PSET_NAME)
            ifcopenshell.api.pset.edit_pset(model, pset=pset, properties=_properties(model, st))
    try:
        with atomic_output(target) as tmp:
            model.write(str(tmp))
    except (OSError, RuntimeError) as exc:
        raise IfcWriteBackError(f"{target}: cannot save the IFC: {exc}") from exc
    return target
