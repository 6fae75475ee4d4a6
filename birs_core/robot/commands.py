"""The mission commands as the control loop receives them: checked at the door, queued in arrival order.

The transports' threads (the Zenoh node's, the ROS 2 graph's) hand a decoded command to the
mission service, which checks it here at once, so that a refusal is the command's own error
event: its room names resolved (:class:`RoomNames`), its numbers finite and on the storey's map
(:func:`check_pose`), a round's rooms on the robot's storey (:func:`round_rooms`). What passes
becomes one record of :data:`Command` on the :class:`Inbox`, which the loop empties at the start
of every cycle; a motion command (:data:`MOTION`: goal, round, stop) wakes the loop, and a later
one of them replaces an earlier one of the same cycle (the service acknowledges it unplanned).
"""

from __future__ import annotations

import math
import queue
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from birs_core.bim.errors import AmbiguousSpaceError, UnknownSpaceError
from birs_core.bim.model import Building, Space
from birs_core.bim.rooms import resolve_space
from birs_core.mapping.grid import OccupancyGrid
from birs_core.protocol import messages as msg
from birs_core.robot.errors import CommandError, excerpt
from birs_core.topology.weights import WeightsConfig

__all__ = [
    "COMMAND_NAMES",
    "MAX_NAME",
    "MAX_NAMES_SEEN",
    "MOTION",
    "Command",
    "GoalRequest",
    "Inbox",
    "InitialPose",
    "LiftDone",
    "Resolve",
    "RoomNames",
    "Stop",
    "TourRequest",
    "check_pose",
    "goal_request",
    "last_of",
    "round_rooms",
]

MAX_NAME = 256  # characters of a room name or a hazard description a command may give

MAX_NAMES_SEEN = 4096
"""Room names a robot remembers having looked up (the table starts again when full)."""

Resolve = Callable[[str, str], Space]
"""``resolve(name, field)``: the room ``name`` names, else :class:`CommandError` naming ``field``."""


@dataclass(frozen=True, slots=True)
class GoalRequest:
    """A goal checked at the door, to be planned on the loop thread in arrival order."""

    goal: Space
    start: Space | None  # None: from where the robot is when the goal is planned
    weights: WeightsConfig | None  # the goal's own weights
    command_id: msg.CommandId | None
    plan_id: str | None = None  # the plan reply's path the supervisor chose (cmd/goal's plan_id)
    requested_by: str = ""


@dataclass(frozen=True, slots=True)
class TourRequest:
    """A scan round checked at the door, to be ordered on the loop thread from where the robot is then."""

    command: msg.TourCommand
    command_id: msg.CommandId | None
    requested_by: str


@dataclass(frozen=True, slots=True)
class Stop:
    command_id: msg.CommandId | None


@dataclass(frozen=True, slots=True)
class InitialPose:
    pose: tuple[float, float, float]  # [m, m, rad]
    std: tuple[float, float, float]  # [m, m, rad]
    command_id: msg.CommandId | None


@dataclass(frozen=True, slots=True)
class LiftDone:
    command_id: msg.CommandId | None


Command = GoalRequest | TourRequest | Stop | InitialPose | LiftDone
COMMAND_NAMES = {
    GoalRequest: "goal",
    TourRequest: "tour",
    Stop: "stop",
    InitialPose: "initialpose",
    LiftDone: "lift_done",
}
"""The ``cmd/<name>`` each record comes from, as its events name it."""

MOTION = (GoalRequest, TourRequest, Stop)
"""The commands that wake the loop, and what a later one of them replaces."""


class Inbox:
    """The commands on their way to the loop: any thread puts, the loop takes them all at once."""

    def __init__(self, wake: Callable[[], None]) -> None:
        self._commands: queue.SimpleQueue[Command] = queue.SimpleQueue()
        self._wake = wake

    def put(self, command: Command) -> None:
        """Queue ``command``; a motion command wakes the loop (applied now if it may run early)."""
        self._commands.put(command)
        if isinstance(command, MOTION):
            self._wake()

    def take(self) -> list[Command]:
        """Every command queued so far, oldest first (loop thread)."""
        commands: list[Command] = []
        while True:
            try:
                commands.append(self._commands.get_nowait())
            except queue.Empty:
                return commands


def last_of(commands: Sequence[Command], kinds: type | tuple[type, ...]) -> int:
    """The index of the last command of ``kinds`` in ``commands``, -1 when there is none.

    >>> last_of([Stop(None), LiftDone(None), Stop(None)], MOTION), last_of([], Stop)
    (2, -1)
    """
    return max((i for i, c in enumerate(commands) if isinstance(c, kinds)), default=-1)


class RoomNames:
    """Room names resolved to the building's rooms, remembered: floods repeat names (any thread).

    Refusing a name costs its suggestions (0.4 ms on the sample building, more on a large one):
    a flood of one bad name must cost a lookup, or the commands behind it wait.
    """

    def __init__(self, building: Building) -> None:
        self._building = building
        self._seen: dict[str, Space | str] = {}  # room names looked up: the room, or why none

    def resolve(self, name: str, field: str) -> Space:
        """The room ``name`` names, else CommandError naming ``field``."""
        if len(name) > MAX_NAME:
            raise CommandError(f"{field}: a room name of {len(name)} characters (at most {MAX_NAME})", field)
        known = self._seen.get(name)
        if known is None:
            try:
                known = resolve_space(self._building, name)
            except (UnknownSpaceError, AmbiguousSpaceError) as exc:
                known = str(exc)
            if len(self._seen) >= MAX_NAMES_SEEN:
                self._seen.clear()
            self._seen[name] = known
        if isinstance(known, str):
            raise CommandError(f"{field}: {known}", field)
        return known


def goal_request(command: msg.GoalCommand, resolve: Resolve, storey: str) -> GoalRequest:
    """``command``'s rooms and weights checked; the robot drives from where it is, on ``storey``."""
    goal = resolve(command["to"], "to")
    start = resolve(command["from"], "from") if "from" in command else None
    if start is not None and start.storey != storey:
        raise CommandError(f"from: {start.display_name} is not on the robot's storey", "from")
    own = msg.weights_config(command["weights"]) if "weights" in command else None
    return GoalRequest(goal, start, own, command.get("id"), command.get("plan_id"), command.get("requested_by", ""))


def round_rooms(names: Sequence[str], resolve: Resolve, storey: str) -> list[Space]:
    """The rooms of a round by name, refused unless all on the robot's ``storey``."""
    spaces = [resolve(name, "rooms") for name in names]
    off = [s.display_name for s in spaces if s.storey != storey]
    if off:
        raise CommandError(f"rooms: {', '.join(off)} not on the robot's storey: the robot drives one storey", "rooms")
    return spaces


def check_pose(
    command: msg.InitialPoseCommand, grid: OccupancyGrid, default_std: Sequence[float]
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The pose and std of ``command``, refused unless finite, on the storey's ``grid`` and sane."""
    values = {"x": command["x"], "y": command["y"], "yaw": command["yaw"]}
    for k, v in values.items():
        if not math.isfinite(v):
            raise CommandError(f"{k}: {excerpt(v)} is not a finite number", k)
    h, w = grid.shape
    low = (float(grid.origin[0]), float(grid.origin[1]))
    high = (low[0] + w * grid.resolution, low[1] + h * grid.resolution)
    for i, k in enumerate(("x", "y")):
        if not low[i] <= values[k] <= high[i]:
            raise CommandError(
                f"{k}: {excerpt(values[k])} m is outside the building's map "
                f"({low[i]:.2f} .. {high[i]:.2f} m on storey {grid.storey_name or grid.storey})",
                k,
            )
    yaw = math.atan2(math.sin(values["yaw"]), math.cos(values["yaw"]))
    std = command.get("std", list(default_std))
    if len(std) != 3:
        raise CommandError(f"std: [sx, sy, syaw] has 3 numbers, got {len(std)}", "std")
    span = math.hypot(high[0] - low[0], high[1] - low[1])
    for i, (s, top, unit) in enumerate(zip(std, (span, span, math.pi), ("m", "m", "rad"), strict=True)):
        if not (math.isfinite(s) and 0.0 <= s <= top):
            raise CommandError(
                f"std.{i}: {excerpt(s)} {unit} is outside 0 .. {top:.3g} {unit} (the map's diagonal, or π)",
                f"std.{i}",
            )
    return (values["x"], values["y"], yaw), (float(std[0]), float(std[1]), float(std[2]))
