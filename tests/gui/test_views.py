"""The dashboard's panels without a browser: state in, widgets and actions out."""

from __future__ import annotations

import datetime as dt
import html
from typing import Any

import ipywidgets as w
import pytest

from birs_core.protocol.weights import WeightsConfig
from birs_gui.app import App
from birs_gui.state import DashboardState
from birs_gui.views.header import OFFLINE
from birs_gui.views.status import status_text
from tests.gui import replies

ROBOT = "jackal"


class Recorder:
    """Actions that only record what the buttons asked for."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, tuple[Any, ...], dict[str, Any]]] = []

    def _record(self, name: str, *args: Any, **kwargs: Any) -> None:
        self.calls.append((name, args, kwargs))

    def request_plan(self, to: str) -> None:
        self._record("request_plan", to)

    def send_goal(self, to: str, plan_id: str | None = None) -> str | None:
        if plan_id is None:
            self._record("send_goal", to)
        else:
            self._record("send_goal", to, plan_id=plan_id)
        return "g1"

    def send_tour(self, rooms: list[str] | None = None, stale_days: float | None = None) -> str | None:
        self._record("send_tour", rooms=rooms, stale_days=stale_days)
        return "t1"

    def request_missions(self) -> None:
        self._record("request_missions")

    def request_tour(self, rooms: list[str] | None = None, stale_days: float | None = None) -> None:
        self._record("request_tour", rooms=rooms, stale_days=stale_days)

    def stop(self) -> None:
        self._record("stop")

    def save_weights(self, config: WeightsConfig) -> None:
        self._record("save_weights", config)

    def save_site(self, room: str, **kwargs: Any) -> None:
        self._record("save_site", room, **kwargs)

    def names(self) -> list[str]:
        return [c[0] for c in self.calls]


@pytest.fixture(scope="module")
def building(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    return dict(replies.building_reply(tmp_path_factory.mktemp("site") / "site.json"))


def open_app(building: Any) -> tuple[App, DashboardState, Recorder]:
    """The dashboard on a robot online with ``building``, standing in CORRIDOR OUEST; its actions recorded."""
    state = DashboardState(today=replies.TODAY)
    actions = Recorder()
    application = App(state, actions)
    state.set_robot_alive(ROBOT, True)
    state.apply_building(building)
    state.apply_pose(replies.pose(1.5, 12.0, 0.0))
    return application, state, actions


@pytest.fixture
def app(building: dict[str, Any]) -> tuple[App, DashboardState, Recorder]:
    return open_app(building)


def gid(state: DashboardState, name: str) -> str:
    return next(r["global_id"] for r in state.rooms() if r["display_name"] == name)


def test_the_robot_selector_shows_offline_until_a_token_appears() -> None:
    state = DashboardState()
    application = App(state, Recorder())
    header = application.header
    assert header.robot.options == (OFFLINE,)
    assert header.robot.disabled
    assert "disconnected — the robot process is not running" in header.connection.value
    state.set_robot_alive("jackal-2", True)
    assert header.robot.value == "jackal-2"
    assert "online: jackal-2" in header.connection.value
    state.set_robot_alive("jackal-2", False)
    assert "disconnected — the robot process is not running" in header.connection.value
    assert status_text(state).startswith("disconnected")


def test_the_destination_drop_down_lists_every_room_sorted(app: tuple[App, DashboardState, Recorder]) -> None:
    application, state, _ = app
    options = list(application.header.destination.options)
    assert len(options) == 13  # both storeys
    assert options == sorted(options, key=str.casefold)
    assert options[0] == "ARCHIVES 105"
    application.header.destination.value = "CORRIDOR EST"
    assert state.destination == gid(state, "CORRIDOR EST")
    assert state.selected_room == state.destination


def test_generate_path_asks_the_planner_for_the_destination(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, actions = app
    application.header.on_generate()
    assert actions.calls == []
    assert state.plan_error == "choose a destination first"
    application.header.destination.value = "CORRIDOR EST"
    application.header.generate.click()
    assert actions.calls == [("request_plan", (gid(state, "CORRIDOR EST"),), {})]


def test_the_summary_lists_the_rooms_in_order_with_the_weight(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    application.header.destination.value = "CORRIDOR EST"
    state.apply_plan(replies.plan_reply("CORRIDOR OUEST", "CORRIDOR EST"))
    text = application.summary.text.value
    assert "CORRIDOR OUEST → CORRIDOR CENTRAL → CORRIDOR EST" in text
    assert "cost 40" in text and 'data-weight="40"' in text
    assert "W =" not in text and "w_m" not in text  # words, not the paper's symbols
    assert 'title="the planned route, the cheapest: cost 40 = ' in text  # explained on hover
    assert "room sizes" in text
    assert "route 2" in text
    assert application.summary.banner.layout.display == "none"
    assert len(application.map.waypoints.layers) == 5
    assert len(application.map.route.locations) == 5
    assert len(application.map.alternatives.layers) == len(state.plan["alternatives"])


def test_a_path_through_a_hazard_opens_the_banner_naming_the_rooms(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, actions = app
    application.header.destination.value = "ARCHIVES 105"
    state.apply_plan(replies.plan_reply("CORRIDOR OUEST", "ARCHIVES 105", hazards=("BUREAU 104",)))
    summary = application.summary
    assert summary.banner.layout.display is None
    assert '<span class="birs-warning-rooms">BUREAU 104</span>' in summary.message.value
    application.header.move.click()
    assert "send_goal" not in actions.names()  # the banner decides
    summary.go_anyway.click()
    assert actions.calls[-1] == ("send_goal", (gid(state, "ARCHIVES 105"),), {})
    assert summary.banner.layout.display == "none"


def test_pick_another_destination_clears_the_choice(app: tuple[App, DashboardState, Recorder]) -> None:
    application, state, actions = app
    application.header.destination.value = "ARCHIVES 105"
    state.apply_plan(replies.plan_reply("CORRIDOR OUEST", "ARCHIVES 105", hazards=("BUREAU 104",)))
    application.summary.pick_another.click()
    assert state.destination is None
    assert application.header.destination.value == ""
    assert application.summary.banner.layout.display == "none"
    assert "send_goal" not in actions.names()


def test_move_robot_without_a_path_plans_first_and_goes_when_it_does_not_warn(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, actions = app
    application.header.destination.value = "CORRIDOR EST"
    application.header.move.click()
    assert actions.names() == ["request_plan"]
    state.apply_plan(replies.plan_reply("CORRIDOR OUEST", "CORRIDOR EST"))
    assert actions.calls[-1] == ("send_goal", (gid(state, "CORRIDOR EST"),), {})
    application.header.stop.click()
    assert actions.names()[-1] == "stop"


def test_the_attribute_panel_shows_the_room_and_highlights_glass(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    state.selected_room = gid(state, "CORRIDOR VITRE")
    table = application.attributes.table.value
    for text in (
        "CORRIDOR VITRE",
        "C03",
        "Rez-de-chaussée",
        "69.8 m²",
        "never scanned",
        'class="birs-glass"',
        "Verre",
    ):
        assert text in table
    state.selected_room = gid(state, "SALLE DE REUNION 106")
    table = application.attributes.table.value
    assert "2026-12-01 (12 days ago)" in table
    assert "Cost to cross" in table and "W_V" not in table
    assert 'class="birs-glass"' not in table
    assert application.attributes.scan_date.value == dt.date(2026, 12, 1)


def test_a_hazard_is_shown_saved_only_after_the_robots_acknowledgement(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, actions = app
    room = gid(state, "CORRIDOR CENTRAL")
    state.selected_room = room
    panel = application.attributes
    panel.hazard.value = True
    panel.description.value = "plastering"
    panel.save.click()
    name, args, kwargs = actions.calls[-1]
    assert (name, args) == ("save_site", ("CORRIDOR CENTRAL",))
    assert kwargs == {"hazard": True, "description": "plastering", "last_scan_date": None, "set_scan": False}
    state.site_pending = {"c7": room}
    state.site_state = "saving…"
    assert "saved" not in panel.feedback.value.replace("saving", "")
    state.apply_event(replies.event("ack", "weights", "other"))
    assert state.site_state == "saving…"
    state.apply_event(replies.event("ack", "site", "c7"))
    assert state.site_state == "saved"
    assert "birs-site-saved" in panel.feedback.value


def test_saved_goes_once_the_site_controls_change_or_another_room_is_chosen(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    state.selected_room = gid(state, "CORRIDOR CENTRAL")
    panel = application.attributes
    state.site_state = "saved"
    panel.description.value = "plastering"  # no hazard: its description is not part of the status
    assert state.site_state == "saved"
    panel.hazard.value = True  # not what the room's status says
    assert state.site_state == ""
    assert "saved" not in panel.feedback.value
    state.site_state = "saved"
    state.selected_room = gid(state, "CORRIDOR EST")
    assert state.site_state == ""


def test_a_refused_site_command_says_why(app: tuple[App, DashboardState, Recorder]) -> None:
    _, state, _ = app
    state.site_pending = {"c8": "x"}
    state.apply_event(replies.event("error", "site", "c8", "room: no room named 'x'"))
    assert state.site_state == "not saved: room: no room named 'x'"
    assert state.messages[0] == "Not done: room: no room named 'x'"


@pytest.mark.parametrize(
    ("path", "text", "needle"),
    [
        ("material.glass", "-3", "-3 is not a finite number"),
        ("material.glass", "twelve", "is not a number"),
        ("area.weights", "2, 8", "needs 3 values"),
        ("scan.thresholds_days", "14, 7", "strictly increasing"),
        ("hazard.active", "", "is not a number"),
    ],
)
def test_the_weight_editor_refuses_a_bad_value_as_typed(
    app: tuple[App, DashboardState, Recorder], path: str, text: str, needle: str
) -> None:
    application, _, actions = app
    editor = application.weights
    box = next(b for b in editor.boxes.values() if "birs-weight-" + path.replace(".", "-") in b._dom_classes)
    box.value = text
    assert "birs-weight-invalid" in box._dom_classes
    assert editor.save.disabled
    name = next(n for n, b in editor.boxes.items() if b is box)
    assert needle in editor.reasons[name].value  # beside its own box
    editor.on_save()
    assert "save_weights" not in actions.names()
    editor.reset.click()
    assert "birs-weight-invalid" not in box._dom_classes
    assert not editor.save.disabled


def test_every_weight_typed_wrong_says_why_beside_its_own_box_all_at_once(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    """Issue 25, item 12: the reasons came one at a time, a screen lower, beside Save."""
    editor = app[0].weights
    typed = {
        "material_glass": ("-3", "-3 is not a finite number >= 0"),
        "hazard_active": ("", "'' is not a number"),
        "area_thresholds_m2": ("100, 50", "thresholds must be strictly increasing"),
        "scan_weights": ("1, 2", "needs 3 values, one per band of “Scan age limits”, got 2"),
    }
    for name, (text, _) in typed.items():
        editor.boxes[name].value = text
    for name, box in editor.boxes.items():
        refused = name in typed
        assert ("birs-weight-invalid" in box._dom_classes) == refused, name
        assert bool(editor.reasons[name].value) == refused, name
    for name, (_, reason) in typed.items():
        assert reason in html.unescape(editor.reasons[name].value), editor.reasons[name].value
        assert editor.reasons[name] in _row_of(editor, name).children  # right under the box
    assert editor.save.disabled and "4 values" in editor.errors.value
    editor.boxes["scan_weights"].value = "1, 2, 3"
    assert editor.reasons["scan_weights"].value == "" and editor.reasons["material_glass"].value


def _row_of(editor: Any, name: str) -> w.VBox:
    """The editor's row holding the box of field ``name``."""
    box = editor.boxes[name]
    return next(row for row in editor.widget.children if isinstance(row, w.VBox) and box in row.children)


def test_save_sends_the_weights_and_reset_restores_the_papers(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, _, actions = app
    editor = application.weights
    editor.boxes["hazard_active"].value = "1000"
    editor.boxes["area_thresholds_m2"].value = "40, 90"
    editor.save.click()
    name, (config,), _ = actions.calls[-1]
    assert name == "save_weights"
    assert config == WeightsConfig(hazard_active=1000.0, area_thresholds_m2=(40.0, 90.0))
    editor.reset.click()
    assert editor.config() == WeightsConfig()


def test_the_editor_shows_the_robots_weights_unless_being_edited(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    editor = application.weights
    state.weights = {"hazard": {"active": 900.0}}
    assert editor.boxes["hazard_active"].value == "900"
    editor.boxes["material_glass"].value = "20"
    state.weights = {"hazard": {"active": 800.0}}
    assert editor.boxes["hazard_active"].value == "900"  # the supervisor's edit is kept


def test_saved_goes_once_the_boxes_no_longer_hold_the_weights_in_force(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    editor = application.weights
    editor.boxes["hazard_active"].value = "900"
    editor.save.click()
    state.weights_state = "saved"  # the robot's acknowledgement
    state.weights = {"hazard": {"active": 900.0}}  # and the weights it has in force
    assert "birs-weights-saved" in editor.feedback.value
    editor.boxes["hazard_active"].value = "900.0"  # the same weights, written otherwise
    assert state.weights_state == "saved"
    editor.reset.click()  # the paper's weights in the boxes, not the robot's
    assert state.weights_state == ""
    assert "saved" not in editor.feedback.value
    editor.boxes["hazard_active"].value = "900"  # back to what the robot has: saved, not claimed again
    assert state.weights_state == ""


def test_the_map_has_no_tiles_and_draws_the_grid_rooms_and_doors(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    view = application.map
    assert not any(type(layer).__name__ == "TileLayer" for layer in view.map.layers)
    assert view.map.crs["name"] == "Simple"
    state.apply_map(replies.map_reply(state.storey))
    assert view.grid.url.startswith("data:image/png;base64,")
    assert [tuple(corner) for corner in view.grid.bounds] == [(-0.5, -0.5), (23.5, 39.5)]
    assert len(view.rooms.layers) == 11
    assert len(view.labels.layers) == 11
    assert len(view.doors.layers) == 10


def test_hazard_and_stale_rooms_are_coloured(
    app: tuple[App, DashboardState, Recorder], building: dict[str, Any]
) -> None:
    application, state, _ = app
    style = application.map.style
    rooms = [dict(r) for r in building["rooms"]]
    central = next(r for r in rooms if r["display_name"] == "CORRIDOR CENTRAL")
    central["hazard"] = True
    archives = next(r for r in rooms if r["display_name"] == "ARCHIVES 105")
    archives["last_scan_date"] = "2026-11-20"  # 23 days before TODAY: past the 14-day threshold
    before = dict(
        zip([r.name for r in application.map.rooms.layers], application.map.labels.layers, strict=True)
    )
    polygons = list(application.map.rooms.layers)
    state.apply_building({**building, "rooms": rooms})  # type: ignore[typeddict-item]
    assert list(application.map.rooms.layers) == polygons  # outlines recoloured in place
    after = dict(
        zip([r.name for r in application.map.rooms.layers], application.map.labels.layers, strict=True)
    )
    assert after == before  # the name markers stay too
    assert "birs-room-hazard" in after["CORRIDOR CENTRAL"].icon.html  # its name turns red
    assert "birs-room-never" in after["CORRIDOR VITRE"].icon.html
    colours = {layer.name: layer.color for layer in application.map.rooms.layers}
    dashes = {layer.name: layer.dash_array for layer in application.map.rooms.layers}
    assert colours["CORRIDOR CENTRAL"] == style.room_hazard
    assert colours["CORRIDOR VITRE"] == style.room  # never scanned: not orange, dotted
    assert dashes["CORRIDOR VITRE"] == "2 5"
    assert colours["ARCHIVES 105"] == style.room_stale
    assert "birs-room-stale" in after["ARCHIVES 105"].icon.html
    assert colours["SALLE DE REUNION 106"] == style.room  # scanned 12 days ago, under 14


def test_the_robot_arrow_moves_in_place_and_truth_is_optional(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    view = application.map
    robot = view.robot
    first = list(robot.locations)
    state.apply_pose(replies.pose(5.0, 11.5, 1.5708))
    assert view.robot is robot
    assert robot.locations != first
    tip_lat, tip_lng = robot.locations[0]
    assert tip_lat == pytest.approx(11.5 + 0.45, abs=1e-3) and tip_lng == pytest.approx(5.0, abs=1e-3)
    assert view.truth.locations == []
    state.show_truth = True
    assert view.truth.locations == []  # ground truth is for experts
    state.expert = True
    assert view.truth.locations[0][1] == pytest.approx(5.1, abs=1e-3)


def test_the_status_line_shows_state_leg_and_room(app: tuple[App, DashboardState, Recorder]) -> None:
    application, state, _ = app
    state.apply_status(replies.status("moving", 2, 4, "CORRIDOR CENTRAL"))
    assert status_text(state) == "moving · leg 2 of 4 · in CORRIDOR CENTRAL"
    assert "birs-state-moving" in application.status.line.value
    state.apply_event(replies.event("arrived", None, None, "arrived at CORRIDOR EST"))
    assert "Arrived at CORRIDOR EST" in application.status.messages.value


def test_a_new_scan_date_is_sent_with_the_hazard_box(app: tuple[App, DashboardState, Recorder]) -> None:
    application, state, actions = app
    state.selected_room = gid(state, "BUREAU 101")
    panel = application.attributes
    panel.scan_date.value = dt.date(2026, 12, 10)
    panel.save.click()
    assert actions.calls[-1] == (
        "save_site",
        ("BUREAU 101",),
        {"hazard": False, "description": "", "last_scan_date": "2026-12-10", "set_scan": True},
    )
    panel.scan_date.value = None
    panel.save.click()
    assert actions.calls[-1][2]["last_scan_date"] is None
    assert actions.calls[-1][2]["set_scan"] is False  # BUREAU 101 was never scanned: nothing to change


def test_the_weight_editor_speaks_in_words_and_shows_file_keys_only_to_experts(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    editor = app[0].weights
    shown = " ".join(
        child.value
        for row in editor.widget.children
        if isinstance(row, w.VBox)
        for child in row.children
        if isinstance(child, w.HTML)
    )
    assert "Room has a glass wall" in shown
    assert "Door opens towards the robot (pull)" in shown
    assert "Not scanned for 1–2 weeks: <b>6</b>" in shown
    assert "[m²]" in shown and "[days]" in shown
    assert "hyperedge.push" not in shown and "scan.never" not in shown
    assert editor.keys.layout.display == "none"
    editor.expert.value = True
    assert editor.keys.layout.display is None
    assert "hyperedge.push" in editor.keys.value
    editor.boxes["scan_thresholds_days"].value = "3, 10"
    bands = editor.bands["scan_weights"].value
    assert "Scanned less than 3 days ago" in bands and "Not scanned for over 10 days" in bands


@pytest.mark.parametrize("typed", ["corridor est", "CORRIDOR EST", "  Corridor   Est "])
@pytest.mark.parametrize("twice", [False, True])
def test_go_to_accepts_any_case(app: tuple[App, DashboardState, Recorder], typed: str, twice: bool) -> None:
    application, state, _ = app
    if twice:  # the destination already, typed again another way
        application.header.destination.value = "CORRIDOR EST"
    application.header.destination.value = typed
    assert state.destination == gid(state, "CORRIDOR EST")
    assert application.header.destination.value == "CORRIDOR EST"
    assert application.header.hint.value == ""


def test_go_to_accepts_a_rooms_number(app: tuple[App, DashboardState, Recorder]) -> None:
    application, state, _ = app
    room = next(r for r in state.rooms() if r["display_name"] == "ARCHIVES 105")
    application.header.destination.value = room["name"].lower()
    assert state.destination == room["global_id"]


def test_go_to_offers_the_candidates_of_an_ambiguous_name_and_one_click_chooses(
    app: tuple[App, DashboardState, Recorder], building: dict[str, Any]
) -> None:
    application, state, _ = app
    rooms = [dict(r) for r in building["rooms"]]
    for r in rooms[:2]:
        r["display_name"] = r["long_name"] = "WC Damen"
    state.apply_building({**building, "rooms": rooms})  # type: ignore[typeddict-item]
    header = application.header
    header.destination.value = "wc damen"
    assert state.destination is None
    assert "is 2 rooms" in header.hint.value
    buttons = header.candidates.children
    assert [b.description for b in buttons] == sorted(f"WC Damen ({r['name']})" for r in rooms[:2])
    chosen = buttons[1].description
    buttons[1].click()
    assert state.destination == next(r["global_id"] for r in rooms if f"WC Damen ({r['name']})" == chosen)
    assert header.destination.value == chosen
    assert header.candidates.children == ()
    assert header.hint.value == ""


def test_go_to_says_when_nothing_matches_and_keeps_no_old_destination(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, actions = app
    header = application.header
    header.destination.value = "CORRIDOR EST"
    assert state.destination is not None
    header.destination.value = "Küche"
    assert state.destination is None
    assert header.destination.value == "Küche"  # the text typed stays
    assert "No room matches “Küche”" in header.hint.value
    header.on_generate()
    assert state.plan_error == "choose a destination first"
    assert "request_plan" not in actions.names()


def test_a_refused_plan_clears_the_path_drawn_before(app: tuple[App, DashboardState, Recorder]) -> None:
    application, state, _ = app
    view = application.map
    application.header.destination.value = "CORRIDOR EST"
    plan: dict[str, Any] = dict(replies.plan_reply("CORRIDOR OUEST", "CORRIDOR EST"))
    plan.pop("v")
    state.apply_path({"v": 1, "t": 0.0, "goal_id": None, "plan": plan, "legs": [], "leg": 1})  # type: ignore[typeddict-item]
    assert view.route.locations != []  # the robot's last path, drawn while nothing else is
    state.clear_plan("no path from CORRIDOR OUEST to ARCHIVES 105")
    assert view.route.locations == []
    assert view.alternatives.layers == ()
    assert "no path" in application.summary.text.value


def test_the_legend_is_in_words_and_engineers_things_need_the_expert_switch(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, state, _ = app
    view = application.map
    names = [name for name, _ in view.legend_items()]
    assert "planned route" in names and "robot" in names
    assert "not scanned for 14 days or more" in names
    assert "A* legs" not in view.legend.value and "ground truth" not in view.legend.value
    assert view.truth_toggle.layout.display == "none"
    view.expert.value = True
    assert state.expert
    assert "A* legs" in view.legend.value and "ground truth" in view.legend.value
    assert view.truth_toggle.layout.display is None


def test_the_map_is_fitted_to_the_storeys_rooms(app: tuple[App, DashboardState, Recorder]) -> None:
    application, _, _ = app
    view = application.map
    view.fit_storey()
    (south, west), (north, east) = ((0.0, 0.0), (24.0, 40.0))
    assert view.map.center[0] == pytest.approx((south + north) / 2, abs=1.0)
    assert view.map.center[1] == pytest.approx((west + east) / 2, abs=1.0)
    assert view.map.zoom >= 4.0  # 40 m wide fills most of a 900 px view, not a third
    view.map.zoom = 4.0
    view.map.set_trait("bounds", ((0.0, 0.0), (62.5, 100.0)))  # the page reports a 1600 x 1000 px map
    assert view.map.zoom == 5.0  # refitted at once to the map's real size


def test_room_names_fit_their_room_and_shrink_or_hide_when_zoomed_out(
    app: tuple[App, DashboardState, Recorder],
) -> None:
    application, _, _ = app
    view = application.map
    view.map.zoom = 5.0
    near = {m.title: m.icon.html for m in view.labels.layers}
    assert ">CORRIDOR OUEST<" in near["CORRIDOR OUEST"]
    view.map.zoom = 1.0
    far = {m.title: m.icon.html for m in view.labels.layers}
    assert all('title="' + name + '"' in html for name, html in far.items())  # full name on hover
    assert all(">" + name + "<" not in html for name, html in far.items())  # none spills over its room
    assert sum("birs-room-label-small" in html for html in far.values()) >= 1


def test_every_event_and_state_reads_in_words_with_no_protocol_names() -> None:
    """The message line and the status line: no ``hazard_warning:``, ``waiting_lift``, nor a file's name."""
    from birs_core.protocol.messages import EVENT_KINDS, STATES
    from birs_gui.words import EVENTS
    from birs_gui.words import STATES as STATE_WORDS

    assert set(EVENTS) == set(EVENT_KINDS) and set(STATE_WORDS) == set(STATES)
    state = DashboardState()
    for kind in EVENT_KINDS:
        state.apply_event(replies.event(kind, None, None, "scanned 2026-12-13: BUREAU 101 (saved to b.site.json)"))
    for line in state.messages:
        assert not any(line.startswith(f"{kind}:") for kind in EVENT_KINDS), line
        assert "site.json" not in line
    state.set_robot_alive("jackal", True)
    state.apply_status(replies.status("waiting_lift"))
    assert status_text(state).startswith("waiting at the lift")
