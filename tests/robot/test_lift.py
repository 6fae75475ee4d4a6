"""Missions across storeys over Zenoh: a real ``birs robot`` on the two-storey sample building.

The robot starts in CORRIDOR EST and is sent to COULOIR ETAGE on the first storey: it drives to
Ascenseur A, waits (``waiting_lift``) until ``cmd/lift_done`` (or, with ``--lift-delay``, until
the simulation's own ride), restarts AMCL on the first storey's map at the lift exit and arrives.
Each test takes a free loopback port.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import zenoh

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from tests.conftest import sample_building
from tests.gui.processes import free_port
from tests.robot.harness import Inbox, Presence, client_session, put, query, running_robot

UPPER, GROUND = "1er étage", "Rez-de-chaussée"
MESSAGE = "take the robot to 1er étage by lift Ascenseur A"


def _storey_id(name: str) -> str:
    return next(s.global_id for s in sample_building().storeys if s.name == name)


class Robot:
    """One robot process and the inboxes of what it publishes."""

    def __init__(self, session: zenoh.Session, robot_id: str) -> None:
        self.session = session
        self.robot_id = robot_id
        self.status = Inbox(session, keys.status(robot_id), msg.Status)
        self.events = Inbox(session, keys.events(robot_id), msg.Event)
        self.poses = Inbox(session, keys.pose(robot_id), msg.Pose)

    def event(self, kind: str, since: int = 0, timeout: float = 120.0) -> dict[str, Any]:
        return self.events.wait_for(lambda e: e["kind"] == kind, timeout, since)


@pytest.fixture
def robot_factory(tmp_path: Path) -> Iterator[Any]:
    port = free_port()
    with client_session(port) as session:
        presence = Presence(session)

        def start(robot_id: str, *extra: str) -> Any:
            robot = Robot(session, robot_id)
            context = running_robot(
                session, presence, robot_id, port, tmp_path / "site.json", "--start", "CORRIDOR EST", *extra
            )
            return robot, context

        yield start


def _drive_to_the_lift(robot: Robot) -> dict[str, Any]:
    put(robot.session, robot.robot_id, "goal", {"v": 1, "id": "up", "to": "COULOIR ETAGE"})
    ack = robot.event("ack", timeout=60.0)
    assert ack["id"] == "up" and "via CORRIDOR EST → COULOIR ETAGE" in ack["message"]
    waiting = robot.status.wait_for(lambda s: s["state"] == "waiting_lift", 180.0)
    assert waiting["message"] == MESSAGE
    assert waiting["storey"] == _storey_id(GROUND) and waiting["storey_name"] == GROUND
    assert waiting["lift"]["to_storey_name"] == UPPER and waiting["lift"]["kind"] == "lift"
    event = robot.event("waiting_lift")
    assert event["message"] == MESSAGE and event["id"] == "up"
    x, y = waiting["lift"]["enter"]
    pose = robot.poses.messages[-1]["estimate"]
    assert (pose["x"] - x) ** 2 + (pose["y"] - y) ** 2 < 1.0**2  # the robot stands at the lift
    return waiting


def _arrive_upstairs(robot: Robot, since_status: int) -> None:
    upper = _storey_id(UPPER)
    arrived = robot.status.wait_for(lambda s: s["state"] == "arrived", 180.0, since_status)
    _check_legs_count_the_whole_mission(robot, since_status)
    assert arrived["storey"] == upper and arrived["storey_name"] == UPPER and arrived["lift"] is None
    assert arrived["current_room"] == "COULOIR ETAGE"
    assert robot.event("arrived")["id"] == "up"
    last = robot.poses.messages[-1]
    assert last["storey"] == upper and last["room"] == "COULOIR ETAGE"


def _check_legs_count_the_whole_mission(robot: Robot, ride: int) -> None:
    """Leg i of n numbers the mission's legs on both storeys: n is the path's, i runs on after the ride."""
    reply = query(robot.session, keys.plan(robot.robot_id), {"v": 1, "from": "CORRIDOR EST", "to": "COULOIR ETAGE"})
    total = len(msg.decode(reply.ok.payload.to_bytes(), msg.PlanReply)["waypoints"]) - 1
    mission = [s for s in robot.status.messages if s["goal_id"] == "up" and s["state"] != "idle"]
    ground = [s for s in robot.status.messages[:ride] if s["goal_id"] == "up" and s["state"] == "moving"]
    upper = [s for s in robot.status.messages[ride:] if s["goal_id"] == "up" and s["state"] == "moving"]
    assert ground and upper
    assert {s["legs"] for s in mission} == {total}
    assert max(s["leg"] for s in ground) < min(s["leg"] for s in upper)  # numbering runs on upstairs
    assert max(s["leg"] for s in upper) == total
    assert all(s["message"] == f"leg {s['leg']} of {total}" for s in ground + upper)


def test_a_mission_to_the_first_storey_waits_at_the_lift_until_lift_done_then_arrives(
    robot_factory: Any,
) -> None:
    robot, context = robot_factory("lift-manual")
    with context:
        reply = query(robot.session, keys.plan(robot.robot_id), {"v": 1, "from": "CORRIDOR EST", "to": "COULOIR ETAGE"})
        plan = msg.decode(reply.ok.payload.to_bytes(), msg.PlanReply)
        (change,) = plan["storey_changes"]
        assert change["message"] == MESSAGE and change["vertical_name"] == "Ascenseur A"

        _drive_to_the_lift(robot)
        waited = len(robot.status)
        robot.status.wait_for(lambda s: s["state"] == "waiting_lift", 30.0, waited)  # it keeps waiting
        assert not any(e["kind"] == "storey_changed" for e in robot.events.messages)

        statuses = len(robot.status)
        put(robot.session, robot.robot_id, "lift_done", {"v": 1, "id": "ride"})
        changed = robot.event("storey_changed", timeout=60.0)
        assert changed["id"] == "ride" and changed["command"] == "lift_done"
        assert changed["message"] == "on 1er étage by lift Ascenseur A"
        _arrive_upstairs(robot, statuses)


def test_without_an_answer_the_simulation_rides_the_lift_after_its_delay(robot_factory: Any) -> None:
    robot, context = robot_factory("lift-auto", "--lift-delay", "2")
    with context:
        waiting = _drive_to_the_lift(robot)
        statuses = len(robot.status)
        changed = robot.event("storey_changed", timeout=120.0)
        assert changed["command"] is None and changed["message"].endswith("(simulated lift)")
        # the ride took the delay on the robot's clock (stamps are rounded to 0.1 ms, the sum is not)
        assert changed["t"] - waiting["t"] >= 2.0 - 1e-3
        _arrive_upstairs(robot, statuses)


def test_lift_done_when_no_mission_waits_is_an_error_event(robot_factory: Any) -> None:
    robot, context = robot_factory("lift-idle")
    with context:
        put(robot.session, robot.robot_id, "lift_done", {"v": 1, "id": "early"})
        error = robot.event("error", timeout=60.0)
        assert error["id"] == "early" and error["command"] == "lift_done"
        assert error["message"] == "the robot is not waiting at a lift"
        put(robot.session, robot.robot_id, "lift_done", b'{"v": 1, "storey": "up"}')
        bad = robot.events.wait_for(lambda e: e["kind"] == "error" and e["field"] == "storey", 60.0)
        assert bad["command"] == "lift_done"
