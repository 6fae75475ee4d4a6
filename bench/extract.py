"""Benchmark: reading a building model, cold and warm, against a naive full-geometry iteration.

The baseline meshes the elements of the classes BIRS reads one by one with
``ifcopenshell.geom.create_shape``, opening subtractions on (ifcopenshell's defaults),
single-threaded: what a first script would do. Against it, on the same file in this process:

* **cold**: ``read_building``, the whole building model from the IFC (walls, doors, passages,
  glazing), as ``birs extract`` does on a file it has not seen;
* **warm**: ``load_building`` once the model is in the per-user cache (``bim.cache``): the file's
  SHA-256 and the XML database, as every later ``birs`` command on the same file does;
* **floor**: what no cold read can skip, ifcopenshell's parse and BIRS's meshing of the same
  elements (``bim.shapes.triangulate``), no checks and no model: on a model whose baseline is
  little more than its parse, this alone is above the goal;
* **swept**: how many of those elements' bodies ``triangulate`` read as upright extrusions
  (``bim.sweeps``: footprint and heights straight from the IFC, neither meshed nor unioned).

Each time is the median of ``--repeat`` runs, wall clock and process CPU (a busy machine
disturbs CPU time less; the geometry threads add theirs to it), the four taken in turn so that
all of them see the same machine; the CPU columns after the naive
seconds are ratios to the naive CPU time. The goal is a ratio of at most
0.3 of the naive baseline on every model.

    python bench/extract.py [--repeat N] [MODEL.ifc ...]
        (default: every model in ../shared/ifc, or in $BIRS_SHARED_IFC)
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import ifcopenshell
import ifcopenshell.geom

from birs_core.bim.ifc_io import read_building
from birs_core.bim.load import load_building
from birs_core.bim.shapes import triangulate

SHARED = Path(
    os.environ.get("BIRS_SHARED_IFC", Path(__file__).resolve().parents[1].parent / "shared" / "ifc")
)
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
GOAL_RATIO = 0.3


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


def floor(path: Path) -> int:
    """The parse and the meshing a cold read cannot do without."""
    ifc = ifcopenshell.open(str(path))
    return len(triangulate(ifc, [e for cls in CLASSES for e in ifc.by_type(cls)]))


def swept(path: Path) -> tuple[int, int]:
    """Bodies read as sweeps (no faces) and bodies built, of the floor's elements."""
    ifc = ifcopenshell.open(str(path))
    meshes = triangulate(ifc, [e for cls in CLASSES for e in ifc.by_type(cls)])
    return sum(len(m.faces) == 0 for m in meshes.values()), len(meshes)


def cold(path: Path) -> int:
    """What ``birs extract`` does on a new file: the whole building model from the IFC."""
    building = read_building(path)
    return len(building.spaces) + len(building.walls) + len(building.doors)


def warm(path: Path) -> int:
    """What every later command does: the model from the per-user cache."""
    building = load_building(path)
    return len(building.spaces) + len(building.walls) + len(building.doors)


def interleaved(fns: list[Callable[[Path], int]], path: Path, repeat: int) -> list[tuple[float, float]]:
    """Median wall-clock and process-CPU seconds of ``repeat`` runs of each of ``fns``, taken in turn.

    A shared machine speeds up and slows down over seconds; measured one block after the other,
    a baseline and the code it is compared with would see different machines, and their ratio
    would move with it.
    """
    walls: list[list[float]] = [[] for _ in fns]
    cpus: list[list[float]] = [[] for _ in fns]
    for _ in range(repeat):
        for i, fn in enumerate(fns):
            wall, cpu = time.perf_counter(), time.process_time()
            fn(path)
            walls[i].append(time.perf_counter() - wall)
            cpus[i].append(time.process_time() - cpu)
    return [(statistics.median(w), statistics.median(c)) for w, c in zip(walls, cpus, strict=True)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("models", nargs="*", type=Path)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    models = args.models or sorted(SHARED.glob("*.ifc"))
    if not models:
        parser.error(f"no IFC models in {SHARED}: name them or set BIRS_SHARED_IFC")
    repeat = max(args.repeat, 1)
    with tempfile.TemporaryDirectory(prefix="birs-bench-cache-") as cache:
        os.environ["BIRS_CACHE_DIR"] = cache  # a cold cache of our own, removed afterwards
        print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs; median of {repeat}")
        header = (
            f"{'model':36} {'MB':>5} {'naive [s]':>10} {'cold [s]':>9} {'ratio':>6} {'warm [s]':>9} {'ratio':>7} "
            f"{'floor':>6}  {'cpu: naive [s]':>14} {'cold':>6} {'ratio':>6} {'warm':>6} {'floor':>6} {'swept':>9}"
            f"  goal <= {GOAL_RATIO}"
        )
        print(header)
        print("-" * len(header))
        for path in models:
            warm(path)  # fill the cache (cold never reads it)
            (base, base_cpu), (ours, ours_cpu), (again, again_cpu), (least, least_cpu) = interleaved(
                [naive, cold, warm, floor], path, repeat
            )
            read, built = swept(path)
            verdict = "ok" if ours / base <= GOAL_RATIO else "MISSED (cold)"
            print(
                f"{path.name[:36]:36} {path.stat().st_size / 1e6:5.1f} {base:10.2f} {ours:9.2f} {ours / base:6.2f} "
                f"{again:9.3f} {again / base:7.3f} {least / base:6.2f}  {base_cpu:14.2f} {ours_cpu:6.2f} "
                f"{ours_cpu / base_cpu:6.2f} {again_cpu / base_cpu:6.3f} {least_cpu / base_cpu:6.2f} "
                f"{f'{read}/{built}':>9}  {verdict}"
            )


if __name__ == "__main__":
    main()
