"""The ``BIRS_SiteStatus`` property set: how the site status lives inside an IFC file.

IFC has no place for "when was this room last scanned" or "is there construction going on in
it", so BIRS keeps them in its own property set on each ``IfcSpace``. The reader
(``bim.ifc_io``) and the writer (``bim.ifc_writeback``) share these names and
:func:`status_from_properties`, so the two can never disagree on spelling or meaning.

- ``LastScanDate``: ``IfcDate`` (``IfcLabel`` in IFC2X3, which has no IfcDate), the ISO day
  ``YYYY-MM-DD`` of the last scan; absent when the space was never scanned.
- ``ConstructionActivity``: ``IfcText``, what is going on in the space; non-empty means an
  active hazard.
- ``HazardActive``: ``IfcBoolean``, the hazard flag; it wins over the text when present.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Mapping

from birs_core.bim.model import SpaceStatus

PSET_NAME = "BIRS_SiteStatus"
"""Name of the property set on each IfcSpace."""

LAST_SCAN_DATE = "LastScanDate"
"""``IfcDate`` (``IfcLabel`` in IFC2X3, which has no IfcDate): ISO day of the last scan."""

CONSTRUCTION_ACTIVITY = "ConstructionActivity"
"""``IfcText``: the hazard description; non-empty means an active hazard."""

HAZARD_ACTIVE = "HazardActive"
"""``IfcBoolean``: the hazard flag, for readers that do not parse text."""

PROPERTY_NAMES = (LAST_SCAN_DATE, CONSTRUCTION_ACTIVITY, HAZARD_ACTIVE)
"""Every property BIRS writes into the set, in the order it writes them."""


def status_from_properties(properties: Mapping[str, object]) -> SpaceStatus:
    """The status a ``BIRS_SiteStatus`` set describes, as ``get_psets`` returns its values.

    ``HazardActive`` decides the flag when it is a boolean; as a fallback (sets written by
    hand or by other tools) a non-empty ``ConstructionActivity`` means an active hazard. A
    ``LastScanDate`` that is not an ISO day is ignored rather than fatal: a stray value in one
    room must not keep the whole building from loading.

    >>> status_from_properties({"LastScanDate": "2026-12-01", "ConstructionActivity": ""})
    SpaceStatus(last_scan_date=datetime.date(2026, 12, 1), hazard=False, hazard_description='')
    >>> status_from_properties({"ConstructionActivity": " Ponçage "}).hazard
    True
    """
    raw_date = properties.get(LAST_SCAN_DATE)
    scan: dt.date | None = None
    if isinstance(raw_date, str):
        try:
            scan = dt.date.fromisoformat(raw_date.strip()[:10])
        except ValueError:
            scan = None
    raw_text = properties.get(CONSTRUCTION_ACTIVITY)
    description = raw_text.strip() if isinstance(raw_text, str) else ""
    raw_flag = properties.get(HAZARD_ACTIVE)
    hazard = raw_flag if isinstance(raw_flag, bool) else bool(description)
    return SpaceStatus(last_scan_date=scan, hazard=hazard, hazard_description=description)
