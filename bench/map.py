"""Benchmark of the metric map (issue 4): rasterisation and inflation, each beside a baseline run here.

* Rasterisation of every storey of Office_A and AC20-Institute at 0.05 m, against a naive
  baseline on the same input: a Python loop over cell centres asking shapely whether each lies in
  the walls, the spaces and the door openings (prepared geometries). With ``--stride N`` the
  baseline visits every N-th row and its time is scaled by N (marked ``~``).
* ``birs map`` after the model is read, on every shared model: the drivability check (cold, and
  from the model cache as a second run has it), then per storey the grid, both map files and
  the preview (goal: under 2 s in all; there is no naive baseline for the whole command).
* Inflation of a 2000 x 2000 grid (Office_A's first storey tiled), with and without a glass band,
  against the straightforward numpy baseline: ``scipy.ndimage.distance_transform_edt`` and Nav2's
  formula, whose costs must agree cell for cell. Nav2's own inflation layer needs about 49 ms
  on that grid in C++ (quoted in the issue, not measured here).

Times are the best of ``--repeat`` runs after one warm-up (which loads the compiled kernels);
the inflation table adds the best process CPU time, which a busy machine disturbs less.

    python bench/map.py [--shared DIR] [--repeat 3] [--stride 4]
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
import shapely
from scipy import ndimage
from shapely.geometry import Point, Polygon
from shapely.prepared import prep

from birs_core.bim.load import load_building
from birs_core.bim.model import Building, Storey
from birs_core.mapping.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    CostmapConfig,
    inflate,
)
from birs_core.mapping.grid import OCCUPIED, UNKNOWN, OccupancyGrid
from birs_core.mapping.rasterize import GridConfig, band_walls, rasterize_storey, storey_doors

MODELS = ("Office_A_20110811.ifc", "AC20-Institute-Var-2.ifc")
INFLATION_SIDE = 2000  # [cells]


def best_of(repeat: int, run: Callable[[], object], clock: Callable[[], float] = time.perf_counter) -> float:
    """Best time of ``repeat`` runs after one warm-up [s], wall clock unless ``clock`` says otherwise."""
    run()
    times = []
    for _ in range(repeat):
        tic = clock()
        run()
        times.append(clock() - tic)
    return min(times)


def naive_raster(
    building: Building, storey: Storey, grid: OccupancyGrid, stride: int
) -> npt.NDArray[np.int8]:
    """The baseline: one point-in-polygon query per cell centre (every ``stride``-th row)."""
    config = GridConfig()
    walls = prep(shapely.union_all([w.footprint for w in band_walls(building, storey, config)]))
    spaces = prep(shapely.union_all([s.footprint for s in building.spaces_on(storey.global_id)]))
    openings = []
    for door in storey_doors(building, storey):
        c, a, n = (np.asarray(v) for v in (door.center, door.axis, door.normal))
        along, across = a * door.width / 2, n * (door.depth / 2 + config.door_margin)
        openings.append(
            Polygon([c - along - across, c + along - across, c + along + across, c - along + across])
        )
    doors = prep(shapely.union_all(openings))
    h, w = grid.shape
    ox, oy = grid.origin
    res = grid.resolution
    out = np.full(grid.shape, UNKNOWN, dtype=np.int8)
    for iy in range(0, h, stride):
        y = oy + (iy + 0.5) * res
        for ix in range(w):
            p = Point(ox + (ix + 0.5) * res, y)
            if doors.contains(p):
                out[iy, ix] = 0
            elif walls.contains(p):
                out[iy, ix] = OCCUPIED
            elif spaces.contains(p):
                out[iy, ix] = 0
    return out


def scipy_inflate(grid: OccupancyGrid, config: CostmapConfig) -> npt.NDArray[np.uint8]:
    """The inflation baseline: scipy's exact EDT on the whole grid, twice, and Nav2's formula in numpy."""
    lethal = grid.cells == OCCUPIED
    glass = grid.glass & lethal

    def costs(obstacle: npt.NDArray[np.bool_], inscribed: float, radius: float) -> npt.NDArray[np.float64]:
        if not obstacle.any():
            return np.zeros(obstacle.shape)
        d = ndimage.distance_transform_edt(~obstacle) * grid.resolution
        factor = np.exp(-config.cost_scaling_factor * (d - inscribed))
        cost = np.where(d <= radius, (INSCRIBED_INFLATED_OBSTACLE - 1) * factor, 0.0)
        cost = np.where(d <= inscribed, INSCRIBED_INFLATED_OBSTACLE, cost)
        return np.where(d == 0, LETHAL_OBSTACLE, cost)

    m = config.glass_margin
    cost = np.maximum(
        np.floor(costs(lethal & ~glass, config.inscribed_radius, config.inflation_radius)),
        np.floor(costs(glass, config.inscribed_radius + m, config.inflation_radius + m)),
    ).astype(np.uint8)
    cost[(grid.cells == UNKNOWN) & (cost < INSCRIBED_INFLATED_OBSTACLE)] = NO_INFORMATION
    return cost


def tiled(grid: OccupancyGrid, side: int, glass_rows: bool) -> OccupancyGrid:
    """``grid`` repeated to ``side x side`` cells, optionally with a glass band every 500 rows."""
    h, w = grid.shape
    cells = np.tile(grid.cells, (math.ceil(side / h), math.ceil(side / w)))[:side, :side].copy()
    glass = np.zeros_like(cells, dtype=np.bool_)
    if glass_rows:
        glass[250::500, 100:-100] = True
        cells[glass] = OCCUPIED
    return OccupancyGrid(grid.storey, grid.storey_name, grid.resolution, (0.0, 0.0), cells, glass)


def map_command(building: Building, out: Path, check: Callable[[Building], Building]) -> None:
    """What ``birs map`` does once the model is read: check, rasterise, write maps and previews."""
    from birs_core.cli.map import storey_stems
    from birs_core.mapping.map_server import write_map, write_preview
    from birs_core.mapping.preview import render_preview

    building = check(building)
    stems = storey_stems(building.storeys)
    for storey in building.storeys:
        if not building.spaces_on(storey.global_id) and not band_walls(building, storey, GridConfig()):
            continue
        grid = rasterize_storey(building, storey.global_id)
        write_map(grid, out, stems[storey.global_id])
        write_preview(render_preview(grid, building), out, stems[storey.global_id])


def map_table(shared: Path, repeat: int) -> None:
    """The ``birs map`` table: wall and CPU seconds per model, cold and cached drivability check."""
    import tempfile

    from birs_core.mapping.drivable import cached_drivable_building, drivable_building

    print("birs map after the model is read (drivability check, grids, map files, previews)")
    header = f"{'model':36} {'storeys':>7} {'cold [s]':>9} {'cpu [s]':>8} {'cached [s]':>11} {'cpu [s]':>8}"
    print(header)
    print("-" * len(header))
    with tempfile.TemporaryDirectory(prefix="birs-bench-map-") as tmp:
        os.environ["BIRS_CACHE_DIR"] = str(Path(tmp) / "cache")
        for path in sorted(shared.glob("*.ifc")):
            building = load_building(path)
            out = Path(tmp) / path.stem

            def cold(b: Building) -> Building:
                return drivable_building(b).building

            def cached(b: Building, path: Path = path) -> Building:
                return cached_drivable_building(path, b).building

            times = [
                best_of(repeat, functools.partial(map_command, building, out, check), clock)
                for check in (cold, cached)
                for clock in (time.perf_counter, time.process_time)
            ]
            print(
                f"{path.name[:36]:36} {len(building.storeys):7} {times[0]:9.2f} {times[1]:8.2f} "
                f"{times[2]:11.2f} {times[3]:8.2f}"
            )
    print("Goal: under 2 s after the model is read, on every model.\n")


def main(shared: Path, repeat: int, stride: int) -> None:
    """Print the two tables."""
    config = GridConfig(resolution=0.05)
    print(
        f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs (other processes skew wall-clock times)\n"
    )
    print(f"Rasterisation at {config.resolution} m (baseline: per-cell shapely point-in-polygon loop)")
    header = (
        f"{'model / storey':44} {'cells':>11} {'birs [s]':>9} {'naive [s]':>10} {'ratio':>7} {'agree':>6}"
    )
    print(header)
    print("-" * len(header))
    first_grid = None
    for name in MODELS:
        tic = time.perf_counter()
        building = load_building(shared / name)
        load_time = time.perf_counter() - tic
        total_birs = total_naive = 0.0
        for storey in building.storeys:
            if not building.spaces_on(storey.global_id) and not band_walls(building, storey, config):
                continue
            grid = rasterize_storey(building, storey.global_id, config)
            first_grid = first_grid or grid
            ours = best_of(repeat, functools.partial(rasterize_storey, building, storey.global_id, config))
            tic = time.perf_counter()
            naive = naive_raster(building, storey, grid, stride)
            naive_time = (time.perf_counter() - tic) * stride
            rows = slice(0, None, stride)
            # Agreement on the cells the baseline decides (it has no outline, flood fill or passages).
            decided = naive[rows] != UNKNOWN
            agree = np.mean((naive[rows] == OCCUPIED)[decided] == (grid.cells[rows] == OCCUPIED)[decided])
            total_birs += ours
            total_naive += naive_time
            h, w = grid.shape
            mark = "~" if stride > 1 else ""
            print(
                f"{name[:20] + ' / ' + storey.name:44} {f'{w}x{h}':>11} {ours:9.3f} {mark + f'{naive_time:.2f}':>10} "
                f"{naive_time / ours:6.0f}x {agree:6.1%}"
            )
        print(
            f"{name[:20] + ' / all storeys':44} {'':>11} {total_birs:9.3f} {total_naive:10.2f} "
            f"{total_naive / total_birs:6.0f}x   (model read in {load_time:.1f} s, not counted)"
        )
    print("Goal: Office_A's storeys in under 2 s in all.\n")
    map_table(shared, repeat)

    assert first_grid is not None
    costmap_config = CostmapConfig()
    print(
        f"Inflation of {INFLATION_SIDE} x {INFLATION_SIDE} cells (baseline: scipy distance_transform_edt + numpy)"
    )
    header = f"{'grid':44} {'birs [ms]':>10} {'cpu [ms]':>9} {'scipy [ms]':>11} {'ratio':>7} {'same':>5}"
    print(header)
    print("-" * len(header))
    for glass_rows in (False, True):
        big = tiled(first_grid, INFLATION_SIDE, glass_rows)
        ours = best_of(repeat, functools.partial(inflate, big, costmap_config))
        cpu = best_of(repeat, functools.partial(inflate, big, costmap_config), time.process_time)
        base = best_of(repeat, functools.partial(scipy_inflate, big, costmap_config))
        same = bool(np.array_equal(inflate(big, costmap_config).cost, scipy_inflate(big, costmap_config)))
        label = "Office_A Level 1 tiled" + (", 4 glass bands" if glass_rows else "")
        print(
            f"{label:44} {ours * 1e3:10.1f} {cpu * 1e3:9.1f} {base * 1e3:11.1f} {base / ours:6.1f}x {same!s:>5}"
        )
    print(
        "Goal: under 50 ms; Nav2's C++ inflation layer needs about 49 ms on this size (quoted, not measured)."
    )


def cli(argv: Sequence[str] | None = None) -> None:
    """Parse the command line and run :func:`main`."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    repo = Path(__file__).resolve().parents[1]
    parser.add_argument(
        "--shared", type=Path, default=repo.parent / "shared" / "ifc", help="the shared IFC folder"
    )
    parser.add_argument("--repeat", type=int, default=3, help="timed runs per measurement (best is shown)")
    parser.add_argument("--stride", type=int, default=4, help="the naive baseline visits every N-th row")
    args = parser.parse_args(argv)
    main(args.shared, max(args.repeat, 1), max(args.stride, 1))


if __name__ == "__main__":
    cli()
