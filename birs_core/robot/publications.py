"""What the mission service publishes, and how often: the pose, scan, status, path and events messages.

The messages are ``protocol.messages`` documents built from the service's state by the functions
here (:func:`pose_message`, :func:`scan_message`, :func:`status_message`, :func:`path_message`,
:func:`event_message`, :func:`initial_pose_message`); a :class:`Publisher` hands them to every
:class:`Sink` attached (the Zenoh node puts them on their keys, the ROS 2 graph republishes the
pose and path) and keeps their rates: a pose every ``1 / pose_rate`` seconds of the loop's
schedule, and at once on a change of mission state or on the first motion of a mission; a scan
at most every ``1 / scan_rate`` seconds of wall-clock time; a status when it changes, else every
``status_period`` (docs/protocol.md, "Publications").
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Protocol, TypedDict, Unpack

import numpy as np
import numpy.typing as npt
from shapely.geometry.base import BaseGeometry

from birs_core.navigation.mission import MissionStatus
from birs_core.navigation.navigator import Navigator, StepResult
from birs_core.protocol import messages as msg
from birs_core.protocol.documents import PlanJson
from birs_core.robot.config import RobotConfig
from birs_core.robot.errors import clip
from birs_core.robot.lift import LiftWait, lift_message
from birs_core.robot.mission_run import RoundProgress
from birs_core.robot.planning import Goal
from birs_core.robot.route_line import with_floor_lines
from birs_core.topology.export import plan_to_json, storey_change_to_json

__all__ = [
    "MAX_MESSAGE",
    "Announce",
    "EventAbout",
    "Publisher",
    "Sink",
    "event_message",
    "goal_warning",
    "initial_pose_message",
    "mission_plan_document",
    "path_message",
    "pose_message",
    "scan_message",
    "status_message",
]

FloatArray = npt.NDArray[np.float64]

MAX_MESSAGE = 1000  # characters of an event's message at most (a client's values are quoted in excerpts)


class Sink(Protocol):
    """Where the service's publications go: ``name`` is pose, status, path, scan or events (docs/protocol.md).

    One more, ``initialpose`` (an :class:`~birs_core.protocol.messages.InitialPoseCommand`
    document), says where the localisation was restarted: the supervisor's pose, or the lift exit
    on a new storey. It has no Zenoh key; the ROS 2 graph publishes it as ``/initialpose``.
    """

    def publish(self, name: str, message: Mapping[str, object]) -> None:
        """Send one ``protocol.messages`` document; called from the loop and the transports' threads."""
        ...


class EventAbout(TypedDict, total=False):
    """What an event concerns, each key optional: the command (its ``id`` and name), the payload field
    at fault, the room (a display name)."""

    command_id: msg.CommandId | None
    command: str | None
    field: str
    room: str | None


class Announce(Protocol):
    """Publishes one event (``birs/<id>/events``): the service's ``event``, which collaborators are given."""

    def __call__(self, kind: str, message: str, **about: Unpack[EventAbout]) -> None:
        """Publish an event of ``kind`` saying ``message``, naming what it is ``about``."""
        ...


def pose_message(r: StepResult, room: str | None, storey: str) -> msg.Pose:
    """The pose of a cycle's result, in ``room`` (display name, None in none) on ``storey``."""
    return {
        "v": msg.VERSION,
        "t": round(r.t, 4),
        "estimate": {
            "x": float(r.estimate[0]),
            "y": float(r.estimate[1]),
            "yaw": float(r.estimate[2]),
            "cov": [[float(c) for c in row] for row in r.covariance],
        },
        "truth": {"x": float(r.truth[0]), "y": float(r.truth[1]), "yaw": float(r.truth[2])},
        "room": room,
        "storey": storey,
    }


def scan_message(r: StepResult, points: int) -> msg.Scan:
    """A cycle's lidar hits, at most ``points`` of them evenly spread, to the millimetre."""
    assert r.hits is not None
    hits = r.hits[np.isfinite(r.hits).all(axis=1)]
    if hits.shape[0] > points:
        hits = hits[np.linspace(0, hits.shape[0] - 1, points).astype(np.int64)]
    return {"v": msg.VERSION, "t": round(r.t, 4), "points": np.round(hits, 3).tolist()}


def goal_warning(goal: Goal | None) -> str:
    """The hazard warning of the path under way, "" when it has none."""
    return goal.plan.best.warning.message if goal is not None and goal.plan.best.warning.active else ""


def status_message(
    t: float,
    status: MissionStatus,
    *,
    room: str | None,
    goal: Goal | None,
    storey: str,
    storey_name: str,
    lift: LiftWait | None,
    round_progress: RoundProgress | None,
    round_end: str | None,
) -> msg.Status:
    """The status at ``t``: the executor's, ``waiting_lift`` over it at a lift, a round's room over its message.

    ``round_end`` is how the last round ended, said until the next mission begins.
    """
    message: msg.Status = {
        "v": msg.VERSION,
        "t": round(t, 4),
        "state": status.state.value,
        "leg": status.leg,
        "legs": status.legs,
        "current_room": room,
        "goal": None if goal is None else goal.destination,
        "goal_id": None if goal is None else goal.command_id,
        "warning": goal_warning(goal),
        "message": status.message,
        "storey": storey,
        "storey_name": storey_name,
        "lift": None,
    }
    if lift is not None:
        message["state"] = "waiting_lift"
        message["message"] = lift_message(lift.change)
        message["lift"] = storey_change_to_json(lift.change)
    if round_progress is not None and goal is not None:
        message["tour_room"], message["tour_rooms"] = round_progress.leg + 1, round_progress.rooms
        message["message"] = f"room {round_progress.leg + 1} of {round_progress.rooms}: {status.message}"
    elif round_end is not None:
        message["message"] = round_end
    return message


def mission_plan_document(
    goal: Goal, footprints: Mapping[str, BaseGeometry], best_crossed: frozenset[int]
) -> PlanJson:
    """The plan of ``goal`` as its path messages carry it, drawn on the rooms' ``footprints``.

    Made once a mission (its path goes out again on each replan and storey), with the best path's
    rooms driven door to door (``best_crossed``) as the mission's start found them.
    """
    return with_floor_lines(plan_to_json(goal.plan), goal.plan, footprints, best_crossed)


def path_message(
    t: float,
    goal: Goal,
    nav: Navigator,
    round_progress: RoundProgress | None,
    plan: PlanJson,
) -> msg.PathMessage:
    """The path of ``goal`` as ``nav`` drives it: the ``plan`` (:func:`mission_plan_document`), each
    leg of this storey, the one under way."""
    executor = nav.executor
    legs = nav.leg_paths(executor.waypoints)
    current = executor.status().leg - executor.legs_before  # legs[] are the storey's
    if executor.path is not None and 1 <= current <= len(legs):
        legs[current - 1] = executor.path
    message: msg.PathMessage = {
        "v": msg.VERSION,
        "t": round(t, 4),
        "goal_id": goal.command_id,
        "plan": plan,
        "legs": [np.round(leg, 3).tolist() for leg in legs],
        "leg": current,
        "waypoints": np.round(executor.waypoints, 3).tolist(),
        "plan_id": goal.plan_id,
    }
    if round_progress is not None:
        message["tour_order"], message["tour_room"] = round_progress.order, round_progress.leg + 1
        message["tour_here"] = round_progress.tour.here
    return message


def event_message(t: float, kind: str, message: str, **about: Unpack[EventAbout]) -> msg.Event:
    """An event at ``t``, its message cut to :data:`MAX_MESSAGE` characters."""
    return {
        "v": msg.VERSION,
        "t": round(t, 4),
        "kind": kind,
        "message": clip(message, MAX_MESSAGE),
        "id": about.get("command_id"),
        "command": about.get("command"),
        "field": about.get("field", ""),
        "room": about.get("room"),
    }


def initial_pose_message(
    pose: Sequence[float], std: Sequence[float], command_id: msg.CommandId | None = None
) -> msg.InitialPoseCommand:
    """Where the localisation restarted (ROS 2: ``/initialpose``, for the robot's own), and the id of the
    command that said so (a pose that came from ROS 2 is not sent back there)."""
    message: msg.InitialPoseCommand = {
        "v": msg.VERSION,
        "x": float(pose[0]),
        "y": float(pose[1]),
        "yaw": float(pose[2]),
        "std": [float(v) for v in std],
    }
    if command_id is not None:
        message["id"] = command_id
    return message


class Publisher:
    """The sinks attached and the publications' rates; the loop's and the transports' threads publish.

    ``period`` is the loop's control period [s] (poses are counted in cycles), ``clock`` the wall
    clock [s] (scans and statuses are timed on it), ``truth`` the robot's pose at the start.
    """

    def __init__(self, config: RobotConfig, period: float, clock: Callable[[], float], truth: FloatArray) -> None:
        self._sinks: list[Sink] = []
        self._clock = clock
        self._pose_every = max(int(1.0 / (period * config.pose_rate)), 1)
        self._scan_every = 1.0 / config.scan_rate - 1e-3
        self._scan_points = config.scan_points
        self._status_period = config.status_period
        self._last_scan_wall = -math.inf
        self._last_status: tuple[object, ...] = ()
        self._last_status_wall = -math.inf
        self._await_motion: FloatArray | None = None  # the pose when a mission started
        self._last_truth = truth

    def attach(self, sink: Sink) -> None:
        """Send every publication to ``sink`` from now on."""
        self._sinks.append(sink)

    def detach_all(self) -> None:
        """Publish nothing more (the service has closed)."""
        self._sinks = []

    def publish(self, name: str, message: Mapping[str, object]) -> None:
        """Hand ``message`` to every sink as the publication ``name``."""
        for sink in self._sinks:
            sink.publish(name, message)

    def mission_started(self, *, replaced: bool) -> None:
        """A mission starts: its first pose goes out as soon as the robot moves (a replaced one is moving)."""
        self._await_motion = None if replaced else self._last_truth.copy()

    def step(self, result: StepResult, room: str | None, storey: str, *, changed: bool, cycle: int) -> None:
        """The pose and scan of cycle number ``cycle``; ``changed``: the mission state just changed."""
        moved = self._await_motion is not None and bool(np.any(np.abs(result.truth - self._await_motion) > 1e-9))
        if moved:
            self._await_motion = None
        self._last_truth = result.truth
        if changed or moved or cycle % self._pose_every == 0:
            self.publish("pose", pose_message(result, room, storey))
        if result.hits is not None:
            now = self._clock()
            if now - self._last_scan_wall >= self._scan_every:
                self._last_scan_wall = now
                self.publish("scan", scan_message(result, self._scan_points))

    def status_due(self, key: tuple[object, ...], *, force: bool) -> bool:
        """Whether a status whose content is ``key`` goes out now: forced, changed, or a period since the last."""
        now = self._clock()
        if not force and key == self._last_status and now - self._last_status_wall < self._status_period:
            return False
        self._last_status = key
        self._last_status_wall = now
        return True
