"""One ``GoToRoom`` goal followed through the mission service's publications, without ROS.

The ROS 2 action (``robot/ros2_goto.py``) sends its goal to :meth:`MissionService.goal` as a
Zenoh ``cmd/goal`` is sent, under a command id of its own, and learns what became of it from what
the service publishes to every sink, so the action and the dashboard can never disagree: the
goal's ``ack`` ("going to ...") starts it, its ``arrived``, ``failed`` or ``stopped`` event ends
it, an ``error`` event naming its id before the start refuses it (a plan_id unknown, a drive that
would not obey), and a status whose ``goal_id`` is another one's ends it as replaced. A
:class:`GoalWatch` keeps that state for one goal; :meth:`GoalWatch.see` takes each publication
on the loop's thread (cheap, under a lock), :meth:`GoalWatch.wait` waits on the action's.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["ARRIVED", "FAILED", "OUTCOMES", "REFUSED", "STOPPED", "Feedback", "GoalWatch", "route_left"]

ARRIVED, FAILED, STOPPED, REFUSED = "arrived", "failed", "stopped", "refused"
OUTCOMES = (ARRIVED, FAILED, STOPPED, REFUSED)
"""The result's ``outcome`` (the action's constants)."""

_ENDS = {"arrived": ARRIVED, "failed": FAILED, "stopped": STOPPED}


@dataclass(frozen=True, slots=True)
class Feedback:
    """What the action's feedback says: the leg of the whole mission, the room, the route left [m]."""

    leg: int
    legs: int
    current_room: str
    distance_left: float


def route_left(legs: Sequence[Sequence[Sequence[float]]], leg: int, xy: Sequence[float]) -> float:
    """The length [m] of the storey's route still to drive from ``xy``: from the robot to the nearest
    point of leg ``leg`` (1-based; each leg its A* path ``(n, 2)`` [m]), on to that leg's end, and
    every leg after it. 0 when there is no such leg.

    >>> legs = [[[0, 0], [1, 0]], [[1, 0], [1, 2]]]
    >>> route_left(legs, 1, (0.0, 0.0)), route_left(legs, 2, (1.5, 1.0)), route_left([], 1, (0, 0))
    (3.0, 1.5, 0.0)
    """
    if leg < 1 or leg > len(legs):
        return 0.0
    here = np.asarray(xy, dtype=np.float64)[:2]
    total = 0.0
    for k in range(leg - 1, len(legs)):
        path = np.asarray(legs[k], dtype=np.float64).reshape(-1, 2)
        if path.shape[0] == 0:
            continue
        steps = np.hypot(*np.diff(path, axis=0).T)  # (n - 1,) [m]
        if k > leg - 1:
            total += float(steps.sum())
            continue
        if path.shape[0] == 1:  # the leg under way: from the robot onto it, then to its end
            total += float(np.hypot(*(path[0] - here)))
            continue
        a, d = path[:-1], np.diff(path, axis=0)
        t = np.clip(np.einsum("ij,ij->i", here - a, d) / np.maximum(steps**2, 1e-12), 0.0, 1.0)  # (n - 1,)
        gaps = np.hypot(*(a + t[:, None] * d - here).T)
        i = int(np.argmin(gaps))
        total += float(gaps[i]) + float(steps[i] * (1.0 - t[i])) + float(steps[i + 1 :].sum())
    return total


class GoalWatch:
    """The fate of the goal sent under ``command_id``, from the service's publications; see the module docstring."""

    def __init__(self, command_id: str) -> None:
        self.command_id = command_id
        self._cond = threading.Condition()
        self.started = False  # its ack came: the mission is under way
        self.outcome: str | None = None  # one of OUTCOMES once it ended
        self.message = ""
        self.rooms: list[str] = []  # the rooms driven, in order (display names)
        self.cancelled = False  # the action's client asked for the stop
        self._leg, self._legs, self._room = 0, 0, ""
        self._legs_xy: list[Any] = []  # this storey's A* legs [[x, y], ...] [m]
        self._path_offset = 0  # the mission's leg minus the storey's (legs driven on other storeys)
        self._xy: tuple[float, float] | None = None

    # -- the service's publications (the loop's and the transports' threads) ----------------------

    def see(self, name: str, message: Mapping[str, Any]) -> None:
        """Take one publication of the service (a :class:`~birs_core.robot.service.Sink`'s)."""
        with self._cond:
            if self.outcome is not None:
                return
            if name == "events":
                self._event(message)
            elif name == "status" and self.started:
                self._status(message)
            elif name == "pose" and self.started:
                est = message["estimate"]
                self._xy = (float(est["x"]), float(est["y"]))
                self._visit(message.get("room"))
            elif name == "path" and message.get("goal_id") == self.command_id:
                self._legs_xy = list(message["legs"])
                self._path_offset = max(self._leg - int(message["leg"]), 0)
            if self.outcome is not None:
                self._cond.notify_all()

    def _event(self, event: Mapping[str, Any]) -> None:
        if event.get("id") != self.command_id:
            return
        kind, text = str(event.get("kind")), str(event.get("message", ""))
        if kind in _ENDS:
            self._visit(event.get("room"))
            self._end(_ENDS[kind], text)
        elif kind == "error" and not self.started:  # after the start, a failure is followed by its "failed"
            self._end(REFUSED, text)
        elif kind == "ack" and event.get("command") == "goal":
            if "replaced by a later command before it started" in text:
                self._end(STOPPED, text)
            else:
                self.started = True
                self.message = text

    def _status(self, status: Mapping[str, Any]) -> None:
        if status.get("goal_id") != self.command_id:  # another mission began: this one was replaced
            self._end(STOPPED, f"replaced by another mission (goal {str(status.get('goal'))[:256]})")
            return
        self._leg, self._legs = int(status.get("leg") or 0), int(status.get("legs") or 0)
        self._visit(status.get("current_room"))

    def _visit(self, room: object) -> None:
        if isinstance(room, str) and room:
            self._room = room
            if not self.rooms or self.rooms[-1] != room:
                self.rooms.append(room)

    def _end(self, outcome: str, message: str) -> None:
        self.outcome, self.message = outcome, message

    # -- the action's thread ---------------------------------------------------------------------

    def end(self, outcome: str, message: str) -> None:
        """End the goal from outside the service (a refusal at the door, the shutdown), unless it ended."""
        with self._cond:
            if self.outcome is None:
                self._end(outcome, message)
            self._cond.notify_all()

    def wait(self, timeout: float) -> bool:
        """Whether the goal has ended, waiting at most ``timeout`` [s] for it."""
        with self._cond:
            return self._cond.wait_for(lambda: self.outcome is not None, timeout)

    def feedback(self) -> Feedback:
        """The feedback to send now."""
        with self._cond:
            left = 0.0
            if self._xy is not None:
                left = route_left(self._legs_xy, self._leg - self._path_offset, self._xy)
            return Feedback(self._leg, self._legs, self._room, left)
