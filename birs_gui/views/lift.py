"""The lift panel: while a mission waits at a lift or ramp, what the supervisor is asked and the button.

A mission across storeys stops at each lift or ramp in the state ``waiting_lift``; its status
carries the storey change awaited (``lift``, docs/protocol.md). The panel shows the robot's
message ("take the robot to 1er étage by lift Ascenseur A") and a **Robot is on 1er étage**
button that sends ``cmd/lift_done``; it is hidden at any other time.
"""

from __future__ import annotations

import html
from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

import ipywidgets as w

from birs_gui.state import DashboardState

__all__ = ["LiftActions", "LiftPanel", "lift_button_text", "line_on", "waypoints_on"]


@runtime_checkable
class LiftActions(Protocol):
    """What the lift button asks of the robot."""

    def lift_done(self) -> None:
        """Tell the robot it is on the storey its mission waits for."""


def lift_button_text(status: dict[str, Any] | None) -> str | None:
    """``Robot is on <storey>`` while the status is ``waiting_lift``, else None.

    >>> lift_button_text({"state": "waiting_lift", "lift": {"to_storey_name": "Erdgeschoss"}})
    'Robot is on Erdgeschoss'
    >>> lift_button_text({"state": "moving", "lift": None}) is None
    True
    """
    if status is None or status.get("state") != "waiting_lift" or not status.get("lift"):
        return None
    lift = status["lift"]
    return f"Robot is on {lift.get('to_storey_name') or lift.get('to_storey') or 'the next storey'}"


def line_on(path: Mapping[str, Any], storey: str | None) -> list[list[float]]:
    """The path as the map draws it on ``storey``: the robot's ``lines`` on the floor of its rooms,
    else its waypoints joined straight (a reply without them, an older robot).

    >>> line_on({"waypoints": [[0, 0], [4, 4]], "lines": [{"storey": "G", "points": [[0, 0], [4, 0], [4, 4]]}]}, "G")
    [[0, 0], [4, 0], [4, 4]]
    >>> line_on({"waypoints": [[0, 0], [4, 4]]}, None)
    [[0, 0], [4, 4]]
    """
    lines = path.get("lines")
    if not lines:
        return waypoints_on(path, storey)
    return [list(p) for line in lines if line["storey"] == storey for p in line["points"]]


def waypoints_on(path: Mapping[str, Any], storey: str | None) -> list[list[float]]:
    """The waypoints of a plan's path that lie on ``storey``: all of them on a one-storey path.

    Waypoint ``2 * step + 1`` is the lift or ramp of ``storey_changes[k]`` (its landing on the
    storey left); the next storey's part starts where the robot gets off (``leave``).

    >>> path = {"waypoints": [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]],
    ...         "storey_changes": [{"step": 1, "from_storey": "G", "to_storey": "U", "leave": [3, 1]}]}
    >>> waypoints_on(path, "G"), waypoints_on(path, "U")
    ([[0, 0], [1, 0], [2, 0], [3, 0]], [[3, 1], [4, 0]])
    """
    points: list[list[float]] = list(path["waypoints"])
    changes = path.get("storey_changes") or []
    if not changes:
        return points
    out: list[list[float]] = []
    begin, current = 0, changes[0]["from_storey"]
    for change in changes:
        cut = 2 * change["step"] + 1
        if current == storey:
            out += points[begin : cut + 1]
        begin, current = cut + 1, change["to_storey"]
        if current == storey:
            out.append(list(change["leave"]))
    if current == storey:
        out += points[begin:]
    return out


class LiftPanel:
    """The waiting-lift message and its button, shown only while the robot waits."""

    def __init__(self, state: DashboardState, actions: LiftActions) -> None:
        self.state = state
        self.actions = actions
        self.message = w.HTML()
        self.message.add_class("birs-lift-message")
        self.button = w.Button(description="Robot is on the next storey", button_style="warning")
        self.button.add_class("birs-lift-done")
        self.button.layout.width = "auto"
        self.button.on_click(self._on_click)
        self.widget = w.HBox([self.message, self.button])
        self.widget.add_class("birs-lift")
        state.observe(self._on_status, names=["status", "online"])
        self._on_status()

    def _on_click(self, _: object) -> None:
        self.button.disabled = True  # one ride per wait; the next status enables it again
        self.actions.lift_done()

    def _on_status(self, _: object = None) -> None:
        status = self.state.status if self.state.online else None
        text = lift_button_text(status)
        if text is None:
            self.widget.layout.display = "none"
            self.button.disabled = False
            return
        assert status is not None
        self.message.value = f'<span class="birs-lift-text">{html.escape(status["message"])}</span>'
        if self.button.description != text:
            self.button.description = text
            self.button.disabled = False
        self.widget.layout.display = "flex"
