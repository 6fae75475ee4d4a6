"""The glass corridor mission (issue 22, item 8), shared by its test and ``bench/localisation.py``."""

from __future__ import annotations

import datetime as dt
from pathlib import Path

from birs_core.bim.ifc_io import read_building
from birs_core.bim.rooms import resolve_space
from birs_core.mapping.grid import OccupancyGrid
from birs_core.mapping.rasterize import rasterize_storey
from birs_core.navigation.mission import RoomMap, storey_rooms
from birs_core.robot.service import plan_goal, weigh_site
from birs_core.topology.weights import WeightsConfig
from tests.mapping.synthetic_ifc import glass_corridor_model

Mission = tuple[OccupancyGrid, tuple[tuple[float, float], ...], RoomMap]


def glass_corridor_mission(path: Path, *, rooms_behind: bool) -> Mission:
    """The grid, the planner's waypoints [m] and the room map of Lobby W -> Lobby E along the glass."""
    building = read_building(glass_corridor_model(path, rooms_behind=rooms_behind))
    day = dt.date(2026, 12, 13)
    site = weigh_site(building, {}, WeightsConfig(), day)
    start, goal = resolve_space(building, "Lobby W"), resolve_space(building, "Lobby E")
    route = plan_goal(site, start, goal, day, alternatives=1).paths[0]
    grid = rasterize_storey(building, str(route.rooms[0].storey))
    return grid, tuple(route.waypoints), storey_rooms(building, grid)
