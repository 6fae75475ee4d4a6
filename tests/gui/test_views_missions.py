"""The dashboard's issue-13 widgets without a browser: route choice, scan rounds, mission records."""

from __future__ import annotations

from typing import Any

import pytest

from birs_gui.app import App
from birs_gui.state import DashboardState
from birs_gui.views.missions import mission_line
from tests.gui import replies
from tests.gui.test_views import Recorder, gid, open_app

RECORD: dict[str, Any] = {
    "v": 1, "robot_id": "jackal", "kind": "tour", "requested_by": "dashboard", "command_id": "t1",
    "plan_id": None, "started": "2026-12-13T09:30:00+00:00", "ended": "2026-12-13T09:32:00+00:00",
    "targets": [{"id": "b", "name": "BUREAU 101"}, {"id": "c", "name": "SALLE 103"}],
    "planned_rooms": [], "planned_edges": [], "planned_weight": 40.0, "stays": [], "doors": [],
    "events": [], "outcome": "arrived", "message": "arrived at SALLE 103", "truncated": False,
}  # fmt: skip


@pytest.fixture
def app(tmp_path_factory: pytest.TempPathFactory) -> tuple[App, DashboardState, Recorder]:
    application, state, actions = open_app(replies.building_reply(tmp_path_factory.mktemp("site") / "site.json"))
    return application, state, actions


def _plan_with_ids() -> dict[str, Any]:
    reply: dict[str, Any] = dict(replies.plan_reply("CORRIDOR OUEST", "CORRIDOR EST"))
    reply["plan_id"] = "x-1-1"
    reply["alternatives"] = [{**a, "plan_id": f"x-1-{i + 2}"} for i, a in enumerate(reply["alternatives"])]
    return reply


def test_choosing_route_2_marks_it_draws_it_as_the_route_and_move_robot_sends_its_plan_id(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, actions = app
    application.header.destination.value = "CORRIDOR EST"
    reply = _plan_with_ids()
    state.apply_plan(reply)  # type: ignore[arg-type]
    summary = application.summary
    assert summary.choice.layout.display is None and summary.choice.value == 0
    assert "birs-path-1 birs-path-chosen" in summary.text.value
    summary.choice.value = 1
    assert state.chosen == 1
    assert "birs-path-2 birs-path-chosen" in summary.text.value
    x, y = reply["alternatives"][0]["waypoints"][1]
    assert tuple(application.map.route.locations[1]) == (y, x)  # route 2 drawn as the route
    application.header.move.click()
    assert actions.calls[-1] == ("send_goal", (gid(state, "CORRIDOR EST"),), {"plan_id": "x-1-2"})
    state.apply_plan(reply)  # type: ignore[arg-type]
    assert state.chosen == 0  # a new plan starts from its planned route


def test_scan_round_buttons_send_the_rooms_picked_or_the_stale_days(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, actions = app
    panel = application.missions
    assert len(panel.rooms.options) == 11
    panel.go.click()
    assert "send_tour" not in actions.names()
    assert state.messages[0] == "pick the rooms of the round first"
    picked = (gid(state, "BUREAU 101"), gid(state, "SALLE 103"))
    panel.rooms.value = picked
    panel.go.click()  # the preview first (issue 25 item 2), then the round when it warns of nothing
    assert actions.calls[-1] == ("request_tour", (), {"rooms": list(picked), "stale_days": None})
    state.tour_preview = dict(replies.tour_reply("CORRIDOR OUEST", ("BUREAU 101", "SALLE 103")))
    assert actions.calls[-1] == ("send_tour", (), {"rooms": list(picked), "stale_days": None})
    panel.days.value = 3
    panel.stale.click()
    state.tour_preview = dict(replies.tour_reply("CORRIDOR OUEST", ("BUREAU 101", "SALLE 103")))
    assert actions.calls[-1] == ("send_tour", (), {"rooms": None, "stale_days": 3.0})
    panel.preview.click()
    assert actions.calls[-1] == ("request_tour", (), {"rooms": list(picked), "stale_days": None})
    panel.preview_stale.click()
    assert actions.calls[-1] == ("request_tour", (), {"rooms": None, "stale_days": 3.0})


PREVIEW: dict[str, Any] = {
    "v": 1, "start": "CORRIDOR OUEST", "order": ["SALLE 103", "BUREAU 101"], "order_ids": [], "legs": [],
    "total_weight": 52.0, "warning": {"active": False, "message": "", "rooms": []}, "unreachable": [],
    "method": "exact",
}  # fmt: skip


def _round_path(goal_id: str, order: list[str], room: int, t: float = 1.0) -> Any:
    """The robot's PathMessage of a scan round under way, at ``t`` [s]."""
    plan = dict(replies.plan_reply("CORRIDOR OUEST", "BUREAU 101"))
    return {"v": 1, "t": t, "goal_id": goal_id, "plan": plan, "legs": [], "leg": 1, "plan_id": None,
            "tour_order": order, "tour_room": room}  # fmt: skip


def test_the_order_shown_before_a_round_is_listed_and_numbered_on_the_map(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    state.tour_preview = dict(PREVIEW)
    assert "Scan round from CORRIDOR OUEST, cost 52" in application.missions.order.value
    assert [m.name for m in application.map.tour_marks.layers] == ["round room 1", "round room 2"]


def test_show_stale_rooms_answers_while_a_round_is_under_way_until_a_new_mission_starts(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    """Issue 25, item 4: the round under way (or the last one) hid the order asked for."""
    application, state, _ = app
    panel = application.missions
    state.apply_path(_round_path("t1", ["ATELIER 107"], 1))
    state.tour_preview = {**PREVIEW, "order": ["SALLE 103", "BUREAU 101", "ATELIER 107"]}
    assert "Scan round from CORRIDOR OUEST" in panel.order.value and panel.order.value.count("<li") == 3
    assert len(application.map.tour_marks.layers) == 3
    state.apply_path(_round_path("t1", ["ATELIER 107"], 1, t=2.0))  # the same round replans
    assert "Scan round from CORRIDOR OUEST" in panel.order.value
    state.apply_path(_round_path("t2", ["BUREAU 101", "SALLE 103"], 1))  # a new round: its order now
    assert state.tour_preview is None
    assert "room 1 of 2" in panel.order.value and len(application.map.tour_marks.layers) == 2


def test_show_stale_rooms_says_in_words_why_it_shows_no_order(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    panel = application.missions
    state.tour_note = "no order: no room of this storey has gone 30 days or more without a scan"
    assert "no room of this storey has gone 30 days or more without a scan" in panel.order.value
    state.tour_note = ""
    state.tour_preview = {**PREVIEW, "order": [], "unreachable": ["ARCHIVES 105", "BUREAU 104"]}
    unreached = "no room of the round can be reached from CORRIDOR OUEST: ARCHIVES 105, BUREAU 104"
    assert unreached in panel.order.value
    state.tour_preview = {**PREVIEW, "unreachable": ["ARCHIVES 105"]}
    assert "ARCHIVES 105 cannot be reached" in panel.order.value and panel.order.value.count("<li") == 2


def test_the_round_order_and_the_robots_route_follow_its_path_message(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    plan = dict(replies.plan_reply("CORRIDOR OUEST", "BUREAU 101"))
    state.apply_path({"v": 1, "t": 1.0, "goal_id": "t1", "plan": plan, "legs": [], "leg": 1,  # type: ignore[typeddict-item]
                      "plan_id": None, "tour_order": ["BUREAU 101", "SALLE 103"], "tour_room": 1})  # fmt: skip
    panel = application.missions
    assert "room 1 of 2" in panel.order.value and panel.order.value.count("<li") == 2
    assert " → ".join(plan["rooms"]) in panel.driving.value
    marks = application.map.tour_marks.layers  # the order on the map: 1, 2 at the rooms' centres
    assert [m.name for m in marks] == ["round room 1", "round room 2"]
    centre = next(r["center"] for r in state.rooms() if r["display_name"] == "SALLE 103")
    assert tuple(marks[1].location) == (centre[1], centre[0])


def test_a_round_begun_in_one_of_its_rooms_marks_that_room_here(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    """Issue 26: the room the robot stands in stays in the round, first, marked "(here)"."""
    application, state, _ = app
    plan = dict(replies.plan_reply("SALLE 103", "SALLE 103"))
    state.apply_path({"v": 1, "t": 1.0, "goal_id": "t1", "plan": plan, "legs": [], "leg": 1,  # type: ignore[typeddict-item]
                      "plan_id": None, "tour_order": ["SALLE 103", "BUREAU 101"], "tour_room": 1,
                      "tour_here": True})  # fmt: skip
    items = application.missions.order.value.split("<li")[1:]
    assert len(items) == 2 and "SALLE 103" in items[0] and "(here)" in items[0] and "(here)" not in items[1]


def test_mission_records_are_listed_in_words_and_one_is_drawn_on_the_map(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    assert "no mission recorded yet" in application.missions.list.value
    rooms = [{"id": gid(state, n), "name": n} for n in ("CORRIDOR OUEST", "CORRIDOR CENTRAL", "BUREAU 101")]
    record = {**RECORD, "planned_rooms": rooms}
    state.missions = [record]
    text = application.missions.list.value
    assert "scan round of 2 rooms (BUREAU 101, SALLE 103): done" in text
    assert "CORRIDOR OUEST → CORRIDOR CENTRAL → BUREAU 101" in text
    assert application.map.mission.locations == []
    application.missions.draw.value = 0
    assert state.mission_shown == 0
    assert len(application.map.mission.locations) == 3
    assert mission_line({**record, "kind": "goal", "outcome": "replaced"}).endswith(
        "to BUREAU 101: replaced by a new mission. Planned: CORRIDOR OUEST → CORRIDOR CENTRAL → BUREAU 101"
    )


def test_a_click_on_a_dashed_route_on_the_map_chooses_it(app: tuple[App, DashboardState, Recorder]) -> None:
    application, state, actions = app
    application.header.destination.value = "CORRIDOR EST"
    state.apply_plan(_plan_with_ids())  # type: ignore[arg-type]
    route_2 = application.map.alternatives.layers[0]
    assert route_2.name == "path 2"
    route_2._handle_mouse_events(None, {"type": "click", "coordinates": [0.0, 0.0]}, None)  # as the page sends it
    assert state.chosen == 1
    assert application.summary.choice.value == 1
    assert [line.name for line in application.map.alternatives.layers] == ["path 1", "path 3"][: len(
        application.map.alternatives.layers
    )]
    application.header.move.click()
    assert actions.calls[-1][2] == {"plan_id": "x-1-2"}


def test_a_rounds_numbers_stay_on_its_own_storey_and_a_lift_ride_is_named_in_the_route(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    """Issue 25, item 11: ground-floor numbers floated over 1er étage; the route never said it took the lift."""
    application, state, _ = app
    state.tour_preview = dict(PREVIEW)
    ground = state.storey
    assert len(application.map.tour_marks.layers) == 2
    upstairs = next(r["storey"] for r in state.rooms() if r["storey"] != ground)
    state.storey = upstairs
    assert application.map.tour_marks.layers == ()
    state.storey = ground
    assert len(application.map.tour_marks.layers) == 2
    state.plan = dict(replies.plan_reply("CORRIDOR EST", "COULOIR ETAGE"))
    rooms = application.summary.text.value
    assert "CORRIDOR EST → by lift " in rooms and " to 1er étage → " in rooms
