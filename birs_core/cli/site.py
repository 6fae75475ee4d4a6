"""``birs site``: what the site knows and the BIM does not, per room: last scan and hazards.

``show`` prints every room's status, ``set`` records a hazard or a scan in the site file beside
the model (``<stem>.site.json``), and ``write-back`` copies the site file into the IFC as
``BIRS_SiteStatus`` property sets. Rooms are named as people name them (display name, Name,
LongName or GlobalId, any case).
"""

from __future__ import annotations

import argparse
import datetime as dt
from collections.abc import Mapping, Sequence
from pathlib import Path

from birs_core.bim.errors import IfcWriteBackError, SiteStatusError
from birs_core.bim.ifc_writeback import write_back
from birs_core.bim.model import Building, SpaceStatus
from birs_core.bim.rooms import describe_space, resolve_space
from birs_core.bim.site_file import default_site_path, load_site_status, save_site_status
from birs_core.bim.site_status import (
    effective_status,
    parse_scan_date,
    scan_age_days,
    with_hazard,
    with_scan,
    without_hazard,
)
from birs_core.cli.common import add_model_argument, open_model

IFC_SUFFIXES = frozenset({".ifc", ".ifczip"})


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs site`` and its actions."""
    parser = subparsers.add_parser(
        "site",
        help="show or set the rooms' last scan dates and construction hazards",
        description="The site status of each room: when it was last scanned and whether construction "
        "work makes it a hazard for the robot. Kept in MODEL's site file (<stem>.site.json beside it) "
        "and, with write-back, in the IFC's BIRS_SiteStatus property sets.",
    )
    actions = parser.add_subparsers(dest="site_action", metavar="ACTION", required=True)

    show = actions.add_parser("show", help="table of every room's scan date, scan age and hazard")
    add_model_argument(show)
    _add_site_argument(show)
    show.set_defaults(func=run_show)

    set_ = actions.add_parser(
        "set",
        help="record a hazard or a scan for one room",
        description="Record a construction hazard (or its end) or a scan for ROOM, in the site file.",
    )
    add_model_argument(set_)
    set_.add_argument("room", metavar="ROOM", help="display name, Name, LongName or GlobalId (any case)")
    hazard = set_.add_mutually_exclusive_group()
    hazard.add_argument(
        "--hazard", type=_description, metavar="DESCRIPTION", help="an active construction activity in ROOM"
    )
    hazard.add_argument("--clear-hazard", action="store_true", help="the construction activity has ended")
    set_.add_argument(
        "--scanned", type=_scan_day, metavar="DATE", help="day of the last scan, YYYY-MM-DD or 'today'"
    )
    _add_site_argument(set_)
    set_.set_defaults(func=run_set)

    back = actions.add_parser(
        "write-back",
        help="write the site file into the IFC as BIRS_SiteStatus property sets",
        description="Write the site file's statuses into MODEL.ifc (or OUT.ifc) as BIRS_SiteStatus "
        "property sets on each IfcSpace; existing sets are edited, not duplicated.",
    )
    back.add_argument("model", type=Path, metavar="MODEL.ifc", help="the IFC model")
    _add_site_argument(back)
    back.add_argument("-o", "--output", type=Path, metavar="OUT.ifc", help="write here instead of over MODEL")
    back.set_defaults(func=run_write_back)


def _add_site_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--site", type=Path, metavar="FILE", help="the site file (default: <stem>.site.json beside MODEL)"
    )


def _scan_day(text: str) -> dt.date:
    """``--scanned``: an ISO day or ``today``, not in the future (the robot's ``cmd/site`` check)."""
    today = dt.date.today()
    if text.strip().casefold() == "today":
        return today
    try:
        return parse_scan_date(text.strip(), today)
    except SiteStatusError as exc:
        raise argparse.ArgumentTypeError(f"{exc} (give YYYY-MM-DD or 'today')") from None


def _description(text: str) -> str:
    """``--hazard``: a non-empty description of the activity."""
    if not text.strip():
        raise argparse.ArgumentTypeError("describe the construction activity, e.g. --hazard 'ponçage'")
    return text.strip()


def _site_path(args: argparse.Namespace, model: Path) -> Path:
    return Path(args.site) if args.site is not None else default_site_path(model)


def status_table(building: Building, status: Mapping[str, SpaceStatus], today: dt.date) -> str:
    """Every room of ``building`` as one line: room, storey, last scan, its age [d], hazard."""
    storeys = {s.global_id: s.name for s in building.storeys}
    header = ("room", "name", "storey", "last scan", "age [d]", "hazard")
    rows: list[Sequence[str]] = [header]
    for space in building.spaces:
        st = status.get(space.global_id, SpaceStatus())
        age = scan_age_days(st, today)
        hazard = (st.hazard_description or "yes") if st.hazard else ""
        rows.append(
            (
                space.display_name,
                space.name if space.name != space.display_name else "",
                storeys.get(space.storey or "", ""),
                "never" if st.last_scan_date is None else st.last_scan_date.isoformat(),
                "" if age is None else str(age),
                hazard,
            )
        )
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip() for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def run_show(args: argparse.Namespace) -> int:
    """``birs site show``."""
    path, building = open_model(args)
    site = _site_path(args, path)
    status = effective_status(building, load_site_status(site))
    print(status_table(building, status, dt.date.today()))
    hazards = sum(1 for st in status.values() if st.hazard)
    print(f"\n{len(status)} rooms, {hazards} with a hazard; site file {site}")
    return 0


def run_set(args: argparse.Namespace) -> int:
    """``birs site set``."""
    if args.hazard is None and not args.clear_hazard and args.scanned is None:
        raise SiteStatusError("nothing to set: give --hazard DESCRIPTION, --clear-hazard or --scanned DATE")
    path, building = open_model(args)
    space = resolve_space(building, args.room)
    site = _site_path(args, path)
    overrides = load_site_status(site)
    gid = space.global_id
    # start from what the room has now, the IFC's set included, and keep it all in the file
    updated = {**overrides, gid: effective_status(building, overrides)[gid]}
    if args.hazard is not None:
        updated = with_hazard(updated, gid, args.hazard)
    if args.clear_hazard:
        updated = without_hazard(updated, gid)
    if args.scanned is not None:
        updated = with_scan(updated, gid, args.scanned)
    save_site_status(site, updated, names={s.global_id: s.display_name for s in building.spaces})
    st = updated[gid]
    scan = "never scanned" if st.last_scan_date is None else f"last scanned {st.last_scan_date.isoformat()}"
    hazard = f"hazard: {st.hazard_description or 'yes'}" if st.hazard else "no hazard"
    print(f"{describe_space(building, space)}: {scan}, {hazard} (saved in {site})")
    return 0


def run_write_back(args: argparse.Namespace) -> int:
    """``birs site write-back``."""
    model = Path(args.model)
    if model.suffix.lower() not in IFC_SUFFIXES:
        raise IfcWriteBackError(
            f"{model}: write-back needs the IFC model (.ifc), not {model.suffix or 'this'}"
        )
    site = _site_path(args, model)
    status = load_site_status(site)
    if not status:
        print(f"nothing to write back: {site} holds no room")
        return 0
    written = write_back(model, status, args.output)
    print(f"wrote BIRS_SiteStatus for {len(status)} room(s) into {written}")
    return 0
