"""Openings on the map: doors found by the opening they fill.

``synthetic_ifc.openings_model`` holds both classes of issue 22: a garage door whose body's box
lies 1.7 m off its wall (the overhead panel), and unfilled openings (an archway, a window, a
slot too narrow for the robot) in a wall meshed without its openings.
"""

from __future__ import annotations

import datetime as dt

import numpy as np
import pytest

from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import Building
from birs_core.mapping.drivable import drivable_building
from birs_core.mapping.grid import FREE, OccupancyGrid
from birs_core.mapping.rasterize import rasterize_building
from birs_core.topology.build import build_hypergraph
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.mapping.synthetic_ifc import openings_model


@pytest.fixture(scope="module", params=[True, False], ids=["fills an opening", "no opening"])
def extracted(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Building:
    path = tmp_path_factory.mktemp("openings") / "openings.ifc"
    return read_building(openings_model(path, garage_fills_opening=request.param))


def space_id(building: Building, name: str) -> str:
    return next(s.global_id for s in building.spaces if s.name == name)


def cell(grid: OccupancyGrid, xy: tuple[float, float]) -> int:
    ix, iy = (int(v) for v in grid.world_to_cell(np.asarray(xy, dtype=np.float64)))
    return int(grid.cells[iy, ix])


def route(building: Building, start: str, goal: str) -> list[str]:
    """The rooms of the best route between two named rooms, after the drivability check."""
    checked = drivable_building(building).building
    graph = build_hypergraph(checked)
    weights = compute_weights(graph, WeightsConfig(), dt.date(2026, 12, 25))
    single = PlannerConfig(alternatives=1)
    best = plan(graph, weights, space_id(checked, start), space_id(checked, goal), single).best
    return [r.name for r in best.rooms]


def test_a_door_whose_body_reaches_beyond_its_wall_stands_in_its_wall(extracted: Building) -> None:
    door = next(d for d in extracted.doors if d.name == "Garage")
    assert door.center == pytest.approx((4.0, 6.07), abs=0.01)
    assert door.depth == pytest.approx(0.14, abs=0.01)
    assert door.width == pytest.approx(3.0, abs=0.01)
    assert set(door.connects) == {space_id(extracted, "Dining"), space_id(extracted, "Banquet")}


def test_the_garage_door_is_free_on_the_map_and_a_route_plans_through_it(extracted: Building) -> None:
    grid = next(iter(rasterize_building(extracted).values()))
    assert cell(grid, (4.0, 6.07)) == FREE
    assert route(extracted, "Dining", "Banquet") == ["Dining", "Banquet"]
