"""Rooms a route only crosses are driven door to door (robot/transit.py), rooms it turns in are not."""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np
from shapely.geometry import Polygon

from birs_core.bim.rooms import resolve_space
from birs_core.navigation.mission import MissionState
from birs_core.robot.config import RobotConfig
from birs_core.robot.lift import storey_legs
from birs_core.robot.service import MissionService
from birs_core.robot.transit import crossed_rooms
from birs_core.topology.site_plan import plan_goal, weigh_site
from birs_core.topology.weights import WeightsConfig
from tests.conftest import sample_building, sample_path

DAY = dt.date(2026, 12, 15)


def _path(start: str, goal: str):  # type: ignore[no-untyped-def]
    building = sample_building()
    site = weigh_site(building, {}, WeightsConfig(), DAY)
    return building, plan_goal(site, resolve_space(building, start), resolve_space(building, goal), DAY).best


def test_the_corridor_between_two_doors_is_crossed_without_its_centre() -> None:
    building, path = _path("SALLE 103", "BUREAU 101")
    names = [r.display_name for r in path.rooms]
    assert names == ["SALLE 103", "CORRIDOR CENTRAL", "BUREAU 101"]
    crossed = crossed_rooms(path, {s.global_id: s.footprint for s in building.spaces})
    assert crossed == {1}
    (leg,) = storey_legs(path, crossed)
    centre = path.rooms[1].center
    assert centre not in leg.waypoints  # SALLE 103's centre, D-103, D-101, BUREAU 101's centre
    assert leg.waypoints == (path.waypoints[0], path.waypoints[1], path.waypoints[3], path.waypoints[4])
    assert storey_legs(path)[0].waypoints == path.waypoints  # asked for nothing crossed: every centre


def test_a_room_whose_doors_see_not_each_other_keeps_its_centre() -> None:
    """An L-shaped corridor: the straight line between its doors would cut through a neighbour."""
    building, path = _path("SALLE 103", "BUREAU 101")
    footprints = {s.global_id: s.footprint for s in building.spaces}
    corridor = path.rooms[1].global_id
    # the corridor as an L: the strip between the two doors carved out, joined round by the south
    footprints[corridor] = Polygon([(2.9, 4.0), (28.1, 4.0), (28.1, 13.0), (20.0, 13.0), (20.0, 8.0),
                                    (10.0, 8.0), (10.0, 13.0), (2.9, 13.0)])  # fmt: skip
    assert crossed_rooms(path, footprints) == frozenset()


def test_the_robot_drives_from_salle_103_to_bureau_101_without_the_corridors_centre(tmp_path: Path) -> None:
    config = RobotConfig(model=sample_path(), site=tmp_path / "site.json", start_room="SALLE 103")
    service = MissionService(config)
    try:
        service.goal({"v": 1, "id": "g", "to": "BUREAU 101"})
        service.cycle()
        waypoints = service._nav.executor.waypoints
        centre = resolve_space(service.building, "CORRIDOR CENTRAL").center
        assert len(waypoints) == 4
        assert np.min(np.hypot(*(waypoints - np.asarray(centre)).T)) > 5.0  # nowhere near the centre
        for _ in range(4000):
            service.cycle()
            if service._nav.executor.state in (MissionState.ARRIVED, MissionState.FAILED):
                break
        assert service._nav.executor.state == MissionState.ARRIVED
    finally:
        service.close()
