"""The ``GoToRoom`` action of ``birs robot --drive ros2`` driving ``birs ros2-sim``, from an independent rclpy client.

Real DDS on a random domain, loopback only; real Zenoh beside it, to check that the action's goal
is the very mission a ``cmd/goal`` is (its ack, status and events). The client is a node of its
own context, as any ROS 2 user's would be, speaking ``birs_interfaces/action/GoToRoom``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from action_msgs.msg import GoalStatus
from birs_interfaces.action import GoToRoom
from geometry_msgs.msg import PoseStamped, Twist
from rclpy.action.client import ActionClient
from rclpy.qos import qos_profile_sensor_data

from birs_core.protocol import messages as msg
from birs_core.robot import ros2_convert as conv
from tests.gui.processes import free_port
from tests.robot.harness import Inbox as ZenohInbox
from tests.robot.harness import put, room_centre
from tests.robot.ros2_harness import Inbox, Peer, SimProcess, in_domain, random_domain, robot_on_sim, until

pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]

RID = "t-goto"
START = "CORRIDOR CENTRAL"
ACTION = "/birs/go_to_room"


@dataclass
class Pair:
    """The simulator, the robot, the Zenoh client's inboxes and the ROS 2 client."""

    session: Any  # zenoh.Session
    robot: Any  # tests.robot.harness.RobotProcess
    client: Peer
    action: ActionClient
    cmd_vel: Inbox
    truth: Inbox
    status: ZenohInbox
    events: ZenohInbox


@pytest.fixture(scope="module")
def pair(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Pair]:
    folder = tmp_path_factory.mktemp("goto")
    domain = random_domain()
    sim = SimProcess(domain, START, folder / "sim.log")
    with in_domain(domain):  # the robot's process too: it takes this process's environment
        client = Peer("birs_test_goto_client")
        try:
            cmd_vel = client.listen(Twist, "/cmd_vel")
            truth = client.listen(PoseStamped, "/birs/truth", qos_profile_sensor_data)
            action = ActionClient(client.node, GoToRoom, ACTION)
            with robot_on_sim(sim, truth, free_port(), folder / "site.json", RID, START) as up:
                up.status.wait_for(lambda s: s["t"] > 0.0, 60.0)  # the robot hears its drive
                assert action.wait_for_server(timeout_sec=30.0), f"no {ACTION} action server"
                yield Pair(up.session, up.process, client, action, cmd_vel, truth, up.status, up.events)
        finally:
            client.close()


@dataclass
class Sent:
    """A goal sent: its handle once accepted, the feedback received."""

    handle: Any
    feedback: list[Any]

    def result(self, timeout: float) -> Any:
        future = self.handle.get_result_async()
        until(future.done, timeout, "the GoToRoom result")
        return future.result()


def _send(pair: Pair, room: str, plan_id: str = "") -> Sent:
    feedback: list[Any] = []
    future = pair.action.send_goal_async(
        GoToRoom.Goal(room=room, plan_id=plan_id), feedback_callback=lambda m: feedback.append(m.feedback)
    )
    until(future.done, 30.0, "the goal's response")
    handle = future.result()
    assert handle.accepted, "the goal is accepted (a refusal comes as its result, with the reason)"
    return Sent(handle, feedback)


def test_go_to_room_by_any_case_arrives_with_feedback_and_the_rooms_driven(pair: Pair) -> None:
    since = len(pair.status)
    sent = _send(pair, "salle 103")  # any case, as cmd/goal takes it
    moving = pair.status.wait_for(lambda s: s["state"] == "moving" and s["goal"] == "SALLE 103", 60.0, since)
    assert str(moving["goal_id"]).startswith(f"ros2:{ACTION}#")  # the very mission a cmd/goal is
    ack = pair.events.wait_for(lambda e: e["kind"] == "ack" and e["id"] == moving["goal_id"], 10.0)
    assert ack["message"].startswith("going to SALLE 103 via")
    response = sent.result(240.0)
    assert response.status == GoalStatus.STATUS_SUCCEEDED
    result = response.result
    assert result.outcome == GoToRoom.Result.ARRIVED and "arrived" in result.message
    assert result.rooms[0] == START and result.rooms[-1] == "SALLE 103"
    assert sent.feedback, "feedback while driving"
    assert all(f.legs >= 1 and 1 <= f.leg <= f.legs for f in sent.feedback)
    assert max(f.distance_left for f in sent.feedback) > 2.0  # a route of metres, driven down
    assert min(f.distance_left for f in sent.feedback) < max(f.distance_left for f in sent.feedback)
    assert {f.current_room for f in sent.feedback} >= {"SALLE 103"}
    time.sleep(0.5)
    x, y, _ = conv.pose_stamped_from_msg(pair.truth.snapshot()[-1][1])[2]
    cx, cy = room_centre(pair.session, RID, "SALLE 103")
    assert math.hypot(x - cx, y - cy) < 0.5


def test_a_cancel_stops_the_robot_and_the_result_says_stopped(pair: Pair) -> None:
    since = len(pair.status)
    sent = _send(pair, "CORRIDOR EST")
    pair.status.wait_for(lambda s: s["state"] == "moving" and s["goal"] == "CORRIDOR EST", 60.0, since)
    until(lambda: sent.feedback, 10.0, "feedback")
    time.sleep(1.0)
    before = len(pair.cmd_vel)
    cancel = sent.handle.cancel_goal_async()
    until(cancel.done, 10.0, "the cancel's response")
    response = sent.result(20.0)
    assert response.status == GoalStatus.STATUS_CANCELED
    assert response.result.outcome == GoToRoom.Result.STOPPED
    pair.status.wait_for(lambda s: s["state"] == "stopped", 10.0, since)
    pair.cmd_vel.wait_for(lambda m: conv.twist_from_msg(m) == (0.0, 0.0), 10.0, before)
    time.sleep(0.5)
    after = len(pair.cmd_vel)
    time.sleep(1.0)
    assert all(
        conv.twist_from_msg(m) == (0.0, 0.0) for _, m in pair.cmd_vel.snapshot()[after:]
    )  # it stays still


def test_a_zenoh_goal_replacing_it_ends_it_stopped_naming_the_replacement(pair: Pair) -> None:
    since = len(pair.status)
    sent = _send(pair, "BUREAU 101")
    pair.status.wait_for(lambda s: s["state"] == "moving" and s["goal"] == "BUREAU 101", 60.0, since)
    put(pair.session, RID, "goal", {"v": msg.VERSION, "to": "CORRIDOR CENTRAL", "id": "goto-z1"})
    response = sent.result(20.0)
    assert response.status == GoalStatus.STATUS_ABORTED
    assert response.result.outcome == GoToRoom.Result.STOPPED
    assert "replaced by another mission (goal CORRIDOR CENTRAL)" in response.result.message
    put(pair.session, RID, "stop", {"v": msg.VERSION, "id": "goto-z2"})
    pair.status.wait_for(lambda s: s["state"] == "stopped" and s["goal_id"] == "goto-z1", 15.0, since)


@pytest.mark.parametrize(
    ("room", "plan_id", "said"),
    [
        ("SALLE 999", "", "SALLE 999"),  # unknown: named
        ("", "", "to:"),  # no name at all
        ("BUREAU 101", "no-such-plan", "plan 'no-such-plan' is unknown"),
    ],
)
def test_a_bad_goal_is_refused_with_the_reason_in_the_result(
    pair: Pair, room: str, plan_id: str, said: str
) -> None:
    since = len(pair.events)
    response = _send(pair, room, plan_id).result(20.0)
    assert response.status == GoalStatus.STATUS_ABORTED
    assert response.result.outcome == GoToRoom.Result.REFUSED
    assert said in response.result.message and "Traceback" not in response.result.message
    error = pair.events.wait_for(
        lambda e: e["kind"] == "error" and str(e["id"]).startswith(f"ros2:{ACTION}#"), 10.0, since
    )
    assert error["message"] == response.result.message  # the same refusal on Zenoh


def test_the_robot_shutting_down_mid_goal_answers_it_stopped_without_a_traceback(pair: Pair) -> None:
    """Last: the robot process is stopped (SIGTERM, by pid) while a goal drives."""
    since = len(pair.status)
    sent = _send(pair, "CORRIDOR EST")
    pair.status.wait_for(lambda s: s["state"] == "moving" and s["goal"] == "CORRIDOR EST", 60.0, since)
    result = sent.handle.get_result_async()
    pair.robot.stop()
    until(result.done, 15.0, "the GoToRoom result at the shutdown")
    response = result.result()
    assert response.result.outcome == GoToRoom.Result.STOPPED  # as the service's last "stopped" event says
    assert "Traceback" not in pair.robot.stderr()
