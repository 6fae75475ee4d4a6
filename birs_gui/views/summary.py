"""The path summary under the map: rooms in order, weight and breakdown, and the hazard banner.

The banner names the rooms that cause the warning and asks for a decision: go anyway (the goal
is sent) or pick another destination (Go to is cleared for a new choice).
"""

from __future__ import annotations

import html
from collections.abc import Mapping
from typing import Any

import ipywidgets as w

from birs_gui.state import DashboardState
from birs_gui.views import Actions
from birs_gui.words import TERMS, cost_words

__all__ = ["PathSummary", "path_html", "route_text"]


def route_text(path: Mapping[str, Any]) -> str:
    """A path's rooms in order, each lift or ramp ridden named where it is taken.

    >>> route_text({"rooms": ["CORRIDOR EST", "COULOIR ETAGE"], "storey_changes": [
    ...     {"step": 0, "kind": "lift", "vertical_name": "Ascenseur A", "to_storey_name": "1er étage"}]})
    'CORRIDOR EST → by lift Ascenseur A to 1er étage → COULOIR ETAGE'
    """
    rides = {c["step"]: f"by {c['kind']} {c['vertical_name']} to {c['to_storey_name']}".replace("  ", " ")
             for c in path.get("storey_changes") or []}  # fmt: skip
    parts: list[str] = []
    for step, room in enumerate(path["rooms"]):
        parts.append(room)
        if step in rides:
            parts.append(rides[step])
    return " → ".join(parts)


def path_html(number: int, path: dict[str, Any], colour: str, plan: int = 0, chosen: bool = False) -> str:
    """One path as a line of room names and its cost in words (the full sum on hover); ``plan``
    numbers the reply. The planner chooses the route of least cost: path 1; ``chosen`` marks the
    one Move Robot drives."""
    rooms = html.escape(route_text(path))
    total = path["total_weight"]
    words = cost_words(total, path["breakdown"])
    parts = ", ".join(f"{TERMS.get(k, k)} {v:g}" for k, v in path["breakdown"].items() if v)
    what = "the planned route, the cheapest" if number == 1 else "another route"
    title = html.escape(
        f"{what}: {words}. Each room and door adds the points set in the weights panel.", quote=True
    )
    mark = " birs-path-chosen" if chosen else ""
    driven = ' <span class="birs-path-drives">(Move Robot drives this one)</span>' if chosen else ""
    return (
        f'<div class="birs-path-{number}{mark}" data-plan="{plan}" data-weight="{total:g}" title="{title}">'
        f'<span style="color:{colour}">■</span> <b>{"planned route" if number == 1 else f"route {number}"}</b>{driven}: '
        f'<span class="birs-path-rooms">{rooms}</span><br>'
        f'<span class="birs-path-weight">cost {total:g}</span>'
        f'<span class="birs-path-terms">{": " + html.escape(parts) if parts else ""}</span></div>'
    )


class PathSummary:
    """The paths of the last Generate path and the warning banner."""

    def __init__(self, state: DashboardState, actions: Actions, colours: tuple[str, ...]) -> None:
        self.state = state
        self.actions = actions
        self.colours = colours  # path 1's, then the alternatives'
        self.text = w.HTML()
        self.text.add_class("birs-summary")
        self.message = w.HTML()
        self.go_anyway = w.Button(description="Go anyway", icon="exclamation-triangle", button_style="danger")
        self.go_anyway.add_class("birs-go-anyway")
        self.pick_another = w.Button(description="Pick another destination", icon="map-marker")
        self.pick_another.add_class("birs-pick-another")
        self.banner = w.VBox([self.message, w.HBox([self.go_anyway, self.pick_another])])
        self.banner.add_class("birs-warning")
        self.choice = w.ToggleButtons(options=[], description="Drive:", style={"button_width": "110px"})
        self.choice.add_class("birs-route-choice")
        self.choice.observe(self._on_choice, names=["value"])
        self.widget = w.VBox([self.banner, self.choice, self.text])
        self.go_anyway.on_click(lambda _: self.on_go_anyway())
        self.pick_another.on_click(lambda _: self.on_pick_another())
        state.observe(self._on_plan, names=["plan", "plans", "plan_error", "warning_open", "chosen", "plan_stale", "plan_note"])
        self._on_plan()

    def _on_plan(self, _: object = None) -> None:
        state = self.state
        plan = state.plan
        if plan is None:
            self.text.value = (
                f'<div class="birs-plan-error">{html.escape(state.plan_error)}</div>'
                if state.plan_error
                else ""
            )
        else:
            paths = [plan, *plan["alternatives"]]
            notes = "".join(
                f'<div class="{css}">{html.escape(text)}</div>'
                for css, text in (
                    ("birs-plan-stale", f"⟳ Out of date: {state.plan_stale}. Move Robot plans it again."
                     if state.plan_stale else ""),
                    ("birs-plan-note", state.plan_note),
                )
                if text
            )  # fmt: skip
            self.text.value = notes + "".join(
                path_html(i + 1, p, self.colours[min(i, len(self.colours) - 1)], state.plans, i == state.chosen)
                for i, p in enumerate(paths)
            )
        self._show_choice()
        chosen = state.chosen_path()
        warning = None if chosen is None else chosen["warning"]
        show = bool(state.warning_open and warning is not None and warning["active"])
        self.banner.layout.display = None if show else "none"
        if show and warning is not None:
            rooms = ", ".join(html.escape(r) for r in warning["rooms"])
            self.message.value = (
                '<div class="birs-warning-text" style="background:#fde2e1;border:2px solid #d62728;'
                'padding:6px;font-weight:bold">⚠ Hazard on the way: '
                f'<span class="birs-warning-rooms">{rooms}</span><br>'
                f'<span style="font-weight:normal">{html.escape(warning["message"])}</span></div>'
            )

    def _show_choice(self) -> None:
        """One button per path of the plan (hidden for a single path); the chosen one pressed."""
        plan = self.state.plan
        count = 0 if plan is None else 1 + len(plan["alternatives"])
        options = [("planned route" if i == 0 else f"route {i + 1}", i) for i in range(count)]
        if list(self.choice.options) != options:
            self.choice.options = options
        if count:
            self.choice.value = min(self.state.chosen, count - 1)
        self.choice.layout.display = None if count > 1 else "none"

    def _on_choice(self, change: dict[str, Any]) -> None:
        if change["new"] is not None and change["new"] != self.state.chosen:
            self.state.chosen = int(change["new"])

    def on_go_anyway(self) -> None:
        """Send the robot along the chosen path, the one that warns."""
        plan, path = self.state.plan, self.state.chosen_path()
        self.state.warning_open = False
        if plan is not None and path is not None:
            self.actions.send_goal(plan["room_ids"][-1], path.get("plan_id"))

    def on_pick_another(self) -> None:
        """Drop this destination so the supervisor chooses another."""
        with self.state.hold_trait_notifications():
            self.state.clear_plan()
            self.state.destination = None
