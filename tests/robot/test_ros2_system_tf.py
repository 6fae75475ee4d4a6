"""TF and one clock across processes: ``birs ros2-sim`` and ``birs robot --drive ros2`` with ``use_sim_time``.

Both are started with ``--ros-args -p use_sim_time:=true`` on a random ROS domain (loopback only),
the robot with a laser mount. An independent rclpy client subscribes to ``/tf`` and composes the
transforms itself (no tf2 buffer: it is no wheel): map → odom (BIRS's AMCL) after odom → base_link
(the simulator's odometry) must be BIRS's estimate on ``/birs/pose``; the laser's mount is on
``/tf_static`` for a late listener; every stamp BIRS writes is simulated time (``/clock``). The
last test replaces the robot by one with ``--localisation external`` and no localisation running:
its mission fails naming the topic.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
import zenoh

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid as GridMsg
from nav_msgs.msg import Odometry
from nav_msgs.msg import Path as PathMsg
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

from birs_core.navigation.odometry import compose
from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from birs_core.robot import ros2_convert as conv
from birs_core.robot.ros2_graph import LATCHED
from tests.gui.processes import free_port
from tests.robot.harness import Inbox as ZenohInbox
from tests.robot.harness import Presence, client_session, put, running_robot
from tests.robot.ros2_harness import (
    Inbox,
    Peer,
    SimProcess,
    in_domain,
    put_goal_once_driven,
    random_domain,
    robot_on_sim,
    until,
)

tf2_msgs = pytest.importorskip("tf2_msgs.msg", reason="tf2_msgs is not built: bash scripts/setup.sh")

# a tf2 listener's own QoS (tf2_ros's DynamicListenerQoS and StaticListenerQoS), not BIRS's
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
TF_STATIC_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]

RID = "t-tf"
START = "CORRIDOR CENTRAL"
SIM_TIME = ("--ros-args", "-p", "use_sim_time:=true")
MOUNT = (0.12, -0.03, 0.0)  # the laser on the base [m, m, rad]
FloatArray = npt.NDArray[np.float64]


@dataclass
class System:
    """The simulator, the robot, the Zenoh client and the observer's inboxes."""

    domain: int
    sim: SimProcess
    robot: Any
    session: zenoh.Session
    observer: Peer
    tf: Inbox
    clock: Inbox
    poses: Inbox
    path: Inbox
    odom: Inbox
    scans: Inbox
    status: ZenohInbox
    events: ZenohInbox
    folder: Path

    def latest(self, parent: str, child: str) -> tuple[float, FloatArray]:
        """The newest transform ``parent`` → ``child`` on ``/tf``: ``(stamp [s], pose (3,))``."""
        for _, message in reversed(self.tf.snapshot()):
            for transform in message.transforms:
                t, p, c, pose = conv.transform_from_msg(transform)
                if (p, c) == (parent, child):
                    return t, pose
        raise AssertionError(f"no {parent} → {child} on /tf")

    def sim_now(self) -> float:
        """The simulated time of the newest ``/clock`` [s]."""
        return conv.seconds(self.clock.snapshot()[-1][1].clock)


@pytest.fixture(scope="module")
def system(tmp_path_factory: pytest.TempPathFactory) -> Iterator[System]:
    folder = tmp_path_factory.mktemp("ros2tf")
    domain = random_domain()
    sim = SimProcess(domain, START, folder / "sim.log", *SIM_TIME)
    with in_domain(domain):
        observer = Peer("birs_test_tf_observer")
        tf = observer.listen(tf2_msgs.TFMessage, "/tf", TF_QOS)
        clock = observer.listen(Clock, "/clock")
        poses = observer.listen(PoseWithCovarianceStamped, "/birs/pose")
        path = observer.listen(PathMsg, "/birs/path", LATCHED)
        odom = observer.listen(Odometry, "/odom", qos_profile_sensor_data)
        scans = observer.listen(LaserScan, "/scan", qos_profile_sensor_data)
        truth = observer.listen(PoseStamped, "/birs/truth", qos_profile_sensor_data)
        mount = ("--laser-mount", *(str(v) for v in MOUNT))
        try:
            with robot_on_sim(sim, truth, free_port(), folder / "site.json", RID, START, *mount, *SIM_TIME) as up:
                up.status.wait_for(lambda s: s["t"] > 0.0, 60.0)  # the drive hears the simulator
                yield System(
                    domain, sim, up.process, up.session, observer, tf, clock, poses, path, odom, scans, up.status,
                    up.events, folder,
                )  # fmt: skip
        finally:
            observer.close()


def _birs_map_odom(system: System, count: int, timeout: float = 30.0) -> None:
    """Until ``count`` map → odom transforms arrived."""
    until(
        lambda: sum(
            1 for _, m in system.tf.snapshot() for tr in m.transforms if tr.header.frame_id == "map"
        ) >= count,
        timeout,
        f"{count} map → odom on /tf",
    )  # fmt: skip


def test_map_to_odom_after_odom_to_base_link_is_birs_estimate(system: System) -> None:
    _birs_map_odom(system, 20)
    until(lambda: len(system.poses) > 0, 30.0, "/birs/pose")
    _, map_odom = system.latest("map", "odom")
    _, odom_base = system.latest("odom", "base_link")  # the simulator's odometry
    composed = compose(map_odom, odom_base)
    _, frame, estimate, _ = conv.pose_cov_from_msg(system.poses.snapshot()[-1][1])
    assert frame == "map"
    assert math.hypot(*(composed[:2] - estimate[:2])) < 0.05  # the robot stands still: the same pose
    assert abs(math.remainder(composed[2] - estimate[2], math.tau)) < 0.02


def test_map_to_odom_comes_at_the_scan_rate_stamped_the_scan_plus_the_tolerance(system: System) -> None:
    before = len(system.tf)
    start = system.sim_now()
    until(lambda: system.sim_now() > start + 3.0, 30.0, "3 s of simulated time")
    stamps = sorted(
        conv.seconds(tr.header.stamp)
        for _, m in system.tf.snapshot()[before:]
        for tr in m.transforms
        if tr.header.frame_id == "map"
    )
    rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    assert 8.0 < rate < 12.0  # ros2-sim scans at 10 Hz
    scan_stamps = np.sort([conv.seconds(m.header.stamp) for _, m in system.scans.snapshot()])
    matched = 0
    for t in stamps:  # each is a scan's stamp plus the 0.1 s transform tolerance
        if np.min(np.abs(scan_stamps + 0.1 - t)) < 1e-6:
            matched += 1
            continue
        # /scan is best effort: on a busy machine this observer may miss a scan BIRS received. Such a
        # stamp must then fall in a gap of the scans seen here, one scan period after the last seen.
        before = scan_stamps[scan_stamps < t - 0.1 - 1e-6]
        after = scan_stamps[scan_stamps > t - 0.1 + 1e-6]
        assert before.size and after.size and after[0] - before[-1] > 0.15, (
            f"map → odom stamped {t:.3f} s is no scan's + 0.1 s, and no scan seen here is missing there"
        )
        assert abs(math.remainder(t - 0.1 - before[-1], 0.1)) < 1e-3, f"map → odom stamped {t:.3f} s is off the scans' 10 Hz"
    assert matched >= 0.8 * len(stamps)  # most scans reach both listeners


def test_the_laser_mount_is_a_static_transform_a_late_listener_gets(system: System) -> None:
    with in_domain(system.domain):
        late = Peer("birs_test_tf_late")
    try:
        static = late.listen(tf2_msgs.TFMessage, "/tf_static", TF_STATIC_QOS)
        message = static.wait_for(lambda m: True, 30.0)
    finally:
        late.close()
    found = [conv.transform_from_msg(tr) for tr in message.transforms]
    assert [(p, c) for _, p, c, _ in found] == [("base_link", "base_laser")]
    assert np.allclose(found[0][3], MOUNT)


def test_every_stamp_birs_writes_is_simulated_time(system: System, tmp_path: Path) -> None:
    since = len(system.path)
    acked = put_goal_once_driven(system.session, system.events, RID, {"v": msg.VERSION, "to": "CORRIDOR EST", "id": "tf-g1"})
    assert acked["kind"] == "ack", acked["message"]
    route = system.path.wait_for(lambda m: len(m.poses) > 0, 60.0, since)
    now = system.sim_now()
    assert now < 1e5  # simulated time starts at 0: far from the wall clock's ~1.8e9 s
    with in_domain(system.domain):
        late = Peer("birs_test_tf_map")
    try:
        grid = late.listen(GridMsg, "/map", LATCHED).wait_for(lambda m: True, 30.0)
    finally:
        late.close()
    map_stamp = conv.seconds(grid.header.stamp)
    assert 0.0 < map_stamp <= now  # published once the first /clock came, not stamped 0 nor wall time
    pose_stamp = conv.seconds(system.poses.snapshot()[-1][1].header.stamp)
    tf_stamp, _ = system.latest("map", "odom")
    after = system.sim_now()  # the late node's start took seconds of simulated time on a busy machine
    for what, stamp in (("/birs/path", conv.seconds(route.header.stamp)), ("/birs/pose", pose_stamp), ("/tf", tf_stamp)):
        assert now - 2.0 < stamp < after + 2.0, f"{what} stamped {stamp:.2f} s, /clock said {now:.2f}-{after:.2f} s"
    put(system.session, RID, "stop", {"v": msg.VERSION, "id": "tf-s1"})
    system.events.wait_for(lambda e: e["kind"] == "stopped", 30.0)


def test_the_simulators_odometry_reports_its_noise_as_covariance(system: System) -> None:
    _, message = system.odom.snapshot()[-1]
    pose_cov, twist_cov = conv.odometry_covariance(message)
    assert np.all(np.diag(pose_cov) > 1e-7)  # the drift so far: the robot drove towards CORRIDOR EST
    assert np.all(np.diag(twist_cov) > 0.0)  # at rest the least, 1e-9: never a zero robot_localization refuses
    assert np.count_nonzero(pose_cov - np.diag(np.diag(pose_cov))) == 0  # a diagonal
    _, first = system.odom.snapshot()[0]
    assert conv.odometry_covariance(message)[0][0, 0] >= conv.odometry_covariance(first)[0][0, 0]


def test_external_localisation_with_no_pose_fails_the_mission_naming_the_topic(system: System) -> None:
    system.robot.stop()  # BIRS's AMCL robot and its map → odom leave the graph
    port = free_port()
    rid = "t-tf-ext"
    with in_domain(system.domain), client_session(port) as session:
        presence = Presence(session)
        events = ZenohInbox(session, keys.events(rid), msg.Event)
        extra = ("--drive", "ros2", "--start", START, "--localisation", "external", *SIM_TIME)
        with running_robot(session, presence, rid, port, system.folder / "site-ext.json", *extra):
            put_goal_once_driven(session, events, rid, {"v": msg.VERSION, "to": "CORRIDOR EST", "id": "ext-g1"})
            failed = events.wait_for(lambda e: e["kind"] in ("failed", "rejected") and e["id"] == "ext-g1", 60.0)
    assert failed["kind"] == "failed"
    assert "pose on /amcl_pose or map → odom on /tf" in failed["message"]
