"""The header: robot selector, storey selector, destination drop-down and the three mission buttons.

**Go to** takes a room in any case, by display name, Name, LongName or number
(:func:`birs_gui.rooms.match_room`): one room is chosen at once, several are offered as buttons,
none is said so under the box. Nothing typed is silently ignored.

While the robot cannot be reached (:meth:`DashboardState.connected`) the header says
"disconnected — the robot process is not running", and Generate path, Move Robot and Stop stay
pressable but say under the box that they need the robot: a greyed button does nothing, and the
supervisor would not know why.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from typing import Any

import ipywidgets as w

from birs_gui.guard import LOGGER
from birs_gui.rooms import match_room
from birs_gui.state import DISCONNECTED, DashboardState
from birs_gui.views import Actions

__all__ = ["OFFLINE", "Header", "room_labels"]

OFFLINE = "offline"
"""What the robot selector shows while no robot's liveliness token is up."""


def room_labels(rooms: Sequence[Mapping[str, Any]]) -> dict[str, str]:
    """Drop-down label → room GlobalId, sorted by label; a display name used twice gets its Name.

    >>> room_labels([{"display_name": "B", "name": "2", "global_id": "g2"},
    ...              {"display_name": "A", "name": "1", "global_id": "g1"}])
    {'A': 'g1', 'B': 'g2'}
    """
    counts: dict[str, int] = {}
    for room in rooms:
        counts[room["display_name"]] = counts.get(room["display_name"], 0) + 1
    labels = {}
    for room in rooms:
        label = room["display_name"]
        if counts[label] > 1:
            label = f"{label} ({room['name'] or room['global_id']})"
        labels[label] = room["global_id"]
    return dict(sorted(labels.items(), key=lambda item: item[0].casefold()))


class Header:
    """Choosing a robot, a storey and a destination; Generate path, Move Robot, Stop."""

    def __init__(self, state: DashboardState, actions: Actions) -> None:
        self.state = state
        self.actions = actions
        self._labels: dict[str, str] = {}
        self._move_when_planned = False  # Move Robot pressed before any path to this destination
        self._fresh = False  # that plan replaces one out of date: drive it without its plan id
        self._typing = False  # the destination is being cleared because of what is typed
        self.robot = w.Dropdown(description="Robot", options=[OFFLINE], value=OFFLINE, disabled=True)
        self.robot.add_class("birs-robot")
        self.connection = w.HTML()
        self.connection.add_class("birs-connection")
        self.storey = w.Dropdown(description="Storey", options=[])
        self.storey.add_class("birs-storey")
        self.destination = w.Combobox(
            description="Go to",
            placeholder="room name or number",
            ensure_option=False,
            continuous_update=True,
        )
        self.destination.add_class("birs-destination")
        self.hint = w.HTML()
        self.hint.add_class("birs-destination-hint")
        self.candidates = w.HBox(layout=w.Layout(flex_flow="row wrap"))
        self.candidates.add_class("birs-candidates")
        self.generate = w.Button(description="Generate path", icon="route", button_style="info")
        self.generate.add_class("birs-generate")
        self.move = w.Button(description="Move Robot", icon="play", button_style="success")
        self.move.add_class("birs-move")
        self.stop = w.Button(description="Stop", icon="stop", button_style="danger")
        self.stop.add_class("birs-stop")
        buttons = w.HBox(
            [self.robot, self.connection, self.storey, self.destination, self.generate, self.move, self.stop],
            layout=w.Layout(flex_flow="row wrap", align_items="center"),
        )
        self.widget = w.VBox(
            [buttons, w.HBox([self.hint, self.candidates], layout=w.Layout(align_items="center"))]
        )
        self.widget.add_class("birs-header")

        self.robot.observe(self._on_robot_chosen, names=["value"])
        self.storey.observe(self._on_storey_chosen, names=["value"])
        self.destination.observe(self._on_destination_typed, names=["value"])
        self.generate.on_click(lambda _: self.on_generate())
        self.move.on_click(lambda _: self.on_move())
        self.stop.on_click(lambda _: self.on_stop())
        state.observe(self._on_robots, names=["robots", "robot_id", "online", "silent"])
        state.observe(self._on_building, names=["building", "storey"])
        state.observe(self._on_destination, names=["destination"])
        state.observe(self._on_plan, names=["plan", "plan_error"])
        self._on_robots()
        self._on_building()

    # state → widgets
    def _on_robots(self, _: object = None) -> None:
        state = self.state
        robots = list(state.robots)
        if state.robot_id is not None and state.robot_id not in robots:
            robots = sorted([*robots, state.robot_id])
        options = robots or [OFFLINE]
        if list(self.robot.options) != options:
            self.robot.options = options
        self.robot.value = state.robot_id if state.robot_id in robots else options[0]
        self.robot.disabled = not robots
        up = state.connected()
        if up and self.hint.value.startswith('<span class="birs-needs-robot"'):
            self.hint.value = ""  # before the connection: the page never shows online beside the hint
        label = f"online: {state.robot_id}" if up else DISCONNECTED
        self.connection.value = (
            f'<span class="birs-connection-{"online" if up else "offline"}">{html.escape(label)}</span>'
        )
        for button in (self.generate, self.move, self.stop):
            button.tooltip = "" if up else f"needs the robot: {DISCONNECTED}"

    def _needs_robot(self, button: str) -> bool:
        """Say under the box that ``button`` needs the robot, when it cannot be reached; True then."""
        if self.state.connected():
            return False
        self._move_when_planned = False
        text = html.escape(f"{button} needs the robot: {DISCONNECTED}.")
        self.hint.value = f'<span class="birs-needs-robot">{text}</span>'
        return True

    def _on_building(self, _: object = None) -> None:
        building = self.state.building
        storeys = [] if building is None else building["storeys"]
        self.storey.options = [(s["name"], s["global_id"]) for s in storeys]
        if self.state.storey is not None and storeys:
            self.storey.value = self.state.storey
        self._labels = room_labels(self.state.rooms())
        self.destination.options = list(self._labels)
        self._on_destination()

    def _on_destination(self, _: object = None) -> None:
        if self._typing:  # the text typed stays in the box, with what it matches under it
            return
        target = self.state.destination
        label = next((k for k, v in self._labels.items() if v == target), "")
        self.hint.value = ""
        self.candidates.children = ()
        if self.destination.value != label:
            self.destination.value = label

    # widgets → state and actions
    def _on_robot_chosen(self, change: dict[str, Any]) -> None:
        if change["new"] not in (OFFLINE, None) and change["new"] != self.state.robot_id:
            self.state.robot_id = change["new"]

    def _on_storey_chosen(self, change: dict[str, Any]) -> None:
        if change["new"] is not None:
            self.state.storey = change["new"]

    def _on_destination_typed(self, change: dict[str, Any]) -> None:
        text = str(change["new"] or "")
        found = match_room(text, self.state.rooms(), self._labels)
        self._offer(text, found.candidates, exact=found.exact)
        if found.room is not None and found.room != self.state.destination:
            self.choose(found.room)
        elif found.room is not None:
            self._on_destination()  # the same room, typed another way: show its label
        elif found.room is None and self.state.destination is not None:
            self._typing = True  # no room, or several: no destination until one is chosen
            try:
                with self.state.hold_trait_notifications():
                    self.state.destination = None
                    self.state.clear_plan()
            finally:
                self._typing = False

    def choose(self, room: str) -> None:
        """Make ``room`` (GlobalId) the destination; the box then shows its label."""
        with self.state.hold_trait_notifications():
            self.state.destination = room
            self.state.selected_room = room
            self.state.clear_plan()

    def _offer(self, text: str, candidates: tuple[str, ...], *, exact: bool) -> None:
        """Say under the box what the text matches: several rooms (buttons), or none."""
        typed = html.escape(text.strip())
        if not typed or (not candidates and exact):  # empty, or one room: nothing to say
            self.hint.value = ""
        elif not candidates:
            self.hint.value = (
                f'<span class="birs-destination-none">No room matches “{typed}”: type a room\'s name, '
                "long name or number.</span>"
            )
        elif exact:
            self.hint.value = f'<span class="birs-destination-ambiguous">“{typed}” is {len(candidates)} rooms; which one?</span>'
        else:
            self.hint.value = '<span class="birs-destination-partial">Did you mean:</span>'
        buttons = []
        for label in candidates:
            button = w.Button(description=label, layout=w.Layout(width="auto"), tooltip=f"go to {label}")
            button.add_class("birs-candidate")
            button.on_click(lambda _, room=self._labels[label]: self.choose(room))
            buttons.append(button)
        self.candidates.children = tuple(buttons)

    def on_generate(self) -> None:
        """Ask the planner for the path to the destination."""
        if self._needs_robot("Generate path"):
            return
        if self.state.destination is None:
            self.state.plan_error = "choose a destination first"
            return
        LOGGER.info("Generate path to %s", self.state.destination)
        self.actions.request_plan(self.state.destination)

    def on_move(self) -> None:
        """Send the robot; a path that warns needs "go anyway" in the banner first."""
        state = self.state
        if self._needs_robot("Move Robot"):
            return
        if state.destination is None:
            state.plan_error = "choose a destination first"
            return
        plan = state.plan
        if plan is None or plan["room_ids"][-1] != state.destination:
            self._move_when_planned = True  # plan first: a path that warns needs the banner
            self.actions.request_plan(state.destination)
            return
        if state.plan_stale:
            self._replan_stale()
            return
        state.plan_note = ""  # chosen again among fresh routes
        path = state.chosen_path() or plan
        if path["warning"]["active"]:
            state.warning_open = True  # the banner asks: go anyway, or pick another destination
            return
        self.actions.send_goal(state.destination, path.get("plan_id"))  # exactly the path chosen

    def _replan_stale(self) -> None:
        """Move Robot on a route that no longer holds: plan again rather than be refused.

        With the planned route chosen, the fresh plan is driven at once (as the robot's own plan,
        no plan id, unless it warns: then the banner asks); with another route chosen, the
        supervisor is asked once, in words, to choose again among the fresh routes.
        """
        state = self.state
        assert state.destination is not None
        other = state.chosen != 0
        self._move_when_planned = not other
        self._fresh = not other
        if other:
            state.plan_note = (
                f"The route you chose no longer holds ({state.plan_stale}): the routes are planned "
                "again from where the robot is; choose one and press Move Robot."
            )
        self.actions.request_plan(state.destination)

    def on_stop(self) -> None:
        """Stop the robot (sent anyway when it seems gone: a stop is never held back)."""
        self._needs_robot("Stop")
        self.actions.stop()

    def _on_plan(self, change: dict[str, Any]) -> None:
        if not self._move_when_planned:
            return
        self._move_when_planned = False
        fresh, self._fresh = self._fresh, False
        plan = self.state.plan
        if change["name"] == "plan" and plan is not None and not plan["warning"]["active"]:
            # replanned because the route went out of date: the robot's own plan from where it
            # stands, which a change in between cannot make it refuse
            self.actions.send_goal(plan["room_ids"][-1], None if fresh else plan.get("plan_id"))
