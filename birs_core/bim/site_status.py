"""The site status of every space: last scan date and construction hazard, which IFC lacks.

Two sources feed it: the ``BIRS_SiteStatus`` property sets read from the IFC
(``Building.site_status``) and the site file beside the model (``bim.site_file``), which a
supervisor edits during the day and which wins. Everything here is pure: helpers return new
mappings and never touch a file, and "today" is always passed in.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
from collections.abc import Iterable, Mapping

from birs_core.bim.errors import SiteStatusError
from birs_core.bim.model import Building, SpaceStatus
from birs_core.excerpt import excerpt, shorten

SHOWN_IDS = 5  # unknown GlobalIds named in an error; the rest are counted

__all__ = [
    "check_space_ids",
    "effective_status",
    "parse_scan_date",
    "scan_age_days",
    "with_hazard",
    "with_scan",
    "without_hazard",
]


def check_space_ids(building: Building, ids: Iterable[str]) -> None:
    """Raise :class:`SiteStatusError` listing every id that is not a space of ``building``."""
    known = {s.global_id for s in building.spaces}
    unknown = sorted({i for i in ids if i not in known})
    if unknown:
        more = f" and {len(unknown) - SHOWN_IDS} more" if len(unknown) > SHOWN_IDS else ""
        raise SiteStatusError(
            f"{len(unknown)} site-status entr{'y' if len(unknown) == 1 else 'ies'} name no space of "
            f"{building.name or 'the building'}: {', '.join(shorten(i) for i in unknown[:SHOWN_IDS])}{more}"
        )


def parse_scan_date(text: str, today: dt.date) -> dt.date:
    """The day of a scan from ``"YYYY-MM-DD"``; :class:`SiteStatusError` if malformed or after ``today``.

    The one check of a last scan date that a person or a client gives, shared by ``birs site set``
    and the robot's ``cmd/site``: a scan in the future would make a room look freshly scanned for
    months.

    >>> import datetime as dt
    >>> parse_scan_date("2026-12-01", dt.date(2026, 12, 13))
    datetime.date(2026, 12, 1)
    >>> parse_scan_date("2027-01-01", dt.date(2026, 12, 13))
    Traceback (most recent call last):
    ...
    birs_core.bim.errors.SiteStatusError: 2027-01-01 is in the future (today is 2026-12-13)
    """
    try:
        if len(text) != len("YYYY-MM-DD"):
            raise ValueError(text)
        day = dt.date.fromisoformat(text)
    except ValueError:
        raise SiteStatusError(f"{excerpt(text)} is not a date YYYY-MM-DD") from None
    if day > today:
        raise SiteStatusError(f"{day.isoformat()} is in the future (today is {today.isoformat()})")
    return day


def effective_status(building: Building, overrides: Mapping[str, SpaceStatus]) -> dict[str, SpaceStatus]:
    """The status of every space, in the building's order: IFC ``BIRS_SiteStatus``, then the file.

    A space with neither gets the default (never scanned, no hazard). ``overrides`` must name
    only spaces of the building; entries of ``building.site_status`` for other ids are ignored.

    >>> from birs_core.bim.model import Building
    >>> b = Building("b", "IFC4", "", (), (), (), (), (), ())
    >>> effective_status(b, {})
    {}
    """
    check_space_ids(building, overrides)
    from_ifc = dict(building.site_status)
    return {
        s.global_id: overrides.get(s.global_id, from_ifc.get(s.global_id, SpaceStatus()))
        for s in building.spaces
    }


def _current(status: Mapping[str, SpaceStatus], space_id: str) -> SpaceStatus:
    return status.get(space_id, SpaceStatus())


def with_hazard(status: Mapping[str, SpaceStatus], space_id: str, description: str) -> dict[str, SpaceStatus]:
    """A copy of ``status`` with an active hazard in ``space_id``, described by ``description``.

    >>> with_hazard({}, "A", "Ponçage des sols")["A"].hazard
    True
    """
    new = dataclasses.replace(_current(status, space_id), hazard=True, hazard_description=description)
    return {**status, space_id: new}


def without_hazard(status: Mapping[str, SpaceStatus], space_id: str) -> dict[str, SpaceStatus]:
    """A copy of ``status`` where ``space_id`` has no hazard and no activity description."""
    new = dataclasses.replace(_current(status, space_id), hazard=False, hazard_description="")
    return {**status, space_id: new}


def with_scan(status: Mapping[str, SpaceStatus], space_id: str, day: dt.date) -> dict[str, SpaceStatus]:
    """A copy of ``status`` recording that ``space_id`` was scanned on ``day``.

    >>> import datetime as dt
    >>> with_scan({}, "A", dt.date(2026, 12, 1))["A"].last_scan_date
    datetime.date(2026, 12, 1)
    """
    new = dataclasses.replace(_current(status, space_id), last_scan_date=day)
    return {**status, space_id: new}


def scan_age_days(status: SpaceStatus, today: dt.date) -> int | None:
    """Whole days since the last scan [d]; None when never scanned, negative if in the future.

    >>> import datetime as dt
    >>> scan_age_days(SpaceStatus(dt.date(2026, 12, 1)), dt.date(2026, 12, 13))
    12
    """
    if status.last_scan_date is None:
        return None
    return (today - status.last_scan_date).days
