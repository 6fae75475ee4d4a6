"""Issue 12, defect classes 1, 4 and 6 on tiny IFC models: links across floors, lift shafts and
transport elements, duplicate doors and Pset_DoorCommon.IsExternal."""

from __future__ import annotations

from pathlib import Path

import pytest

from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import OUTSIDE, UNKNOWN, Building
from birs_core.bim.xml_db import export_building, import_building
from tests.bim.storeys_ifc import StoreysModel, cafe_model, shaft_model, two_corridors


def by_name(building: Building, name: str) -> str:
    """The GlobalId of the one space called ``name``."""
    (gid,) = [s.global_id for s in building.spaces if s.name == name]
    return gid


def door_named(building: Building, name: str) -> tuple[str, ...]:
    """The spaces the one door called ``name`` joins."""
    (door,) = [d for d in building.doors if d.name == name]
    return door.connects


# -- class 1: links across floors ------------------------------------------------------------


def cafe_over_car_park(tmp_path: Path) -> Building:
    return read_building(cafe_model().write(tmp_path / "cafe.ifc"))


def test_an_exterior_door_over_a_car_park_leads_outside_not_into_the_car_park(tmp_path: Path) -> None:
    building = cafe_over_car_park(tmp_path)
    assert set(door_named(building, "D-street")) == {by_name(building, "Cafe"), OUTSIDE}
    assert set(door_named(building, "D-foyer")) == {by_name(building, "Cafe"), by_name(building, "Foyer")}
    (warning,) = [w for w in building.warnings if "D-street" in w]
    assert "'Parking'" in warning and "-2.70 m" in warning and "OUTSIDE" in warning


def test_no_door_joins_spaces_on_another_floor_than_its_own(tmp_path: Path) -> None:
    building = cafe_over_car_park(tmp_path)
    floors = {s.global_id: s.floor_z for s in building.spaces}
    for door in building.doors:
        assert door.floor_z == pytest.approx(0.0, abs=1e-6)
        for side in door.connects:
            if side not in (OUTSIDE, UNKNOWN):
                assert abs(floors[side] - door.floor_z) < 1.0, door.name


def test_spaces_of_two_floors_filed_under_one_storey_share_no_passage(tmp_path: Path) -> None:
    m = StoreysModel({"Erdgeschoss": 0.0})
    m.space("Halle", "Erdgeschoss", (0.0, 0.0, 5.0, 5.0), 0.0)
    m.space("Halle-2", "Erdgeschoss", (5.0, 0.0, 10.0, 5.0), 0.0)
    m.space("Empore", "Erdgeschoss", (5.0, 5.0, 10.0, 10.0), 3.5)  # a floor up, filed under the ground floor
    building = read_building(m.write(tmp_path / "mezzanine.ifc"))
    halle, halle2, empore = (by_name(building, n) for n in ("Halle", "Halle-2", "Empore"))
    assert [p.spaces for p in building.passages] == [tuple(sorted((halle, halle2)))]
    assert all(empore not in p.spaces for p in building.passages)


# -- class 4: lifts and ramps ----------------------------------------------------------------


def shaft_building(tmp_path: Path, transport: bool = False) -> Building:
    return read_building(shaft_model(transport).write(tmp_path / "shaft.ifc"))


def test_a_space_spanning_storeys_with_doors_on_both_is_a_lift_shaft(tmp_path: Path) -> None:
    building = shaft_building(tmp_path)
    shaft, kg, eg = (by_name(building, n) for n in ("Schacht 1", "Flur KG", "Flur EG"))
    (lift,) = building.verticals
    assert (lift.kind, lift.passable, lift.shaft, lift.ifc_class) == ("lift", True, shaft, "IfcSpace")
    assert lift.spaces == (kg, eg)
    assert [building.storey(s).name for s in lift.storeys] == ["Keller", "Erdgeschoss"]
    doors = {d.global_id: d.name for d in building.doors}
    assert [doors[d] for d in lift.doors] == ["D-KG", "D-EG"]
    assert set(door_named(building, "D-EG")) == {eg, shaft}  # the upper door opens into the shaft


def test_a_transport_element_in_a_shaft_is_the_lift_of_every_storey_the_shaft_serves(tmp_path: Path) -> None:
    building = shaft_building(tmp_path, transport=True)
    (lift,) = building.verticals
    assert (lift.ifc_class, lift.name, lift.kind, lift.shaft) == (
        "IfcTransportElement",
        "Aufzug A",
        "lift",
        by_name(building, "Schacht 1"),
    )
    assert lift.spaces == (by_name(building, "Flur KG"), by_name(building, "Flur EG"))


def test_a_large_space_open_over_two_floors_is_no_lift(tmp_path: Path) -> None:
    m = StoreysModel({"Keller": -3.0, "Erdgeschoss": 0.0})
    m.space("Flur KG", "Keller", (0.0, 0.0, 6.0, 4.0), -3.0)
    m.space("Flur EG", "Erdgeschoss", (0.0, 0.0, 6.0, 4.0), 0.0)
    m.space("Atrium", "Keller", (6.2, -5.0, 14.0, 9.0), -3.0, height=5.8)
    m.door("D-KG", "Keller", (6.1, 2.0), (1.0, 0.0), -3.0)
    m.door("D-EG", "Erdgeschoss", (6.1, 2.0), (1.0, 0.0), 0.0)
    building = read_building(m.write(tmp_path / "atrium.ifc"))
    (void,) = building.verticals
    assert (void.kind, void.passable) == ("void", False)
    assert any("Atrium" in w and "neither a lift nor stairs" in w for w in building.warnings)


def test_a_ramp_joins_the_storeys_it_spans(tmp_path: Path) -> None:
    building = read_building(two_corridors("IfcRamp", "Rampe").write(tmp_path / "ramp.ifc"))
    (ramp,) = building.verticals
    assert (ramp.kind, ramp.passable) == ("ramp", True)
    assert ramp.spaces == (by_name(building, "Flur KG"), by_name(building, "Flur EG"))


def test_lift_fields_survive_the_xml_database_exactly(tmp_path: Path) -> None:
    building = shaft_building(tmp_path, transport=True)
    again = import_building(export_building(building))
    assert again == building
    assert again.verticals[0].doors and again.verticals[0].shaft
    assert all(s.top_z is not None for s in again.spaces) and all(d.floor_z is not None for d in again.doors)


# -- class 6: duplicate doors and IsExternal -------------------------------------------------


def two_rooms(m: StoreysModel) -> None:
    m.space("A", "Erdgeschoss", (0.0, 0.0, 4.0, 4.0), 0.0)
    m.space("B", "Erdgeschoss", (4.2, 0.0, 8.2, 4.0), 0.0)


def test_two_doors_at_one_place_are_merged_into_the_one_standing_alone(tmp_path: Path) -> None:
    m = StoreysModel({"Erdgeschoss": 0.0})
    two_rooms(m)
    curtain = m.ifc.create_entity("IfcCurtainWall", GlobalId="2CurtainWall0000000000", Name="CW")
    m.ifc.create_entity(
        "IfcRelContainedInSpatialStructure",
        GlobalId="2Contained000000000000",
        RelatedElements=[curtain],
        RelatingStructure=m.storeys["Erdgeschoss"],
    )
    inner = m.door("D-in-CW", "Erdgeschoss", (4.1, 2.0), (1.0, 0.0), 0.0)
    m.aggregate(curtain, inner)
    m.door("D-alone", "Erdgeschoss", (4.12, 2.03), (-1.0, 0.0), 0.0)
    m.door("D-other", "Erdgeschoss", (4.1, 3.4), (1.0, 0.0), 0.0, width=0.5)  # a real second door
    building = read_building(m.write(tmp_path / "dup.ifc"))
    assert sorted(d.name for d in building.doors) == ["D-alone", "D-other"]
    (note,) = [w for w in building.warnings if "merged" in w]
    assert "D-alone" in note and "D-in-CW" in note


def test_is_external_keeps_a_side_outside_where_the_space_boundaries_name_another_room(
    tmp_path: Path,
) -> None:
    m = StoreysModel({"Erdgeschoss": 0.0})
    a = m.space("A", "Erdgeschoss", (0.0, 0.0, 4.0, 4.0), 0.0)
    far = m.space("Far", "Erdgeschoss", (20.0, 0.0, 24.0, 4.0), 0.0)
    hinted = m.door("D-ext", "Erdgeschoss", (2.0, -0.1), (0.0, 1.0), 0.0, is_external=True)
    plain = m.door("D-plain", "Erdgeschoss", (-0.1, 2.0), (1.0, 0.0), 0.0)
    for door in (hinted, plain):  # a bogus boundary: the far room
        m.boundary(a, door)
        m.boundary(far, door)
    building = read_building(m.write(tmp_path / "external.ifc"))
    a_id, far_id = by_name(building, "A"), by_name(building, "Far")
    assert set(door_named(building, "D-ext")) == {a_id, OUTSIDE}
    assert set(door_named(building, "D-plain")) == {a_id, far_id}  # without the hint, as before


def test_an_internal_door_with_no_space_on_one_side_leaves_it_unknown(tmp_path: Path) -> None:
    m = StoreysModel({"Erdgeschoss": 0.0})
    m.space("A", "Erdgeschoss", (0.0, 0.0, 4.0, 4.0), 0.0)
    m.door("D-int", "Erdgeschoss", (2.0, -0.1), (0.0, 1.0), 0.0, is_external=False)
    building = read_building(m.write(tmp_path / "internal.ifc"))
    assert set(door_named(building, "D-int")) == {by_name(building, "A"), UNKNOWN}
    assert any("D-int" in w and "UNKNOWN" in w for w in building.warnings)


def test_a_transport_element_spanning_two_floors_without_a_shaft_is_a_lift(tmp_path: Path) -> None:
    m = two_corridors()
    m.element("IfcTransportElement", "Aufzug B", "Keller", (6.2, 1.0, 8.2, 3.0), (-3.0, 2.8), "ELEVATOR")
    building = read_building(m.write(tmp_path / "car.ifc"))
    (lift,) = building.verticals
    assert (lift.kind, lift.shaft) == ("lift", None)
    assert lift.spaces == (by_name(building, "Flur KG"), by_name(building, "Flur EG"))


def test_a_lift_reaching_one_storey_is_reported(tmp_path: Path) -> None:
    m = two_corridors()
    m.element("IfcTransportElement", "Aufzug C", "Keller", (6.2, 1.0, 8.2, 3.0), (-3.0, -0.6), "ELEVATOR")
    building = read_building(m.write(tmp_path / "stub.ifc"))
    assert any("Aufzug C" in w and "joins no storeys" in w for w in building.warnings)


def test_a_stairwell_spanning_storeys_is_the_stair_and_no_lift(tmp_path: Path) -> None:
    m = two_corridors()
    m.space("Treppenhaus", "Keller", (6.2, 0.0, 9.2, 4.0), -3.0, height=5.8)
    m.door("D-KG", "Keller", (6.1, 2.0), (1.0, 0.0), -3.0)
    m.door("D-EG", "Erdgeschoss", (6.1, 2.0), (1.0, 0.0), 0.0)
    m.element("IfcStair", "Treppe", "Keller", (6.5, 0.5, 8.9, 3.5), (-3.0, 0.0))
    building = read_building(m.write(tmp_path / "stairwell.ifc"))
    (stairs,) = building.verticals
    assert (stairs.kind, stairs.passable, stairs.name) == ("stairs", False, "Treppe")
    assert stairs.shaft == by_name(building, "Treppenhaus")
    assert stairs.spaces == (by_name(building, "Flur KG"), by_name(building, "Flur EG"))
