"""The mission executor on small synthetic maps, with a perfect pose so that only the cascade is tested."""

from __future__ import annotations

import datetime as dt
from typing import Any

import numpy as np
import pytest
from shapely.geometry import box

from birs_core.bim.model import SpaceStatus
from birs_core.mapping.grid import FREE, OCCUPIED, OccupancyGrid
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.jackal import Jackal
from birs_core.navigation.lidar import LidarConfig, beam_angles, cast, scan_points
from birs_core.navigation.mission import (
    MissionConfig,
    MissionExecutor,
    MissionState,
    RoomVisit,
    label_rooms,
    scanned_status,
)
from birs_core.navigation.world import Obstacle, World, make_world

RES = 0.05  # [m]
GOOD_COV = np.diag([0.01, 0.01, 0.001])  # a converged filter's covariance [m², m², rad²]


def two_gap_grid() -> OccupancyGrid:
    """12 m x 8 m, split at x = 6 by a wall with two 1.5 m gaps (y 1–2.5 and 5.5–7)."""
    h, w = round(8 / RES), round(12 / RES)
    cells = np.full((h, w), FREE, dtype=np.int8)
    cells[:3, :] = cells[-3:, :] = OCCUPIED
    cells[:, :3] = cells[:, -3:] = OCCUPIED
    wall = slice(round(5.9 / RES), round(6.1 / RES))
    cells[:, wall] = OCCUPIED
    cells[round(1.0 / RES) : round(2.5 / RES), wall] = FREE
    cells[round(5.5 / RES) : round(7.0 / RES), wall] = FREE
    return OccupancyGrid("s", "S", RES, (0.0, 0.0), cells, np.zeros((h, w), dtype=bool))


def rooms(grid: OccupancyGrid):  # type: ignore[no-untyped-def]
    return label_rooms(grid, ["W", "E"], ["WEST ROOM", "EAST ROOM"], [box(0, 0, 6, 8), box(6, 0, 12, 8)])


def drive(
    executor: MissionExecutor, world: World, pose: tuple[float, float, float], seconds: float = 60.0
) -> tuple[Jackal, list[MissionState]]:
    """Close the loop with the true pose as the estimate and a noise-free lidar at 10 Hz."""
    robot = Jackal(pose)
    angles = beam_angles(LidarConfig(beams=180))
    states = []
    for k in range(round(seconds * 50)):
        if k % 5 == 0:
            ranges = cast(world.visible, world.resolution, world.origin, robot.pose, angles, 30.0)
            executor.observe(scan_points(robot.pose, angles, ranges, 30.0), robot.pose[:2])
        cmd = executor.step(0.02, robot.pose, GOOD_COV, robot.v)
        states.append(executor.state)
        if executor.done:
            break
        robot.step(cmd.v, cmd.w, 0.02, world)
    return robot, states


def test_a_mission_reports_its_legs_rooms_and_arrival() -> None:
    grid = two_gap_grid()
    executor = MissionExecutor(grid, rooms=rooms(grid))
    assert executor.status().state == MissionState.IDLE
    executor.start([(2.0, 4.0), (6.0, 6.25), (10.0, 4.0)])
    first = executor.status()
    assert (first.state, first.leg, first.legs) == (MissionState.PLANNING, 1, 2)
    robot, states = drive(executor, make_world(grid), (2.0, 4.0, 0.0))
    assert executor.state == MissionState.ARRIVED
    assert robot.collisions == 0
    assert np.hypot(robot.pose[0] - 10.0, robot.pose[1] - 4.0) <= 0.25
    assert MissionState.MOVING in states
    assert [v.name for v in executor.visits] == ["WEST ROOM", "EAST ROOM"]
    west, east = executor.visits
    assert west.entered < west.left == east.entered < east.left == pytest.approx(executor.time)  # type: ignore[operator]
    assert executor.counters.replans == 0


def test_an_unknown_obstacle_on_the_path_makes_the_executor_replan_around_it() -> None:
    grid = two_gap_grid()
    executor = MissionExecutor(grid)
    executor.start([(2.0, 1.75), (10.0, 1.75)])  # straight through the south gap
    executor.step(0.02, np.array([2.0, 1.75, 0.0]), GOOD_COV)
    assert executor.state == MissionState.MOVING
    first = executor.path
    assert first is not None and first[:, 1].max() < 3.0
    pallet = np.column_stack([np.full(31, 6.0), np.linspace(1.0, 2.5, 31)])  # fills the south gap
    marked = executor.observe(pallet, np.array([4.5, 1.75]))
    assert marked > 0
    assert executor.status().state == MissionState.PLANNING
    executor.step(0.02, np.array([2.0, 1.75, 0.0]), GOOD_COV)
    assert executor.status().state == MissionState.MOVING
    second = executor.path
    assert second is not None and second[:, 1].max() > 5.0  # through the north gap now
    assert executor.counters.replans == 1


def test_lidar_hits_on_mapped_walls_are_not_marked() -> None:
    grid = two_gap_grid()
    executor = MissionExecutor(grid)
    executor.start([(2.0, 4.0), (10.0, 4.0)])
    walls = np.array([[0.1, 4.0], [3.0, 7.9], [6.0, 4.0], [6.2, 4.0]])  # on or just off the walls
    assert executor.observe(walls, np.array([3.0, 4.0])) == 0
    too_far = np.array([[9.0, 4.0]])  # free, but beyond obstacle_range of the robot
    assert executor.observe(too_far, np.array([3.0, 4.0])) == 0
    assert not executor.local.any()


def test_a_mission_with_unknown_obstacles_replans_and_arrives_without_collision() -> None:
    grid = two_gap_grid()
    pallet = Obstacle("pallet", (6.0, 1.75), (1.6, 1.2), 0.0)  # blocks the south gap, unknown to the map
    world = make_world(grid, [pallet])
    executor = MissionExecutor(grid)
    executor.start([(2.0, 1.75), (10.0, 1.75)])
    robot, _ = drive(executor, world, (2.0, 1.75, 0.0), seconds=90.0)
    assert executor.state == MissionState.ARRIVED
    assert robot.collisions == 0
    assert executor.counters.replans >= 1


def test_a_fully_blocked_mission_fails_cleanly_after_the_blocked_time() -> None:
    grid = two_gap_grid()
    world = make_world(
        grid,
        [
            Obstacle("lift", (6.0, 1.75), (2.5, 1.2), np.pi / 2),
            Obstacle("lift", (6.0, 6.25), (2.5, 1.2), np.pi / 2),
        ],
    )
    executor = MissionExecutor(grid, config=MissionConfig(max_blocked_time=5.0))
    executor.start([(2.0, 4.0), (10.0, 4.0)])
    robot, states = drive(executor, world, (2.0, 4.0, 0.0), seconds=120.0)
    assert executor.state == MissionState.FAILED
    assert MissionState.BLOCKED in states
    assert "blocked" in executor.message or "replans" in executor.message
    assert robot.collisions == 0


def test_a_lost_estimate_stops_the_robot_turning_in_place_then_resumes() -> None:
    grid = two_gap_grid()
    executor = MissionExecutor(grid)
    executor.start([(2.0, 4.0), (10.0, 4.0)])
    pose = np.array([2.0, 4.0, 0.0])
    executor.step(0.02, pose, GOOD_COV)
    cmd = executor.step(0.02, pose, np.diag([1.0, 1.0, 0.1]))
    assert executor.state == MissionState.BLOCKED and "re-localising" in executor.message
    assert cmd.v == 0.0 and cmd.w == executor.config.relocalise_angular_vel
    cmd = executor.step(0.02, pose, GOOD_COV, mode_weight=0.2)  # recovery spread the particles
    assert executor.status().state == MissionState.BLOCKED
    for _ in range(round(executor.config.settle_time / 0.02) + 1):  # good again: settles, then plans
        cmd = executor.step(0.02, pose, GOOD_COV)
    assert executor.status().state == MissionState.MOVING
    assert executor.counters.relocalisations == 1


def test_the_legs_of_one_storey_are_numbered_within_the_whole_missions_legs_across_storeys() -> None:
    grid = two_gap_grid()
    executor = MissionExecutor(grid, rooms=rooms(grid))
    executor.start([(2.0, 4.0), (6.0, 6.25), (10.0, 4.0)], legs_before=3, legs_after=4)  # legs 4-5 of 9
    first = executor.status()
    assert (first.state, first.leg, first.legs, first.message) == (MissionState.PLANNING, 4, 9, "planning leg 4")
    seen: set[tuple[int, int, str]] = set()
    robot, world = Jackal((2.0, 4.0, 0.0)), make_world(grid)
    for _ in range(60 * 50):
        cmd = executor.step(0.02, robot.pose, GOOD_COV, robot.v)
        status = executor.status()
        if status.state == MissionState.MOVING:
            seen.add((status.leg, status.legs, status.message))
        if executor.done:
            break
        robot.step(cmd.v, cmd.w, 0.02, world)
    assert executor.state == MissionState.ARRIVED
    assert seen == {(4, 9, "leg 4 of 9"), (5, 9, "leg 5 of 9")}
    assert executor.legs == 2 and executor.legs_before == 3  # it drove its own two
    with pytest.raises(NavigationError, match=">= 0"):
        executor.start([(2.0, 4.0), (10.0, 4.0)], legs_before=-1)


def test_stop_ends_the_mission_and_commands_zero() -> None:
    grid = two_gap_grid()
    executor = MissionExecutor(grid, rooms=rooms(grid))
    executor.start([(2.0, 4.0), (10.0, 4.0)])
    executor.step(0.02, np.array([2.0, 4.0, 0.0]), GOOD_COV)
    executor.stop()
    assert executor.done and executor.state == MissionState.STOPPED
    assert executor.step(0.02, np.array([2.0, 4.0, 0.0]), GOOD_COV) == (0.0, 0.0)
    assert executor.visits[-1].left is not None


def _held(executor: MissionExecutor, seconds: float) -> list[MissionState]:
    """Step ``executor`` for ``seconds`` with the robot held where it started (its wheels win nothing)."""
    pose = np.array([2.0, 4.0, 0.0])
    states = []
    for _ in range(round(seconds / 0.02)):
        executor.step(0.02, pose, GOOD_COV)
        states.append(executor.state)
        if executor.done:
            break
    return states


def test_a_held_robot_replans_on_and_on_without_a_progress_limit() -> None:
    executor = MissionExecutor(two_gap_grid())
    executor.start([(2.0, 4.0), (10.0, 4.0)])
    _held(executor, 45.0)
    assert not executor.done and executor.counters.replans >= 3  # one per stuck_time (10 s)


def test_no_progress_for_the_configured_time_fails_the_mission_instead_of_replanning_on() -> None:
    executor = MissionExecutor(two_gap_grid(), config=MissionConfig(max_no_progress_time=30.0))
    executor.start([(2.0, 4.0), (10.0, 4.0)])
    states = _held(executor, 45.0)
    assert executor.state == MissionState.FAILED
    assert executor.message.startswith("no progress for 30 s (8.0 m of the route left)")
    assert 30.0 < executor.time <= 30.1 and len(states) == round(executor.time / 0.02)


def test_a_mission_needs_two_waypoints() -> None:
    executor = MissionExecutor(two_gap_grid())
    with pytest.raises(NavigationError, match="two waypoints"):
        executor.start([(2.0, 4.0)])


def test_a_waypoint_inside_an_inflated_wall_is_moved_to_free_space() -> None:
    grid = two_gap_grid()
    executor = MissionExecutor(grid)
    executor.start([(2.0, 4.0), (0.3, 4.0)])  # 0.15 m from the west wall's face: lethal
    executor.step(0.02, np.array([2.0, 4.0, 0.0]), GOOD_COV)
    assert executor.state == MissionState.MOVING
    assert executor.path is not None and 0.3 < executor.path[-1, 0] < 1.0


def test_label_rooms_marks_each_cell_with_its_room() -> None:
    grid = two_gap_grid()
    labels = rooms(grid).labels
    assert labels[80, 40] == 0 and labels[80, 200] == 1  # (2, 4) m and (10, 4) m
    assert set(np.unique(labels)) == {0, 1}


def test_visited_rooms_get_the_mission_day_as_last_scan_date() -> None:
    day = dt.date(2026, 12, 13)
    before = {
        "W": SpaceStatus(dt.date(2026, 11, 1), hazard=True, hazard_description="dust"),
        "E": SpaceStatus(),
    }
    visits = [RoomVisit("W", "WEST ROOM", 0.0, 12.0), RoomVisit("E", "EAST ROOM", 12.0, 12.5)]
    after = scanned_status(before, visits, day, min_stay=1.0)
    assert after["W"] == SpaceStatus(day, hazard=True, hazard_description="dust")
    assert after["E"].last_scan_date is None  # half a second is no scan
    assert scanned_status(before, visits, day)["E"].last_scan_date == day


@pytest.mark.parametrize(
    "kwargs",
    [{"goal_tolerance": 0.0}, {"waypoint_tolerance": 0.1}, {"min_mode_weight": 2.0}, {"max_no_progress_time": 0.0}],
)
def test_mission_config_rejects_invalid_values(kwargs: dict[str, Any]) -> None:
    with pytest.raises(ValueError, match="MissionConfig"):
        MissionConfig(**kwargs)
