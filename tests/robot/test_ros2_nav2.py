"""``birs robot --drive nav2``: BIRS plans the rooms, a Nav2 action server drives them (``robot/ros2_nav2.py``).

``birs ros2-sim`` is the robot; the tests' own Nav2 (``tests/robot/nav2_server.py``: Jazzy's
NavigateThroughPoses and FollowWaypoints, field for field) drives it along the poses it is sent,
or rejects them, or aborts with an error code. A Zenoh client sends the goals and reads the
status and events, as the dashboard does. Real rclpy over Fast DDS on a random ROS domain,
loopback only; processes started and stopped by pid.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")
pytest.importorskip("nav2_msgs", reason="nav2_msgs is not built: bash scripts/setup.sh")

from geometry_msgs.msg import PoseStamped
from rclpy.qos import qos_profile_sensor_data

from birs_core.protocol import messages as msg
from birs_core.robot import ros2_convert as conv
from tests.gui.processes import free_port
from tests.robot.harness import Inbox as ZenohInbox
from tests.robot.harness import put, room_centre
from tests.robot.nav2_server import ABORT_CODE, FakeNav2
from tests.robot.ros2_harness import Inbox, Peer, SimProcess, in_domain, random_domain, robot_on_sim, until

pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]

RID = "t-nav2"
START = "CORRIDOR CENTRAL"


@dataclass
class Stack:
    """The simulator, the tests' Nav2, BIRS handing its legs to it, and the clients."""

    domain: int
    nav2: FakeNav2
    observer: Peer
    truth: Inbox
    session: Any  # zenoh.Session
    status: ZenohInbox
    events: ZenohInbox


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    folder = tmp_path_factory.mktemp("nav2")
    domain = random_domain()
    sim = SimProcess(domain, START, folder / "sim.log")
    with in_domain(domain):
        nav2 = FakeNav2()
        observer = Peer("birs_test_nav2_observer")
        truth = observer.listen(PoseStamped, "/birs/truth", qos_profile_sensor_data)
        try:
            with robot_on_sim(sim, truth, free_port(), folder / "site.json", RID, START, "--drive", "nav2") as up:
                up.status.wait_for(lambda s: s["t"] > 0.0, 60.0)  # it hears its drive
                yield Stack(domain, nav2, observer, truth, up.session, up.status, up.events)
        finally:
            observer.close()
            nav2.close()


def _event(stack: Stack, kind: str, goal_id: str, since: int, timeout: float = 60.0) -> dict[str, Any]:
    return stack.events.wait_for(lambda e: e["kind"] == kind and e.get("id") == goal_id, timeout, since)


def test_a_goal_goes_to_nav2_as_navigate_through_poses_and_arrives_where_nav2_drove_the_robot(stack: Stack) -> None:
    goal = room_centre(stack.session, RID, "CORRIDOR EST")
    since, goals = len(stack.status), len(stack.nav2.goals)
    put(stack.session, RID, "goal", {"v": msg.VERSION, "to": "CORRIDOR EST", "id": "n1"})
    moving = stack.status.wait_for(lambda s: s["state"] == "moving" and s["goal_id"] == "n1", 60.0, since)
    assert "Nav2 (NavigateThroughPoses)" in moving["message"]
    kind, poses = until(lambda: stack.nav2.goals[goals:], 30.0, "a goal at the Nav2 server")[0]
    assert kind == "navigate_through_poses" and all(frame == "map" for frame, _ in poses)
    assert math.dist(poses[-1][1][:2], goal) < 0.3  # the storey's waypoints end at the room's centre
    arrived = stack.status.wait_for(lambda s: s["state"] in ("arrived", "failed") and s["goal_id"] == "n1", 240.0, since)
    assert arrived["state"] == "arrived", arrived["message"]
    assert arrived["current_room"] == "CORRIDOR EST"
    legs = {s["leg"] for s in stack.status.messages[since:] if s["goal_id"] == "n1" and s["state"] == "moving"}
    assert max(legs) == arrived["legs"] == len(poses)  # the leg under way followed Nav2's feedback to the last
    assert stack.nav2.feedbacks > 0
    time.sleep(0.5)
    x, y, _ = conv.pose_stamped_from_msg(stack.truth.snapshot()[-1][1])[2]
    assert math.hypot(x - goal[0], y - goal[1]) < 0.5
    # Nav2 drives: BIRS is no second publisher on /cmd_vel
    publishers = stack.observer.node.get_publishers_info_by_topic("/cmd_vel")
    assert [p.node_name for p in publishers] == ["birs_test_nav2"]


def test_stop_cancels_the_nav2_goal(stack: Stack) -> None:
    since, cancels = len(stack.status), stack.nav2.cancels
    put(stack.session, RID, "goal", {"v": msg.VERSION, "to": START, "id": "n2"})
    stack.status.wait_for(lambda s: s["state"] == "moving" and s["goal_id"] == "n2", 60.0, since)
    until(lambda: stack.nav2.feedbacks > 0, 10.0, "feedback")
    put(stack.session, RID, "stop", {"v": msg.VERSION, "id": "s2"})
    until(lambda: stack.nav2.cancels > cancels, 5.0, "the cancel at the Nav2 server")
    stack.status.wait_for(lambda s: s["state"] == "stopped", 10.0, since)


def test_a_goal_nav2_rejects_fails_the_mission_saying_so(stack: Stack) -> None:
    stack.nav2.mode = "reject"
    try:
        since = len(stack.events)
        put(stack.session, RID, "goal", {"v": msg.VERSION, "to": "CORRIDOR EST", "id": "n3"})
        failed = _event(stack, "failed", "n3", since)
    finally:
        stack.nav2.mode = "follow"
    assert "Nav2 did not take the NavigateThroughPoses goal" in failed["message"]
    assert "/navigate_through_poses rejected the goal" in failed["message"]


def test_a_goal_nav2_aborts_fails_the_mission_naming_the_status_and_the_error_code(stack: Stack) -> None:
    stack.nav2.mode = "abort"
    try:
        since = len(stack.events)
        put(stack.session, RID, "goal", {"v": msg.VERSION, "to": "CORRIDOR EST", "id": "n4"})
        failed = _event(stack, "failed", "n4", since)
    finally:
        stack.nav2.mode = "follow"
    text = failed["message"]
    assert "ABORTED" in text and f"error code {ABORT_CODE} (FollowPath FAILED_TO_MAKE_PROGRESS)" in text
    assert "Failed to make progress" in text and "\x1b" not in text
