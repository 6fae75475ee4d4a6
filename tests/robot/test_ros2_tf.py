"""TF from the ROS 2 drive over real DDS (REP 105): BIRS's map → odom, the laser's static mount, and the
robot's own localisation read and checked with ``--localisation external``.

A peer node on a random domain (loopback only) plays the robot's driver stack and listens as RViz
or tf2 would: it composes the transforms itself (tf2's buffer is no wheel). The drive's wall
clock is a counter the tests move.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
import numpy.typing as npt
import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan
from tf2_msgs.msg import TFMessage

from birs_core.navigation.navigator import SensedScan, StepResult
from birs_core.navigation.odometry import compose, inverse
from birs_core.robot import ros2_convert as conv
from birs_core.robot.config import Ros2Config
from birs_core.robot.ros2_drive import Ros2Drive
from birs_core.robot.ros2_session import RosSession
from birs_core.robot.ros2_tf import TF_QOS, TF_STATIC_QOS
from tests.robot.ros2_harness import Peer, in_domain, random_domain, until

pytestmark = pytest.mark.timeout(120)

TIMEOUT = 20.0
INC = math.radians(1.0)


class FakeWall:
    """A wall clock the test moves [s]."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture(scope="module")
def domain() -> Iterator[int]:
    d = random_domain()
    with in_domain(d):
        yield d


@contextmanager
def _drive(config: Ros2Config, name: str, wall: FakeWall) -> Iterator[tuple[Ros2Drive, Peer, RosSession]]:
    session = RosSession(f"birs_test_{name}")
    drive = Ros2Drive(session, config, wall=wall)
    peer = Peer(f"peer_{name}")
    try:
        for kind, topic in ((LaserScan, "/scan"), (Odometry, "/odom"), (TFMessage, "/tf")):
            peer.publisher(kind, topic)
        if config.localisation == "external":
            peer.publisher(PoseWithCovarianceStamped, "/amcl_pose")
        for topic in list(peer.pubs):
            if topic != "/tf" or config.localisation == "external":
                peer.wait_matched(topic)
        until(
            lambda: all(s.get_publisher_count() >= 1 for s in session.node.subscriptions if s.topic_name in peer.pubs),
            TIMEOUT,
            "the drive's subscriptions match the peer's publishers",
        )
        yield drive, peer, session
    finally:
        peer.close()
        session.close()


def _odom(drive: Ros2Drive, peer: Peer, t: float, raw: tuple[float, float, float]) -> None:
    peer.pubs["/odom"].publish(conv.odometry_msg(t, raw, 0.0, 0.0))
    until(lambda: drive.read().t == pytest.approx(t), TIMEOUT, f"odometry at {t} s")


def _result(t: float, estimate: tuple[float, float, float], odometry: npt.NDArray[np.float64]) -> StepResult:
    est = np.array(estimate)
    scan = SensedScan(t, est, est, odometry, np.ones(3))
    return StepResult(t, est, est, np.eye(3) * 0.01, None, False, 0.0, 0.0, scan=scan, has_truth=False)


def _hear_tf(peer: Peer) -> None:
    """Until the peer's ``/tf`` subscription matches the drive's publisher (and its own)."""
    until(
        lambda: all(s.get_publisher_count() >= 2 for s in peer.node.subscriptions if s.topic_name == "/tf"),
        TIMEOUT,
        "the peer hears the drive's /tf",
    )


def _transforms(inbox_items: list[tuple[float, TFMessage]]) -> list[tuple[float, str, str, np.ndarray]]:
    return [conv.transform_from_msg(tr) for _, m in inbox_items for tr in m.transforms]


def test_birs_amcl_broadcasts_map_to_odom_stamped_as_amcl_and_it_composes_with_the_odometry_to_the_estimate(
    domain: int,
) -> None:
    wall = FakeWall()
    with _drive(Ros2Config(), "map_odom", wall) as (drive, peer, _):
        tf = peer.listen(TFMessage, "/tf", TF_QOS)
        _hear_tf(peer)
        _odom(drive, peer, 1.0, (2.0, 1.0, 0.5))  # the first odometry: the navigator's origin
        raw = (2.5, 1.3, 0.9)
        _odom(drive, peer, 2.0, raw)
        odometry = drive.read().odometry  # what the navigator sees: relative to the first message
        drive.localised(_result(1.95, (10.0, 11.5, 0.2), odometry))
        tf.wait_for(lambda m: True, TIMEOUT)
        (t, parent, child, map_odom), *rest = _transforms(tf.snapshot())
        assert not rest
        assert (parent, child) == ("map", "odom")
        assert t == pytest.approx(1.95 + 0.1)  # the scan's stamp plus the transform tolerance
        assert np.allclose(compose(map_odom, np.array(raw)), (10.0, 11.5, 0.2), atol=1e-9)


def test_no_map_to_odom_with_external_localisation_and_none_without_a_scan(domain: int) -> None:
    wall = FakeWall()
    with _drive(Ros2Config(localisation="external"), "no_map_odom", wall) as (drive, peer, _):
        mine = peer.listen(TFMessage, "/tf", TF_QOS)
        _hear_tf(peer)
        _odom(drive, peer, 1.0, (0.0, 0.0, 0.0))
        drive.localised(_result(1.0, (1.0, 1.0, 0.0), np.zeros(3)))
        with_no_scan = _result(1.0, (1.0, 1.0, 0.0), np.zeros(3))
        drive.localised(StepResult(1.0, with_no_scan.truth, with_no_scan.estimate, np.eye(3), None, False, 0.0, 0.0))
        peer.pubs["/tf"].publish(conv.tf_message(conv.transform_msg(1.0, "odom", "base_link", (0.0, 0.0, 0.0))))
        mine.wait_for(lambda m: True, TIMEOUT)  # the peer's own, sent after: the drive sent nothing before it
    assert [(p, c) for _, p, c, _ in _transforms(mine.snapshot())] == [("odom", "base_link")]


def test_the_laser_mount_goes_out_once_on_tf_static_and_a_late_listener_gets_it(domain: int) -> None:
    wall = FakeWall()
    config = Ros2Config(laser_mount=(0.25, -0.05, math.pi / 2))
    with _drive(config, "laser_static", wall) as (drive, peer, _):
        _odom(drive, peer, 1.0, (0.0, 0.0, 0.0))
        peer.pubs["/scan"].publish(conv.laserscan_msg(1.0, "front_laser", [1.0, 2.0], 0.0, INC, 0.1, 30.0))
        until(lambda: drive.read().scan is not None, TIMEOUT, "a scan")
        late = Peer("peer_late_static")  # joins after the static transform went out
        try:
            static = late.listen(TFMessage, "/tf_static", TF_STATIC_QOS)
            static.wait_for(lambda m: True, TIMEOUT)
        finally:
            late.close()
    (_, parent, child, mount), *rest = _transforms(static.snapshot())
    assert not rest
    assert (parent, child) == ("base_link", "front_laser")
    assert np.allclose(mount, (0.25, -0.05, math.pi / 2))


def test_external_localisation_without_a_pose_for_a_second_stops_the_robot_naming_the_topic(domain: int) -> None:
    wall = FakeWall()
    with _drive(Ros2Config(localisation="external"), "no_pose", wall) as (drive, peer, _):
        _odom(drive, peer, 1.0, (0.0, 0.0, 0.0))
        peer.pubs["/scan"].publish(conv.laserscan_msg(1.0, "base_laser", [1.0], 0.0, INC, 0.1, 30.0))
        until(lambda: drive.read().scan is not None, TIMEOUT, "a scan")
        assert drive.read().fault.startswith("waiting for a pose on /amcl_pose")
        peer.pubs["/amcl_pose"].publish(conv.pose_cov_msg(1.0, (4.0, 5.0, 0.3), np.eye(3) * 0.01))
        until(lambda: drive.read().pose is not None, TIMEOUT, "the pose")
        wall.now += 0.3
        peer.pubs["/odom"].publish(conv.odometry_msg(1.3, (0.0, 0.0, 0.0), 0.0, 0.0))
        peer.pubs["/scan"].publish(conv.laserscan_msg(1.3, "base_laser", [1.0], 0.0, INC, 0.1, 30.0))
        faults0: list[str] = []

        def fresh0() -> bool:
            readings = drive.read()
            if readings.scan is not None and readings.t == pytest.approx(1.3):
                faults0.append(readings.fault)
            return bool(faults0)

        until(fresh0, TIMEOUT, "fresh odometry and scan")
        assert faults0 == [""]
        wall.now += 0.8  # the pose is 1.1 s old; /scan and /odom are fresh enough
        peer.pubs["/odom"].publish(conv.odometry_msg(2.1, (0.0, 0.0, 0.0), 0.0, 0.0))
        peer.pubs["/scan"].publish(conv.laserscan_msg(2.1, "base_laser", [1.0], 0.0, INC, 0.1, 30.0))
        faults: list[str] = []

        def fresh() -> bool:
            readings = drive.read()
            if readings.scan is not None and readings.t == pytest.approx(2.1):
                faults.append(readings.fault)
            return bool(faults)

        until(fresh, TIMEOUT, "fresh odometry and scan")
        fault = faults[0]
    assert fault.startswith("no pose on /amcl_pose or map → odom on /tf for 1.10 s (more than 1 s)")
    assert fault.endswith("robot stopped")


def test_an_external_pose_in_another_frame_than_the_map_stops_the_robot_naming_the_topic(domain: int) -> None:
    wall = FakeWall()
    with _drive(Ros2Config(localisation="external"), "odom_pose", wall) as (drive, peer, _):
        _odom(drive, peer, 1.0, (0.0, 0.0, 0.0))
        peer.pubs["/amcl_pose"].publish(conv.pose_cov_msg(1.0, (4.0, 5.0, 0.3), np.eye(3) * 0.01, frame="odom"))
        until(lambda: drive.rejected["pose frame"] == 1, TIMEOUT, "the pose in frame odom is refused")
        fault = drive.read().fault
        assert fault == "/amcl_pose: a pose in frame 'odom', not the map frame 'map': robot stopped"
        peer.pubs["/tf"].publish(conv.tf_message(conv.transform_msg(1.0, "world", "odom", (1.0, 0.0, 0.0))))
        until(lambda: drive.rejected["pose frame"] == 2, TIMEOUT, "odom placed in frame world is refused")
        assert drive.read().fault == "/tf: odom is placed in frame 'world', not the map frame 'map': robot stopped"


def test_external_localisation_reads_the_robots_map_to_odom_on_tf(domain: int) -> None:
    wall = FakeWall()
    with _drive(Ros2Config(localisation="external"), "tf_pose", wall) as (drive, peer, _):
        _odom(drive, peer, 1.0, (1.0, 0.0, 0.0))
        raw = np.array([1.6, 0.5, 0.4])
        _odom(drive, peer, 1.2, tuple(raw))  # type: ignore[arg-type]
        map_odom = np.array([5.0, 3.0, -0.3])
        peer.pubs["/tf"].publish(
            conv.tf_message(
                conv.transform_msg(1.2, "odom", "base_link", raw),  # the odometry's own: not an estimate
                conv.transform_msg(1.3, "map", "odom", map_odom),  # Nav2's amcl
            )
        )
        found: list[object] = []

        def got() -> bool:
            pose = drive.read().pose
            if pose is not None:
                found.append(pose)
            return bool(found)

        until(got, TIMEOUT, "the estimate read from /tf")
        pose = found[0]
        assert np.allclose(pose.pose, compose(map_odom, raw), atol=1e-9)  # type: ignore[attr-defined]
        assert np.allclose(pose.odometry, compose(inverse(np.array([1.0, 0.0, 0.0])), raw))  # type: ignore[attr-defined]
        assert "pose" not in drive.read().fault  # fresh: only the scan is awaited
