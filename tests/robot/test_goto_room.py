"""A GoToRoom goal followed through the service's publications (``robot/goto_room.py``), without ROS."""

from __future__ import annotations

from typing import Any

import pytest

from birs_core.robot.goto_room import ARRIVED, REFUSED, STOPPED, GoalWatch, route_left

ID = "ros2:/birs/go_to_room#1"


def _event(
    kind: str, message: str, command_id: str = ID, command: str | None = None, room: str | None = None
) -> dict[str, Any]:
    return {
        "v": 1,
        "t": 0.0,
        "kind": kind,
        "message": message,
        "id": command_id,
        "command": command,
        "field": "",
        "room": room,
    }


def _status(goal_id: str, room: str, leg: int = 1, legs: int = 3) -> dict[str, Any]:
    return {"goal_id": goal_id, "goal": "SALLE 103", "current_room": room, "leg": leg, "legs": legs}


def _pose(x: float, y: float, room: str) -> dict[str, Any]:
    return {"estimate": {"x": x, "y": y, "yaw": 0.0}, "room": room}


def test_a_goal_acknowledged_then_arrived_ends_arrived_with_the_rooms_driven_in_order() -> None:
    watch = GoalWatch(ID)
    watch.see("events", _event("ack", "going to SALLE 103 via A → B", command="goal"))
    for room in ("A", "A", "B", "SALLE 103"):
        watch.see("status", _status(ID, room))
        watch.see("pose", _pose(0.0, 0.0, room))
    watch.see("events", _event("arrived", "arrived after 3 legs", room="SALLE 103"))
    assert watch.wait(0.0)
    assert (watch.outcome, watch.message, watch.rooms) == (
        ARRIVED,
        "arrived after 3 legs",
        ["A", "B", "SALLE 103"],
    )


@pytest.mark.parametrize(
    ("events", "outcome"),
    [
        ([_event("error", "plan 'x' is unknown", command="goal")], REFUSED),
        (
            [_event("ack", "going to B: replaced by a later command before it started", command="goal")],
            STOPPED,
        ),
        ([_event("ack", "going to B via A → B", command="goal"), _event("stopped", "stopped")], STOPPED),
    ],
)
def test_each_end_of_a_goal_is_its_outcome(events: list[dict[str, Any]], outcome: str) -> None:
    watch = GoalWatch(ID)
    for event in events:
        watch.see("events", event)
    assert watch.outcome == outcome and watch.message == events[-1]["message"]


def test_another_goal_taking_over_ends_this_one_stopped_as_replaced_and_other_ids_are_ignored() -> None:
    watch = GoalWatch(ID)
    watch.see("events", _event("arrived", "arrived", command_id="other"))
    assert not watch.wait(0.0)
    watch.see("events", _event("ack", "going to SALLE 103 via A", command="goal"))
    watch.see("status", _status("p7", "A"))
    assert watch.outcome == STOPPED and "replaced by another mission" in watch.message


def test_the_feedback_gives_the_leg_the_room_and_the_route_left_along_the_storeys_legs() -> None:
    watch = GoalWatch(ID)
    watch.see("events", _event("ack", "going to SALLE 103 via A", command="goal"))
    watch.see("status", _status(ID, "A", leg=2, legs=3))  # one leg driven on another storey
    watch.see("path", {"goal_id": ID, "leg": 1, "legs": [[[0, 0], [4, 0]], [[4, 0], [4, 3]]]})
    watch.see("pose", _pose(1.0, 0.0, "A"))
    feedback = watch.feedback()
    assert (feedback.leg, feedback.legs, feedback.current_room) == (2, 3, "A")
    assert feedback.distance_left == pytest.approx(6.0)
    assert feedback.distance_left == pytest.approx(
        route_left([[[0, 0], [4, 0]], [[4, 0], [4, 3]]], 1, (1.0, 0.0))
    )
