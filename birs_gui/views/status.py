"""The status line: mission state, leg i of n, current room, and the robot's latest messages."""

from __future__ import annotations

import html

import ipywidgets as w

from birs_gui.state import DISCONNECTED, LEGS_DONE, ROUND_ENDS, DashboardState, capitalised
from birs_gui.words import state_words

__all__ = ["StatusLine", "status_text"]


def status_text(state: DashboardState) -> str:
    """The one-line summary: ``moving · leg 2 of 5 · in CORRIDOR CENTRAL · to CORRIDOR EST``."""
    if not state.connected():
        return DISCONNECTED if state.robot_id is None else f"{DISCONNECTED}: waiting for {state.robot_id}"
    status = state.status
    if status is None:
        return "online"
    message = LEGS_DONE.sub("", status["message"])  # the state word says it arrived already
    ended = status["state"] in ROUND_ENDS and status["goal_id"] is not None and status["goal_id"] == state.round_id
    outcome = capitalised(message) if message.startswith("round ") else state.round_outcome() if ended else ""
    if outcome:  # a round's end in words, the room it ended in after it
        room = status["current_room"] or state.current_room()
        return " · ".join([outcome, *([f"in {room}"] if room else [])])
    parts = [state_words(status["state"])]
    if status["legs"]:
        parts.append(f"leg {status['leg']} of {status['legs']}")
    room = status["current_room"] or state.current_room()
    if room:
        parts.append(f"in {room}")
    if status["goal"]:
        parts.append(f"to {status['goal']}")
    if message and message not in parts:
        parts.append(message)
    return " · ".join(parts)


class StatusLine:
    """State, leg, room and messages, under the map."""

    def __init__(self, state: DashboardState) -> None:
        self.state = state
        self.line = w.HTML()
        self.line.add_class("birs-status")
        self.messages = w.HTML()
        self.messages.add_class("birs-messages")
        self.widget = w.VBox([self.line, self.messages])
        state.observe(
            self._on_change, names=["status", "online", "silent", "robot_id", "pose", "messages", "round_end"]
        )
        self._on_change()

    def _on_change(self, _: object = None) -> None:
        state = self.state
        css = (
            state.status["state"]
            if state.connected() and state.status is not None
            else "offline"
            if not state.connected()
            else "online"
        )
        text = f'<span class="birs-state birs-state-{css}">{html.escape(status_text(state))}</span>'
        if self.line.value != text:
            self.line.value = text
        messages = "".join(f"<li>{html.escape(m)}</li>" for m in state.messages)
        value = f'<ul class="birs-message-list">{messages}</ul>' if messages else ""
        if self.messages.value != value:
            self.messages.value = value
