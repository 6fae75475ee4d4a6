"""``birs ros2-sim`` and ``birs robot --drive ros2`` on the sample building, over real DDS and real Zenoh.

The module's pair runs on a random ROS domain, discovering on loopback only; the robot serves
Zenoh on a free loopback port. A client Zenoh session sends the goals, as the dashboard does, and
an observer node records what a ROS user would see (``/cmd_vel``, ``/birs/truth``, ``/birs/path``,
``/birs/rooms``). Processes are started and stopped by pid. Tests run in file order; the last one
kills the simulator.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import zenoh

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import OccupancyGrid as GridMsg
from nav_msgs.msg import Path as PathMsg
from rclpy.qos import qos_profile_sensor_data
from visualization_msgs.msg import Marker, MarkerArray

from birs_core.mapping.map_server import read_map
from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from birs_core.robot import ros2_convert as conv
from birs_core.robot.mission_record import missions_path, read_missions
from birs_core.robot.ros2_graph import LATCHED
from tests.conftest import sample_path
from tests.gui.processes import free_port
from tests.robot.harness import (
    START_TIMEOUT,
    Presence,
    client_session,
    put,
    query,
    room_centre,
    running_robot,
)
from tests.robot.harness import Inbox as ZenohInbox
from tests.robot.ros2_harness import (
    Inbox,
    Peer,
    SimProcess,
    in_domain,
    put_goal_once_driven,
    random_domain,
    robot_on_sim,
    ros_env,
    until,
)

pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]

RID = "t-ros"
START = "CORRIDOR CENTRAL"
CYCLE = 1.0 / 20.0  # the ROS 2 drive's control period [s]


@dataclass
class Pair:
    """The simulator, the robot, the Zenoh client and the ROS observer."""

    domain: int
    sim: SimProcess
    robot: Any
    session: zenoh.Session
    observer: Peer
    cmd_vel: Inbox
    truth: Inbox
    path: Inbox
    rooms: Inbox
    poses: Inbox
    status: ZenohInbox
    events: ZenohInbox
    port: int

    def room_center(self, name: str) -> tuple[float, float]:
        return room_centre(self.session, RID, name)

    def moving(self, since: int, timeout: float = 60.0) -> int:
        """Index of the first non-zero ``/cmd_vel`` from ``since`` on."""
        self.cmd_vel.wait_for(lambda m: conv.twist_from_msg(m) != (0.0, 0.0), timeout, since)
        return len(self.cmd_vel)


@pytest.fixture(scope="module")
def pair(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Pair]:
    folder = tmp_path_factory.mktemp("ros2")
    domain = random_domain()
    port = free_port()
    sim = SimProcess(domain, START, folder / "sim.log")
    with in_domain(domain):
        observer = Peer("birs_test_observer")
        cmd_vel = observer.listen(Twist, "/cmd_vel")
        truth = observer.listen(PoseStamped, "/birs/truth", qos_profile_sensor_data)
        path = observer.listen(PathMsg, "/birs/path", LATCHED)
        rooms = observer.listen(MarkerArray, "/birs/rooms", LATCHED)
        poses = observer.listen(PoseWithCovarianceStamped, "/birs/pose")
        try:
            with robot_on_sim(sim, truth, port, folder / "site.json", RID, START) as up:
                _hearing(up.status)
                yield Pair(
                    domain,
                    sim,
                    up.process,
                    up.session,
                    observer,
                    cmd_vel,
                    truth,
                    path,
                    rooms,
                    poses,
                    up.status,
                    up.events,
                    port,
                )
        finally:
            observer.close()


def _hearing(status: ZenohInbox) -> None:
    """Until the robot hears its drive: its clock (the odometry's stamps) runs once discovery is done."""
    status.wait_for(lambda s: s["t"] > 0.0, 60.0)


def _latest_truth(pair: Pair) -> np.ndarray[Any, np.dtype[np.float64]]:
    _, message = pair.truth.snapshot()[-1]
    return conv.pose_stamped_from_msg(message)[2]


def test_a_late_joining_subscriber_gets_the_map_and_its_cells_equal_birs_maps_pgm(
    pair: Pair, tmp_path: Path
) -> None:
    with in_domain(pair.domain):
        late = Peer("birs_test_late")  # joins long after /map was published
    try:
        maps = late.listen(GridMsg, "/map", LATCHED)
        glass = late.listen(GridMsg, "/birs/glass_map", LATCHED)
        grid_msg = maps.wait_for(lambda m: True, 30.0)
        glass_msg = glass.wait_for(lambda m: True, 30.0)
    finally:
        late.close()
    assert grid_msg.header.frame_id == "map"
    grid = conv.grid_from_msg(grid_msg)
    subprocess.run(
        [sys.executable, "-m", "birs_core", "map", str(sample_path()), "-o", str(tmp_path)],
        check=True, capture_output=True, timeout=300,
    )  # fmt: skip
    same = []
    for yaml_path in sorted(tmp_path.glob("*.yaml")):
        if yaml_path.stem.endswith("_glass"):
            continue
        pgm = read_map(yaml_path)  # as nav2's map_server reads the PGM
        if pgm.cells.shape == grid.cells.shape and np.allclose(pgm.origin, grid.origin):
            same.append(pgm)
    assert len(same) == 1, "one storey's map matches the robot's"
    assert set(np.unique(grid.cells).tolist()) <= {0, 100, -1}
    assert np.array_equal(grid.cells, same[0].cells)
    assert grid.resolution == pytest.approx(same[0].resolution)
    glass_cells = conv.grid_from_msg(glass_msg).cells
    assert np.array_equal(glass_cells == 100, same[0].glass)


def test_the_rooms_arrive_as_footprints_and_labels(pair: Pair) -> None:
    markers = pair.rooms.wait_for(lambda m: True, 30.0).markers
    labels = {m.text for m in markers if m.type == Marker.TEXT_VIEW_FACING}
    assert {"CORRIDOR CENTRAL", "CORRIDOR EST", "BUREAU 101"} <= labels
    assert all(m.header.frame_id == "map" for m in markers)


def test_a_zenoh_goal_to_corridor_est_arrives_and_the_truth_is_within_half_a_metre_of_its_centre(
    pair: Pair,
) -> None:
    goal = pair.room_center("CORRIDOR EST")
    since, paths = len(pair.status), len(pair.path)
    acked = put_goal_once_driven(pair.session, pair.events, RID, {"v": msg.VERSION, "to": "CORRIDOR EST", "id": "ros-g1"})
    assert acked["kind"] == "ack", acked["message"]
    pair.status.wait_for(lambda s: s["state"] == "moving" and s["goal_id"] == "ros-g1", 60.0, since)
    route = pair.path.wait_for(lambda m: True, 30.0, paths)
    points = conv.path_from_msg(route)
    assert points.shape[0] >= 2 and math.dist(points[-1], goal) < 0.3  # the A* legs end at the room centre
    pair.status.wait_for(lambda s: s["state"] == "arrived" and s["goal_id"] == "ros-g1", 240.0, since)
    time.sleep(0.5)  # the truth of the robot at rest
    x, y, _ = _latest_truth(pair)
    assert math.hypot(x - goal[0], y - goal[1]) < 0.5
    estimate = pair.poses.snapshot()[-1][1]  # BIRS's own estimate, as RViz shows it
    _, frame, pose, cov = conv.pose_cov_from_msg(estimate)
    assert frame == "map" and math.hypot(pose[0] - x, pose[1] - y) < 0.2 and cov[0, 0] > 0.0


def test_the_mission_driven_over_ros2_is_recorded_in_a_bag_from_the_drives_readings(pair: Pair) -> None:
    """Issue 23: the ROS 2 drive's readings are recorded as the simulated Jackal's are (after the goal above)."""
    from rosbags.rosbag2 import Reader

    pair.events.wait_for(lambda e: e["kind"] == "recorded" and e["id"] == "ros-g1", 30.0)
    missions = missions_path(pair.robot.site)
    record = next(r for r in read_missions(missions).records if r.command_id == "ros-g1")
    assert record.bag is not None and record.bag.closed == "complete" and record.bag.messages > 0
    with Reader(missions.parent / record.bag.path) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts["/scan"] > 0 and counts["/odom"] > counts["/scan"] and counts["/birs/pose"] == counts["/odom"]
    assert [r.name for r in record.bag.rooms] == [s.room.name for s in record.stays]


def test_stop_gives_a_zero_cmd_vel_at_the_next_control_cycle(pair: Pair) -> None:
    since = len(pair.status)
    put(pair.session, RID, "goal", {"v": msg.VERSION, "to": "CORRIDOR CENTRAL", "id": "ros-g2"})
    pair.moving(len(pair.cmd_vel))
    time.sleep(1.0)
    before = len(pair.cmd_vel)
    sent = time.monotonic()
    put(pair.session, RID, "stop", {"v": msg.VERSION, "id": "ros-s1"})
    zero = pair.cmd_vel.wait_for(lambda m: conv.twist_from_msg(m) == (0.0, 0.0), 10.0, before)
    after = pair.cmd_vel.snapshot()[before:]
    index = next(i for i, (_, m) in enumerate(after) if m is zero)
    arrived_at = after[index][0]
    # at 20 Hz, 0.1 s is two cycles: at most the twists of the cycles already under way precede the zero
    assert index <= 2, f"{index} twists after the stop before the zero one"
    print(f"stop -> zero /cmd_vel: {1000 * (arrived_at - sent):.1f} ms ({index} twists in flight)")
    pair.status.wait_for(lambda s: s["state"] == "stopped", 10.0, since)
    time.sleep(1.0)
    later = pair.cmd_vel.snapshot()[before + index + 1 :]
    assert all(conv.twist_from_msg(m) == (0.0, 0.0) for _, m in later)  # and it stays stopped


def test_a_goal_pose_from_a_ros_client_drives_the_robot_to_the_room_holding_it_on_a_dense_path_cleared_at_the_end(
    pair: Pair,
) -> None:
    with in_domain(pair.domain):
        rviz = Peer("birs_test_rviz_goal")  # an independent rclpy client, as RViz's "2D Goal Pose" tool
    try:
        goal_pose = rviz.publisher(PoseStamped, "/goal_pose")
        waypoints = rviz.listen(PathMsg, "/birs/waypoints", LATCHED)
        rviz.wait_matched("/goal_pose")
        x, y = pair.room_center("SALLE 103")
        since, paths = len(pair.status), len(pair.path)
        goal_pose.publish(conv.pose_stamped_msg(0.0, (x + 1.0, y - 0.5, 0.0)))  # inside the room, off its centre
        moving = pair.status.wait_for(lambda s: s["state"] == "moving" and s["goal"] == "SALLE 103", 60.0, since)
        goal_id = moving["goal_id"]
        assert str(goal_id).startswith("ros2:/goal_pose#")
        route = conv.path_from_msg(pair.path.wait_for(lambda m: len(m.poses) > 0, 30.0, paths))
        assert float(np.hypot(*np.diff(route, axis=0).T).max()) <= 0.1 + 1e-9  # the dense route driven
        assert math.dist(route[-1], (x, y)) < 0.3
        pair.status.wait_for(lambda s: s["state"] == "arrived" and s["goal_id"] == goal_id, 240.0, since)
        time.sleep(0.5)
        tx, ty, _ = _latest_truth(pair)
        assert math.hypot(tx - x, ty - y) < 0.5  # the robot stands at the room's centre
        pair.path.wait_for(lambda m: not m.poses, 10.0, paths)  # cleared at the end
        until(lambda: len(waypoints) and not waypoints.snapshot()[-1][1].poses, 10.0, "/birs/waypoints cleared")
        time.sleep(0.5)
        assert not pair.path.snapshot()[-1][1].poses
    finally:
        rviz.close()


def test_a_second_cmd_vel_publisher_of_zero_twists_is_a_warning_and_stops_the_mission(pair: Pair) -> None:
    since = len(pair.events)
    put(pair.session, RID, "goal", {"v": msg.VERSION, "to": "BUREAU 101", "id": "ros-rogue"})
    pair.status.wait_for(lambda s: s["state"] == "moving" and s["goal_id"] == "ros-rogue", 60.0)
    with in_domain(pair.domain):
        rogue = Peer("birs_test_rogue")  # zero twists at 20 Hz: it used to stall a mission for 90 s unsaid
    try:
        zero = rogue.publisher(Twist, "/cmd_vel")
        timer = rogue.node.create_timer(0.05, lambda: zero.publish(Twist()))
        warned = pair.events.wait_for(lambda e: e["kind"] == "warning", 15.0, since)
        assert "another node publishes on /cmd_vel (/birs_test_rogue)" in warned["message"]
        failed = pair.events.wait_for(lambda e: e["kind"] == "failed" and e["id"] == "ros-rogue", 15.0, since)
        assert "/cmd_vel (/birs_test_rogue): robot stopped" in failed["message"]
        refused_at = len(pair.events)
        put(pair.session, RID, "goal", {"v": msg.VERSION, "to": "BUREAU 101", "id": "ros-rogue-2"})
        refused = pair.events.wait_for(lambda e: e["id"] == "ros-rogue-2", 15.0, refused_at)
        assert refused["kind"] == "error" and "another node publishes on /cmd_vel" in refused["message"]
        rogue.node.destroy_timer(timer)
    finally:
        rogue.close()
    time.sleep(2.0)  # the rogue's endpoint leaves the graph
    again = len(pair.status)
    put(pair.session, RID, "goal", {"v": msg.VERSION, "to": "CORRIDOR CENTRAL", "id": "ros-after-rogue"})
    pair.status.wait_for(lambda s: s["goal_id"] == "ros-after-rogue" and s["state"] == "moving", 60.0, again)
    put(pair.session, RID, "stop", {"v": msg.VERSION, "id": "ros-after-rogue-stop"})  # the next test wants it still
    pair.status.wait_for(lambda s: s["state"] == "stopped", 15.0, again)


def test_two_pairs_on_different_domains_do_not_see_each_other(pair: Pair, tmp_path: Path) -> None:
    other_domain = random_domain()
    while other_domain == pair.domain:
        other_domain = random_domain()
    other_sim = SimProcess(other_domain, "BUREAU 101", tmp_path / "sim-b.log")
    port = free_port()
    with in_domain(other_domain):
        watcher = Peer("birs_test_watcher_b")
    try:
        truth_b = watcher.listen(PoseStamped, "/birs/truth", qos_profile_sensor_data)
        other_sim.start()
        truth_b.wait_for(lambda m: True, START_TIMEOUT)
        with client_session(port) as session:
            presence = Presence(session)
            events_b = ZenohInbox(session, keys.events("t-ros-b"), msg.Event)
            status_b = ZenohInbox(session, keys.status("t-ros-b"), msg.Status)
            extra = ("--drive", "ros2", "--start", "BUREAU 101")
            env = ros_env(other_domain)
            saved = dict(os.environ)
            os.environ.update(env)
            try:
                robot_b = running_robot(session, presence, "t-ros-b", port, tmp_path / "site-b.json", *extra)
                with robot_b:
                    os.environ.clear()
                    os.environ.update(saved)
                    _hearing(status_b)
                    acked = put_goal_once_driven(
                        session, events_b, "t-ros-b", {"v": msg.VERSION, "to": "SALLE 103", "id": "b1"}
                    )
                    assert acked["kind"] == "ack", acked["message"]
                    status_b.wait_for(lambda s: s["state"] == "moving", 60.0)
                    time.sleep(3.0)
                    # each domain has one robot: neither sees the other's odometry as a second publisher
                    assert pair.observer.node.count_publishers("/odom") == 1
                    assert watcher.node.count_publishers("/odom") == 1
                    recent_a = np.array(
                        [conv.pose_stamped_from_msg(m)[2][:2] for _, m in pair.truth.snapshot()[-100:]]
                    )
                    assert float(np.ptp(recent_a, axis=0).max()) < 0.01  # A stood still while B drove
                    moved_b = [conv.pose_stamped_from_msg(m)[2][:2] for _, m in truth_b.snapshot()]
                    assert np.linalg.norm(moved_b[-1] - moved_b[0]) > 0.2  # B drove
                    faults = [
                        e for e in pair.events.messages + events_b.messages if "publishers" in e["message"]
                    ]
                    assert not faults
                    put(session, "t-ros-b", "stop", {"v": msg.VERSION, "id": "b2"})
            finally:
                os.environ.clear()
                os.environ.update(saved)
    finally:
        other_sim.stop()
        watcher.close()


def test_killing_ros2_sim_mid_mission_fails_it_naming_the_topic_and_the_robot_stays_up(pair: Pair) -> None:
    since_events = len(pair.events)
    put(pair.session, RID, "goal", {"v": msg.VERSION, "to": "CORRIDOR OUEST", "id": "ros-g3"})
    pair.moving(len(pair.cmd_vel))
    time.sleep(1.0)
    killed = time.monotonic()
    pair.sim.kill()
    failed = pair.events.wait_for(lambda e: e["kind"] == "failed" and e["id"] == "ros-g3", 15.0, since_events)
    delay = time.monotonic() - killed
    assert "silent" in failed["message"] and ("/odom" in failed["message"] or "/scan" in failed["message"])
    print(f"simulator killed -> mission failed: {1000 * delay:.0f} ms ({failed['message']})")
    assert pair.robot.proc.poll() is None  # the robot process stays up
    reply = query(pair.session, keys.building(RID))
    assert reply.ok is not None
    # the last word to the wheels was stop: the zero twist goes out with the failure, over DDS while
    # the event comes over Zenoh, so on a busy machine it may reach this subscriber a little later
    deadline = time.monotonic() + 5.0
    while conv.twist_from_msg(pair.cmd_vel.snapshot()[-1][1]) != (0.0, 0.0) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert conv.twist_from_msg(pair.cmd_vel.snapshot()[-1][1]) == (0.0, 0.0)
