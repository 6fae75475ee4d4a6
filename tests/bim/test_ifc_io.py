"""The IFC reader on every shared model: real facts about real exports."""

from __future__ import annotations

from collections import Counter

import pytest
import shapely
from shapely.geometry import Point

from birs_core.bim.model import OUTSIDE, BoundsMethod, Building, DirectionSource
from tests.conftest import SHARED_MODELS, shared_building

# spaces, doors, storeys, as the shared README lists them
COUNTS = {
    "smallhouse_revit2016.ifc": (3, 3, 2),
    "AC20-FZK-Haus.ifc": (7, 5, 2),
    "Duplex_A_20110907.ifc": (21, 14, 4),
    "Ifc4_SampleHouse.ifc": (4, 3, 2),
    "AC22-Space-CurtainWall-01.ifc": (1, 1, 2),
    "AC20-Institute-Var-2.ifc": (82, 77, 5),
    "Office_A_20110811.ifc": (99, 102, 3),
    "xbim_House_broken_door_geometry.ifc": (13, 19, 3),
}
KNOWN_NAMES = {
    "AC20-FZK-Haus.ifc": {"Schlafzimmer", "Bad", "Buero", "Flur", "Wohnen", "Küche", "Galerie"},
    "AC20-Institute-Var-2.ifc": {"Flur EG West", "Seminarraum", "Labor K1", "WC Damen"},
    "Office_A_20110811.ifc": {"CORRIDOR", "OPEN OFFICE", "CONFERENCE RM"},
    "Duplex_A_20110907.ifc": {"Living Room", "Kitchen", "Foyer", "Bedroom 1"},
    "xbim_House_broken_door_geometry.ifc": {"Коридор", "Гараж", "Прихожая"},
    "Ifc4_SampleHouse.ifc": {"Living room", "Bedroom", "Entrance hall"},
}


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_counts_match_the_models(name: str) -> None:
    building = shared_building(name)
    spaces, doors, storeys = COUNTS[name]
    assert (len(building.spaces), len(building.doors), len(building.storeys)) == (spaces, doors, storeys)
    assert building.walls, "every model has walls"


@pytest.mark.parametrize("name", sorted(KNOWN_NAMES))
def test_room_names_in_any_language(name: str) -> None:
    names = {s.display_name for s in shared_building(name).spaces}
    assert KNOWN_NAMES[name] <= names


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_every_space_has_an_inside_centre_and_its_own_area(name: str) -> None:
    for space in shared_building(name).spaces:
        assert space.footprint.is_valid
        assert space.footprint.contains(Point(space.center)), space.display_name
        assert space.area_m2 == pytest.approx(space.footprint.area)
        assert space.walls, f"{space.display_name} has no bounding walls"
        assert space.bounds_method in {BoundsMethod.BOUNDARIES, BoundsMethod.GEOMETRY}


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_areas_match_stored_quantities_or_are_reported(name: str) -> None:
    building = shared_building(name)
    stored = [s for s in building.spaces if s.stored_area_m2 is not None]
    for space in stored:
        assert space.stored_area_m2 is not None
        if abs(space.area_m2 - space.stored_area_m2) > 0.05 * space.stored_area_m2:
            assert any(space.global_id in w and "FloorArea" in w for w in building.warnings)
    matching = [
        s for s in stored if abs(s.area_m2 - (s.stored_area_m2 or 0)) <= 0.05 * (s.stored_area_m2 or 0)
    ]
    # only attic spaces under sloped roofs (NetFloorArea counts the part with headroom) may disagree
    assert len(matching) >= len(stored) - 3


def test_units_are_metres_whatever_the_file_uses() -> None:
    smallhouse = shared_building("smallhouse_revit2016.ifc")  # millimetres
    assert [round(s.elevation, 3) for s in smallhouse.storeys] == [0.0, 4.0]
    assert all(d.width == pytest.approx(0.915, abs=0.01) for d in smallhouse.doors)
    xbim = shared_building("xbim_House_broken_door_geometry.ifc")  # millimetres, no area unit
    assert xbim.storeys[0].elevation == pytest.approx(-0.6)
    for space in xbim.spaces:
        assert space.stored_area_m2 == pytest.approx(space.area_m2, rel=0.05)
    institute = shared_building("AC20-Institute-Var-2.ifc")  # metres
    assert [s.elevation for s in institute.storeys] == pytest.approx([-3.0, 0.0, 3.0, 6.0, 9.0])


def _interior(building: Building) -> list[tuple[str, ...]]:
    return [d.connects for d in building.doors if OUTSIDE not in d.connects]


@pytest.mark.parametrize("name", ["AC20-Institute-Var-2.ifc", "Duplex_A_20110907.ifc", "AC20-FZK-Haus.ifc"])
def test_every_door_joins_two_distinct_spaces_or_the_outside(name: str) -> None:
    building = shared_building(name)
    ids = {s.global_id for s in building.spaces}
    for door in building.doors:
        assert len(door.connects) == 2, door.name
        assert len(set(door.connects)) == 2
        assert set(door.connects) <= ids | {OUTSIDE}


def test_office_doors_connect_except_stalls_inside_one_restroom() -> None:
    building = shared_building("Office_A_20110811.ifc")
    single = [d for d in building.doors if len(d.connects) < 2]
    assert single and all("Toilet Partition" in d.name for d in single)
    assert all(len(set(d.connects)) == 2 for d in building.doors if d not in single)
    # the README: nine doors have no space boundary at all; geometry still connects them
    assert sum(1 for d in building.doors if len(d.connects) == 2) >= 90


def test_doors_swing_into_rooms_off_the_corridors() -> None:
    """Office doors open into the office: checks the placement +Y convention on a real export."""
    building = shared_building("AC20-Institute-Var-2.ifc")
    names = {s.global_id: s.display_name for s in building.spaces}
    into = Counter()
    for door in building.doors:
        if door.swings_into is None or OUTSIDE in door.connects:
            continue
        other = next(c for c in door.connects if c != door.swings_into)
        if names[other].startswith("Flur") != names[door.swings_into].startswith("Flur"):
            into["room" if names[other].startswith("Flur") else "corridor"] += 1
    assert into["room"] >= 20
    assert into["room"] >= 8 * into["corridor"]


def test_direction_sources_are_recorded() -> None:
    fzk = shared_building("AC20-FZK-Haus.ifc")
    by_name = {d.name: d for d in fzk.doors}
    assert by_name["Innentuer-1"].direction_source is DirectionSource.TYPE
    assert by_name["Terrassentuer"].operation_type == "DOUBLE_DOOR_SLIDING"
    assert by_name["Terrassentuer"].swings_into is None  # sliding: no push or pull side
    assert by_name["Terrassentuer"].direction_source is DirectionSource.UNKNOWN
    sample_house = shared_building("Ifc4_SampleHouse.ifc")  # IFC4: operation type on the door
    assert {d.direction_source for d in sample_house.doors} == {DirectionSource.OPERATION_TYPE}


def test_broken_door_geometry_is_reported_and_doors_still_connect() -> None:
    building = shared_building("xbim_House_broken_door_geometry.ifc")
    for door in building.doors:
        assert any(door.global_id in w and "no body geometry" in w for w in building.warnings)
    connected = [d for d in building.doors if len(d.connects) == 2 and OUTSIDE not in d.connects]
    assert len(connected) >= 8


def test_curtain_wall_spaces_are_glass() -> None:
    ac22 = shared_building("AC22-Space-CurtainWall-01.ifc")
    (space,) = ac22.spaces
    glass = [ac22.wall(w) for w in space.walls if ac22.wall(w).is_glass]
    assert glass and glass[0].ifc_class == "IfcCurtainWall"
    house = shared_building("Ifc4_SampleHouse.ifc")
    flagged = {s.display_name for s in house.spaces if any(house.wall(w).is_glass for w in s.walls)}
    assert "Living room" in flagged
    assert not flagged & {"Bedroom", "Entrance hall"}  # brick walls with fiberglass batts are not glass


def test_curtain_walls_carry_their_parts_materials() -> None:
    house = shared_building("Ifc4_SampleHouse.ifc")
    curtain = [w for w in house.walls if w.ifc_class == "IfcCurtainWall"]
    assert len(curtain) == 2
    assert all({"Glass", "Aluminium"} <= set(w.materials) and w.footprint.area > 0 for w in curtain)


def test_layered_wall_materials_are_listed() -> None:
    duplex = shared_building("Duplex_A_20110907.ifc")
    assert max(len(w.materials) for w in duplex.walls) >= 3


def test_passages_join_open_plan_spaces() -> None:
    fzk = shared_building("AC20-FZK-Haus.ifc")
    names = {s.global_id: s.display_name for s in fzk.spaces}
    pairs = {frozenset(names[i] for i in p.spaces) for p in fzk.passages}
    assert frozenset({"Wohnen", "Küche"}) in pairs
    assert all(p.width >= 0.6 for p in fzk.passages)


def test_stairs_join_storeys_and_are_impassable() -> None:
    institute = shared_building("AC20-Institute-Var-2.ifc")
    assert institute.verticals
    for vertical in institute.verticals:
        assert not vertical.passable
        assert len(vertical.storeys) >= 2
    fzk = shared_building("AC20-FZK-Haus.ifc")
    (stair,) = fzk.verticals
    assert [fzk.storey(s).name for s in stair.storeys] == ["Erdgeschoss", "Dachgeschoss"]


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_room_centres_stand_clear_of_walls(name: str) -> None:
    """A waypoint on a wall is unreachable: centres keep 0.3 m from the walls of their floor."""
    building = shared_building(name)
    elevations = {s.global_id: s.elevation for s in building.storeys}
    for space in building.spaces:
        floor = elevations.get(space.storey or "", space.floor_z)
        blocking = [w.footprint for w in building.walls if w.z_min < floor + 1.8 and w.z_max > floor + 0.1]
        clearance = shapely.union_all(blocking).distance(Point(space.center))
        assert clearance >= 0.25, (
            f"{space.display_name} centre {space.center} is {clearance:.2f} m from a wall"
        )


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_doors_sit_in_walls_of_their_own_floor(name: str) -> None:
    """Depths are wall thicknesses, not the walls of the storey above crossing the door's line."""
    for door in shared_building(name).doors:
        assert 0.01 <= door.depth <= 0.7, f"{door.name}: depth {door.depth:.2f} m"


def test_open_edges_under_bulkheads_are_passages() -> None:
    """Office_A's open-plan spaces meet under walls hanging 2.6 m up: the robot drives under them."""
    office = shared_building("Office_A_20110811.ifc")
    assert len(office.passages) >= 8
    names = {s.global_id: s.display_name for s in office.spaces}
    assert any(
        "CORRIDOR" in names[a] and "CORRIDOR" in names[b] for a, b in (p.spaces for p in office.passages)
    )
