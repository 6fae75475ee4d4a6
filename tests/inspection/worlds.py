"""Worlds that differ from the sample building, and the scans driven or cast in them (tests/inspection).

``without_walls`` builds a ``world_of`` for :func:`~birs_core.navigation.simulation.run_mission`
whose ground truth lacks some walls (the as-built engineer's ``--as-built`` will do it for real);
``mission`` drives the LABORATOIRE 102 mission once per session, ``cast_log`` casts noise-free
scans from given poses without driving.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import functools
import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from birs_core.bim.model import Building, Wall
from birs_core.bim.rooms import resolve_space
from birs_core.bim.site_status import effective_status
from birs_core.inspection.compare import Comparison, compare_scans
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


def cast_log(
    building: Building, world: World, poses: Sequence[tuple[float, float, float]], std: float = 0.02
) -> ScanLog:
    """Noise-free scans cast in ``world`` from ``poses``, as if localised with ``std`` [m]."""
    lidar = LidarConfig(beams=360)
    angles = beam_angles(lidar)
    ranges = np.array(
        [cast(world.visible, world.resolution, world.origin, p, angles, lidar.range_max) for p in poses]
    ).reshape(len(poses), angles.shape[0])
    n = len(poses)
    cov = np.zeros((n, 3, 3))
    cov[:, 0, 0] = cov[:, 1, 1] = std**2
    cov[:, 2, 2] = 0.005**2
    storey = building.storeys[0].global_id
    return ScanLog(
        mission="cast",
        model=model_fingerprint(building),
        t=np.arange(n, dtype=np.float64),
        pose=np.asarray(poses, dtype=np.float64).reshape(-1, 3),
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
