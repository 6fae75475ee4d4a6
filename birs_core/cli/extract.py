"""``birs extract``: read a building and print what BIRS found in it."""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

from birs_core.bim.model import OUTSIDE, Building
from birs_core.cli.common import add_extract_options, add_model_argument, open_model


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs extract``."""
    parser = subparsers.add_parser(
        "extract",
        help="read an IFC model into the BIRS building model",
        description="Read an IFC model (or BIRS XML database) and print a summary, or the whole model as JSON.",
    )
    add_model_argument(parser)
    add_extract_options(parser)
    parser.add_argument("--json", action="store_true", help="print the whole model as JSON on stdout")
    parser.add_argument(
        "-o", "--output", type=Path, metavar="FILE", help="also write the BIRS XML database to FILE"
    )
    parser.set_defaults(func=run)


def summary(building: Building, seconds: float) -> str:
    """A human summary: counts per class and per storey, door connectivity, warnings."""
    lines = [
        f"{building.name} ({building.schema}, {Path(building.source).name}) read in {seconds:.2f} s",
        f"  storeys {len(building.storeys)}, spaces {len(building.spaces)}, walls {len(building.walls)}, "
        f"doors {len(building.doors)}, passages {len(building.passages)}, "
        f"vertical connections {len(building.verticals)}",
    ]
    classes = Counter(w.ifc_class for w in building.walls)
    lines.append("  obstacles: " + ", ".join(f"{c} {n}" for c, n in sorted(classes.items())))
    per_storey = Counter(s.storey for s in building.spaces)
    for storey in building.storeys:
        count = per_storey.get(storey.global_id, 0)
        lines.append(f"  storey {storey.name!r} at {storey.elevation:.2f} m: {count} spaces")
    if per_storey.get(None):
        lines.append(f"  no storey: {per_storey[None]} spaces")
    interior = sum(1 for d in building.doors if len(d.connects) == 2 and OUTSIDE not in d.connects)
    exterior = sum(1 for d in building.doors if OUTSIDE in d.connects)
    lines.append(
        f"  doors: {interior} between two spaces, {exterior} to the outside, "
        f"{len(building.doors) - interior - exterior} unresolved"
    )
    glass = sum(1 for w in building.walls if w.is_glass and w.ifc_class != "IfcWindow")
    windows = sum(1 for w in building.walls if w.is_glass and w.ifc_class == "IfcWindow")
    lines.append(
        f"  glass walls: {glass}"
        + (f", and {windows} windows glazed through the height band" if windows else "")
    )
    if building.warnings:
        lines.append(f"  warnings ({len(building.warnings)}):")
        lines.extend(f"    - {w}" for w in building.warnings)
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Read the model and print it."""
    start = time.perf_counter()
    _, building = open_model(args)
    seconds = time.perf_counter() - start
    if args.output is not None:
        from birs_core.bim.xml_db import write_building

        write_building(building, args.output)
    if args.json:
        from birs_core.bim.json_view import building_json

        json.dump(building_json(building), sys.stdout, ensure_ascii=False, indent=1)
        sys.stdout.write("\n")
    else:
        print(summary(building, seconds))
        if args.output is not None:
            print(f"  XML database written to {args.output}")
    return 0
