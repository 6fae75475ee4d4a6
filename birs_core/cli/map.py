"""``birs map``: each storey's occupancy grid as ROS map_server files, a glass layer and a preview.

Writes ``DIR/<storey>.yaml`` + ``.pgm`` (AMCL's and A*'s map), ``<storey>_glass.yaml`` + ``.pgm``
(the glass the lidar cannot see) and ``<storey>.png`` (rooms and doors drawn), and prints each
grid's size and the time taken.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from birs_core.bim.model import Building, Storey
from birs_core.cli.common import add_model_argument, open_model
from birs_core.mapping.errors import EmptyStoreyError
from birs_core.mapping.rasterize import GridConfig, find_storey, rasterize_storey

__all__ = ["drivable_model", "register", "run", "storey_stems"]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs map``."""
    defaults = GridConfig()
    parser = subparsers.add_parser(
        "map",
        help="write each storey's occupancy grid (map_server YAML + PGM), glass layer and preview",
        description="Rasterise the walls a lidar meets in a height band above each storey's floor into "
        "an occupancy grid, and write it in the ROS map_server format with a glass layer and a PNG preview.",
    )
    add_model_argument(parser)
    parser.add_argument("--storey", metavar="NAME", help="only this storey (name or GlobalId; default: all)")
    parser.add_argument(
        "--resolution",
        type=float,
        default=defaults.resolution,
        metavar="M",
        help="cell size [m] (default: %(default)s)",
    )
    parser.add_argument(
        "--band",
        type=float,
        nargs=2,
        default=(defaults.band_min, defaults.band_max),
        metavar=("LOW", "HIGH"),
        help="height band above the floor that blocks the robot [m] (default: %(default)s)",
    )
    parser.add_argument("--furniture", action="store_true", help="furniture blocks the robot too")
    parser.add_argument(
        "-o", "--output", type=Path, default=Path("maps"), metavar="DIR", help="(default: %(default)s)"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Rasterise and write the storeys; exit code 0."""
    config = GridConfig(
        resolution=args.resolution, band_min=args.band[0], band_max=args.band[1], furniture=args.furniture
    )
    from birs_core.mapping.map_server import write_map, write_preview  # PyYAML, Pillow: only when mapping
    from birs_core.mapping.preview import render_preview

    path, building = open_model(args)
    start = time.perf_counter()
    building = drivable_model(path, building, config)
    storeys = (find_storey(building, args.storey),) if args.storey else building.storeys
    stems = storey_stems(building.storeys)
    for storey in storeys:
        tic = time.perf_counter()
        try:
            grid = rasterize_storey(building, storey.global_id, config)
        except EmptyStoreyError as exc:
            if args.storey:
                raise
            print(f"{storey.name}: skipped ({exc})")
            continue
        elapsed = time.perf_counter() - tic
        stem = stems[storey.global_id]
        yaml_path = write_map(grid, args.output, stem)
        write_preview(render_preview(grid, building), args.output, stem)
        h, w = grid.shape
        print(
            f"{storey.name}: {w} x {h} cells at {grid.resolution} m "
            f"({w * grid.resolution:.1f} x {h * grid.resolution:.1f} m), rasterised in {elapsed:.3f} s -> {yaml_path}"
        )
    print(f"total {time.perf_counter() - start:.3f} s")
    return 0


def drivable_model(path: Path, building: Building, grid_config: GridConfig | None = None) -> Building:
    """``building`` (read from ``path``) without the doors and passages the robot cannot drive.

    Each removal, and each room centre moved onto the floor its doors reach, is a warning on
    stderr (``birs_core.mapping.drivable``); the result comes from the model cache when it can.
    """
    from birs_core.mapping.drivable import cached_drivable_building

    checked = cached_drivable_building(path, building, grid_config)
    for note in checked.warnings:
        print(f"birs: warning: {note}", file=sys.stderr)
    return checked.building


def storey_stems(storeys: Sequence[Storey]) -> dict[str, str]:
    """A file stem per storey GlobalId: the name with unsafe characters as ``_``, numbered when names repeat.

    >>> storey_stems([Storey("a", "Rez-de-chaussée", 0.0), Storey("b", "Level 1/2", 3.0), Storey("c", "Level 1/2", 6.0)])
    {'a': 'Rez-de-chaussée', 'b': 'Level_1_2', 'c': 'Level_1_2-2'}
    """
    stems: dict[str, str] = {}
    used: set[str] = set()
    for storey in storeys:
        base = re.sub(r"[^\w.-]+", "_", storey.name, flags=re.UNICODE).strip("._") or storey.global_id
        stem, n = base, 1
        while stem in used:
            n += 1
            stem = f"{base}-{n}"
        used.add(stem)
        stems[storey.global_id] = stem
    return stems
