"""The lift panel and the map following the robot's storey, on the real sample building's replies."""

from __future__ import annotations

from typing import Any

import pytest

from birs_core.protocol import messages as msg
from birs_gui.app import App
from birs_gui.state import DashboardState
from tests.gui import replies
from tests.gui.test_views import ROBOT, Recorder


class LiftRecorder(Recorder):
    """The recorder of test_views, able to send cmd/lift_done too."""

    def lift_done(self) -> None:
        self._record("lift_done")


def _storey(building: dict[str, Any], name: str) -> str:
    return next(s["global_id"] for s in building["storeys"] if s["name"] == name)


def _status(state: str, storey: str, storey_name: str, lift: dict[str, Any] | None, message: str = "") -> Any:
    document = {**replies.status(state, 1, 1, "CORRIDOR EST"), "message": message,
                "storey": storey, "storey_name": storey_name, "lift": lift}  # fmt: skip
    return msg.check(document, msg.Status)


@pytest.fixture
def page(tmp_path_factory: pytest.TempPathFactory) -> tuple[App, DashboardState, LiftRecorder, dict[str, Any]]:
    building = dict(replies.building_reply(tmp_path_factory.mktemp("site") / "site.json"))
    state = DashboardState(today=replies.TODAY)
    actions = LiftRecorder()
    app = App(state, actions)
    state.set_robot_alive(ROBOT, True)
    state.apply_building(building)  # type: ignore[arg-type]
    return app, state, actions, building


def _change(building: dict[str, Any]) -> dict[str, Any]:
    plan = replies.plan_reply("CORRIDOR EST", "COULOIR ETAGE")
    (change,) = plan["storey_changes"]
    assert change["to_storey"] == _storey(building, "1er étage")
    return dict(change)


def test_the_lift_panel_shows_only_while_waiting_and_its_button_sends_lift_done(page: Any) -> None:
    app, state, actions, building = page
    assert app.lift is not None and app.lift.widget.layout.display == "none"
    ground = _storey(building, "Rez-de-chaussée")
    change = _change(building)
    state.apply_status(_status("moving", ground, "Rez-de-chaussée", None))
    assert app.lift.widget.layout.display == "none"
    state.apply_status(_status("waiting_lift", ground, "Rez-de-chaussée", change, change["message"]))
    assert app.lift.widget.layout.display == "flex"
    assert app.lift.button.description == "Robot is on 1er étage"
    assert "take the robot to 1er étage by lift Ascenseur A" in app.lift.message.value
    app.lift.button.click()
    assert actions.names() == ["lift_done"] and app.lift.button.disabled
    state.apply_status(_status("moving", _storey(building, "1er étage"), "1er étage", None))
    assert app.lift.widget.layout.display == "none" and not app.lift.button.disabled


def test_the_map_follows_the_robot_to_the_first_storey_and_keeps_a_storey_picked_by_hand(page: Any) -> None:
    app, state, _, building = page
    ground, upper = _storey(building, "Rez-de-chaussée"), _storey(building, "1er étage")
    state.apply_status(_status("moving", ground, "Rez-de-chaussée", None))
    assert state.storey == ground and app.header.storey.value == ground
    state.storey = upper  # the supervisor looks upstairs while the robot is still below
    state.apply_status(_status("moving", ground, "Rez-de-chaussée", None))
    assert state.storey == upper
    state.storey = ground
    state.apply_pose({**replies.pose(38.6, 22.3, 0.0, "COULOIR ETAGE"), "storey": upper})  # type: ignore[typeddict-item]
    assert state.storey == upper and app.header.storey.value == upper
    assert {r["display_name"] for r in state.rooms_on(state.storey)} == {"COULOIR ETAGE", "BUREAU 201"}


def test_actions_without_lift_done_get_no_lift_panel(tmp_path_factory: pytest.TempPathFactory) -> None:
    state = DashboardState(today=replies.TODAY)
    assert App(state, Recorder()).lift is None


def test_the_map_draws_the_route_of_the_storey_shown_only(page: Any) -> None:
    app, state, _, building = page
    ground, upper = _storey(building, "Rez-de-chaussée"), _storey(building, "1er étage")
    plan = replies.plan_reply("CORRIDOR OUEST", "COULOIR ETAGE")
    (change,) = plan["storey_changes"]
    state.storey = ground
    state.apply_plan(plan)
    below = app.map.route.locations
    assert tuple(below[-1]) == (change["enter"][1], change["enter"][0])  # (lat, lng): up to the lift
    assert len(below) == 2 * change["step"] + 2
    state.storey = upper
    above = app.map.route.locations
    assert tuple(above[0]) == (change["leave"][1], change["leave"][0]) and len(above) == 2
    assert len(below) + len(above) == len(plan["waypoints"]) + 1
