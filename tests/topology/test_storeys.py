"""Planning across storeys (issue 12, classes 1, 4 and the topology half of 5): only lifts and ramps
lead between floors, each path says where it changes storey and by what, and a refusal names
the stairs when only stairs join two storeys. Tiny IFC models from tests/bim/storeys_ifc.py."""

from __future__ import annotations

import dataclasses
import datetime as dt
import json
from pathlib import Path

import pytest

from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import Building
from birs_core.mapping.grid import OCCUPIED
from birs_core.mapping.rasterize import rasterize_storey
from birs_core.topology.build import LANDING_STANDOFF, build_hypergraph
from birs_core.topology.errors import NoPathError, UnknownNodeError
from birs_core.topology.export import StoreyChangeJson, storey_change_to_json
from birs_core.topology.hypergraph import HyperEdgeKind
from birs_core.topology.planner import Plan, PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.bim.storeys_ifc import StoreysModel, cafe_model, shaft_model, stacked_lift_model, two_corridors

NOW = dt.date(2026, 12, 13)


def gid(building: Building, name: str) -> str:
    (found,) = [s.global_id for s in building.spaces if s.name == name]
    return found


def route(building: Building, start: str, goal: str, k: int = 1) -> Plan:
    graph = build_hypergraph(building)
    weights = compute_weights(graph, WeightsConfig(), NOW)
    return plan(graph, weights, gid(building, start), gid(building, goal), PlannerConfig(alternatives=k))


def read(model: StoreysModel, tmp_path: Path) -> Building:
    return read_building(model.write(tmp_path / "model.ifc"))


def test_a_route_through_a_lift_shaft_changes_storey_at_the_lift_doors(tmp_path: Path) -> None:
    building = read(shaft_model(), tmp_path)
    best = route(building, "Flur KG", "Flur EG").best
    assert [r.display_name for r in best.rooms] == ["Flur KG", "Flur EG"]
    assert [e.kind for e in best.hyperedges] == [HyperEdgeKind.VERTICAL]
    (change,) = best.storey_changes
    doors = {d.name: d for d in building.doors}
    assert (change.step, change.kind, change.from_storey_name, change.to_storey_name) == (
        0,
        "lift",
        "Keller",
        "Erdgeschoss",
    )
    # the robot waits, and leaves, in front of each lift door on the corridor's side (x < 6 m)
    for point, door in ((change.enter, doors["D-KG"]), (change.leave, doors["D-EG"])):
        assert point == pytest.approx((door.center[0] - door.depth / 2 - LANDING_STANDOFF, door.center[1]))
    assert best.waypoints[1] == change.enter  # the robot drives to the lift door
    assert change.message == "take the robot to Erdgeschoss by lift Schacht 1"


def test_the_shaft_of_a_lift_is_no_room_of_the_map(tmp_path: Path) -> None:
    building = read(shaft_model(), tmp_path)
    graph = build_hypergraph(building)
    assert gid(building, "Schacht 1") not in graph.index
    assert all(e.kind is HyperEdgeKind.VERTICAL for e in graph.edges)


def test_a_transport_element_names_the_lift_the_supervisor_is_asked_to_take(tmp_path: Path) -> None:
    building = read(shaft_model(transport=True), tmp_path)
    (change,) = route(building, "Flur EG", "Flur KG").best.storey_changes
    assert change.message == "take the robot to Keller by lift Aufzug A"
    assert change.vertical_id == building.verticals[0].global_id


def test_a_ramp_is_driven_and_reported_as_a_storey_change(tmp_path: Path) -> None:
    building = read(two_corridors("IfcRamp", "Rampe"), tmp_path)
    (change,) = route(building, "Flur KG", "Flur EG").best.storey_changes
    assert (change.kind, change.message) == ("ramp", "the robot drives to Erdgeschoss by ramp Rampe")


def test_only_stairs_between_two_storeys_are_refused_by_name(tmp_path: Path) -> None:
    building = read(two_corridors("IfcStair", "Treppe"), tmp_path)
    with pytest.raises(NoPathError) as refused:
        route(building, "Flur KG", "Flur EG")
    assert "only stairs join Keller and Erdgeschoss; a wheeled robot cannot take them" in str(refused.value)


def test_no_route_leads_from_the_car_park_through_the_cafe_door_above_it(tmp_path: Path) -> None:
    building = read(cafe_model(), tmp_path)
    assert [r.display_name for r in route(building, "Cafe", "Foyer").best.rooms] == ["Cafe", "Foyer"]
    with pytest.raises(NoPathError, match="no lift or ramp joins Tiefgarage"):
        route(building, "Parking", "Foyer")


def test_a_door_record_across_floors_gives_no_hyperarc(tmp_path: Path) -> None:
    """An XML database written before the floor check may still hold such a door: the map drops it."""
    building = read(cafe_model(), tmp_path)
    street = next(d for d in building.doors if d.name == "D-street")
    forged = dataclasses.replace(street, connects=(gid(building, "Cafe"), gid(building, "Parking")))
    graph = build_hypergraph(dataclasses.replace(building, doors=(forged,)))
    assert graph.n_edges == 0


def test_a_stairwell_is_no_room_and_its_stairs_are_refused(tmp_path: Path) -> None:
    m = two_corridors()
    m.space("Treppenhaus", "Keller", (6.2, 0.0, 9.2, 4.0), -3.0, height=5.8)
    m.door("D-KG", "Keller", (6.1, 2.0), (1.0, 0.0), -3.0)
    m.door("D-EG", "Erdgeschoss", (6.1, 2.0), (1.0, 0.0), 0.0)
    m.element("IfcStair", "Treppe", "Keller", (6.5, 0.5, 8.9, 3.5), (-3.0, 0.0))
    building = read(m, tmp_path)
    with pytest.raises(NoPathError, match="only stairs join Keller and Erdgeschoss"):
        route(building, "Flur EG", "Flur KG")


def test_a_storey_change_has_a_json_document_with_every_field(tmp_path: Path) -> None:
    building = read(shaft_model(transport=True), tmp_path)
    (change,) = route(building, "Flur KG", "Flur EG").best.storey_changes
    document = json.loads(json.dumps(storey_change_to_json(change)))
    assert set(document) == set(StoreyChangeJson.__annotations__)
    assert document["message"] == "take the robot to Erdgeschoss by lift Aufzug A"
    assert document["enter"] == list(change.enter) and document["to_storey"] == change.to_storey


def test_sending_the_robot_into_a_lift_shaft_is_refused_naming_the_lift(tmp_path: Path) -> None:
    building = read(shaft_model(transport=True), tmp_path)
    with pytest.raises(UnknownNodeError, match="is the shaft of the lift Aufzug A, not a room"):
        route(building, "Flur KG", "Schacht 1")


def test_lift_spaces_stacked_on_two_storeys_are_one_lift_joining_them(tmp_path: Path) -> None:
    """Issue 22, class 6: a space "Lift" on each storey at the same plan position, each with a landing door."""
    building = read(stacked_lift_model(), tmp_path)
    (lift,) = building.verticals
    cabins = sorted(s.global_id for s in building.spaces if s.name == "Lift")
    assert (lift.kind, lift.name, len(lift.storeys)) == ("lift", "Lift", 2)
    assert sorted(lift.cabins) == cabins and lift.shaft in cabins
    assert [building.space(s).name for s in lift.spaces] == ["Flur EG", "Flur OG"]
    graph = build_hypergraph(building)
    assert not set(cabins) & set(graph.index)  # the cabins are no rooms: the robot waits at their doors
    for storey in lift.storeys:  # and occupied on the map, as a shaft is
        grid = rasterize_storey(building, storey)
        ix, iy = grid.world_to_cell((7.2, 2.0))
        assert grid.cells[iy, ix] == OCCUPIED
    best = route(building, "Flur EG", "Flur OG").best
    assert [r.display_name for r in best.rooms] == ["Flur EG", "Flur OG"]
    (change,) = best.storey_changes
    assert (change.kind, change.from_storey_name, change.to_storey_name) == ("lift", "Erdgeschoss", "Obergeschoss")
    assert change.enter == pytest.approx((6.0 - LANDING_STANDOFF, 2.0)) == change.leave
    weights = compute_weights(graph, WeightsConfig(), NOW)
    with pytest.raises(UnknownNodeError, match="is the shaft of the lift Lift, not a room"):
        plan(graph, weights, gid(building, "Flur EG"), cabins[1], PlannerConfig())


@pytest.mark.parametrize(
    ("names", "offset"), [(("Lift", "Lift"), 3.0), (("Lift", "Abstellraum"), 0.0)], ids=["apart", "one-named"]
)
def test_lift_spaces_not_stacked_or_not_all_named_like_a_lift_join_no_storeys(
    names: tuple[str, str], offset: float, tmp_path: Path
) -> None:
    building = read(stacked_lift_model(names, offset), tmp_path)
    assert building.verticals == ()
    with pytest.raises(NoPathError, match="no lift or ramp joins"):
        route(building, "Flur EG", "Flur OG")
