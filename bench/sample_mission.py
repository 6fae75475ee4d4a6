"""The sample mission the simulation benchmarks share: CORRIDOR OUEST → CORRIDOR EST on the sample building."""

from __future__ import annotations

import datetime as dt

from birs_core.bim.load import load_building
from birs_core.bim.rooms import resolve_space
from birs_core.bim.sample import default_sample_path
from birs_core.mapping.grid import OccupancyGrid
from birs_core.mapping.rasterize import rasterize_storey
from birs_core.navigation.mission import RoomMap, storey_rooms
from birs_core.robot.service import plan_goal, weigh_site
from birs_core.topology.weights import WeightsConfig

REFERENCE_DAY = dt.date(2026, 12, 13)  # fixed, so the planned route never depends on the day it runs


def sample_mission() -> tuple[OccupancyGrid, tuple[tuple[float, float], ...], RoomMap]:
    """The storey's grid, the planner's waypoints [m] and the room map of the sample mission."""
    building = load_building(default_sample_path())
    site = weigh_site(building, {}, WeightsConfig(), REFERENCE_DAY)
    a, b = resolve_space(building, "CORRIDOR OUEST"), resolve_space(building, "CORRIDOR EST")
    path = plan_goal(site, a, b, REFERENCE_DAY, alternatives=1).paths[0]
    grid = rasterize_storey(building, str(path.rooms[0].storey))
    return grid, tuple(path.waypoints), storey_rooms(building, grid)
