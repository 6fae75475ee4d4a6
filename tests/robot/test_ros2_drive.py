"""The ROS 2 drive against a peer node over real DDS: good data reaches the loop, bad data is handled as a driver stack would.

One random ROS domain for the module, on loopback only. The drive's wall clock is a counter the
tests move, so silences are tested without waiting for them.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from geometry_msgs.msg import PoseWithCovarianceStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from birs_core.navigation.drive import ExternalPose, Readings
from birs_core.navigation.mission import MissionState
from birs_core.navigation.navigator import Navigator
from birs_core.navigation.simulation import SimulationConfig
from birs_core.protocol import messages as msg
from birs_core.robot import ros2_convert as conv
from birs_core.robot.config import RobotConfig, Ros2Config
from birs_core.robot.drive_site import DriveSite
from birs_core.robot.ros2_cmd_vel import DISCOVERY_GRACE
from birs_core.robot.ros2_drive import Ros2Drive, open_ros2_drive
from birs_core.robot.ros2_session import RosSession
from birs_core.robot.service import MissionService
from tests.navigation.test_simulated_robot import TO_BUREAU_101, _maps
from tests.robot.ros2_harness import Inbox, Peer, in_domain, random_domain, until

pytestmark = pytest.mark.timeout(120)

INC = math.radians(1.0)  # one beam per degree
TIMEOUT = 20.0


class FakeWall:
    """A wall clock the test moves [s]."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


@dataclass
class Rig:
    """A drive under test and the peer playing the robot's driver stack."""

    drive: Ros2Drive
    peer: Peer
    wall: FakeWall
    cmd: Inbox
    session: RosSession
    topics: tuple[str, str, str]  # scan, odom, cmd_vel
    said: list[tuple[str, str]] = field(default_factory=list)  # the drive's events: (kind, message)

    def odom(self, t: float, x: float, y: float = 0.0, yaw: float = 0.0, v: float = 0.0) -> None:
        self.peer.pubs[self.topics[1]].publish(conv.odometry_msg(t, (x, y, yaw), v, 0.0))

    def scan(self, t: float, ranges: list[float], frame: str = "base_laser", angle_min: float = 0.0) -> None:
        self.peer.pubs[self.topics[0]].publish(conv.laserscan_msg(t, frame, ranges, angle_min, INC, 0.1, 30.0))


@pytest.fixture(scope="module")
def domain() -> Iterator[int]:
    d = random_domain()
    with in_domain(d):
        yield d


@contextmanager
def _rig(config: Ros2Config, name: str) -> Iterator[Rig]:
    wall = FakeWall()
    said: list[tuple[str, str]] = []
    session = RosSession(f"birs_test_{name}", config.namespace.strip("/"))
    drive = Ros2Drive(session, config, wall=wall, announce=lambda kind, text: said.append((kind, text)))
    peer = Peer(f"peer_{name}")
    scan, odom, cmd = (config.topic(config.scan_topic), config.topic(config.odom_topic), config.topic(config.cmd_vel_topic))
    peer.publisher(LaserScan, scan)
    peer.publisher(Odometry, odom)
    if config.localisation == "external":
        peer.publisher(PoseWithCovarianceStamped, config.topic(config.amcl_pose_topic))
    inbox = peer.listen(TwistStamped if config.cmd_vel_stamped else Twist, cmd)
    fed = set(peer.pubs)  # the topics the peer publishes
    peer.wait_matched(scan)
    peer.wait_matched(odom)
    until(lambda: session.node.count_subscribers(cmd) >= 1, TIMEOUT, "the peer subscribes /cmd_vel")
    _wait_subscriptions_matched(session, fed)
    try:
        yield Rig(drive, peer, wall, inbox, session, (scan, odom, cmd), said)
    finally:
        peer.close()
        session.close()


def _wait_subscriptions_matched(session: RosSession, topics: set[str]) -> None:
    """Until the drive's subscriptions to ``topics`` see a publisher each.

    The peer's publisher matching the subscription is half of discovery: a best-effort sample
    (sensor data QoS) sent before the subscription has matched the publisher is lost for good.
    """
    until(
        lambda: all(sub.get_publisher_count() >= 1 for sub in session.node.subscriptions if sub.topic_name in topics),
        TIMEOUT,
        "the drive's subscriptions match the peer's publishers",
    )


@pytest.fixture
def rig(domain: int, request: pytest.FixtureRequest) -> Iterator[Rig]:
    with _rig(Ros2Config(), request.node.name[5:40].replace("[", "_").replace("]", "")) as r:
        yield r


def _next_scan(rig: Rig) -> Readings:
    """Read until a scan comes (the peer's messages travel on another thread)."""
    found: list[Readings] = []

    def got() -> bool:
        r = rig.drive.read()
        if r.scan is not None:
            found.append(r)
        return bool(found)

    until(got, TIMEOUT, "a scan reaches the drive")
    return found[0]


def _settle(rig: Rig, t: float, x: float) -> None:
    """Odometry at ``t``, then wait until the drive has it."""
    rig.odom(t, x)
    until(lambda: rig.drive.read().t == pytest.approx(t), TIMEOUT, f"odometry at {t} s reaches the drive")


def test_a_good_scan_and_odometry_reach_the_loop_and_wake_it(domain: int) -> None:
    woke: list[bool] = []
    session = RosSession("birs_test_wake")
    drive = Ros2Drive(session, Ros2Config(), wake=lambda: woke.append(True))
    peer = Peer("peer_wake")
    try:
        peer.publisher(LaserScan, "/scan")
        peer.publisher(Odometry, "/odom")
        peer.wait_matched("/scan")
        peer.wait_matched("/odom")
        _wait_subscriptions_matched(session, {"/scan", "/odom"})
        peer.pubs["/odom"].publish(conv.odometry_msg(5.0, (2.0, 1.0, 0.5), 0.3, 0.0))
        until(lambda: drive.read().t == 5.0, TIMEOUT, "odometry")
        peer.pubs["/scan"].publish(conv.laserscan_msg(5.0, "base_laser", [1.0, 2.0, 3.0], 0.0, INC, 0.1, 30.0))
        until(lambda: woke, TIMEOUT, "the scan wakes the loop")
        readings = drive.read()
        assert readings.scan is not None
        assert readings.scan.ranges.tolist() == [1.0, 2.0, 3.0]
        assert np.allclose(readings.scan.angles, [0.0, INC, 2 * INC])
        assert np.allclose(readings.odometry, 0.0)  # the first odometry is the reported frame's origin
        assert readings.speed == pytest.approx(0.3)
        assert drive.read().scan is None  # each scan is handed over once
    finally:
        peer.close()
        session.close()


def test_nan_inf_and_out_of_range_beams_become_no_returns(rig: Rig) -> None:
    _settle(rig, 1.0, 0.0)
    rig.scan(1.0, [1.0, float("nan"), float("inf"), 0.01, 50.0, float("-inf"), 2.0])
    readings = _next_scan(rig)
    assert readings.scan is not None
    assert readings.scan.ranges.tolist() == [1.0, math.inf, math.inf, math.inf, math.inf, math.inf, 2.0]
    assert rig.drive.filtered_beams == 5
    assert not rig.drive.rejected


def test_a_scan_with_another_beam_count_is_refused_with_a_logged_reason(
    rig: Rig, caplog: pytest.LogCaptureFixture
) -> None:
    _settle(rig, 1.0, 0.0)
    rig.scan(1.0, [1.0] * 6)
    _next_scan(rig)
    with caplog.at_level(logging.WARNING, logger="birs.ros2"):
        rig.scan(1.1, [1.0] * 5)
        until(lambda: rig.drive.rejected["scan beams"] == 1, TIMEOUT, "the short scan is refused")
        bad = conv.laserscan_msg(1.2, "base_laser", [1.0] * 6, 0.0, INC, 0.1, 30.0)
        bad.angle_max = 40 * INC  # the angles claim 41 beams
        rig.peer.pubs[rig.topics[0]].publish(bad)
        until(lambda: rig.drive.rejected["scan beams"] == 2, TIMEOUT, "the inconsistent scan is refused")
    assert rig.drive.read().scan is None
    assert "5 beams, the first scan had 6" in caplog.text
    assert "angle_min/max/increment give 41 beams" in caplog.text


def test_a_scan_in_another_frame_than_the_one_configured_is_refused(domain: int) -> None:
    with _rig(Ros2Config(laser_frame="front_laser"), "frame") as rig:
        _settle(rig, 1.0, 0.0)
        rig.scan(1.0, [1.0, 2.0], frame="rear_laser")
        until(lambda: rig.drive.rejected["scan frame"] == 1, TIMEOUT, "the scan is refused")
        rig.scan(1.1, [1.0, 2.0], frame="front_laser")
        assert _next_scan(rig).scan is not None


def test_messages_out_of_order_are_dropped(rig: Rig) -> None:
    _settle(rig, 2.0, 0.0)
    rig.odom(1.5, 0.1)
    until(lambda: rig.drive.rejected["odom order"] == 1, TIMEOUT, "the older odometry is dropped")
    assert rig.drive.read().t == 2.0
    rig.scan(2.0, [1.0])
    _next_scan(rig)
    rig.scan(1.9, [1.0])
    until(lambda: rig.drive.rejected["scan order"] == 1, TIMEOUT, "the older scan is dropped")
    assert rig.drive.read().scan is None


def test_a_scan_late_behind_the_odometry_is_dropped(rig: Rig) -> None:
    _settle(rig, 10.0, 0.0)
    rig.scan(9.0, [1.0, 2.0])  # 1 s behind the odometry: more than the 0.5 s timeout
    until(lambda: rig.drive.rejected["scan late"] == 1, TIMEOUT, "the late scan is dropped")
    rig.scan(9.8, [1.0, 2.0])
    assert _next_scan(rig).scan is not None


def test_an_odometry_jump_of_metres_is_refused_and_three_mean_a_reset_that_fails_the_mission(rig: Rig) -> None:
    _settle(rig, 1.0, 3.0)
    rig.scan(1.0, [1.0])
    _next_scan(rig)  # both topics heard from: no fault but the jumps' own
    rig.odom(1.02, 3.01)
    until(lambda: rig.drive.read().t == 1.02, TIMEOUT, "a small step is taken")
    rig.odom(1.04, 8.0)  # 5 m in 20 ms
    until(lambda: rig.drive.rejected["odom jump"] == 1, TIMEOUT, "the jump is refused")
    readings = rig.drive.read()
    assert readings.odometry[0] == pytest.approx(0.01) and not readings.fault
    rig.odom(1.06, 8.01)
    rig.odom(1.08, 8.02)
    until(lambda: rig.drive.rejected["odom jump"] == 3, TIMEOUT, "three jumps")
    readings = rig.drive.read()
    assert "jumped" in readings.fault and "/odom" in readings.fault
    assert readings.odometry[0] == pytest.approx(0.01)  # carried on from the last good pose
    assert not rig.drive.read().fault  # a reset fails one mission; the new reference is trusted
    rig.odom(1.10, 8.12)
    until(lambda: rig.drive.read().odometry[0] == pytest.approx(0.11), TIMEOUT, "motion after the reset")


def test_a_silent_topic_stops_the_robot_with_a_fault_naming_it(rig: Rig) -> None:
    _settle(rig, 1.0, 0.0)
    rig.scan(1.0, [1.0])
    _next_scan(rig)
    assert not rig.drive.read().fault
    rig.wall.now += 0.4
    assert not rig.drive.read().fault
    rig.odom(1.4, 0.0)
    until(lambda: rig.drive.read().t == 1.4, TIMEOUT, "fresh odometry")
    rig.wall.now += 0.2  # the scan is now 0.6 s old, the odometry 0.2 s
    fault = rig.drive.read().fault
    assert fault.startswith("/scan silent for 0.60 s") and "robot stopped" in fault


def test_a_drive_fault_fails_the_mission_and_commands_zero() -> None:
    grid, rooms = _maps()
    nav = Navigator(grid, (15.5, 11.5, math.pi), np.random.default_rng(0), rooms=rooms)
    nav.start(TO_BUREAU_101)
    still = Readings(t=0.0, odometry=np.zeros(3), speed=0.0)
    nav.step(still)
    result = nav.step(Readings(t=0.05, odometry=np.zeros(3), speed=0.0, fault="/odom silent for 0.6 s"))
    assert nav.executor.state == MissionState.FAILED
    assert nav.executor.message == "/odom silent for 0.6 s"
    assert (result.v, result.w) == (0.0, 0.0)


def test_external_localisation_drives_on_the_robots_estimate_carried_by_the_odometry() -> None:
    grid, rooms = _maps()
    config = dataclasses.replace(SimulationConfig().navigator, localisation="external")
    nav = Navigator(grid, (15.5, 11.5, math.pi), np.random.default_rng(0), rooms=rooms, config=config)
    cov = np.diag([0.01, 0.01, 0.001])
    pose = ExternalPose(0.0, np.array([10.0, 11.5, 0.0]), cov, np.zeros(3))
    nav.step(Readings(t=0.0, odometry=np.zeros(3), speed=0.0, pose=pose))
    assert np.allclose(nav.estimate, (10.0, 11.5, 0.0))
    nav.step(Readings(t=0.1, odometry=np.array([0.5, 0.0, 0.0]), speed=0.5))  # no new estimate: odometry carries it
    assert np.allclose(nav.estimate, (10.5, 11.5, 0.0))
    assert np.allclose(nav.covariance, cov)


def test_two_robots_publishing_odometry_on_one_domain_is_a_fault(rig: Rig) -> None:
    _settle(rig, 1.0, 0.0)
    other = Peer("peer_second_robot")
    try:
        other.publisher(Odometry, rig.topics[1])
        other.wait_matched(rig.topics[1])

        def fault() -> str:
            rig.wall.now += 1.0  # past the graph check's period
            message = rig.drive.read().fault
            return message if "publishers" in message else ""

        message = until(fault, TIMEOUT, "the second publisher is seen")
        assert message.startswith("2 publishers on /odom") and "ROS_DOMAIN_ID" in message
    finally:
        other.close()


def test_stop_publishes_a_zero_twist_and_an_idle_drive_publishes_nothing(rig: Rig) -> None:
    rig.drive.command(0.5, 0.2)
    first = rig.cmd.wait_for(lambda m: True, TIMEOUT)
    assert conv.twist_from_msg(first) == pytest.approx((0.5, 0.2))
    rig.drive.stop()
    rig.cmd.wait_for(lambda m: conv.twist_from_msg(m) == (0.0, 0.0), TIMEOUT, since=1)
    published = rig.drive.published
    for _ in range(10):
        rig.drive.command(0.0, 0.0)
    assert rig.drive.published == published  # an idle robot is left to its joystick
    rig.drive.command(0.3, 0.0)
    rig.drive.command(0.0, 0.0)  # the motion ends: one zero twist
    assert rig.drive.published == published + 2
    rig.drive.close()  # on exit, a last zero twist
    assert rig.drive.published == published + 3
    until(lambda: len(rig.cmd) >= 5, TIMEOUT, "every twist arrives")
    assert [conv.twist_from_msg(m) for _, m in rig.cmd.snapshot()] == [
        pytest.approx((0.5, 0.2)),
        (0.0, 0.0),
        pytest.approx((0.3, 0.0)),
        (0.0, 0.0),
        (0.0, 0.0),
    ]


def test_twist_stamped_carries_the_stamp_of_the_scan_it_was_computed_from(domain: int) -> None:
    with _rig(Ros2Config(cmd_vel_stamped=True), "stamped") as rig:
        _settle(rig, 3.0, 0.0)
        rig.scan(3.25, [1.0])
        _next_scan(rig)
        rig.drive.command(0.4, 0.0)
        message = rig.cmd.wait_for(lambda m: True, TIMEOUT)
        assert isinstance(message, TwistStamped)
        assert conv.seconds(message.header.stamp) == pytest.approx(3.25)
        assert message.header.frame_id == "base_link"


def test_a_namespace_puts_every_topic_under_it(domain: int) -> None:
    with _rig(Ros2Config(namespace="robot1"), "ns") as rig:
        assert rig.topics == ("/robot1/scan", "/robot1/odom", "/robot1/cmd_vel")
        _settle(rig, 1.0, 0.0)
        rig.scan(1.0, [1.0])
        assert _next_scan(rig).scan is not None


def test_the_laser_mount_puts_the_beams_in_the_base_frame(domain: int) -> None:
    with _rig(Ros2Config(laser_mount=(0.5, 0.0, math.pi)), "mount") as rig:
        _settle(rig, 1.0, 0.0)
        rig.scan(1.0, [1.0, 2.0], angle_min=0.0)  # a laser facing backwards, 0.5 m ahead of the centre
        readings = _next_scan(rig)
        assert readings.scan is not None
        # 1 m ahead of a laser that faces backwards from 0.5 m ahead of the centre: 0.5 m behind the centre
        assert readings.scan.ranges[0] == pytest.approx(0.5)
        assert abs(abs(readings.scan.angles[0]) - math.pi) < 1e-9


def test_external_localisation_takes_the_robots_own_pose_in_the_map_frame_only(domain: int) -> None:
    with _rig(Ros2Config(localisation="external"), "external") as rig:
        _settle(rig, 1.0, 0.0)
        pub = rig.peer.pubs["/amcl_pose"]
        rig.peer.wait_matched("/amcl_pose")
        pub.publish(conv.pose_cov_msg(1.0, (4.0, 5.0, 0.3), np.diag([0.01, 0.01, 0.001]), frame="odom"))
        until(lambda: rig.drive.rejected["pose frame"] == 1, TIMEOUT, "a pose in the odom frame is refused")
        pub.publish(conv.pose_cov_msg(1.0, (4.0, 5.0, 0.3), np.diag([0.01, 0.01, 0.001])))
        found: list[Readings] = []

        def got() -> bool:
            r = rig.drive.read()
            if r.pose is not None:
                found.append(r)
            return bool(found)

        until(got, TIMEOUT, "the robot's pose reaches the drive")
        pose = found[0].pose
        assert pose is not None and np.allclose(pose.pose, (4.0, 5.0, 0.3))
        assert pose.covariance[0, 0] == pytest.approx(0.01)


def _tick(rig: Rig) -> Readings:
    """Read the drive a second later: past its next graph check."""
    rig.wall.now += 1.0
    return rig.drive.read()


def _fault_naming(rig: Rig, fragment: str) -> str:
    """Read the drive, a graph check each time, until its fault contains ``fragment``."""

    def fault() -> str:
        message = _tick(rig).fault
        return message if fragment in message else ""

    return str(until(fault, TIMEOUT, f"a fault naming {fragment!r}"))


def test_another_publisher_on_cmd_vel_is_a_warning_and_by_default_stops_the_robot(rig: Rig) -> None:
    _settle(rig, 1.0, 0.0)
    assert rig.drive.refusal() == ""  # the peer, the robot's base, takes BIRS's Twist
    joystick = Peer("peer_joystick")
    try:
        joystick.publisher(Twist, rig.topics[2])  # zero twists at 20 Hz, or a joystick: it fights BIRS
        fault = _fault_naming(rig, "another node publishes on /cmd_vel")
        assert fault == "another node publishes on /cmd_vel (/peer_joystick): robot stopped"
        for _ in range(3):
            assert _tick(rig).fault == fault  # for as long as it publishes
        warnings = [text for kind, text in rig.said if kind == "warning"]
        assert len(warnings) == 1 and "(/peer_joystick)" in warnings[0] and "robot stopped" in warnings[0]
        assert rig.drive.refusal() == fault  # no mission starts meanwhile
    finally:
        joystick.close()
    until(lambda: "another" not in _tick(rig).fault, TIMEOUT, "the fault ends when the other publisher leaves")
    assert rig.drive.refusal() == ""


def test_with_cmd_vel_others_warn_another_publisher_is_only_a_warning(domain: int) -> None:
    with _rig(Ros2Config(cmd_vel_others="warn"), "warn_only") as rig:
        _settle(rig, 1.0, 0.0)
        joystick = Peer("peer_teleop")
        try:
            joystick.publisher(Twist, rig.topics[2])
            until(lambda: _tick(rig) and rig.said, TIMEOUT, "the warning")
            assert rig.said[0][0] == "warning" and "(/peer_teleop)" in rig.said[0][1] and "drives on" in rig.said[0][1]
            assert "another" not in _tick(rig).fault and rig.drive.refusal() == ""
        finally:
            joystick.close()


@pytest.mark.parametrize(
    ("stamped", "listens", "refusal"),
    [
        (True, Twist, "/cmd_vel: the robot (/peer_base) takes Twist, BIRS publishes TwistStamped: drop --cmd-vel-stamped"),
        (False, TwistStamped, "/cmd_vel: the robot (/peer_base) takes TwistStamped, BIRS publishes Twist: add --cmd-vel-stamped"),
        (False, None, "nobody subscribes to /cmd_vel: no robot base would take BIRS's Twist"),
    ],
)
def test_a_mission_nobody_would_obey_is_refused_naming_the_mismatch(
    domain: int, stamped: bool, listens: type | None, refusal: str
) -> None:
    session = RosSession(f"birs_test_mismatch_{int(stamped)}_{listens is None}")
    later = [0.0]
    drive = Ros2Drive(session, Ros2Config(cmd_vel_stamped=stamped), wall=lambda: time.monotonic() + later[0])
    later[0] = DISCOVERY_GRACE  # the node has been in the graph long enough to have seen the base
    base = Peer("peer_base")
    try:
        if listens is not None:
            base.listen(listens, "/cmd_vel")
            until(lambda: [e for e in session.node.get_subscriptions_info_by_topic("/cmd_vel") if e.node_name == "peer_base"],
                  TIMEOUT, "the base is seen")  # fmt: skip
        assert drive.refusal().startswith(refusal) and drive.refusal().endswith("mission refused")
    finally:
        base.close()
        session.close()


def test_no_subscriber_in_the_first_seconds_of_the_node_is_said_not_discovered_yet(domain: int) -> None:
    session = RosSession("birs_test_undiscovered")
    now = [100.0]
    drive = Ros2Drive(session, Ros2Config(cmd_vel_topic="/birs_test_nobody/cmd_vel"), wall=lambda: now[0])
    try:
        now[0] += 1.5
        young = drive.refusal()
        now[0] += DISCOVERY_GRACE
        old = drive.refusal()
    finally:
        session.close()
    assert young == (
        "no subscriber to /birs_test_nobody/cmd_vel discovered yet: BIRS's ROS 2 node joined the graph 1.5 s ago "
        "and discovery takes a few seconds; try again in a moment; mission refused"
    )
    assert old.startswith("nobody subscribes to /birs_test_nobody/cmd_vel: no robot base would take")


def test_the_mission_service_refuses_a_goal_the_robot_would_not_obey_with_the_goals_error_event(
    domain: int, tmp_path: Path
) -> None:
    config = RobotConfig(
        site=tmp_path / "site.json",
        drive="ros2",
        start_room="CORRIDOR CENTRAL",
        ros2=Ros2Config(cmd_vel_stamped=True, node_name="birs_test_stamped"),
    )
    service = MissionService(config)
    events: list[Any] = []
    service.attach(type("Sink", (), {"publish": lambda self, name, m: events.append(m) if name == "events" else None})())
    base = Peer("peer_base_twist")
    try:
        base.listen(Twist, "/cmd_vel")  # a base that takes Twist, against --cmd-vel-stamped
        until(lambda: "peer_base_twist" in service._refusal(), TIMEOUT, "the base is seen")
        service.goal({"v": msg.VERSION, "to": "SALLE 103", "id": "g-stamped"})
        service.cycle()
        refused = [e for e in events if e["id"] == "g-stamped"]
        assert [e["kind"] for e in refused] == ["error"] and refused[0]["command"] == "goal"
        assert "takes Twist, BIRS publishes TwistStamped: drop --cmd-vel-stamped" in refused[0]["message"]
        assert service._goal is None and service._nav.executor.state == MissionState.IDLE
    finally:
        base.close()
        service.close()


@pytest.mark.parametrize(("timeout", "limit"), [(30.0, 30.0), (5.0, 5.0), (0.0, None)])
def test_the_ros2_drive_fails_a_mission_with_no_progress_after_its_progress_timeout(
    domain: int, timeout: float, limit: float | None
) -> None:
    grid, _ = _maps()
    config = RobotConfig(drive="ros2", ros2=Ros2Config(progress_timeout=timeout, node_name="birs_test_progress"))
    opened = open_ros2_drive(DriveSite(config, grid, (15.5, 11.5, 0.0), np.random.default_rng(0), lambda: None))
    try:
        assert opened.navigation.mission.max_no_progress_time == limit  # the simulated drive's stays None
        assert config.simulation.navigator.mission.max_no_progress_time is None
    finally:
        opened.close()
