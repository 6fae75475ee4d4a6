"""What ``birs plan`` and ``birs simulate`` share: the route arguments, and planning from them with the robot's own planning (``topology.site_plan.weigh_site`` and ``plan_goal``)."""

from __future__ import annotations

import argparse
import datetime as dt
from pathlib import Path

from birs_core.bim.errors import SiteStatusError
from birs_core.bim.model import Building, Space, SpaceStatus
from birs_core.bim.rooms import resolve_space
from birs_core.bim.site_file import default_site_path, load_site_status, weights_path_beside
from birs_core.bim.site_status import effective_status, with_hazard, with_scan
from birs_core.cli.arguments import parse_whole
from birs_core.cli.common import open_model
from birs_core.cli.map import drivable_model
from birs_core.topology.planner import Plan
from birs_core.topology.site_plan import plan_goal, weigh_site
from birs_core.topology.weights import WeightsConfig
from birs_core.topology.weights_file import load_weights

__all__ = [
    "add_route_arguments",
    "add_site_arguments",
    "parse_count",
    "parse_date",
    "parse_room_date",
    "plan_route",
    "route_weights",
    "site_status",
]


def parse_date(text: str) -> dt.date:
    """A ``YYYY-MM-DD`` date, for argparse.

    >>> parse_date("2026-12-01")
    datetime.date(2026, 12, 1)
    """
    try:
        if len(text) != 10:
            raise ValueError(text)
        return dt.date.fromisoformat(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a date YYYY-MM-DD") from None


def parse_room_date(text: str) -> tuple[str, dt.date]:
    """``ROOM=YYYY-MM-DD`` (the room may itself hold ``=``: the date is after the last one).

    >>> parse_room_date("BUREAU 101=2026-12-10")
    ('BUREAU 101', datetime.date(2026, 12, 10))
    """
    room, sep, day = text.rpartition("=")
    if not sep or not room.strip():
        raise argparse.ArgumentTypeError(f"{text!r} is not ROOM=YYYY-MM-DD")
    return room.strip(), parse_date(day.strip())


def parse_count(text: str) -> int:
    """A whole number >= 1, for argparse."""
    return parse_whole(text, 1)


def add_route_arguments(parser: argparse.ArgumentParser) -> None:
    """``--from``, ``--to`` and the site options (:func:`add_site_arguments`)."""
    parser.add_argument("--from", dest="start", required=True, metavar="ROOM", help="start room")
    parser.add_argument("--to", dest="goal", required=True, metavar="ROOM", help="destination room")
    add_site_arguments(parser)


def add_site_arguments(parser: argparse.ArgumentParser) -> None:
    """``--weights``, ``--site``, ``--hazard``, ``--scanned`` and ``--now``: what weighs the map."""
    parser.add_argument("--weights", type=Path, metavar="FILE", help="weights file (TOML; see birs weights)")
    parser.add_argument(
        "--site",
        type=Path,
        metavar="FILE",
        help="site-status file (default: <model stem>.site.json beside it)",
    )
    parser.add_argument(
        "--hazard",
        nargs="+",
        action="extend",
        default=[],
        metavar="ROOM",
        help="treat these rooms as having an active construction hazard",
    )
    parser.add_argument(
        "--scanned",
        nargs="+",
        action="extend",
        default=[],
        type=parse_room_date,
        metavar="ROOM=DATE",
        help="treat ROOM as last scanned on DATE (YYYY-MM-DD)",
    )
    parser.add_argument(
        "--now", type=parse_date, metavar="DATE", help="reference date for scan ages (default: today)"
    )


def site_status(
    building: Building,
    site_file: Path,
    hazards: list[str],
    scans: list[tuple[str, dt.date]],
    *,
    explicit: bool,
) -> dict[str, SpaceStatus]:
    """The status of every space: IFC, then the site file, then ``--hazard`` and ``--scanned``."""
    if explicit and not site_file.is_file():
        raise SiteStatusError(f"{site_file}: no such site file")
    status = effective_status(building, load_site_status(site_file))
    for room in hazards:
        gid = _room_id(resolve_space(building, room))
        status = with_hazard(status, gid, status[gid].hazard_description or "set with --hazard")
    for room, day in scans:
        status = with_scan(status, _room_id(resolve_space(building, room)), day)
    return status


def route_weights(args: argparse.Namespace, site_file: Path) -> WeightsConfig:
    """``--weights``, else the weights a robot on this site file saved (the dashboard's), else the paper's.

    The same file the robot reads at start (``robot.site_keeper.weights_path_beside``): a route
    planned here weighs what the robot would weigh. Read only; the robot cleans its temporaries.
    """
    if args.weights is not None:
        return load_weights(args.weights)
    saved = weights_path_beside(site_file)
    return load_weights(saved) if saved.is_file() else WeightsConfig()


def _room_id(space: Space) -> str:
    """The GlobalId the site status keeps for ``space``: a piece of a split room's is the room's."""
    return space.piece_of or space.global_id


def plan_route(args: argparse.Namespace, alternatives: int) -> tuple[Path, Building, Plan]:
    """Read the model and plan between ``--from`` and ``--to`` with the weights and site status asked for."""
    path, building = open_model(args)
    building = drivable_model(path, building)  # only doors and passages the robot can drive
    site_file = default_site_path(path) if args.site is None else args.site
    weights_config = route_weights(args, site_file)
    scans = args.scanned
    status = site_status(building, site_file, args.hazard, scans, explicit=args.site is not None)
    start = resolve_space(building, args.start)
    goal = resolve_space(building, args.goal)
    day = args.now or dt.date.today()
    site = weigh_site(building, {}, weights_config, day, status=status)
    return path, building, plan_goal(site, start, goal, day, alternatives=alternatives)
