"""RViz's 2D Goal Pose and 2D Pose Estimate into BIRS over real DDS: /goal_pose and /initialpose.

The mission service runs in this process on the simulated drive with BIRS's ROS 2 graph, stepped
by hand; a peer node on a random domain (loopback only) publishes as RViz does. Every refusal is
an error event naming the reason, and BIRS's own /initialpose never comes back as an input.
"""

from __future__ import annotations

import datetime as dt
import math
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
import shapely

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped

from birs_core.protocol import messages as msg
from birs_core.robot import ros2_convert as conv
from birs_core.robot.config import RobotConfig, Ros2Config
from birs_core.robot.ros2_graph import RosGraph
from birs_core.robot.ros2_inputs import MAX_RATE
from birs_core.robot.service import MissionService
from tests.robot.ros2_harness import Inbox, Peer, in_domain, random_domain, until

pytestmark = pytest.mark.timeout(300)

TIMEOUT = 30.0


class Events:
    """The service's events, as a sink."""

    def __init__(self) -> None:
        self.inbox = Inbox()

    def publish(self, name: str, message: Any) -> None:
        if name == "events":
            self.inbox(message)


@dataclass
class Rviz:
    service: MissionService
    graph: RosGraph
    peer: Peer
    events: Inbox

    def send(self, topic: str, message: Any) -> None:
        """Publish as RViz does, a click at a time (slower than the inputs' rate cap)."""
        time.sleep(1.2 / MAX_RATE)
        self.peer.pubs[topic].publish(message)

    def event(self, predicate: Any, since: int) -> Any:
        """The first event from ``since`` satisfying ``predicate``, cycling the loop meanwhile."""
        found: list[Any] = []

        def seen() -> bool:
            self.service.cycle()
            found.extend(e for _, e in self.events.snapshot()[since:] if predicate(e))
            return bool(found)

        until(seen, TIMEOUT, "the event")
        return found[0]


@pytest.fixture(scope="module")
def rviz(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Rviz]:
    site = tmp_path_factory.mktemp("inputs") / "site.json"
    service = MissionService(
        RobotConfig(site=site, start_room="CORRIDOR CENTRAL", ros2=Ros2Config(graph=True)),
        today=lambda: dt.date(2026, 12, 25),
    )
    events = Events()
    service.attach(events)
    with in_domain(random_domain()):
        graph = RosGraph(service, service.config.ros2)
        service.attach(graph)
        peer = Peer("birs_test_rviz_tools")
    try:
        peer.publisher(PoseStamped, "/goal_pose")
        peer.publisher(PoseWithCovarianceStamped, "/initialpose")
        peer.wait_matched("/goal_pose")
        peer.wait_matched("/initialpose")
        yield Rviz(service, graph, peer, events.inbox)
    finally:
        peer.close()
        service.close()
        graph.close()


def _centre(service: MissionService, name: str) -> tuple[float, float]:
    space = next(s for s in service.building.spaces if s.display_name == name)
    return float(space.center[0]), float(space.center[1])


def _goal(x: float, y: float, frame: str = "map") -> PoseStamped:
    return conv.pose_stamped_msg(0.0, (x, y, 0.5), frame)


_LATE = ("recorded", "compared", "scanned")  # an earlier mission's ends: its record is appended after its bag closes


def _from(topic: str) -> Any:
    """Events answering a message of ``topic``; not the late ones of a mission an earlier one began."""
    return lambda e: str(e["id"] or "").startswith(f"ros2:{topic}#") and e["kind"] not in _LATE


def test_a_goal_pose_inside_a_room_sends_the_robot_to_that_room_planned_as_a_zenoh_goal(rviz: Rviz) -> None:
    x, y = _centre(rviz.service, "SALLE 103")
    since = len(rviz.events)
    rviz.send("/goal_pose", _goal(x + 1.5, y - 1.0))  # anywhere in the room, not only its centre
    ack = rviz.event(lambda e: _from("/goal_pose")(e) and e["kind"] == "ack", since)
    assert ack["command"] == "goal" and ack["message"].startswith("going to SALLE 103 via CORRIDOR CENTRAL")
    assert ack["room"] == "SALLE 103"
    status = rviz.service._nav.status()  # the mission is under way as for cmd/goal
    assert status.state.value in ("planning", "moving") and status.legs >= 1
    rviz.service.stop({"v": msg.VERSION, "id": "s1"})
    rviz.event(lambda e: e["kind"] == "stopped", since)


def _off_every_room(service: MissionService) -> tuple[float, float]:
    """A point on the robot's map but in no room's footprint (beyond the building's outline)."""
    grid = service.grid
    x, y = float(grid.origin[0]) + 0.1, float(grid.origin[1]) + 0.1
    assert not any(s.footprint.covers(shapely.Point(x, y)) for s in service.building.spaces)
    return x, y


@pytest.mark.parametrize(
    ("where", "frame", "reason"),
    [
        ("nan", "map", "pose: [nan"),
        ("far", "map", "x: 500.0 m is outside the building's map"),
        ("no room", "map", "is in no room of storey"),
        ("centre", "odom", "/goal_pose: frame 'odom', but only 'map' is accepted"),
        ("centre", "base_link" * 200, "/goal_pose: frame 'base_link"),
    ],
)
def test_a_bad_goal_pose_is_refused_with_an_error_event_giving_the_reason(
    rviz: Rviz, where: str, frame: str, reason: str
) -> None:
    x, y = {
        "nan": (math.nan, 17.0),
        "far": (500.0, 17.0),
        "no room": _off_every_room(rviz.service),
        "centre": _centre(rviz.service, "SALLE 103"),
    }[where]
    since = len(rviz.events)
    rviz.send("/goal_pose", _goal(x, y, frame))
    # the refusal of this pose: an earlier mission's late record or comparison carries its own id
    error = rviz.event(lambda e: _from("/goal_pose")(e) and e["command"] == "goal", since)
    assert error["kind"] == "error", error
    assert reason in error["message"] and "Traceback" not in error["message"]
    assert len(error["message"]) <= 1000
    if where == "no room":
        assert "nearest: " in error["message"]
    assert rviz.service._nav.executor.state.value in ("idle", "stopped", "arrived")  # no mission began


def test_a_goal_pose_with_no_frame_is_taken_in_the_map_frame_with_a_warning(rviz: Rviz) -> None:
    x, y = _centre(rviz.service, "LABORATOIRE 102")
    since = len(rviz.events)
    rviz.send("/goal_pose", _goal(x, y, ""))
    warning = rviz.event(_from("/goal_pose"), since)
    assert warning["kind"] == "warning" and "no frame_id, taken as 'map'" in warning["message"]
    ack = rviz.event(lambda e: _from("/goal_pose")(e) and e["kind"] == "ack", since)
    assert ack["room"] == "LABORATOIRE 102"
    rviz.service.stop({"v": msg.VERSION, "id": "s2"})
    rviz.event(lambda e: e["id"] == "s2", since)


def test_an_initial_pose_from_rviz_restarts_amcl_there_and_is_not_sent_back(rviz: Rviz) -> None:
    heard = rviz.peer.listen(PoseWithCovarianceStamped, "/initialpose")
    until(lambda: rviz.peer.pubs["/initialpose"].get_subscription_count() >= 2, TIMEOUT, "both listen")
    x, y = _centre(rviz.service, "CORRIDOR CENTRAL")
    since = len(rviz.events)
    pose = conv.pose_cov_msg(0.0, (x + 2.0, y, 1.0), np.diag([0.04, 0.04, 0.01]))
    rviz.send("/initialpose", pose)
    ack = rviz.event(_from("/initialpose"), since)
    assert ack["kind"] == "ack" and ack["command"] == "initialpose" and ack["message"] == "pose estimate set"
    estimate = rviz.service._nav.estimate  # the filter restarted there (the scans pull it back to the truth since)
    assert math.hypot(estimate[0] - (x + 2.0), estimate[1] - y) < 0.3 and abs(estimate[2] - 1.0) < 0.5
    time.sleep(1.0)
    assert len(heard) == 1  # the peer's own: BIRS did not echo RViz's pose back to /initialpose


def test_birs_own_initialpose_is_not_fed_back_as_an_input(rviz: Rviz) -> None:
    heard = rviz.peer.listen(PoseWithCovarianceStamped, "/initialpose")
    until(lambda: len(rviz.peer.node.get_publishers_info_by_topic("/initialpose")) >= 2, TIMEOUT,
          "BIRS's /initialpose publisher is seen")  # fmt: skip
    x, y = _centre(rviz.service, "CORRIDOR CENTRAL")
    since = len(rviz.events)
    ignored = rviz.graph.inputs.own_ignored

    def sent() -> bool:  # the supervisor's pose from the dashboard, which BIRS publishes on /initialpose
        rviz.service.initial_pose({"v": msg.VERSION, "x": x, "y": y, "yaw": 0.0, "id": "dash-1"})
        rviz.service.cycle()
        return len(heard) > 0

    until(sent, TIMEOUT, "BIRS publishes the pose on /initialpose")
    until(lambda: rviz.graph.inputs.own_ignored > ignored, TIMEOUT, "BIRS hears its own message and ignores it")
    for _ in range(10):
        rviz.service.cycle()
    fed_back = [e for _, e in rviz.events.snapshot()[since:] if _from("/initialpose")(e)]
    assert not fed_back


@pytest.mark.parametrize(
    ("pose", "cov", "frame", "reason"),
    [
        ((15.5, 11.5, math.inf), np.diag([0.04, 0.04, 0.01]), "map", "orientation: [1.0, 0.0, 0.0, inf]"),
        ((math.nan, 11.5, 0.0), np.diag([0.04, 0.04, 0.01]), "map", "pose: [nan, 11.5"),
        ((15.5, 11.5, 0.0), np.diag([0.04, math.nan, 0.01]), "map", "covariance: "),
        ((15.5, 11.5, 0.0), np.diag([0.04, -0.04, 0.01]), "map", "negative variance"),
        ((15.5, 11.5, 0.0), np.diag([0.04, 0.04, 0.01]), "odom", "frame 'odom', but only 'map'"),
        ((-400.0, 11.5, 0.0), np.diag([0.04, 0.04, 0.01]), "map", "x: -400.0 m is outside the building's map"),
    ],
)
def test_a_bad_initial_pose_is_refused_with_an_error_event_giving_the_reason(
    rviz: Rviz, pose: tuple[float, float, float], cov: Any, frame: str, reason: str
) -> None:
    since = len(rviz.events)
    message = conv.pose_cov_msg(0.0, (pose[0], pose[1], 0.0), cov, frame)
    if not math.isfinite(pose[2]):
        message.pose.pose.orientation.z = pose[2]  # a quaternion that is no rotation
    rviz.send("/initialpose", message)
    error = rviz.event(_from("/initialpose"), since)
    assert error["kind"] == "error" and error["command"] == "initialpose"
    assert reason in error["message"] and "Traceback" not in error["message"]
