"""Issue 25 items 2 and 3: a scan round asks before crossing a hazard, and a stopped one resumes."""

from __future__ import annotations

from typing import Any

import pytest

from birs_gui.app import App
from birs_gui.state import DashboardState
from birs_gui.views.status import status_text
from tests.gui import replies
from tests.gui.test_views import Recorder, gid, open_app


@pytest.fixture
def app(tmp_path_factory: pytest.TempPathFactory) -> tuple[App, DashboardState, Recorder]:
    application, state, actions = open_app(replies.building_reply(tmp_path_factory.mktemp("site") / "site.json"))
    return application, state, actions


ROUND = ("CORRIDOR EST", "BUREAU 101")


def test_a_round_through_a_hazard_asks_go_anyway_and_is_sent_only_on_yes(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, actions = app
    panel = application.missions
    picked = tuple(gid(state, name) for name in ROUND)
    panel.rooms.value = picked
    panel.go.click()
    assert actions.names() == ["request_tour"]
    state.tour_preview = dict(replies.tour_reply("CORRIDOR OUEST", ROUND, hazards=("CORRIDOR CENTRAL",)))
    assert "send_tour" not in actions.names()
    assert panel.ask.layout.display is None
    assert "The round passes through a hazard: CORRIDOR CENTRAL. Go anyway?" in panel.question.value
    panel.go_anyway.click()
    assert actions.calls[-1] == ("send_tour", (), {"rooms": list(picked), "stale_days": None})
    assert panel.ask.layout.display == "none"


def test_a_round_through_a_hazard_is_not_sent_on_no(app: tuple[App, DashboardState, Recorder]) -> None:
    application, state, actions = app
    panel = application.missions
    panel.stale.click()
    state.tour_preview = dict(replies.tour_reply("CORRIDOR OUEST", ROUND, hazards=("CORRIDOR CENTRAL",)))
    panel.cancel.click()
    assert "send_tour" not in actions.names()
    assert panel.ask.layout.display == "none" and state.tour_note == "round not sent"
    panel.go_anyway.click()  # hidden, and nothing waits any more
    assert "send_tour" not in actions.names()


def test_a_round_whose_preview_is_refused_is_not_sent(app: tuple[App, DashboardState, Recorder]) -> None:
    application, state, actions = app
    application.missions.stale.click()
    state.tour_note = "no order: no room of this storey has gone 14 days or more without a scan"
    state.tour_preview = dict(replies.tour_reply("CORRIDOR OUEST", ROUND))  # a later Show order's
    assert "send_tour" not in actions.names()


def test_the_same_preview_again_still_sends_the_round(app: tuple[App, DashboardState, Recorder]) -> None:
    """Show order, then Scan these rooms: the robot's second answer equals the first."""
    application, state, actions = app
    panel = application.missions
    panel.rooms.value = tuple(gid(state, name) for name in ROUND)
    reply = dict(replies.tour_reply("CORRIDOR OUEST", ROUND))
    state.tour_preview = reply
    panel.go.click()
    state.tour_preview = dict(reply)
    assert actions.names()[-1] == "send_tour"


THREE = ["BUREAU 101", "LABORATOIRE 102", "SALLE 103"]
STOPPED = (
    "round stopped: 1 of 3 rooms scanned in 40 s (BUREAU 101); not scanned: LABORATOIRE 102, "
    "SALLE 103 (stopped by the supervisor)"
)


def _round_path(goal_id: str, order: list[str], room: int) -> Any:
    plan = dict(replies.plan_reply("CORRIDOR OUEST", "BUREAU 101"))
    return {"v": 1, "t": 1.0, "goal_id": goal_id, "plan": plan, "legs": [], "leg": 1, "plan_id": None,
            "tour_order": order, "tour_room": room}  # fmt: skip


def _event(kind: str, message: str, room: str | None = None) -> Any:
    return {**replies.event(kind, None, "t1", message), "room": room}


def _status(state: str, message: str) -> Any:
    return {**replies.status(state, room="BUREAU 101"), "goal_id": "t1", "message": message}


def test_a_stopped_round_offers_resume_round_which_sends_the_rooms_not_scanned(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, actions = app
    panel = application.missions
    state.apply_path(_round_path("t1", THREE, 1))
    assert panel.resume.layout.display == "none"
    state.apply_event(_event("scanned", "scanned 2026-12-13: BUREAU 101, CORRIDOR CENTRAL (saved to site.json)"))
    state.apply_event(_event("stopped", STOPPED, "BUREAU 101"))
    assert panel.resume.layout.display is None
    assert panel.resume.description == "Resume round (2 left)"
    assert "Round stopped: 1 of 3 rooms scanned in 40 s (BUREAU 101)" in panel.outcome.value
    state.apply_status(_status("stopped", STOPPED))
    assert status_text(state).startswith("Round stopped: 1 of 3 rooms scanned")
    panel.resume.click()
    left = [gid(state, "LABORATOIRE 102"), gid(state, "SALLE 103")]
    assert actions.calls[-1] == ("request_tour", (), {"rooms": left, "stale_days": None})
    state.tour_preview = dict(replies.tour_reply("BUREAU 101", ("LABORATOIRE 102", "SALLE 103")))
    assert actions.calls[-1] == ("send_tour", (), {"rooms": left, "stale_days": None})
    state.apply_path(_round_path("t2", ["LABORATOIRE 102", "SALLE 103"], 1))  # the resumed round
    assert panel.resume.layout.display == "none" and panel.outcome.value == ""


def test_a_round_done_is_said_in_words_not_arrived_after_n_legs(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    state.apply_path(_round_path("t1", THREE, 1))
    state.apply_event(_event("arrived", "arrived after 2 legs", "BUREAU 101"))
    assert state.messages[0] == "reached BUREAU 101"
    state.apply_status(_status("arrived", "room 3 of 3: arrived after 4 legs"))
    assert "arrived after" not in status_text(state)
    done = "round done: 3 rooms scanned in 6 min 12 s (BUREAU 101, LABORATOIRE 102, SALLE 103)"
    state.apply_event(_event("arrived", done, "SALLE 103"))
    assert state.messages[0] == "Round done: 3 rooms scanned in 6 min 12 s (BUREAU 101, LABORATOIRE 102, SALLE 103)"
    assert status_text(state).startswith("Round done: 3 rooms scanned in 6 min 12 s")
    assert "arrived after" not in application.status.line.value
    assert "Round done: 3 rooms scanned" in application.missions.outcome.value
    assert application.missions.resume.layout.display == "none"  # it arrived: nothing to resume
