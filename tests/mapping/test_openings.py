"""Openings on the map: doors found by the opening they fill, and openings no door fills.

``synthetic_ifc.openings_model`` holds both classes of issue 22: a garage door whose body's box
lies 1.7 m off its wall (the overhead panel), and unfilled openings (an archway, a window, a
slot too narrow for the robot) in a wall meshed without its openings.
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import ifcopenshell.api.feature
import ifcopenshell.api.root
import numpy as np
import pytest

from birs_core.bim.ifc_io import read_building
from birs_core.bim.json_view import building_json
from birs_core.bim.model import Building, PassageKind
from birs_core.mapping.drivable import drivable_building
from birs_core.mapping.grid import FREE, OccupancyGrid
from birs_core.mapping.rasterize import rasterize_building
from birs_core.topology.build import build_hypergraph
from birs_core.topology.hypergraph import HyperEdgeKind
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.mapping.synthetic_ifc import PlanModel, openings_model, rectangle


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


def test_an_archway_no_door_fills_is_a_passage_with_its_width(extracted: Building) -> None:
    arches = [p for p in extracted.passages if p.kind is PassageKind.OPENING]
    assert len(arches) == 1
    arch = arches[0]
    assert arch.name == "Arch"
    assert arch.spaces == tuple(sorted((space_id(extracted, "Banquet"), space_id(extracted, "Office"))))
    assert arch.width == pytest.approx(1.2, abs=0.01)
    assert arch.depth == pytest.approx(0.2, abs=0.01)
    assert arch.center == pytest.approx((8.1, 8.1), abs=0.01)


def test_the_archway_is_free_on_the_map_and_a_route_plans_through_it(extracted: Building) -> None:
    grid = next(iter(rasterize_building(extracted).values()))
    assert cell(grid, (8.1, 8.1)) == FREE
    assert route(extracted, "Banquet", "Office") == ["Banquet", "Office"]
    graph = build_hypergraph(drivable_building(extracted).building)
    arcs = [e for e in graph.edges if e.passage_kind == "opening"]
    assert len(arcs) == 2
    assert {e.kind for e in arcs} == {HyperEdgeKind.PASSAGE}
    assert [e.width for e in arcs] == [pytest.approx(1.2, abs=0.01)] * 2


def test_a_window_and_a_slot_narrower_than_the_robot_are_no_passages(extracted: Building) -> None:
    shop, kitchen = space_id(extracted, "Shop"), space_id(extracted, "Kitchen")
    assert not [p for p in extracted.passages if shop in p.spaces or kitchen in p.spaces]
    grid = next(iter(rasterize_building(extracted).values()))
    assert cell(grid, (8.1, 1.6)) != FREE
    assert cell(grid, (8.1, 2.7)) != FREE


def test_an_opening_into_a_shaft_whose_floor_is_elsewhere_is_no_passage(extracted: Building) -> None:
    """Office_A's lift: a shaft from its pit up, unfilled openings at its landings, no doors."""
    shaft = space_id(extracted, "Lift shaft")
    assert not [p for p in extracted.passages if shaft in p.spaces]
    assert any("Landing" in w and "Lift shaft" in w and "no passage" in w for w in extracted.warnings)


def test_the_json_view_names_an_opening_passage_and_its_kind(extracted: Building) -> None:
    document = building_json(extracted)
    kinds = {p["kind"]: p for p in document["passages"]}
    assert set(kinds) == {"opening"}
    assert kinds["opening"]["name"] == "Arch"
    assert kinds["opening"]["depth"] == pytest.approx(0.2, abs=0.01)


def test_hostile_openings_give_warnings_and_no_traceback(tmp_path: Path) -> None:
    """An opening without a body, one in a slab, one placed with a zero-length RefDirection
    beside an ordinary arch: the read goes on, with a warning for the last."""
    m = PlanModel("Hostile")
    wall = m.wall("x4", (3.9, 0, 4.1, 4))
    m.space("West", rectangle(0, 0, 3.9, 4))
    m.space("East", rectangle(4.1, 0, 8, 4))
    bodiless = ifcopenshell.api.root.create_entity(m.ifc, ifc_class="IfcOpeningElement", name="No body")
    ifcopenshell.api.feature.add_feature(m.ifc, feature=bodiless, element=wall)
    slab = ifcopenshell.api.root.create_entity(m.ifc, ifc_class="IfcSlab", name="Slab")
    m.opening(slab, "In a slab", (1.0, 1.0, 2.0, 2.0), (-0.2, 0.0))
    m.opening(wall, "Arch", (3.8, 1.0, 4.2, 2.2), (0.0, 2.4))
    tilted = m.opening(wall, "Tilted", (3.8, 2.6, 4.2, 3.8), (0.0, 2.4))
    tilted.ObjectPlacement.RelativePlacement.RefDirection = m.ifc.createIfcDirection((0.0, 0.0, 0.0))
    building = read_building(m.write(tmp_path / "hostile.ifc"))
    assert "Arch" in [p.name for p in building.passages]
    assert any("(Tilted)" in w and "zero length" in w for w in building.warnings)


def test_an_opening_holding_a_curtain_wall_or_an_unrelated_door_is_no_passage(tmp_path: Path) -> None:
    """Revit sets curtain walls in openings they do not fill; some exports forget to relate a door
    to its opening. Either way something stands in the opening: no passage, the map unchanged."""
    m = PlanModel("Filled unrelated")
    wall = m.wall("x4", (3.9, 0, 4.1, 6))
    m.space("West", rectangle(0, 0, 3.9, 6))
    m.space("East", rectangle(4.1, 0, 8, 6))
    m.curtain_wall(wall, "Glass", (3.9, 0.5, 4.1, 2.5), fill=False)
    m.door(wall, "D", (4.0, 4.0), 0.9, 0.2, along_x=False)
    m.opening(wall, "Stray", (3.85, 3.5, 4.15, 4.5), (0.0, 2.2))
    building = read_building(m.write(tmp_path / "unrelated.ifc"))
    assert building.passages == ()
    assert [len(d.connects) for d in building.doors] == [2]
