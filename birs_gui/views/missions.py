"""Data collection: a scan round (rooms picked, or the stale ones) and the robot's last missions.

The supervisor picks several rooms of the storey, or asks for every room not scanned for a number
of days; the robot orders the round for the least weight from where it stands and drives it room
after room (the order is listed here and the status line says "room i of n"). Below, the last
missions the robot recorded, newest last; choosing one draws its planned rooms on the map.

A round is sent only once the robot has said how it would drive it (its ``birs/<id>/tour``
preview, asked first): a round one of whose legs crosses a hazard asks "The round passes through a
hazard: <rooms>. Go anyway?", as a single goal's banner does, and is sent only on yes.

A round's end is said in words under the buttons ("Round stopped: 1 of 3 rooms scanned in 40 s
(A); not scanned: B, C (stopped by the supervisor)"), and a round stopped or failed offers
**Resume round**: a round of its rooms not scanned yet (``DashboardState.round_left``), checked
for hazards like any other.
"""

from __future__ import annotations

import html
from typing import Any

import ipywidgets as w

from birs_gui.state import DashboardState
from birs_gui.views import Actions

__all__ = ["MissionsPanel", "mission_line", "round_question"]

_OUTCOMES = {
    "arrived": "done",
    "failed": "failed",
    "stopped": "stopped",
    "replaced": "replaced by a new mission",
    "interrupted": "interrupted (the robot shut down)",
}


def mission_line(record: dict[str, Any]) -> str:
    """One record in words: when, what, through which rooms, how it ended."""
    when = str(record["started"])[:16].replace("T", " ")
    targets = [t["name"] for t in record["targets"]]
    what = (
        f"scan round of {len(targets)} rooms ({', '.join(targets)})"
        if record["kind"] == "tour"
        else f"to {targets[0] if targets else '?'}"
    )
    rooms = " → ".join(r["name"] for r in record["planned_rooms"])
    outcome = _OUTCOMES.get(record["outcome"], record["outcome"])
    return f"{when} UTC: {what}: {outcome}. Planned: {rooms}"


def round_question(preview: dict[str, Any]) -> str | None:
    """What to ask before a round whose legs warn (a TourReply), or None when none does.

    Only the legs count: the rooms a round leaves out (unreachable) also make its warning active,
    but they are not driven through, and the order already names them.
    """
    warned = [leg["warning"] for leg in preview["legs"] if leg["warning"]["active"]]
    if not warned:
        return None
    rooms = list(dict.fromkeys(room for warning in warned for room in warning["rooms"]))
    if rooms:
        return f"The round passes through a hazard: {', '.join(rooms)}. Go anyway?"
    return f"The round warns: {'; '.join(w['message'] for w in warned)}. Go anyway?"


def _note_html(text: str) -> str:
    return f'<div class="birs-tour-note">{html.escape(text)}</div>'


def _order_html(title: str, order: list[str], current: int, here: bool = False) -> str:
    """``title`` over the rooms of ``order`` numbered, the ``current``-th (from 1) marked, the first
    marked "(here)" when ``here`` (the room the robot stands in, scanned first: issue 26)."""
    mark = ' <span class="birs-tour-here">(here)</span>'
    items = "".join(
        f'<li class="{"birs-tour-current" if i == current else ""}">{html.escape(name)}'
        f"{mark if here and i == 1 else ''}</li>"
        for i, name in enumerate(order, start=1)
    )
    return f"<div>{html.escape(title)}:<ol>{items}</ol></div>"


def _preview_html(preview: dict[str, Any]) -> str:
    """A TourReply: its order, or in words why it has none (no room of it can be reached)."""
    start, order, unreachable = preview["start"], list(preview["order"]), list(preview["unreachable"])
    if not order:
        rooms = f": {', '.join(unreachable)}" if unreachable else ""
        return _note_html(f"no room of the round can be reached from {start}{rooms}")
    notes = [preview["warning"]["message"]] if preview["warning"]["active"] else []
    if unreachable:
        notes.append(f"{', '.join(unreachable)} cannot be reached")
    title = f"Scan round from {start}, cost {preview['total_weight']:g}" + "".join(f"; {n}" for n in notes)
    return _order_html(title, order, 0, bool(preview.get("here", False)))


class MissionsPanel:
    """Scan rounds and mission records."""

    def __init__(self, state: DashboardState, actions: Actions) -> None:
        self.state = state
        self.actions = actions
        self.rooms = w.SelectMultiple(options=[], rows=6, description="Rooms:", layout=w.Layout(width="320px"))
        self.rooms.add_class("birs-tour-rooms")
        self.preview = w.Button(description="Show order", icon="eye")
        self.preview.add_class("birs-tour-preview")
        self.preview_stale = w.Button(description="Show stale rooms", icon="eye")
        self.preview_stale.add_class("birs-tour-preview-stale")
        self.go = w.Button(description="Scan these rooms", icon="list-ol", button_style="info")
        self.go.add_class("birs-tour-go")
        self.days = w.BoundedIntText(value=14, min=0, max=36500, description="Older than (days):",
                                     style={"description_width": "initial"}, layout=w.Layout(width="200px"))  # fmt: skip
        self.days.add_class("birs-stale-days")
        self.stale = w.Button(description="Scan stale rooms", icon="history", button_style="warning")
        self.stale.add_class("birs-tour-stale")
        self.driving = w.HTML()
        self.driving.add_class("birs-driving")
        self.order = w.HTML()
        self.order.add_class("birs-tour-order")
        self.list = w.HTML()
        self.list.add_class("birs-missions")
        self.draw = w.Dropdown(options=[("none", -1)], value=-1, description="Draw:", layout=w.Layout(width="420px"))
        self.draw.add_class("birs-mission-draw")
        self.refresh = w.Button(description="Refresh", icon="refresh")
        self.refresh.add_class("birs-missions-refresh")
        self._pending: tuple[list[str] | None, float | None] | None = None  # a round awaiting its preview
        self.question = w.HTML()
        self.question.add_class("birs-round-question")
        self.go_anyway = w.Button(description="Go anyway", icon="exclamation-triangle", button_style="danger")
        self.go_anyway.add_class("birs-round-go-anyway")
        self.cancel = w.Button(description="Do not send", icon="times")
        self.cancel.add_class("birs-round-cancel")
        self.ask = w.VBox([self.question, w.HBox([self.go_anyway, self.cancel])])
        self.ask.add_class("birs-round-warning")
        self.ask.layout.display = "none"
        self.outcome = w.HTML()
        self.outcome.add_class("birs-round-outcome")
        self.resume = w.Button(description="Resume round", icon="play-circle", button_style="info")
        self.resume.add_class("birs-tour-resume")
        self.resume.layout.display = "none"
        self.widget = w.VBox(
            [
                self.driving,
                self.ask,
                w.HTML("<b>Scan round</b>: pick rooms (Ctrl-click for several), or scan the stale ones"),
                w.HBox([self.rooms, w.VBox([self.preview, self.go, self.days, self.preview_stale, self.stale])]),
                w.HBox([self.outcome, self.resume], layout=w.Layout(align_items="center")),
                self.order,
                w.HTML("<b>Last missions</b>"),
                self.list,
                w.HBox([self.draw, self.refresh]),
            ]
        )
        self.widget.add_class("birs-missions-panel")
        self.go.on_click(lambda _: self.on_go())
        self.preview.on_click(lambda _: self.on_preview())
        self.preview_stale.on_click(lambda _: self.actions.request_tour(stale_days=float(self.days.value)))
        self.stale.on_click(lambda _: self.on_stale())
        self.refresh.on_click(lambda _: self.actions.request_missions())
        self.go_anyway.on_click(lambda _: self.on_go_anyway())
        self.cancel.on_click(lambda _: self.on_cancel())
        self.resume.on_click(lambda _: self.on_resume())
        state.observe(self._on_round, names=["round_end", "round_rooms", "round_scanned"])
        state.observe(self._on_preview_reply, names=["tour_preview"])
        state.observe(self._on_tour_note, names=["tour_note"])
        self.draw.observe(self._on_draw, names=["value"])
        state.observe(self._on_rooms, names=["building", "storey"])
        state.observe(self._on_order, names=["path", "status", "tour_preview", "tour_note"])
        state.observe(self._on_missions, names=["missions", "mission_shown"])
        state.observe(self._on_weights, names=["weights"])
        self._on_rooms()
        self._on_missions()

    def _on_rooms(self, _: object = None) -> None:
        options = [(r["display_name"], r["global_id"]) for r in self.state.rooms_on(self.state.storey)]
        if list(self.rooms.options) != options:
            self.rooms.options = options

    def _on_round(self, _: object = None) -> None:
        outcome, left = self.state.round_outcome(), self.state.round_left()
        self.outcome.value = f"<b>{html.escape(outcome)}</b>" if outcome else ""
        self.resume.layout.display = None if left else "none"
        self.resume.tooltip = f"scan {', '.join(left)}" if left else ""
        self.resume.description = f"Resume round ({len(left)} left)" if left else "Resume round"

    def on_resume(self) -> None:
        """A round of the last round's rooms not scanned yet, asked and checked like any round."""
        if rooms := self.state.round_left_ids():
            self.send_checked(rooms=rooms)

    def _on_weights(self, _: object = None) -> None:
        self.days.value = int(self.state.stale_days())

    def _on_order(self, _: object = None) -> None:
        """The robot's route, then beside the buttons: the note (asked, or why no order), then the
        order Show order asked for, else the robot's round."""
        path, preview, note = self.state.path, self.state.tour_preview, self.state.tour_note
        rooms = [] if path is None else path["plan"]["rooms"]
        self.driving.value = (
            f'Robot\'s route: <span class="birs-driving-rooms">{html.escape(" → ".join(rooms))}</span>'
            if rooms
            else ""
        )
        shown = _note_html(note) if note else ""
        if preview is not None:
            shown += _preview_html(preview)
        elif path is not None and path.get("tour_order"):
            order, current = list(path["tour_order"]), int(path.get("tour_room", 0))
            title = f"Scan round order (room {current} of {len(order)})"
            shown += _order_html(title, order, current, bool(path.get("tour_here", False)))
        self.order.value = shown

    def _on_missions(self, _: object = None) -> None:
        records = self.state.missions
        self.list.value = (
            '<ol class="birs-mission-list">'
            + "".join(f"<li>{html.escape(mission_line(r))}</li>" for r in records)
            + "</ol>"
            if records
            else "<i>no mission recorded yet</i>"
        )
        options = [("none", -1)] + [(mission_line(r)[:80], i) for i, r in enumerate(records)]
        if list(self.draw.options) != options:
            self.draw.options = options
        self.draw.value = self.state.mission_shown if self.state.mission_shown < len(records) else -1

    def _on_draw(self, change: dict[str, Any]) -> None:
        value = change["new"]
        if value is not None and value != self.state.mission_shown:
            self.state.mission_shown = int(value)

    def _picked(self) -> list[str]:
        """The rooms picked for a round; none (and a message saying so) when the list is empty."""
        picked = list(self.rooms.value)
        if not picked:
            self.state.add_message("pick the rooms of the round first")
        return picked

    def on_preview(self) -> None:
        """Ask the order of a round through the rooms picked (drawn on the map before going)."""
        if picked := self._picked():
            self.actions.request_tour(rooms=picked)

    def on_go(self) -> None:
        """Send a round through the rooms picked, once its preview says it crosses no hazard."""
        if picked := self._picked():
            self.send_checked(rooms=picked)

    def on_stale(self) -> None:
        """Send a round through every room not scanned for the days given, checked the same way."""
        self.send_checked(stale_days=float(self.days.value))

    def send_checked(self, rooms: list[str] | None = None, stale_days: float | None = None) -> None:
        """Ask the robot for the round's preview; send the round when it comes and warns of nothing.

        The preview shown is dropped first: the robot's answer to the same round would be equal
        to it and, a trait not changing, never be noticed.
        """
        self._pending = (rooms, stale_days)
        self.ask.layout.display = "none"
        self.state.set_trait("tour_preview", None)
        self.actions.request_tour(rooms=rooms, stale_days=stale_days)

    def _on_preview_reply(self, change: dict[str, Any]) -> None:
        preview = change["new"]
        if self._pending is None or preview is None:
            return
        if not preview["order"]:  # nothing to drive: the order says why
            self._pending = None
            return
        question = round_question(preview)
        if question is None:
            self._send()
            return
        self.question.value = (
            '<div class="birs-round-question-text" style="background:#fde2e1;border:2px solid #d62728;'
            f'padding:6px;font-weight:bold">⚠ {html.escape(question)}</div>'
        )
        self.ask.layout.display = None

    def _on_tour_note(self, change: dict[str, Any]) -> None:
        note = str(change["new"])
        if self._pending is not None and note and not note.startswith("asking"):
            self._pending = None  # no preview (refused, no answer, no robot): the note says why

    def _send(self) -> None:
        assert self._pending is not None
        rooms, stale_days = self._pending
        self._pending = None
        self.ask.layout.display = "none"
        if rooms:
            self.actions.send_tour(rooms=rooms)
        else:
            self.actions.send_tour(stale_days=stale_days)

    def on_go_anyway(self) -> None:
        """Yes: send the round that crosses a hazard."""
        if self._pending is not None:
            self._send()

    def on_cancel(self) -> None:
        """No: the round is not sent."""
        self._pending = None
        self.ask.layout.display = "none"
        self.state.tour_note = "round not sent"
