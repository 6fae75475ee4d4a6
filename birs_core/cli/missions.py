"""``birs missions``: the missions the robot drove on a model, from ``<model>.missions.jsonl``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from birs_core.bim.errors import IfcImportError
from birs_core.bim.site_file import default_site_path
from birs_core.cli.common import add_model_argument, model_path
from birs_core.cli.route import parse_count
from birs_core.robot.mission_compare import REPORT, deviations_words
from birs_core.robot.mission_record import MissionRecord, encode_record, missions_path, read_missions

__all__ = ["compared_lines", "format_mission", "register", "run"]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs missions``."""
    parser = subparsers.add_parser(
        "missions",
        help="list the missions the robot drove: plan, rooms entered and left, doors, outcome",
        description=(
            "List the recorded missions of MODEL (goals and scan rounds), oldest first: when, who "
            "asked, the planned rooms, the rooms the robot entered and left with their times, the "
            "doors it passed, the events and the outcome. They are read from <stem>.missions.jsonl "
            "beside the site file; damaged lines are skipped with a warning."
        ),
    )
    add_model_argument(parser)
    parser.add_argument(
        "--site",
        type=Path,
        metavar="FILE",
        help="the site file whose missions to list (default: <model stem>.site.json beside it)",
    )
    parser.add_argument("--last", type=parse_count, metavar="N", help="only the N most recent missions")
    parser.add_argument("--json", action="store_true", help="print the missions as a JSON array on stdout")
    parser.set_defaults(func=run)


def _seconds(t: float | None) -> str:
    return "" if t is None else f"{t:.1f} s"


MAX_REPORT = 16 * 1024 * 1024  # bytes of a report.json read at most: a larger one is not the robot's


def compared_lines(record: MissionRecord, folder: Path) -> list[str]:
    """What the comparison of ``record``'s scans with the model found (``report.json`` in its bag
    folder, relative to ``folder``): what differs, and each scanned room's share of walls seen.

    None of it when the mission has no report yet; one line when the report cannot be read.
    """
    if record.bag is None:
        return []
    path = folder / record.bag.path / REPORT
    if not path.is_file():
        return []
    try:
        if path.stat().st_size > MAX_REPORT:
            raise ValueError(f"over {MAX_REPORT // 2**20} MiB")
        document = json.loads(path.read_text(encoding="utf-8"))
        words = deviations_words(document)
        seen = []
        for room in document["rooms"]:
            found = len(room["unexpected"]) + len(room["missing"])
            coverage = room["coverage"]
            share = "no opaque wall" if coverage is None else f"{100 * float(coverage):.0f} %"
            seen.append(f"{room['room']} {share}" + (f" ({found} found)" if found else ""))
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
        return [f"  compared with the model: {path} cannot be read ({exc})"]
    return [f"  compared with the model: {words}", f"  walls seen: {', '.join(seen)}"]


def format_mission(record: MissionRecord, folder: Path | None = None) -> str:
    """One mission as a block of lines: the header, then plan, rooms, doors and events; with the
    missions file's ``folder``, what its comparison with the model found."""
    when = record.started.strftime("%Y-%m-%d %H:%M:%S UTC")
    duration = (record.ended - record.started).total_seconds()
    to = " → ".join(r.name for r in record.targets) or "?"
    who = [f"robot {record.robot_id}"]
    if record.requested_by:
        who.append(f"asked by {record.requested_by}")
    if record.command_id is not None:
        who.append(f"id {record.command_id}")
    lines = [
        f"{when}  {record.kind.value} to {to}: {record.outcome.value} after {duration:.0f} s ({', '.join(who)})"
    ]
    if record.message:
        lines.append(f"  {record.message}")
    lines.append(
        f"  planned: {' → '.join(r.name for r in record.planned_rooms)} (weight {record.planned_weight:g})"
    )
    stays = [f"{s.room.name} {_seconds(s.entered)}–{_seconds(s.left)}" for s in record.stays]
    lines.append(f"  driven: {' → '.join(stays) if stays else 'no room recorded'}")
    if record.doors:
        doors = [
            f"{'?' if d.edge is None else f'{d.edge.kind} {d.edge.name}'} at {_seconds(d.t)}"
            for d in record.doors
        ]
        lines.append(f"  through: {'; '.join(doors)}")
    lines.extend(f"  {_seconds(event.t)} {event.kind}: {event.message}" for event in record.events)
    if record.mission_id:
        lines.append(f"  mission {record.mission_id}")
    bag = record.bag
    if bag is not None:
        dropped = f", {bag.dropped} samples dropped" if bag.dropped else ""
        how = "" if bag.closed == "complete" else f", {bag.closed}"
        lines.append(f"  sensed: {bag.path} ({bag.messages} messages, {bag.bytes / 1e6:.1f} MB{dropped}{how})")
        if folder is not None:
            lines += compared_lines(record, folder)
    if record.truncated:
        lines.append("  (entries were left out of the middle of this record to keep it under the line cap)")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Read the missions file and list it."""
    model = model_path(args)
    if args.site is None and not model.exists():
        raise IfcImportError(f"{model}: no such file")
    path = missions_path(default_site_path(model) if args.site is None else args.site)
    log = read_missions(path)
    for problem in log.skipped:
        print(f"birs: warning: {problem}", file=sys.stderr)
    records = log.records[-args.last :] if args.last else log.records
    if args.json:
        json.dump([encode_record(r) for r in records], sys.stdout, ensure_ascii=False, indent=1)
        sys.stdout.write("\n")
    elif not records:
        print(f"no missions recorded in {path}")
    else:
        print("\n".join(format_mission(r, path.parent) for r in records))
    return 0
