"""Benchmark: ``birs extract`` against a naive full-geometry ifcopenshell iteration.

The baseline meshes the same elements one by one with ``ifcopenshell.geom.create_shape``,
opening subtractions on (ifcopenshell's defaults), single-threaded: what a first script
would do. Both run in this process, one after the other, on the same file; the ratio is
what the goal is stated in (at most 0.5 of the naive baseline on AC20-Institute).

    python bench/extract.py [--repeat N] [MODEL.ifc ...]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import ifcopenshell
import ifcopenshell.geom

from birs_core.bim.ifc_io import read_building

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "ifc"
DEFAULT_MODELS = ("AC20-Institute-Var-2.ifc", "Office_A_20110811.ifc")
CLASSES = (
    "IfcSpace",
    "IfcWall",
    "IfcCurtainWall",
    "IfcPlate",
    "IfcMember",
    "IfcColumn",
    "IfcDoor",
    "IfcStair",
    "IfcStairFlight",
    "IfcRamp",
    "IfcTransportElement",
)
GOAL_RATIO = 0.5


def naive(path: Path) -> int:
    """Open the file and mesh every element of the classes BIRS reads, the straightforward way."""
    ifc = ifcopenshell.open(str(path))
    settings = ifcopenshell.geom.settings()
    settings.set("use-world-coords", True)
    count = 0
    for cls in CLASSES:
        for element in ifc.by_type(cls):
            if element.Representation is None:
                continue
            try:
                ifcopenshell.geom.create_shape(settings, element)
                count += 1
            except RuntimeError:
                pass
    return count


def birs(path: Path) -> int:
    """What ``birs extract`` does: the whole building model, walls, doors and passages included."""
    building = read_building(path)
    return len(building.spaces) + len(building.walls) + len(building.doors)


def timed(fn, path: Path, repeat: int) -> float:  # type: ignore[no-untyped-def]
    runs = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn(path)
        runs.append(time.perf_counter() - start)
    return statistics.median(runs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("models", nargs="*", type=Path)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    models = args.models or [SHARED / m for m in DEFAULT_MODELS]
    print(f"{'model':32} {'naive [s]':>10} {'birs extract [s]':>17} {'ratio':>7}  goal <= {GOAL_RATIO}")
    for path in models:
        base = timed(naive, path, args.repeat)
        ours = timed(birs, path, args.repeat)
        ratio = ours / base
        verdict = "ok" if ratio <= GOAL_RATIO else "MISSED"
        print(f"{path.name:32} {base:10.2f} {ours:17.2f} {ratio:7.2f}  {verdict}")


if __name__ == "__main__":
    main()
