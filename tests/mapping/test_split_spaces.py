"""Issue 22, item 3: a space covering separate pieces of floor is a node per piece with an opening.

A real dining room's footprint held four pieces of drivable floor; the check moved its one node
to the piece with most doors (a vestibule with 5 % of the floor) and removed the passages into the
main piece. Here (``synthetic_ifc.split_room_model``) a partition cuts Dining into a hall and a
vestibule, each with a door to the corridor: both pieces must be on the route map, the room's
name must lead to the hall, and a warning must name the split.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from shapely.geometry import box

from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import Building, Space
from birs_core.cli import main
from birs_core.mapping.drivable import Drivability, cached_drivable_building, drivable_building
from birs_core.topology.build import build_hypergraph
from tests.mapping.synthetic_ifc import split_room_model, vestibule_model

HALL = box(2.1, 2.1, 10, 7)
VESTIBULE = box(0, 2.1, 2.0, 7)


@pytest.fixture(scope="module")
def model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return split_room_model(tmp_path_factory.mktemp("split_room") / "split_room.ifc")


@pytest.fixture(scope="module")
def extracted(model: Path) -> Building:
    return read_building(model)


@pytest.fixture(scope="module")
def checked(extracted: Building) -> Drivability:
    return drivable_building(extracted)


def _dining(building: Building) -> list[Space]:
    return [s for s in building.spaces if s.name.startswith("Dining")]


def test_the_ifc_has_one_dining_space_with_its_centre_in_the_hall(extracted: Building) -> None:
    (dining,) = _dining(extracted)
    assert HALL.contains(box(*dining.center, *dining.center).centroid)


def test_each_piece_with_a_door_is_a_node_named_after_the_room(checked: Drivability) -> None:
    hall, vestibule = _dining(checked.building)
    assert hall.piece_of is None and hall.name == "Dining"
    assert vestibule.name == "Dining (2 of 2)"
    assert vestibule.piece_of == hall.global_id
    assert vestibule.global_id == f"{hall.global_id}#2"
    assert HALL.buffer(1e-6).contains(box(*hall.center, *hall.center))
    assert VESTIBULE.buffer(1e-6).contains(box(*vestibule.center, *vestibule.center))
    assert vestibule.area_m2 < hall.area_m2
    nodes = {n.global_id for n in build_hypergraph(checked.building).nodes}
    assert {hall.global_id, vestibule.global_id} <= nodes


def test_the_pieces_survive_the_model_cache(model: Path, extracted: Building, checked: Drivability) -> None:
    cached_drivable_building(model, extracted)
    again = cached_drivable_building(model, extracted)  # read back from the cache's XML
    assert again.building.spaces == checked.building.spaces
    assert again.warnings == checked.warnings


def test_each_door_joins_the_corridor_to_the_piece_it_opens_into(checked: Drivability) -> None:
    hall, vestibule = _dining(checked.building)
    corridor = next(s.global_id for s in checked.building.spaces if s.name == "Corridor")
    doors = {d.name: set(d.connects) for d in checked.building.doors}
    assert doors == {"D1": {corridor, vestibule.global_id}, "D2": {corridor, hall.global_id}}


def test_a_warning_names_the_split(checked: Drivability) -> None:
    (note,) = [w for w in checked.warnings if "separate pieces" in w]
    assert note.startswith("space Dining [")
    assert "Dining (2 of 2)" in note
    assert not any("removed from the topological map" in w for w in checked.warnings)


def test_the_room_s_name_leads_to_the_hall_and_the_piece_s_name_to_the_vestibule(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["plan", str(model), "--from", "Corridor", "--to", "Dining", "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["rooms"] == ["Corridor", "Dining"]
    assert [e["name"] for e in plan["hyperedges"]] == ["D2"]
    assert main(["plan", str(model), "--from", "Corridor", "--to", "Dining (2 of 2)", "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert [e["name"] for e in plan["hyperedges"]] == ["D1"]


@pytest.mark.parametrize("goal", ["Dining", "Dining (2 of 2)"])
def test_birs_simulate_drives_into_each_piece(
    model: Path, goal: str, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["simulate", str(model), "--from", "Corridor", "--to", goal, "--speed", "max", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["reached"] is True, report["message"]


@pytest.fixture(scope="module")
def vestibule(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return vestibule_model(tmp_path_factory.mktemp("vestibule") / "vestibule.ifc")


def test_the_piece_with_most_doors_does_not_take_the_room_s_node(vestibule: Path) -> None:
    checked = drivable_building(read_building(vestibule))
    hall, piece = _dining(checked.building)
    assert HALL.buffer(1e-6).contains(box(*hall.center, *hall.center))
    names = {s.global_id: s.name for s in checked.building.spaces}
    doors = {d.name: {names[s] for s in d.connects} for d in checked.building.doors}
    assert doors == {
        "D1": {"Corridor", "Dining (2 of 2)"},
        "D3": {"Porch", "Dining (2 of 2)"},
        "D2": {"Terrace", "Dining"},
    }
    assert piece.piece_of == hall.global_id


@pytest.mark.parametrize(
    ("start", "rooms", "doors"),
    [
        ("Terrace", ["Terrace", "Dining"], ["D2"]),
        ("Corridor", ["Corridor", "Dining (2 of 2)"], ["D1"]),  # the largest piece it reaches
    ],
)
def test_a_goal_of_the_room_s_name_reaches_its_largest_reachable_piece(
    vestibule: Path, start: str, rooms: list[str], doors: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["plan", str(vestibule), "--from", start, "--to", "Dining", "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["rooms"] == rooms
    assert [e["name"] for e in plan["hyperedges"]] == doors
    code = main(["simulate", str(vestibule), "--from", start, "--to", "Dining", "--speed", "max", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["reached"] is True, report["message"]


def test_a_hazard_named_by_a_piece_marks_the_whole_room(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    route = ["plan", str(model), "--from", "Corridor", "--to", "Dining", "--json"]
    assert main([*route, "--hazard", "Dining (2 of 2)"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["breakdown"]["w_h"] > 0
