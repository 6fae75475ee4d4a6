"""Issue 25 item 1: a route shows the moment it is out of date, and Move Robot then plans it again."""

from __future__ import annotations

from typing import Any

import pytest

from birs_gui.app import App
from birs_gui.state import DashboardState
from tests.gui import replies
from tests.gui.test_views import Recorder, gid, open_app


@pytest.fixture
def app(tmp_path_factory: pytest.TempPathFactory) -> tuple[App, DashboardState, Recorder]:
    application, state, actions = open_app(replies.building_reply(tmp_path_factory.mktemp("site") / "site.json"))
    application.header.destination.value = "CORRIDOR EST"
    return application, state, actions


def _plan(run: int) -> dict[str, Any]:
    reply: dict[str, Any] = dict(replies.plan_reply("CORRIDOR OUEST", "CORRIDOR EST"))
    reply["plan_id"] = f"b687e3-{run}-1"
    reply["alternatives"] = [{**a, "plan_id": f"b687e3-{run}-{i + 2}"} for i, a in enumerate(reply["alternatives"])]
    return reply


def test_a_site_acknowledgement_marks_the_route_out_of_date_and_move_robot_drives_a_fresh_plan(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, actions = app
    state.apply_plan(_plan(3))  # type: ignore[arg-type]
    assert "Out of date" not in application.summary.text.value
    state.apply_event(replies.event("ack", "site", "s1", "saved"))
    assert "Out of date: the site or the weights changed" in application.summary.text.value
    application.header.move.click()
    assert actions.calls[-1] == ("request_plan", (gid(state, "CORRIDOR EST"),), {})
    state.apply_plan(_plan(4))  # type: ignore[arg-type]
    assert actions.calls[-1] == ("send_goal", (gid(state, "CORRIDOR EST"),), {})  # no plan id: the robot's own
    assert "Out of date" not in application.summary.text.value


def test_the_robot_in_another_room_asks_once_in_words_when_another_route_was_chosen(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, actions = app
    state.apply_plan(_plan(3))  # type: ignore[arg-type]
    application.summary.choice.value = 1
    state.apply_pose(replies.pose(10.0, 12.0, 0.0, room="CORRIDOR CENTRAL"))
    assert "the robot is in CORRIDOR CENTRAL now" in application.summary.text.value
    application.header.move.click()
    assert actions.names()[-1] == "request_plan"
    state.apply_plan(_plan(4))  # type: ignore[arg-type]
    assert "send_goal" not in actions.names()
    assert "The route you chose no longer holds" in application.summary.text.value
    application.summary.choice.value = 1
    application.header.move.click()
    assert actions.calls[-1] == ("send_goal", (gid(state, "CORRIDOR EST"),), {"plan_id": "b687e3-4-2"})
    assert "The route you chose" not in application.summary.text.value


def test_no_plan_id_is_shown_in_the_robots_messages(app: tuple[App, DashboardState, Recorder]) -> None:
    application, state, _ = app
    text = ("plan b687e3-3-1 starts in SALLE 103, the robot stands in CORRIDOR CENTRAL now: the new plan "
            "b687e3-4-1 goes CORRIDOR CENTRAL → CORRIDOR EST; choose it and move again")  # fmt: skip
    state.apply_event({**replies.event("error", "goal", "g1", text), "field": "plan_id"})  # type: ignore[typeddict-item]
    assert "b687e3" not in application.status.messages.value
    assert "the new route goes CORRIDOR CENTRAL" in application.status.messages.value
    state.clear_plan(text)
    assert "b687e3" not in application.summary.text.value
