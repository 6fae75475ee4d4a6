"""The dashboard state: robots coming and going, acknowledgements, the room the robot is in."""

from __future__ import annotations

from birs_gui.state import DashboardState
from tests.gui import replies


def test_the_first_robot_up_is_followed_and_stays_followed_while_away() -> None:
    state = DashboardState()
    state.set_robot_alive("b", True)
    state.set_robot_alive("a", True)
    assert (state.robots, state.robot_id, state.online) == (["a", "b"], "b", True)
    state.set_robot_alive("b", False)
    assert (state.robots, state.robot_id, state.online) == (["a"], "b", False)
    state.set_robot_alive("b", True)
    assert state.online


def test_weights_are_shown_saved_only_on_their_acknowledgement() -> None:
    state = DashboardState()
    state.weights_pending = "w1"
    state.weights_state = "saving…"
    state.apply_event(replies.event("ack", "site", "w1"))
    assert state.weights_state == "saving…"
    state.apply_event(replies.event("error", "weights", "w1", "area.weights: needs 3 values"))
    assert state.weights_state == "not saved: area.weights: needs 3 values"
    assert state.weights_pending is None


def test_mission_events_go_to_the_messages_newest_first_and_acks_of_saves_do_not() -> None:
    state = DashboardState(messages_kept=2)
    state.site_pending = {"s1": "room"}
    state.apply_event(replies.event("ack", "site", "s1"))
    assert state.messages == []
    for kind in ("blocked", "replanned", "arrived"):
        state.apply_event(replies.event(kind, None, None, kind + "!"))
    assert state.messages == ["Arrived!", "Took another way: replanned!"]


def test_the_robots_room_comes_from_its_pose_then_its_status() -> None:
    state = DashboardState()
    assert state.current_room() is None
    state.apply_status(replies.status("idle", room="BUREAU 104"))
    assert state.current_room() == "BUREAU 104"
    state.apply_pose(replies.pose(1.0, 12.0, 0.0, room="CORRIDOR OUEST"))
    assert state.current_room() == "CORRIDOR OUEST"
    assert state.pose_count == 1


def test_stale_rooms_follow_the_last_scan_threshold_in_force() -> None:
    state = DashboardState()
    assert state.stale_days() == 14.0
    state.weights = {"scan": {"thresholds_days": [3.0, 30.0], "weights": [1.0, 2.0, 3.0]}}
    assert state.stale_days() == 30.0
