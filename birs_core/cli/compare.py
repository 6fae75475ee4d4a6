"""``birs compare``: a mission's scans against the model (as built against as planned, issue 23).

The scans come from ``--scans FILE`` or, by mission id, from ``<model stem>.scans/<ID>.npz``
beside the site file (the last one written when no ``--mission`` is given), else from the
mission's ROS 2 bag named in the missions file beside the site file (``robot/bag_scans.py``;
without ``--mission``, the newest mission with a bag). Writes ``DIR/report.json``, ``DIR/<storey>.png`` per storey
scanned and ``DIR/deviations.bcf``, and prints one line per room.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from pathlib import Path
from typing import TYPE_CHECKING

from birs_core.bim.errors import IfcImportError
from birs_core.bim.site_file import default_site_path
from birs_core.cli.common import add_model_argument, model_path, open_model
from birs_core.inspection.errors import InspectionError, MissionNotFound
from birs_core.robot.mission_record import missions_path

if TYPE_CHECKING:
    from birs_core.bim.model import Building
    from birs_core.inspection.scans import ScanLog
    from birs_core.robot.mission_record import MissionRecord

__all__ = ["register", "run", "scans_folder"]

_MISSION_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,127}")


def scans_folder(model: Path) -> Path:
    """Where the missions' scans of ``model`` are kept: ``<site stem>.scans/`` beside its site file."""
    site = default_site_path(model)
    stem = site.name.removesuffix(".site.json")
    return site.with_name(f"{stem}.scans")


def _tolerance(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of metres: {text!r}") from None
    if not (math.isfinite(value) and 0.0 <= value <= 5.0):
        raise argparse.ArgumentTypeError(f"the tolerance must be between 0 and 5 m, got {text}")
    return value


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs compare``."""
    parser = subparsers.add_parser(
        "compare",
        help="compare a mission's scans with the model: unexpected objects, missing walls, coverage",
        description=(
            "Set a mission's lidar scans against MODEL's walls in the robot's height band, room by room: "
            "objects where the model has free floor, walls the beams went through, and the share of each "
            "room's walls observed. Writes DIR/report.json, a PNG per storey and DIR/deviations.bcf."
        ),
    )
    add_model_argument(parser)
    which = parser.add_mutually_exclusive_group()
    which.add_argument(
        "--mission", metavar="ID", help="the mission whose scans to compare (default: the last)"
    )
    which.add_argument("--scans", type=Path, metavar="FILE", help="a scans file (.npz) to compare instead")
    parser.add_argument(
        "-o", "--output", type=Path, default=Path("as-built"), metavar="DIR", help="(default: %(default)s)"
    )
    parser.add_argument(
        "--tolerance",
        type=_tolerance,
        default=0.1,
        metavar="M",
        help="fit distance to a wall [m] (default: 0.1)",
    )
    parser.set_defaults(func=run)


def _scans_path(args: argparse.Namespace, model: Path) -> Path:
    if args.scans is not None:
        return Path(args.scans)
    folder = scans_folder(model)
    if args.mission is not None:
        if not _MISSION_ID.fullmatch(args.mission):
            raise MissionNotFound(f"{args.mission!r} is not a mission id")
        path = folder / f"{args.mission}.npz"
        if not path.is_file():
            known = sorted(p.stem for p in folder.glob("*.npz")) if folder.is_dir() else []
            listed = ", ".join(known[-5:]) if known else "none"
            raise MissionNotFound(f"no scans for mission {args.mission!r} in {folder} (missions: {listed})")
        return path
    files = sorted(folder.glob("*.npz"), key=lambda p: p.stat().st_mtime) if folder.is_dir() else []
    if not files:
        raise MissionNotFound(f"no mission's scans in {folder}: give --scans FILE")
    return files[-1]


def _bagged_mission(args: argparse.Namespace, model: Path, missing: str) -> MissionRecord:
    """The record of ``--mission`` (or the newest mission) with a bag, or the one-line error of both."""
    from birs_core.robot.bag_scans import mission_with_bag

    missions = missions_path(default_site_path(model))
    try:
        return mission_with_bag(missions, args.mission)
    except MissionNotFound:
        raise MissionNotFound(f"{missing}; nor a mission's bag in {missions}") from None


def _bag_log(record: MissionRecord, model: Path, building: Building) -> ScanLog:
    """The scans of ``record``'s ROS 2 bag, for ``building``."""
    from birs_core.inspection.scans import model_fingerprint
    from birs_core.robot.bag_scans import scans_from_bag

    return scans_from_bag(record, missions_path(default_site_path(model)), model_fingerprint(building))


def _write(path: Path, data: bytes) -> None:
    try:
        path.write_bytes(data)
    except OSError as exc:
        raise InspectionError(f"{path}: cannot write: {exc.strerror or exc}") from None


def run(args: argparse.Namespace) -> int:
    """Compare, write the report, the pictures and the BCF file; exit code 0."""
    from birs_core.inspection.bcf_export import deviations_bcf
    from birs_core.inspection.compare import CompareConfig, Missing, StoreyModel, Unexpected, compare_scans
    from birs_core.inspection.report import Picture, deviation_title, report_document, storey_picture
    from birs_core.inspection.scans import load_scans

    model = model_path(args)
    if not model.exists():
        raise IfcImportError(f"{model}: no such file")
    bagged = None
    try:
        log = load_scans(_scans_path(args, model))  # a bad scans file fails before the model is read
    except MissionNotFound as missing:
        if args.scans is not None or (args.mission is not None and not _MISSION_ID.fullmatch(args.mission)):
            raise
        log, bagged = None, _bagged_mission(args, model, str(missing))  # no scans file: the mission's bag
    _, building = open_model(args)
    if log is None:
        assert bagged is not None
        log = _bag_log(bagged, model, building)
    models: dict[str, StoreyModel] = {}
    comparison = compare_scans(building, log, CompareConfig(tolerance=args.tolerance), models)
    out: Path = args.output
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InspectionError(f"{out}: cannot create the folder: {exc.strerror or exc}") from None
    pictures: dict[str, Picture] = {}
    for storey, storey_model in models.items():
        pictures[storey] = storey_picture(storey_model.grid, building, comparison)
        name = re.sub(r"[^\w.-]+", "_", building.storey(storey).name).strip("_") or storey
        _write(out / f"{name}.png", pictures[storey].png)
    document = report_document(comparison, building)
    _write(out / "report.json", (json.dumps(document, ensure_ascii=False, indent=1) + "\n").encode("utf-8"))
    _write(out / "deviations.bcf", deviations_bcf(comparison, building, pictures))
    count = 0
    for room in comparison.rooms:
        coverage = "no opaque wall" if room.coverage is None else f"{room.coverage:.0%} of its walls seen"
        print(f"{room.name}: {coverage}")
        deviations: list[Unexpected | Missing] = [*room.unexpected, *room.missing]
        for deviation in deviations:
            print(f"  {deviation_title(deviation, room.name)}")
            count += 1
    print(f"mission {comparison.mission}: {count} deviation(s); report in {out}")
    return 0
