"""``birs plan``: the path best for the site between two rooms named as the supervisor names them."""

from __future__ import annotations

import argparse
import json
import sys

from birs_core.cli.common import add_model_argument
from birs_core.cli.route import add_route_arguments, parse_count, plan_route
from birs_core.protocol.cost_words import cost_words
from birs_core.topology.export import plan_to_json
from birs_core.topology.planner import Plan, PlannerConfig, SemanticPath

__all__ = ["format_plan", "register", "run"]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs plan``."""
    parser = subparsers.add_parser(
        "plan",
        help="plan the path best for the site between two rooms",
        description=(
            "Plan the optimal path between two rooms (Shortest Sum B-Tree over the building's "
            "hypergraph, Karimi et al. weights) and print its rooms, doors, waypoints, weight "
            "breakdown, warning and alternatives. Rooms are named by display name, Name, LongName "
            "or GlobalId, in any case."
        ),
    )
    add_model_argument(parser)
    add_route_arguments(parser)
    parser.add_argument(
        "--alternatives",
        type=parse_count,
        default=PlannerConfig().alternatives,
        metavar="K",
        help="number of paths to show, the optimal one first, with distinct rooms (default: %(default)s)",
    )
    parser.add_argument("--json", action="store_true", help="print the plan as JSON on stdout")
    parser.set_defaults(func=run)


def _path_lines(number: int, path: SemanticPath) -> list[str]:
    lines = [
        f"path {number}: " + " → ".join(r.display_name for r in path.rooms),
        f"  {cost_words(path.total_weight, path.breakdown.as_dict())}",
    ]
    if path.hyperedges:
        through = []
        for edge in path.hyperedges:
            how = "" if edge.push is None else " (push)" if edge.push else " (pull)"
            through.append(f"{edge.kind} {edge.name}{how}")
        lines.append("  through: " + "; ".join(through))
    lines.append("  waypoints: " + " ".join(f"({x:.2f}, {y:.2f})" for x, y in path.waypoints))
    lines += [f"  storey change: {change.message}" for change in path.storey_changes]
    if path.warning.active:
        lines.append(f"  WARNING: {path.warning.message}")
    return lines


def format_plan(result: Plan) -> str:
    """The plan as the supervisor reads it: one block per path, the optimal one first."""
    lines: list[str] = []
    for i, path in enumerate(result.paths, start=1):
        lines += _path_lines(i, path)
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Read the model, weigh it and print the plan."""
    _, _, result = plan_route(args, args.alternatives)
    if args.json:
        json.dump(plan_to_json(result), sys.stdout, ensure_ascii=False, indent=1)
        sys.stdout.write("\n")
    else:
        print(format_plan(result))
    return 0
