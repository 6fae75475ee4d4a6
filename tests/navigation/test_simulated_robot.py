"""The simulated Jackal as a drive under BIRS's navigator (the pair the robot service steps), without Zenoh: missions run, stop, are replaced; the pose can be set."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

from birs_core.mapping.grid import OccupancyGrid
from birs_core.mapping.rasterize import rasterize_storey
from birs_core.navigation.drive import Drive
from birs_core.navigation.mission import MissionState, RoomMap, label_rooms
from birs_core.navigation.simulation import SimulatedRobot
from tests.conftest import sample_building

# CORRIDOR CENTRAL's centre, then door D-101, then BUREAU 101's centre [m]
TO_BUREAU_101 = np.array([[15.5, 11.5], [6.5, 13.0], [6.5, 17.0]])


@cache
def _maps() -> tuple[OccupancyGrid, RoomMap]:
    building = sample_building()
    grid = rasterize_storey(building, building.storeys[0].global_id)
    spaces = building.spaces
    rooms = label_rooms(
        grid, [s.global_id for s in spaces], [s.display_name for s in spaces], [s.footprint for s in spaces]
    )
    return grid, rooms


class _Pair:
    """A simulated robot and the navigator driving it, stepped one cycle at a time."""

    def __init__(self, seed: int) -> None:
        grid, rooms = _maps()
        rng = np.random.default_rng(seed)
        self.robot = SimulatedRobot(grid, (15.5, 11.5, math.pi), rng)
        self.nav = self.robot.navigator(rng, rooms=rooms)
        self.drive: Drive = self.robot  # the protocol the service drives


def _driver(seed: int = 3) -> _Pair:
    return _Pair(seed)


def _run(driver: _Pair, seconds: float) -> None:
    for _ in range(round(seconds / driver.robot.config.jackal.dt)):
        driver.nav.cycle(driver.robot)
        if driver.nav.executor.done:
            return


def test_a_mission_started_from_the_estimate_arrives_in_the_room() -> None:
    driver = _driver()
    nav = driver.nav
    nav.start(TO_BUREAU_101)
    assert np.allclose(nav.executor.waypoints[0], nav.estimate[:2])
    _run(driver, 120.0)
    assert nav.executor.state == MissionState.ARRIVED
    assert math.hypot(driver.robot.truth[0] - 6.5, driver.robot.truth[1] - 17.0) < 0.5
    assert nav.rooms is not None
    assert nav.rooms.names[nav.room_at(nav.estimate[:2])] == "BUREAU 101"


def test_stop_commands_zero_velocity_on_the_next_step() -> None:
    driver = _driver()
    driver.nav.start(TO_BUREAU_101)
    _run(driver, 3.0)
    assert driver.robot.robot.v > 0.1
    driver.nav.stop()
    driver.drive.stop()
    result = driver.nav.cycle(driver.drive)
    assert (result.v, result.w) == (0.0, 0.0)
    assert driver.nav.executor.state == MissionState.STOPPED
    for _ in range(100):  # 2 s: braking at 4 m/s² from at most 2 m/s takes 0.5 s
        driver.nav.cycle(driver.drive)
    assert driver.robot.robot.v == 0.0


def test_a_new_mission_replaces_the_one_under_way() -> None:
    driver = _driver()
    driver.nav.start(TO_BUREAU_101)
    _run(driver, 3.0)
    driver.nav.start(np.array([[0.0, 0.0], [24.0, 11.5]]))  # back east along the corridor
    assert driver.nav.executor.legs == 1
    _run(driver, 60.0)
    assert driver.nav.executor.state == MissionState.ARRIVED
    assert abs(driver.robot.truth[0] - 24.0) < 0.5


def test_set_pose_restarts_the_filter_around_the_given_pose() -> None:
    driver = _driver()
    driver.nav.set_pose((15.0, 11.0, 0.5), (0.01, 0.01, 0.01))
    assert np.allclose(driver.nav.estimate, (15.0, 11.0, 0.5), atol=0.1)


def test_the_same_seed_gives_the_same_run() -> None:
    a, b = _driver(7), _driver(7)
    for d in (a, b):
        d.nav.start(TO_BUREAU_101)
        _run(d, 4.0)
    assert np.array_equal(a.robot.truth, b.robot.truth)


def test_leg_paths_join_every_waypoint_pair() -> None:
    driver = _driver()
    legs = driver.nav.leg_paths(TO_BUREAU_101)
    assert len(legs) == 2
    assert np.allclose(legs[0][0], TO_BUREAU_101[0], atol=0.05)
    assert np.allclose(legs[-1][-1], TO_BUREAU_101[-1], atol=0.05)


def test_a_start_inside_a_wall_is_refused() -> None:
    grid, _ = _maps()
    from birs_core.navigation.errors import NavigationError

    with pytest.raises(NavigationError, match="inside an obstacle"):
        SimulatedRobot(grid, (0.0, 12.0, 0.0), np.random.default_rng(0))
