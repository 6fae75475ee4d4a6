"""Issue 25 item 5: the page says when the robot cannot be reached, and its buttons say they need it."""

from __future__ import annotations

from birs_gui.app import App
from birs_gui.state import DISCONNECTED, DashboardState
from birs_gui.views.status import status_text
from tests.gui import replies
from tests.gui.test_views import ROBOT, Recorder

SILENCE_S = 3.5  # DashboardConfig.silence_s


def _online() -> tuple[App, DashboardState, Recorder]:
    state = DashboardState(today=replies.TODAY)
    actions = Recorder()
    application = App(state, actions)
    state.set_robot_alive(ROBOT, True)
    state.heard(100.0)
    state.apply_status(replies.status("idle"))
    return application, state, actions


def test_a_robot_silent_for_longer_than_the_limit_is_shown_disconnected_though_its_token_is_up() -> None:
    application, state, _ = _online()
    state.check_silence(100.0 + SILENCE_S - 0.1, SILENCE_S)
    assert "online: jackal" in application.header.connection.value
    state.check_silence(100.0 + SILENCE_S + 0.1, SILENCE_S)
    assert state.online and not state.connected()  # the token is still up: Zenoh's lease has not run out
    assert DISCONNECTED in application.header.connection.value
    assert "birs-connection-offline" in application.header.connection.value
    assert status_text(state).startswith(DISCONNECTED)
    assert "birs-state-offline" in application.status.line.value


def test_the_next_status_brings_a_silent_robot_back_online() -> None:
    application, state, _ = _online()
    state.check_silence(200.0, SILENCE_S)
    state.heard(201.0)
    state.apply_status(replies.status("idle"))
    assert state.connected()
    assert "online: jackal" in application.header.connection.value
    assert "robot jackal answers again" in state.messages
    assert status_text(state).startswith("idle")


def test_move_robot_and_generate_path_say_they_need_the_robot_instead_of_doing_nothing() -> None:
    application, state, actions = _online()
    state.check_silence(200.0, SILENCE_S)
    header = application.header
    assert not header.move.disabled  # pressable: a greyed button would say nothing
    header.move.click()
    assert actions.calls == []
    assert f"Move Robot needs the robot: {DISCONNECTED}." in header.hint.value
    header.generate.click()
    assert actions.calls == []
    assert "Generate path needs the robot" in header.hint.value
    state.heard(201.0)
    assert header.hint.value == ""  # back: the line goes


def test_a_robot_whose_token_went_is_disconnected_and_not_silent_once_it_is_back() -> None:
    application, state, _ = _online()
    state.check_silence(200.0, SILENCE_S)
    state.set_robot_alive(ROBOT, False)
    assert DISCONNECTED in application.header.connection.value
    state.set_robot_alive(ROBOT, True)
    assert state.connected()
    assert "online: jackal" in application.header.connection.value
