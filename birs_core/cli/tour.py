"""``birs tour``: a scan round, the order of visiting several rooms that weighs least for the site."""

from __future__ import annotations

import argparse
import datetime as dt
import json
import sys
from collections.abc import Mapping

from birs_core.bim.model import Building, SpaceStatus
from birs_core.bim.rooms import resolve_space
from birs_core.bim.site_file import default_site_path
from birs_core.bim.site_status import scan_age_days
from birs_core.cli.common import add_model_argument, open_model
from birs_core.cli.plan import format_plan
from birs_core.cli.route import add_site_arguments, parse_count, site_status
from birs_core.topology.build import build_hypergraph
from birs_core.topology.tours import Tour, TourConfig, TourError, order_text, plan_tour, tour_to_json
from birs_core.topology.weights import WeightsConfig, compute_weights
from birs_core.topology.weights_file import load_weights

__all__ = ["format_tour", "register", "run", "stale_rooms"]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs tour``."""
    parser = subparsers.add_parser(
        "tour",
        help="order a scan round through several rooms for the least total weight",
        description=(
            "Order the rooms of a scan round for the least total weight from a start room, over the "
            f"same hypergraph weights as birs plan (exact up to {TourConfig().exact_max_rooms} rooms, "
            "Held–Karp; a heuristic beyond), and print the order, each leg's plan and the total. Rooms are named by display "
            "name, Name, LongName or GlobalId, in any case."
        ),
    )
    add_model_argument(parser)
    parser.add_argument("--from", dest="start", required=True, metavar="ROOM", help="start room")
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument("--rooms", nargs="+", metavar="ROOM", help="the rooms to visit")
    which.add_argument(
        "--stale-days",
        type=parse_count,
        metavar="N",
        help="visit every room not scanned for N days or more, or never scanned",
    )
    parser.add_argument(
        "--return", dest="return_to_start", action="store_true", help="end the round back in the start room"
    )
    add_site_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print the round as JSON on stdout")
    parser.set_defaults(func=run)


def stale_rooms(
    building: Building, status: Mapping[str, SpaceStatus], days: int, today: dt.date
) -> list[str]:
    """GlobalIds of the spaces not scanned for ``days`` days or more on ``today``, or never scanned.

    >>> from birs_core.bim.model import Building
    >>> stale_rooms(Building("b", "IFC4", "", (), (), (), (), (), ()), {}, 7, dt.date(2026, 12, 13))
    []
    """
    stale = []
    for space in building.spaces:
        age = scan_age_days(status.get(space.global_id, SpaceStatus()), today)
        if age is None or age >= days:
            stale.append(space.global_id)
    return stale


def _leg_lines(number: int, count: int, tour: Tour) -> list[str]:
    leg = tour.legs[number - 1]
    best = leg.best
    lines = [
        f"leg {number} of {count}: {best.rooms[0].display_name} → {best.rooms[-1].display_name}, "
        f"cost {best.total_weight:g}"
    ]
    lines += ["  " + line for line in format_plan(leg).splitlines()]
    return lines


def format_tour(tour: Tour) -> str:
    """The round as the supervisor reads it: the order, each leg's plan, the total and the warning."""
    stops = order_text(tour) if tour.here else f"{tour.start.display_name} → {order_text(tour)}"
    if len(tour.legs) > len(tour.order):
        stops += f" → {tour.start.display_name}"
    how = "exact" if tour.method == "exact" else "heuristic, not proven optimal"
    lines = [f"scan round of {len(tour.order)} room{'' if len(tour.order) == 1 else 's'} ({how}): {stops}"]
    for number in range(1, len(tour.legs) + 1):
        lines += _leg_lines(number, len(tour.legs), tour)
    lines.append(
        f"total cost {tour.total_weight:g} (the legs' costs, each room where one leg ends and the "
        "next begins counted once)"
    )
    if tour.warning.active:
        lines.append(f"WARNING: {tour.warning.message}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Read the model, weigh it, order the round and print it."""
    weights_config = WeightsConfig() if args.weights is None else load_weights(args.weights)
    path, building = open_model(args)
    site_file = default_site_path(path) if args.site is None else args.site
    status = site_status(building, site_file, args.hazard, args.scanned, explicit=args.site is not None)
    today = args.now or dt.date.today()
    start = resolve_space(building, args.start)
    if args.rooms is not None:
        rooms = [resolve_space(building, room).global_id for room in args.rooms]
    else:
        rooms = stale_rooms(building, status, args.stale_days, today)  # the start too: scanned first
        if not rooms:
            raise TourError(f"no room has gone {args.stale_days} days without a scan on {today.isoformat()}")
    graph = build_hypergraph(building, status)
    weights = compute_weights(graph, weights_config, today)
    tour = plan_tour(graph, weights, start.global_id, rooms, TourConfig(return_to_start=args.return_to_start))
    if args.json:
        json.dump(tour_to_json(tour), sys.stdout, ensure_ascii=False, indent=1)
        sys.stdout.write("\n")
    else:
        print(format_tour(tour))
    return 0
