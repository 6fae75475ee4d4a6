"""The as-built comparison on the sample building: missions driven in a world that differs from the model.

One mission drives CORRIDOR OUEST → CORRIDOR CENTRAL → LABORATOIRE 102 past a box in the central
corridor, in a world where the partition x = 20 (between LABORATOIRE 102 and SALLE 103) was never
built; the same mission in a world equal to the model must report nothing. Cheaper cases cast
scans from a few poses without driving.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import functools
import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
import pytest

from birs_core.bim.model import Building, Wall
from birs_core.bim.rooms import resolve_space
from birs_core.bim.site_status import effective_status
from birs_core.inspection.compare import CompareConfig, Comparison, compare_scans
from birs_core.inspection.errors import InspectionError, ModelMismatch
from birs_core.inspection.scans import ScanLog, model_fingerprint, simulate_scans
from birs_core.mapping.grid import FREE, OccupancyGrid
from birs_core.mapping.rasterize import geometry_mask, rasterize_storey
from birs_core.navigation.lidar import LidarConfig, beam_angles, cast
from birs_core.navigation.mission import storey_rooms
from birs_core.navigation.world import Obstacle, World, make_world
from birs_core.topology.build import build_hypergraph
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.conftest import sample_building

BOX = Obstacle("box", (9.0, 12.2), (0.6, 0.4), 0.0)  # in CORRIDOR CENTRAL, by its north wall
REMOVED = "Cloison x=20"  # between LABORATOIRE 102 and SALLE 103


def wall_named(building: Building, name: str) -> Wall:
    return next(w for w in building.walls if w.name == name)


def without_walls(building: Building, removed: Sequence[str]):  # type: ignore[no-untyped-def]
    """A ``world_of`` whose ground truth lacks the walls ``removed`` (GlobalIds): their cells are
    floor wherever no other wall stands (the model's grid rasterised without them)."""
    gone = [w for w in building.walls if w.global_id in removed]
    kept = [w.footprint for w in building.walls if w.global_id not in removed and w.z_min < 1.8]

    def world_of(grid: OccupancyGrid, obstacles: Sequence[Obstacle]) -> World:
        args = (grid.origin, grid.resolution, grid.shape)
        cut = geometry_mask([w.footprint for w in gone], *args, outline=True)
        cut &= ~geometry_mask(kept, *args, outline=True)
        cells = grid.cells.copy()
        cells[cut] = FREE
        return make_world(dataclasses.replace(grid, cells=cells, glass=grid.glass & ~cut), obstacles)

    return world_of


def route(building: Building, start: str, goal: str) -> tuple[str, npt.NDArray[np.float64]]:
    """The planner's storey and waypoints from ``start`` to ``goal``."""
    graph = build_hypergraph(building, effective_status(building, {}))
    weights = compute_weights(graph, WeightsConfig(), dt.date(2026, 12, 13))
    a, b = resolve_space(building, start), resolve_space(building, goal)
    path = plan(graph, weights, a.global_id, b.global_id, PlannerConfig(alternatives=1)).paths[0]
    return str(path.rooms[0].storey), np.asarray(path.waypoints, dtype=np.float64)


@functools.cache
def mission(as_built: bool) -> tuple[ScanLog, Comparison]:
    """The LABORATOIRE 102 mission, in the world as built (box, no x = 20) or equal to the model."""
    building = sample_building()
    storey, waypoints = route(building, "CORRIDOR OUEST", "LABORATOIRE 102")
    grid = rasterize_storey(building, storey)
    removed = [wall_named(building, REMOVED).global_id] if as_built else []
    log, report = simulate_scans(
        building,
        grid,
        storey_rooms(building, grid),
        waypoints,
        np.random.default_rng(0),
        mission="as-built" if as_built else "as-planned",
        obstacles=[BOX] if as_built else [],
        world_of=without_walls(building, removed),
    )
    assert report.reached and report.collisions == 0
    return log, compare_scans(building, log)


def room_named(comparison: Comparison, name: str):  # type: ignore[no-untyped-def]
    return next(r for r in comparison.rooms if r.name == name)


def test_the_box_in_the_corridor_is_unexpected_in_that_corridor_with_its_centre_and_area() -> None:
    _, comparison = mission(as_built=True)
    found = [u for r in comparison.rooms for u in r.unexpected]
    assert len(found) == 1
    corridor = room_named(comparison, "CORRIDOR CENTRAL")
    assert corridor.unexpected == tuple(found)
    box = found[0]
    assert math.dist(box.center, BOX.center) < 0.2
    assert 0.12 <= box.area_m2 <= 0.45  # 0.24 m² planned; the lidar sees the faces it faces


def test_the_wall_never_built_is_missing_with_its_global_id_in_the_room_it_was_faced_from() -> None:
    building = sample_building()
    _, comparison = mission(as_built=True)
    found = [m for r in comparison.rooms for m in r.missing]
    assert [m.wall for m in found] == [wall_named(building, REMOVED).global_id]
    assert found[0] in room_named(comparison, "LABORATOIRE 102").missing
    assert 1.0 < found[0].length_m <= 7.9  # the partition is 7.85 m long


def test_a_world_equal_to_the_model_shows_no_deviation() -> None:
    _, comparison = mission(as_built=False)
    assert comparison.rooms
    assert [(r.name, r.unexpected, r.missing) for r in comparison.rooms if r.unexpected or r.missing] == []


def test_coverage_is_a_share_and_higher_in_the_rooms_driven_through() -> None:
    log, comparison = mission(as_built=False)
    coverage = {r.name: r.coverage for r in comparison.rooms}
    assert all(c is None or 0.0 <= c <= 1.0 for c in coverage.values())
    driven = {"CORRIDOR CENTRAL", "LABORATOIRE 102"}
    glimpsed = [c for name, c in coverage.items() if name not in driven and name != "CORRIDOR OUEST" and c]
    assert min(coverage[n] or 0.0 for n in driven) > 0.7
    assert glimpsed and max(glimpsed) < min(coverage[n] or 0.0 for n in driven)
    assert comparison.scans_used + comparison.scans_skipped == len(log)


def cast_log(building: Building, world: World, poses: Sequence[tuple[float, float, float]], std: float = 0.02) -> ScanLog:
    """Noise-free scans cast in ``world`` from ``poses``, as if localised with ``std`` [m]."""
    lidar = LidarConfig(beams=360)
    angles = beam_angles(lidar)
    ranges = np.stack([cast(world.visible, world.resolution, world.origin, p, angles, lidar.range_max) for p in poses])
    n = len(poses)
    cov = np.zeros((n, 3, 3))
    cov[:, 0, 0] = cov[:, 1, 1] = std**2
    cov[:, 2, 2] = 0.005**2
    storey = building.storeys[0].global_id
    return ScanLog(
        mission="cast",
        model=model_fingerprint(building),
        t=np.arange(n, dtype=np.float64),
        pose=np.asarray(poses, dtype=np.float64),
        covariance=cov,
        angles=angles,
        ranges=ranges.astype(np.float32),
        range_max=lidar.range_max,
        storeys=(storey,),
        storey_index=np.zeros(n, np.int32),
        rooms=(),
        room_index=np.full(n, -1, np.int32),
    )


VITRE = [(x, 22.4, yaw) for x in np.arange(4.0, 27.0, 0.5) for yaw in (0.0, math.pi / 2)]


def test_glass_is_never_reported_although_every_beam_passes_through_it() -> None:
    building = sample_building()
    grid = rasterize_storey(building, building.storeys[0].global_id)
    log = cast_log(building, make_world(grid), VITRE)
    comparison = compare_scans(building, log)
    assert all(not r.missing and not r.unexpected for r in comparison.rooms)
    vitre = room_named(comparison, "CORRIDOR VITRE")
    # the curtain wall, which no beam can see, is not counted: the opaque rest was all faced
    assert vitre.coverage is not None and vitre.coverage > 0.9


def test_a_glass_wall_removed_from_the_world_is_not_missing_either() -> None:
    building = sample_building()
    glass = next(w for w in building.walls if w.is_glass)
    grid = rasterize_storey(building, building.storeys[0].global_id)
    world = without_walls(building, [glass.global_id])(grid, ())
    comparison = compare_scans(building, cast_log(building, world, VITRE))
    assert [m.wall for r in comparison.rooms for m in r.missing] == []


def test_uncertain_scans_are_skipped_and_widen_nothing_into_a_deviation() -> None:
    building = sample_building()
    grid = rasterize_storey(building, building.storeys[0].global_id)
    world = without_walls(building, [wall_named(building, REMOVED).global_id])(grid, ())
    poses = [(x, 17.0, yaw) for x in (12.0, 14.0, 16.0) for yaw in (0.0, 1.0, -1.0)]
    sure = compare_scans(building, cast_log(building, world, poses))
    assert [m.wall_name for r in sure.rooms for m in r.missing] == [REMOVED]
    lost = compare_scans(building, cast_log(building, world, poses, std=0.5))
    assert lost.scans_used == 0 and lost.scans_skipped == len(poses) and lost.rooms == ()


def test_a_tolerance_larger_than_the_box_hides_it_and_a_bad_tolerance_is_refused() -> None:
    building = sample_building()
    grid = rasterize_storey(building, building.storeys[0].global_id)
    world = make_world(grid, [Obstacle("box", (15.0, 11.5), (0.6, 0.4))])
    poses = [(x, 11.5, 0.0) for x in (11.0, 12.0, 13.0)] + [(x, 11.5, math.pi) for x in (17.0, 18.0)]
    log = cast_log(building, world, poses)
    seen = compare_scans(building, log)
    assert [room_named(seen, "CORRIDOR CENTRAL").name] == [r.name for r in seen.rooms if r.unexpected]
    assert all(not r.unexpected for r in compare_scans(building, log, CompareConfig(tolerance=2.0)).rooms)
    with pytest.raises(InspectionError, match="tolerance"):
        CompareConfig(tolerance=math.nan)


def test_scans_of_another_model_are_refused() -> None:
    building = sample_building()
    log = dataclasses.replace(cast_log(building, make_world(rasterize_storey(building, building.storeys[0].global_id)), VITRE[:2]), model="0123456789abcdef")
    with pytest.raises(ModelMismatch, match="another model"):
        compare_scans(building, log)
