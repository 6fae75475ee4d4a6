"""Issue 25 items 2 and 3: a scan round asks before crossing a hazard, and a stopped one resumes."""

from __future__ import annotations

import pytest

from birs_gui.app import App
from birs_gui.state import DashboardState
from tests.gui import replies
from tests.gui.test_views import ROBOT, Recorder, gid


@pytest.fixture
def app(tmp_path_factory: pytest.TempPathFactory) -> tuple[App, DashboardState, Recorder]:
    state = DashboardState(today=replies.TODAY)
    actions = Recorder()
    application = App(state, actions)
    state.set_robot_alive(ROBOT, True)
    state.apply_building(replies.building_reply(tmp_path_factory.mktemp("site") / "site.json"))
    state.apply_pose(replies.pose(1.5, 12.0, 0.0))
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
