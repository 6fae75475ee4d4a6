"""Benchmark of the as-built comparison (issue 23 item 2): precision, recall, and the time of a long mission.

* **Precision and recall** on seeded differences on the sample building: per seed, a mission
  from CORRIDOR OUEST to a room drawn at random is driven in a world where one partition bounding
  a room on the way is removed and ``--boxes`` boxes are placed at random on the free floor of
  the rooms on the way (a box the robot never sees cannot be found: a box counts for recall when
  some scan's true pose had it within 6 m in line of sight; a wall when a room it bounds was
  driven through). A reported unexpected object is right when its centre lies within 0.5 m of a
  seeded box (the centre error is reported too), a missing wall when its GlobalId was removed.
  The same missions in a world equal to the model give the false alarms; so do scans cast in
  the shared models (``--shared DIR``) from random free poses, recorded with a 5 cm / 0.01 rad
  pose error their covariance admits.
* **Time** to compare a 10-minute mission (6000 scans of 720 beams, one driven mission's scans
  repeated) with the vectorised comparison (chunks of 256 scans), against the naive baseline run
  here: the same code fed one scan at a time (a Python loop over scans, numpy over each scan's
  beams). Best of ``--repeat`` after a warm-up, wall-clock and process CPU time.

    python bench/as_built.py [--seeds 8] [--boxes 2] [--tolerance 0.1] [--std-factor K] [--repeat 3] [--shared DIR]
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as dt
import math
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from scipy import ndimage

from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import Building
from birs_core.bim.rooms import resolve_space
from birs_core.bim.sample_path import default_sample_path
from birs_core.bim.site_status import effective_status
from birs_core.inspection.compare import CompareConfig, Comparison, compare_scans
from birs_core.inspection.scans import ScanLog, model_fingerprint, simulate_scans
from birs_core.mapping.grid import FREE, OccupancyGrid
from birs_core.mapping.rasterize import geometry_mask, rasterize_building, rasterize_storey
from birs_core.navigation.lidar import LidarConfig, beam_angles, cast
from birs_core.navigation.mission import storey_rooms
from birs_core.navigation.world import DEFAULT_SIZES, Obstacle, World, make_world
from birs_core.topology.build import build_hypergraph
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights

GOALS = ("BUREAU 101", "LABORATOIRE 102", "SALLE 103", "BUREAU 104", "SALLE DE REUNION 106", "ATELIER 107",
         "CORRIDOR EST", "CORRIDOR VITRE")  # fmt: skip
MATCH = 0.5  # a reported object within this of a seeded box is that box [m]
SIGHT = 6.0  # a box within this of a true pose, in line of sight, counts for recall [m]


def world_without(building: Building, removed: Sequence[str]):  # type: ignore[no-untyped-def]
    """A ``world_of`` whose ground truth lacks the walls ``removed`` (floor where no other wall stands)."""
    gone = [w.footprint for w in building.walls if w.global_id in removed]
    kept = [w.footprint for w in building.walls if w.global_id not in removed and w.z_min < 1.8]

    def world_of(grid: OccupancyGrid, obstacles: Sequence[Obstacle]) -> World:
        args = (grid.origin, grid.resolution, grid.shape)
        cut = geometry_mask(gone, *args, outline=True) & ~geometry_mask(kept, *args, outline=True)
        cells = grid.cells.copy()
        cells[cut] = FREE
        return make_world(dataclasses.replace(grid, cells=cells, glass=grid.glass & ~cut), obstacles)

    return world_of


def route(building: Building, goal: str) -> tuple[str, np.ndarray, list[str]]:  # type: ignore[type-arg]
    graph = build_hypergraph(building, effective_status(building, {}))
    weights = compute_weights(graph, WeightsConfig(), dt.date(2026, 12, 13))
    a, b = resolve_space(building, "CORRIDOR OUEST"), resolve_space(building, goal)
    path = plan(graph, weights, a.global_id, b.global_id, PlannerConfig(alternatives=1)).paths[0]
    return str(path.rooms[0].storey), np.asarray(path.waypoints), [r.global_id for r in path.rooms]


def seeded(building: Building, grid: OccupancyGrid, rooms: list[str], rng: np.random.Generator, boxes: int,
           waypoints: np.ndarray) -> tuple[list[str], list[Obstacle]]:  # type: ignore[type-arg]  # fmt: skip
    """One partition bounding a room on the way, and boxes on the free floor of those rooms."""
    on_way = [building.space(g) for g in rooms]
    partitions = [
        w for w in building.walls
        if not w.is_glass and w.name.startswith("Cloison") and w.z_min < 1.8
        and any(_bounds(s.footprint, w.footprint) for s in on_way[1:])
    ]  # fmt: skip
    wall = partitions[int(rng.integers(len(partitions)))]
    clear = np.asarray(np.where(grid.cells == FREE))
    placed: list[Obstacle] = []
    for _ in range(200):
        if len(placed) == boxes:
            break
        iy, ix = clear[:, int(rng.integers(clear.shape[1]))]
        x, y = grid.cell_to_world((ix, iy))
        box = Obstacle(
            "box", (float(x), float(y)), DEFAULT_SIZES["box"], float(rng.uniform(-math.pi, math.pi))
        )
        space = next((s for s in on_way if s.footprint.buffer(-0.8).contains(_point(x, y))), None)
        far_from_path = np.min(np.hypot(waypoints[:, 0] - x, waypoints[:, 1] - y)) > 1.2
        apart = all(math.dist(box.center, p.center) > 2.0 for p in placed)
        if space is not None and far_from_path and apart:
            placed.append(box)
    return [wall.global_id], placed


def _bounds(space, wall) -> bool:  # type: ignore[no-untyped-def]
    """Whether ``wall`` bounds ``space`` along a metre or more (not only at a corner)."""
    return bool(wall.intersection(space.buffer(0.3)).area > 0.15)


def _point(x: float, y: float):  # type: ignore[no-untyped-def]
    from shapely.geometry import Point

    return Point(x, y)


def in_sight(box: Obstacle, truth: np.ndarray, world: World) -> bool:  # type: ignore[type-arg]
    """Whether some true pose saw ``box``'s centre within SIGHT with nothing in between."""
    for pose in truth[::5]:
        d = math.dist(pose[:2], box.center)
        if d > SIGHT:
            continue
        bearing = math.atan2(box.center[1] - pose[1], box.center[0] - pose[0])
        r = cast(world.visible, world.resolution, world.origin, (pose[0], pose[1], 0.0), [bearing], SIGHT)[0]
        if r >= d - 0.45:
            return True
    return False


def score(comparison: Comparison, walls: list[str], boxes: list[Obstacle], seen_boxes: list[bool],
          walls_faced: bool) -> tuple[int, int, int, int, int, list[float]]:  # fmt: skip
    """(true reports, reports, found in view, seeded in view, found at all, centre errors [m])."""
    unexpected = [u for r in comparison.rooms for u in r.unexpected]
    missing = [m for r in comparison.rooms for m in r.missing]
    right = 0
    errors = []
    found_boxes = set()
    for u in unexpected:
        d = [math.dist(u.center, b.center) for b in boxes]
        if d and min(d) <= MATCH:
            right += 1
            found_boxes.add(int(np.argmin(d)))
            errors.append(min(d))
    right += sum(m.wall in walls for m in missing)
    wall_found = any(m.wall in walls for m in missing)
    found = sum(1 for k in found_boxes if seen_boxes[k]) + int(walls_faced and wall_found)
    in_view = sum(seen_boxes) + int(walls_faced)
    return right, len(unexpected) + len(missing), found, in_view, len(found_boxes) + int(wall_found), errors


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--boxes", type=int, default=2)
    parser.add_argument("--tolerance", type=float, default=0.1)
    parser.add_argument("--std-factor", type=float, default=None, help="CompareConfig.std_factor (default: its)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--shared", type=Path, default=Path(__file__).resolve().parents[2] / "shared" / "ifc")
    args = parser.parse_args()
    building = read_building(default_sample_path())
    cfg = CompareConfig(tolerance=args.tolerance)
    if args.std_factor is not None:
        cfg = dataclasses.replace(cfg, std_factor=args.std_factor)
    totals = np.zeros(6, dtype=np.int64)
    false_alarms = 0
    errors: list[float] = []
    longest: ScanLog | None = None
    print(f"seeded differences on the sample building, tolerance {cfg.tolerance} m, std factor {cfg.std_factor}")
    for seed in range(args.seeds):
        rng = np.random.default_rng(seed)
        goal = GOALS[seed % len(GOALS)]
        storey, waypoints, rooms = route(building, goal)
        grid = rasterize_storey(building, storey)
        walls, boxes = seeded(building, grid, rooms, rng, args.boxes, waypoints)
        world_of = world_without(building, walls)
        log, report = simulate_scans(building, grid, storey_rooms(building, grid), waypoints,
                                     np.random.default_rng(seed), mission=f"seed-{seed}", obstacles=boxes,
                                     world_of=world_of)  # fmt: skip
        world = world_of(grid, boxes)
        truth = _truth(log)
        seen_boxes = [in_sight(b, truth, world) for b in boxes]
        wall = building.wall(walls[0])
        driven = {log.rooms[i] for i in log.room_index if i >= 0}
        faced = any(_bounds(building.space(g).footprint, wall.footprint) for g in driven)
        comparison = compare_scans(building, log, cfg)
        right, reported, found, in_view, found_all, errs = score(comparison, walls, boxes, seen_boxes, faced)
        totals += (right, reported, found, in_view, found_all, len(boxes) + len(walls))
        errors += errs
        plain, _ = simulate_scans(building, grid, storey_rooms(building, grid), waypoints,
                                  np.random.default_rng(seed), mission=f"plain-{seed}")  # fmt: skip
        clean = compare_scans(building, plain, cfg)
        alarms = sum(len(r.unexpected) + len(r.missing) for r in clean.rooms)
        false_alarms += alarms
        print(
            f"  seed {seed}: to {goal:<21} reached {report.reached!s:<5} removed {wall.name:<16} "
            f"boxes in view {sum(seen_boxes)}/{len(boxes)}; reported {reported} ({right} right), "
            f"found {found}/{in_view}; world as planned: {alarms} deviation(s)"
        )
        if longest is None or len(log) > len(longest):
            longest = log
    right, reported, found, in_view, found_all, seeded_all = (int(v) for v in totals)
    precision = right / reported if reported else 1.0
    recall = found / in_view if in_view else 1.0
    print(f"precision {precision:.3f} ({right}/{reported}), recall {recall:.3f} ({found}/{in_view} in view, "
          f"{found_all}/{seeded_all} of all seeded); "
          f"false alarms on worlds as planned: {false_alarms}; "
          f"box centre error median {np.median(errors) if errors else math.nan:.3f} m, "
          f"max {max(errors) if errors else math.nan:.3f} m")  # fmt: skip
    shared_false_alarms(args.shared, cfg)
    assert longest is not None
    timing(building, longest, args.repeat)


def _truth(log: ScanLog) -> np.ndarray:  # type: ignore[type-arg]
    """The scans' poses (the estimate: close enough to the truth to judge line of sight)."""
    return log.pose


SHARED = ("Duplex_A_20110907.ifc", "AC20-FZK-Haus.ifc", "smallhouse_revit2016.ifc", "Office_A_20110811.ifc")


def shared_false_alarms(folder: Path, cfg: CompareConfig, poses: int = 200) -> None:
    """Scans cast from random free poses of each shared model's storeys, in a world equal to the
    model, recorded with a Gaussian pose error of 5 cm and 0.01 rad that the covariance admits:
    every deviation reported is a false alarm."""
    lidar = LidarConfig()
    angles = beam_angles(lidar)
    print(f"shared models, world as planned, {poses} scans per storey with 5 cm / 0.01 rad pose error:")
    for name in SHARED:
        if not (folder / name).is_file():
            print(f"  {name}: not in {folder} (bash scripts/fetch-models.sh)")
            continue
        building = read_building(folder / name)
        alarms, storeys = 0, 0
        for storey, grid in rasterize_building(building).items():
            clear = ndimage.distance_transform_edt(grid.cells == FREE) * grid.resolution
            iy, ix = np.nonzero(clear > 0.4)
            if iy.size == 0:
                continue
            rng = np.random.default_rng(0)
            pick = rng.choice(iy.size, size=min(poses, iy.size), replace=False)
            xy = grid.cell_to_world(np.column_stack((ix[pick], iy[pick])))
            truth = np.column_stack((xy, rng.uniform(-math.pi, math.pi, xy.shape[0])))
            world = make_world(grid)
            ranges = np.array([cast(world.visible, world.resolution, world.origin, p, angles, lidar.range_max) for p in truth])
            n = truth.shape[0]
            covariance = np.zeros((n, 3, 3))
            covariance[:, 0, 0] = covariance[:, 1, 1] = 0.05**2
            covariance[:, 2, 2] = 0.01**2
            noise = np.column_stack((rng.normal(0.0, 0.05, (n, 2)), rng.normal(0.0, 0.01, n)))
            log = ScanLog(
                mission="shared", model=model_fingerprint(building), t=np.arange(n, dtype=np.float64),
                pose=truth + noise, covariance=covariance, angles=angles, ranges=ranges.astype(np.float32),
                range_max=lidar.range_max, storeys=(storey,), storey_index=np.zeros(n, np.int32), rooms=(),
                room_index=np.full(n, -1, np.int32),
            )  # fmt: skip
            comparison = compare_scans(building, log, cfg)
            alarms += sum(len(r.unexpected) + len(r.missing) for r in comparison.rooms)
            storeys += 1
        print(f"  {name}: {storeys} storey(s), {alarms} false alarm(s)")


def tiled(log: ScanLog, scans: int) -> ScanLog:
    """``log``'s scans repeated to ``scans`` scans (a 10-minute mission at 10 Hz is 6000)."""
    k = np.arange(scans) % len(log)
    return dataclasses.replace(
        log,
        t=np.arange(scans) / 10.0,
        pose=log.pose[k],
        covariance=log.covariance[k],
        ranges=log.ranges[k],
        storey_index=log.storey_index[k],
        room_index=log.room_index[k],
    )


def timing(building: Building, log: ScanLog, repeat: int) -> None:
    long = tiled(log, 6000)
    storey = long.storeys[0]
    from birs_core.inspection.compare import storey_model

    models = {storey: storey_model(building, storey)}

    def best(cfg: CompareConfig) -> tuple[float, float]:
        """Best wall-clock and best process CPU time [s] (the CPU time is less disturbed by a busy machine)."""
        compare_scans(building, tiled(log, 300), cfg, models)  # warm-up: the compiled caster
        wall, cpu = [], []
        for _ in range(repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            compare_scans(building, long, cfg, models)
            wall.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        return min(wall), min(cpu)

    (fast, fast_cpu), (naive, naive_cpu) = best(CompareConfig()), best(CompareConfig(chunk_scans=1))
    print(
        f"10-minute mission ({len(long)} scans x {long.angles.shape[0]} beams, storey model cached): "
        f"vectorised {fast:.2f} s (CPU {fast_cpu:.2f} s), naive per-scan loop {naive:.2f} s "
        f"(CPU {naive_cpu:.2f} s): {naive_cpu / fast_cpu:.1f}x"
    )
    t0 = time.perf_counter()
    compare_scans(building, long, CompareConfig())
    print(f"  with the storey's model built (rasterised, walls labelled): {time.perf_counter() - t0:.2f} s")


if __name__ == "__main__":
    main()
