"""The reader on the generated sample building: every fact docs/sample-building.md states."""

from __future__ import annotations

import pytest

from birs_core.bim.model import OUTSIDE, BoundsMethod, DirectionSource
from tests.conftest import sample_building

AREAS = {
    "CORRIDOR OUEST": 65.8,
    "CORRIDOR CENTRAL": 71.7,
    "CORRIDOR VITRE": 69.8,
    "CORRIDOR EST": 279.1,
    "BUREAU 101": 53.8,
    "LABORATOIRE 102": 77.3,
    "SALLE 103": 61.6,
    "BUREAU 104": 28.4,
    "ARCHIVES 105": 18.3,
    "SALLE DE REUNION 106": 106.1,
    "ATELIER 107": 86.5,
    "COULOIR ETAGE": 137.8,  # the first storey
    "BUREAU 201": 137.8,
}
DOORS = {  # name: (centre, {connected display names}, swings into)
    "D-ENTREE": ((0.0, 5.0), {"CORRIDOR OUEST", OUTSIDE}, "CORRIDOR OUEST"),
    "D-101": ((6.5, 13.0), {"CORRIDOR CENTRAL", "BUREAU 101"}, "BUREAU 101"),
    "D-102a": ((15.0, 13.0), {"CORRIDOR CENTRAL", "LABORATOIRE 102"}, "LABORATOIRE 102"),
    "D-102b": ((15.0, 21.0), {"LABORATOIRE 102", "CORRIDOR VITRE"}, "CORRIDOR VITRE"),
    "D-103": ((24.0, 13.0), {"CORRIDOR CENTRAL", "SALLE 103"}, "CORRIDOR CENTRAL"),
    "D-104": ((5.5, 10.0), {"CORRIDOR CENTRAL", "BUREAU 104"}, "BUREAU 104"),
    "D-105": ((5.5, 4.0), {"BUREAU 104", "ARCHIVES 105"}, "ARCHIVES 105"),
    "D-106": ((13.5, 10.0), {"CORRIDOR CENTRAL", "SALLE DE REUNION 106"}, "SALLE DE REUNION 106"),
    "D-107a": ((23.5, 10.0), {"CORRIDOR CENTRAL", "ATELIER 107"}, "ATELIER 107"),
    "D-107b": ((28.0, 5.0), {"ATELIER 107", "CORRIDOR EST"}, "CORRIDOR EST"),
    "D-201": ((34.0, 12.0), {"COULOIR ETAGE", "BUREAU 201"}, "BUREAU 201"),  # the first storey
}
PASSAGES = {
    frozenset({"CORRIDOR OUEST", "CORRIDOR CENTRAL"}),
    frozenset({"CORRIDOR CENTRAL", "CORRIDOR EST"}),
    frozenset({"CORRIDOR OUEST", "CORRIDOR VITRE"}),
    frozenset({"CORRIDOR VITRE", "CORRIDOR EST"}),
}


def _names() -> dict[str, str]:
    names = {s.global_id: s.display_name for s in sample_building().spaces}
    names[OUTSIDE] = OUTSIDE
    return names


def test_spaces_and_areas() -> None:
    building = sample_building()
    assert {s.display_name: round(s.area_m2, 1) for s in building.spaces} == AREAS
    assert not building.warnings
    for space in building.spaces:
        assert space.stored_area_m2 == pytest.approx(space.area_m2, rel=1e-6)
        assert space.bounds_method is BoundsMethod.GEOMETRY  # the sample writes no space boundaries


def test_doors_connect_and_swing_as_drawn() -> None:
    names = _names()
    doors = {d.name: d for d in sample_building().doors}
    assert set(doors) == set(DOORS)
    for name, (center, connects, swings_into) in DOORS.items():
        door = doors[name]
        assert door.center == pytest.approx(center, abs=0.01)
        assert {names[c] for c in door.connects} == connects
        assert names[door.swings_into or ""] == swings_into
        assert door.direction_source is DirectionSource.OPERATION_TYPE
        assert door.width == pytest.approx(1.0 if name == "D-ENTREE" else 0.9)
        assert door.depth == pytest.approx(0.3 if name == "D-ENTREE" else 0.15, abs=0.01)


def test_passages_are_the_four_corridor_junctions() -> None:
    names = _names()
    found = {frozenset(names[i] for i in p.spaces) for p in sample_building().passages}
    assert found == PASSAGES


def test_only_the_corridor_along_the_curtain_wall_is_glass() -> None:
    building = sample_building()
    glass = {s.display_name for s in building.spaces if any(building.wall(w).is_glass for w in s.walls)}
    assert glass == {"CORRIDOR VITRE"}
    (curtain,) = [w for w in building.walls if w.ifc_class == "IfcCurtainWall"]
    assert {"Verre", "Aluminium"} <= set(curtain.materials)


def test_the_site_status_set_is_read() -> None:
    building = sample_building()
    names = _names()
    statuses = {names[gid]: status for gid, status in building.site_status}
    assert set(statuses) == {"SALLE DE REUNION 106"}
    assert statuses["SALLE DE REUNION 106"].last_scan_date.isoformat() == "2026-12-01"  # type: ignore[union-attr]
    assert not statuses["SALLE DE REUNION 106"].hazard


def test_the_first_storey_is_reached_by_a_lift_and_a_ramp_from_corridor_est() -> None:
    building = sample_building()
    names = _names()
    storeys = {s.name: s for s in building.storeys}
    assert {n: s.elevation for n, s in storeys.items()} == {"Rez-de-chaussée": 0.0, "1er étage": 3.0}
    upper = {s.display_name for s in building.spaces_on(storeys["1er étage"].global_id)}
    assert upper == {"COULOIR ETAGE", "BUREAU 201"}
    verticals = {v.name: v for v in building.verticals}
    assert set(verticals) == {"Ascenseur A", "Rampe R"}
    assert [names[s] for s in verticals["Ascenseur A"].spaces] == ["CORRIDOR EST", "COULOIR ETAGE"]
    assert [names[s] for s in verticals["Rampe R"].spaces] == ["CORRIDOR EST", "BUREAU 201"]
    assert {v.kind for v in verticals.values()} == {"lift", "ramp"}
    assert all(v.passable and len(v.storeys) == 2 for v in verticals.values())
