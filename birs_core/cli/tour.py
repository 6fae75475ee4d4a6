"""``birs tour``: a scan round, the order of visiting several rooms that weighs least for the site."""

from __future__ import annotations

import argparse
import datetime as dt
import json
import sys

from birs_core.bim.rooms import resolve_space
from birs_core.bim.site_file import default_site_path
from birs_core.cli.common import add_model_argument, open_model
from birs_core.cli.map import drivable_model
from birs_core.cli.plan import format_plan
from birs_core.cli.route import add_site_arguments, parse_count, route_weights, site_status
from birs_core.robot.mission_run import stale_spaces
from birs_core.topology.build import build_hypergraph
from birs_core.topology.tours import Tour, TourConfig, TourError, order_text, plan_tour, tour_to_json
from birs_core.topology.weights import compute_weights

__all__ = ["format_tour", "register", "run"]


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
        help="visit every room of the start's storey not scanned for N days or more, or never scanned",
    )
    parser.add_argument(
        "--return", dest="return_to_start", action="store_true", help="end the round back in the start room"
    )
    add_site_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print the round as JSON on stdout")
    parser.set_defaults(func=run)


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
    path, building = open_model(args)
    building = drivable_model(path, building)  # the doors and passages the robot drives, as it plans
    site_file = default_site_path(path) if args.site is None else args.site
    weights_config = route_weights(args, site_file)  # the weights the dashboard saved, as the robot reads
    status = site_status(building, site_file, args.hazard, args.scanned, explicit=args.site is not None)
    today = args.now or dt.date.today()
    start = resolve_space(building, args.start)
    if args.rooms is not None:
        asked = [resolve_space(building, room) for room in args.rooms]
        off = sorted({s.display_name for s in asked if s.storey != start.storey})
        if off:  # as the robot refuses it (robot/commands.py round_rooms)
            raise TourError(f"rooms: {', '.join(off)} not on the storey of {start.display_name}: a round drives one storey")
        rooms = [s.global_id for s in asked]
    else:
        # the start's storey, as the robot's round: it drives one storey (and the start is scanned first)
        here = building.spaces_on(start.storey)
        rooms = [s.global_id for s in stale_spaces(here, status, args.stale_days, today)]
        if not rooms:
            raise TourError(
                f"no room of {start.display_name}'s storey has gone {args.stale_days} days without a scan "
                f"on {today.isoformat()}"
            )
    graph = build_hypergraph(building, status)
    weights = compute_weights(graph, weights_config, today)
    tour = plan_tour(graph, weights, start.global_id, rooms, TourConfig(return_to_start=args.return_to_start))
    if args.json:
        json.dump(tour_to_json(tour), sys.stdout, ensure_ascii=False, indent=1)
        sys.stdout.write("\n")
    else:
        print(format_tour(tour))
    return 0
