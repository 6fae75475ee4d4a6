"""The left panel: the selected room's attributes, and the site controls that change them.

Hazard and scan date are saved through the robot's ``cmd/site`` and shown saved only once the
robot acknowledges them (``state.site_state``); until then the panel says "saving…". "saved"
goes as soon as the controls no longer hold the room's status, or another room is chosen.
"""

from __future__ import annotations

import datetime as dt
import html
from typing import Any

import ipywidgets as w

from birs_core.protocol.messages import DeviationsRoom, RoomJson
from birs_gui.geometry import room_condition, scan_age_days
from birs_gui.state import DashboardState
from birs_gui.views import Actions
from birs_gui.words import cost_words

__all__ = ["AttributePanel", "room_table"]


def room_table(
    room: RoomJson, storey_name: str, today: dt.date, stale_days: float, scanned: DeviationsRoom | None = None
) -> str:
    """The room's attributes as an HTML table; glass walls carry the ``birs-glass`` class.

    ``scanned`` is what the last comparison with the model found in the room (None: not scanned then).
    """
    e = html.escape
    walls = []
    for wall in room["walls"]:
        materials = ", ".join(wall["materials"]) or "no material"
        css = ' class="birs-glass"' if wall["is_glass"] else ""
        walls.append(f"<li{css}>{e(wall['name'] or wall['ifc_class'])}: {e(materials)}</li>")
    age = scan_age_days(room, today)
    scan = "never scanned" if age is None else f"{room['last_scan_date']} ({age} days ago)"
    condition = room_condition(room, today, stale_days)
    hazard = (
        f'<span class="birs-hazard-on">yes{": " + e(room["hazard_description"]) if room["hazard_description"] else ""}</span>'
        if room["hazard"]
        else "no"
    )
    rows = [
        ("Name", e(room["name"])),
        ("LongName", e(room["long_name"] or "—")),
        ("GlobalId", f"<code>{e(room['global_id'])}</code>"),
        ("Storey", e(storey_name or "—")),
        ("Area", f"{room['area_m2']:.1f} m²"),
        ("Centre", f"({room['center'][0]:.2f}, {room['center'][1]:.2f}) m"),
        ("Walls", f"<ul class='birs-walls'>{''.join(walls) or '<li>none found</li>'}</ul>"),
        ("Last scan", f'<span class="birs-scan-{condition}">{e(scan)}</span>'),
        *([] if scanned is None else [("Walls seen on the last scan", _coverage_words(scanned))]),
        ("Hazard", hazard),
        (
            "Cost to cross",
            f'<span class="birs-room-cost">{e(cost_words(room["weight"], room["weight_terms"]))}</span>',
        ),
    ]
    body = "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in rows)
    return f'<h3 class="birs-room-title">{e(room["display_name"])}</h3><table class="birs-room-table">{body}</table>'


def _coverage_words(scanned: DeviationsRoom) -> str:
    """The share of the room's walls the last scan saw, and what differed there, in words."""
    coverage = scanned["coverage"]
    seen = "no opaque wall to see" if coverage is None else f"{round(100 * coverage)} %"
    n_u, n_m = len(scanned["unexpected"]), len(scanned["missing"])
    differs = [f"{n_u} unexpected object{'s' * (n_u != 1)}"] if n_u else []
    differs += [f"{n_m} missing wall{'s' * (n_m != 1)}"] if n_m else []
    after = f" ({', '.join(differs)})" if differs else ""
    return f'<span class="birs-coverage">{html.escape(seen + after)}</span>'


class AttributePanel:
    """What BIRS knows of one room, and the hazard and scan-date controls."""

    def __init__(self, state: DashboardState, actions: Actions) -> None:
        self.state = state
        self.actions = actions
        self.table = w.HTML("<i>Choose a room: type its name in Go to, or click it on the map.</i>")
        self.table.add_class("birs-attributes")
        self.hazard = w.Checkbox(description="construction hazard", indent=False)
        self.hazard.add_class("birs-hazard-toggle")
        self.description = w.Text(
            placeholder="what is going on", description="Activity", layout=w.Layout(width="270px")
        )
        self.description.add_class("birs-hazard-description")
        self.scan_date = w.DatePicker(description="Scanned on", layout=w.Layout(width="270px"))
        self.scan_date.add_class("birs-scan-date")
        self.save = w.Button(description="Save site status", icon="save")
        self.save.add_class("birs-site-save")
        self.feedback = w.HTML()
        self.feedback.add_class("birs-site-state")
        self.controls = w.VBox([self.hazard, self.description, self.scan_date, self.save, self.feedback])
        self.widget = w.VBox([self.table, self.controls], layout=w.Layout(width="290px", min_width="290px"))
        self.widget.add_class("birs-left")
        self.save.on_click(lambda _: self.on_save())
        state.observe(self._on_room, names=["selected_room", "building", "weights", "today", "deviations"])
        state.observe(self._on_feedback, names=["site_state"])
        state.observe(self._on_other_room, names=["selected_room"])
        for control in (self.hazard, self.description, self.scan_date):
            control.observe(self._on_edit, names=["value"])
        self._on_room()

    def _on_room(self, _: object = None) -> None:
        state = self.state
        room = state.room(state.selected_room)
        self.controls.layout.display = "none" if room is None else None
        if room is None:
            return
        self.table.value = room_table(
            room, state.storey_name(room["storey"]), state.today, state.stale_days(),
            state.deviations_room(room["global_id"]),
        )  # fmt: skip
        self.hazard.value = room["hazard"]
        self.description.value = room["hazard_description"]
        day = room["last_scan_date"]
        self.scan_date.value = None if day is None else dt.date.fromisoformat(day)

    def _on_feedback(self, change: dict[str, Any]) -> None:
        text = change["new"]
        css = "saved" if text == "saved" else "pending" if text.startswith("saving") else "error"
        self.feedback.value = f'<span class="birs-site-{css}">{html.escape(text)}</span>' if text else ""

    def _on_other_room(self, _: object = None) -> None:
        if self.state.site_state == "saved":
            self.state.site_state = ""  # it was another room's status that was saved

    def _on_edit(self, _: object = None) -> None:
        room = self.state.room(self.state.selected_room)
        if self.state.site_state == "saved" and (room is None or self._status() != _status_of(room)):
            self.state.site_state = ""  # "saved" spoke of other values than the controls hold now

    def _status(self) -> tuple[bool, str, str | None]:
        """The controls' values as a room's status says them: hazard, its description, scan date."""
        day: dt.date | None = self.scan_date.value
        hazard = bool(self.hazard.value)
        return hazard, self.description.value if hazard else "", None if day is None else day.isoformat()

    def on_save(self) -> None:
        """Send the controls' values; the panel shows them saved after the robot's ack."""
        room = self.state.room(self.state.selected_room)
        if room is None:
            return
        hazard, description, new = self._status()
        self.actions.save_site(
            room["display_name"] if _unique_name(self.state, room) else room["global_id"],
            hazard=hazard,
            description=description,
            last_scan_date=new,
            set_scan=new != room["last_scan_date"],
        )


def _status_of(room: RoomJson) -> tuple[bool, str, str | None]:
    """A room's hazard, its description and its scan date, as :meth:`AttributePanel._status` gives them."""
    return room["hazard"], room["hazard_description"] if room["hazard"] else "", room["last_scan_date"]


def _unique_name(state: DashboardState, room: RoomJson) -> bool:
    return sum(r["display_name"] == room["display_name"] for r in state.rooms()) == 1
