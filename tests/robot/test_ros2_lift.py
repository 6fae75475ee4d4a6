"""A mission across storeys with a ROS 2 robot: ``birs ros2-sim`` + ``birs robot --drive ros2`` ride the lift.

The sample building's robot starts in CORRIDOR EST and is sent over Zenoh to COULOIR ETAGE on
"1er étage". It drives to Ascenseur A and waits (``waiting_lift``); BIRS asks for the ride on
``/birs/lift``; ``birs ros2-sim --lift-delay 2`` plays the people who carry it to the lift exit
upstairs (its ``/birs/truth_storey`` says so); the test plays the supervisor and sends
``cmd/lift_done`` over Zenoh. BIRS then republishes ``/map`` for the new storey, publishes
``/initialpose`` at the exit, restarts AMCL there and arrives. Real rclpy over Fast DDS on a
random ROS domain, loopback only; Zenoh on a free loopback port; processes started and stopped by
pid.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid as GridMsg
from nav_msgs.msg import Odometry
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from birs_core.mapping.map_server import read_map
from birs_core.protocol import messages as msg
from birs_core.robot import ros2_convert as conv
from birs_core.robot.ros2_graph import LATCHED
from tests.conftest import sample_building, sample_path
from tests.gui.processes import free_port
from tests.robot.harness import put, room_centre
from tests.robot.ros2_harness import (
    Peer,
    SimProcess,
    in_domain,
    put_goal_once_driven,
    random_domain,
    robot_on_sim,
)

pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]

RID = "t-ros-lift"
START, GOAL = "CORRIDOR EST", "COULOIR ETAGE"
UPPER = "1er étage"
RIDE = 2.0  # the people's ride in ros2-sim [s of simulated time]


def _storey_id(name: str) -> str:
    return next(s.global_id for s in sample_building().storeys if s.name == name)


@dataclass
class Trip:
    """Everything the mission left behind, recorded once by the fixture; each test checks one part."""

    domain: int
    folder: Path
    goal: tuple[float, float]  # the goal room's centre [m]
    statuses: list[dict[str, Any]]
    events: list[dict[str, Any]]
    lift: list[str]  # /birs/lift, in order
    truth_storey: list[str]
    initial: list[Any]  # /initialpose
    odom: list[Any]
    truth_at_rest: np.ndarray[Any, np.dtype[np.float64]]
    waiting: dict[str, Any]  # the status that first said waiting_lift


@pytest.fixture(scope="module")
def trip(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Trip]:
    folder = tmp_path_factory.mktemp("ros2lift")
    domain = random_domain()
    port = free_port()
    sim = SimProcess(domain, START, folder / "sim.log", "--lift-delay", str(RIDE))
    upper = _storey_id(UPPER)
    with in_domain(domain):
        observer = Peer("birs_test_lift_observer")
        truth = observer.listen(PoseStamped, "/birs/truth", qos_profile_sensor_data)
        odom = observer.listen(Odometry, "/odom", qos_profile_sensor_data)
        truth_storey = observer.listen(String, "/birs/truth_storey", LATCHED)
        lift = observer.listen(String, "/birs/lift", LATCHED)
        initial = observer.listen(PoseWithCovarianceStamped, "/initialpose")
        maps = observer.listen(GridMsg, "/map", LATCHED)
        try:
            with robot_on_sim(sim, truth, port, folder / "site.json", RID, START) as up:
                session, status, events = up.session, up.status, up.events
                status.wait_for(lambda s: s["t"] > 0.0, 60.0)  # it hears its drive
                goal = room_centre(session, RID, GOAL)
                acked = put_goal_once_driven(up.session, up.events, RID, {"v": msg.VERSION, "to": GOAL, "id": "up"})
                assert acked["kind"] == "ack", acked["message"]
                waiting = status.wait_for(lambda s: s["state"] == "waiting_lift", 300.0)
                # the people carry the robot after RIDE seconds; then the supervisor says so
                truth_storey.wait_for(lambda m: m.data == upper, 60.0)
                sent = time.monotonic()
                put(session, RID, "lift_done", {"v": msg.VERSION, "id": "ride"})
                maps.wait_for(lambda m: True, 30.0, 1)  # the new storey's
                print(f"cmd/lift_done -> the new /map: {1000 * (maps.snapshot()[1][0] - sent):.0f} ms")
                status.wait_for(lambda s: s["state"] == "arrived" and s["goal_id"] == "up", 300.0)
                time.sleep(0.5)  # the robot at rest
                at_rest = conv.pose_stamped_from_msg(truth.snapshot()[-1][1])[2]
                lift.wait_for(lambda m: m.data == "", 10.0, 1)  # the request withdrawn
                yield Trip(
                    domain,
                    folder,
                    goal,
                    status.messages,
                    events.messages,
                    [m.data for _, m in lift.snapshot()],
                    [m.data for _, m in truth_storey.snapshot()],
                    [m for _, m in initial.snapshot()],
                    [m for _, m in odom.snapshot()],
                    at_rest,
                    waiting,
                )
        finally:
            observer.close()


def test_the_mission_waits_at_the_lift_changes_storey_on_lift_done_and_arrives_within_half_a_metre(
    trip: Trip,
) -> None:
    kinds = [
        e["kind"] for e in trip.events if e["kind"] in ("waiting_lift", "storey_changed", "arrived", "failed")
    ]
    assert kinds == ["waiting_lift", "storey_changed", "arrived"]
    changed = next(e for e in trip.events if e["kind"] == "storey_changed")
    assert changed["id"] == "ride" and changed["command"] == "lift_done"
    assert changed["message"] == "on 1er étage by lift Ascenseur A"
    arrived = [s for s in trip.statuses if s["state"] == "arrived"][-1]
    assert arrived["storey"] == _storey_id(UPPER) and arrived["current_room"] == GOAL
    x, y, _ = trip.truth_at_rest
    assert math.hypot(x - trip.goal[0], y - trip.goal[1]) < 0.5
    assert trip.truth_storey[-1] == _storey_id(UPPER)  # the simulated robot really is upstairs


def test_birs_asks_for_the_ride_on_ros_and_withdraws_the_request_after_it(trip: Trip) -> None:
    asked = [json.loads(text) for text in trip.lift if text]
    assert asked, "no request on /birs/lift"
    assert asked[0] == trip.waiting["lift"]  # the status's storey change, as JSON
    assert asked[0]["to_storey"] == _storey_id(UPPER) and asked[0]["vertical_name"] == "Ascenseur A"
    assert trip.lift[0] == "" and trip.lift[-1] == ""  # none before the wait, none after it


def test_the_initial_pose_is_published_at_the_lift_exit_in_the_map_frame(trip: Trip) -> None:
    (message,) = trip.initial
    _, frame, pose, cov = conv.pose_cov_from_msg(message)
    leave = trip.waiting["lift"]["leave"]
    assert frame == "map"
    assert math.hypot(pose[0] - leave[0], pose[1] - leave[1]) < 1e-6
    assert np.all(np.diag(cov) > 0.0)


def test_odometry_runs_on_through_the_ride_without_a_jump(trip: Trip) -> None:
    t = np.array([conv.odometry_from_msg(m)[0] for m in trip.odom])
    xy = np.array([conv.odometry_from_msg(m)[1][:2] for m in trip.odom])
    speed = np.linalg.norm(np.diff(xy, axis=0), axis=1) / np.maximum(np.diff(t), 1e-9)
    # the Jackal drives at most 2 m/s: no message pair moves faster, the ride included (best effort may drop some)
    assert xy.shape[0] > 100 and float(speed.max()) < 2.5
    trusted = [e for e in trip.events if "cannot be trusted" in e["message"]]
    assert not trusted


def test_a_late_subscriber_after_the_ride_gets_the_first_storeys_map_equal_to_birs_maps_pgm(
    trip: Trip, tmp_path: Path
) -> None:
    subprocess.run(
        [sys.executable, "-m", "birs_core", "map", str(sample_path()), "--storey", UPPER, "-o", str(tmp_path)],
        check=True, capture_output=True, timeout=300,
    )  # fmt: skip
    (yaml_path,) = [p for p in tmp_path.glob("*.yaml") if not p.stem.endswith("_glass")]
    pgm = read_map(yaml_path)  # as nav2's map_server reads it
    with in_domain(trip.domain):
        late = Peer("birs_test_lift_late")
    try:
        grid_msg = late.listen(GridMsg, "/map", LATCHED).wait_for(lambda m: True, 30.0)
        glass_msg = late.listen(GridMsg, "/birs/glass_map", LATCHED).wait_for(lambda m: True, 30.0)
        rooms_msg = late.listen(MarkerArray, "/birs/rooms", LATCHED).wait_for(lambda m: True, 30.0)
    finally:
        late.close()
    assert grid_msg.header.frame_id == "map" == glass_msg.header.frame_id
    grid = conv.grid_from_msg(grid_msg)
    assert grid.cells.shape == pgm.cells.shape and np.allclose(grid.origin, pgm.origin)
    assert grid.resolution == pytest.approx(pgm.resolution)
    assert np.array_equal(grid.cells, pgm.cells)
    assert np.array_equal(conv.grid_from_msg(glass_msg).cells == 100, pgm.glass)
    labels = [m.text for m in rooms_msg.markers if m.type == Marker.TEXT_VIEW_FACING]
    assert any(text.startswith(GOAL) for text in labels)  # the rooms of the storey the robot is on
    assert not any(text.startswith(START) for text in labels)
