"""Missions across storeys: a path cut at its lifts and ramps into one leg per storey, and the wait between.

The planner's path runs through every storey at once (its waypoints alternate room centres and
hyperedge centres, a lift's being its landing on the storey left). A robot drives one storey's
map at a time, so :func:`storey_legs` cuts the waypoints at each :class:`StoreyChange`: a leg ends
where the robot gets on (``enter``), the next begins where it gets off (``leave``). Between two
legs the mission is ``waiting_lift`` (:class:`LiftWait`) until the supervisor says the robot is on
the next storey (``cmd/lift_done``) or, in a simulation with a lift delay, until that much
simulated time has passed. A ramp is waited at like a lift: the simulation drives one storey's
2-D map and cannot drive between two (docs/protocol.md, "Missions across storeys").

The ride itself is shared by every simulated lift: ``birs robot --drive sim --lift-delay`` and
``birs ros2-sim --lift-delay`` both wait with :meth:`LiftWait.due` and put the robot at
:func:`exit_pose`. The exit pose is the lift's landing on the storey reached, facing the heading
the robot had when the wait began turned by what the odometry saw turn since: a lift moves the
robot behind the wheels' back, so odometry (wheels, a gyro) runs on continuously through the
ride and only its rotation says anything about the exit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from birs_core.bim.model import Point2
from birs_core.navigation.odometry import wrap_angle
from birs_core.robot.errors import RobotError, excerpt
from birs_core.topology.planner import SemanticPath, StoreyChange

__all__ = [
    "LiftWait",
    "StoreyLeg",
    "change_from_json",
    "exit_pose",
    "leg_numbering",
    "lift_message",
    "storey_legs",
]


@dataclass(frozen=True, slots=True)
class StoreyLeg:
    """The part of a mission on one storey."""

    storey: str | None  # GlobalId of the storey it is driven on
    waypoints: tuple[Point2, ...]  # [m]; the first is where the robot starts (its estimate replaces it)
    arrive_by: StoreyChange | None  # the lift or ramp that brings the robot here; None for the first leg


@dataclass(frozen=True, slots=True)
class LiftWait:
    """A mission waiting at a lift or ramp: what for, and since when on the drive's clock."""

    change: StoreyChange
    since: float  # [s] drive clock
    heading: float = 0.0  # [rad] the estimate's yaw when the wait began
    odometry_yaw: float = 0.0  # [rad] the odometry's yaw then, in the odometry frame

    def due(self, now: float, delay: float | None) -> bool:
        """Whether a simulated ride of ``delay`` [s] (None: no simulated ride) is over at ``now`` [s].

        >>> wait = LiftWait(None, since=10.0)  # type: ignore[arg-type]
        >>> wait.due(11.9, 2.0), wait.due(12.0, 2.0), wait.due(99.0, None)
        (False, True, False)
        """
        return delay is not None and now - self.since >= delay


def storey_legs(path: SemanticPath, crossed: frozenset[int] = frozenset()) -> tuple[StoreyLeg, ...]:
    """``path`` cut into one leg per storey driven, in order (one leg when it changes no storey).

    Waypoint ``2 * step + 1`` is the centre of ``hyperedges[step]``: the leg before a change ends
    at the change's ``enter``, the leg after it starts at its ``leave`` and goes on from the
    centre of ``rooms[step + 1]``. The centres of the rooms ``crossed`` (indices into
    ``path.rooms``, :func:`~birs_core.robot.transit.crossed_rooms`) are left out: driven door to door.
    """
    skipped = {2 * i for i in crossed if 0 < i < len(path.rooms) - 1}
    points: list[Point2 | None] = [None if k in skipped else p for k, p in enumerate(path.waypoints)]
    legs: list[StoreyLeg] = []
    begin, arrive_by = 0, None
    storey = path.rooms[0].storey
    head: list[Point2] = []
    for change in path.storey_changes:
        cut = 2 * change.step + 1
        kept = [p for p in points[begin:cut] if p is not None]
        legs.append(StoreyLeg(storey, (*head, *kept, change.enter), arrive_by))
        begin, arrive_by, head, storey = cut + 1, change, [change.leave], change.to_storey
    legs.append(StoreyLeg(storey, (*head, *(p for p in points[begin:] if p is not None)), arrive_by))
    return tuple(legs)


def lift_message(change: StoreyChange) -> str:
    """What the supervisor is asked while the robot waits: a ramp is a request too, like a lift.

    The planner's message says a robot "drives" up a ramp; BIRS's simulation cannot (one 2-D map
    per storey), so the mission asks for the robot to be taken there either way.
    """
    if change.kind == "lift":
        return change.message
    return f"take the robot to {change.to_storey_name or change.to_storey} by ramp {change.vertical_name}"


def exit_pose(wait: LiftWait, odometry_yaw: float) -> tuple[float, float, float]:
    """Where the robot stands after the ride of ``wait``: the landing reached, and its heading.

    The heading is the one the robot had when the wait began, turned by the odometry's rotation
    since (``odometry_yaw`` now [rad]): a robot turned round in the cabin leaves facing the other way.

    >>> from birs_core.topology.planner import StoreyChange
    >>> change = StoreyChange(3, "L", "A", "lift", "g", "u", "G", "U", (1.0, 2.0), (1.5, 2.0))
    >>> exit_pose(LiftWait(change, 0.0, heading=0.5, odometry_yaw=0.2), odometry_yaw=0.2 + math.pi)[:2]
    (1.5, 2.0)
    >>> round(exit_pose(LiftWait(change, 0.0, heading=0.5, odometry_yaw=0.2), 0.2 + math.pi)[2], 6)
    -2.641593
    """
    x, y = wait.change.leave
    return float(x), float(y), float(wrap_angle(wait.heading + odometry_yaw - wait.odometry_yaw))


def leg_numbering(legs: Sequence[StoreyLeg], index: int) -> tuple[int, int]:
    """The legs of the mission driven before storey leg ``index`` and still to drive after it.

    The status counts the legs of the whole mission (``leg i of n`` across storeys), while the
    executor drives one storey's; a leg of K waypoints is K - 1 legs (at least one: a lone
    waypoint is driven to from where the robot stands).

    >>> legs = [StoreyLeg("g", ((0.0, 0.0), (1.0, 0.0), (2.0, 0.0)), None), StoreyLeg("u", ((2.0, 0.0),) * 4, None)]
    >>> leg_numbering(legs, 0), leg_numbering(legs, 1)
    ((0, 3), (2, 0))
    """
    counts = [max(len(leg.waypoints) - 1, 1) for leg in legs]
    return sum(counts[:index]), sum(counts[index + 1 :])


_TEXT_FIELDS = ("vertical_id", "vertical_name", "kind", "from_storey_name", "to_storey_name")


def change_from_json(document: object) -> StoreyChange:
    """The :class:`StoreyChange` of a ``storey_change_to_json`` document (a status's ``lift``).

    Every field is checked: a document from the network is hostile (``birs ros2-sim`` reads it
    from ``/birs/lift``). Raises :class:`RobotError` naming the first bad field.

    >>> change_from_json({"kind": "lift"})
    Traceback (most recent call last):
    ...
    birs_core.robot.errors.RobotError: storey change: step must be an integer >= 0, got None
    """
    if not isinstance(document, Mapping):
        raise RobotError(f"storey change: a JSON object, got {excerpt(document)}")
    step = document.get("step")
    if not isinstance(step, int) or isinstance(step, bool) or step < 0:
        raise RobotError(f"storey change: step must be an integer >= 0, got {excerpt(step)}")
    text: dict[str, str] = {}
    for name in _TEXT_FIELDS:
        value = document.get(name)
        if not isinstance(value, str):
            raise RobotError(f"storey change: {name} must be a string, got {excerpt(value)}")
        text[name] = value
    storeys: dict[str, str | None] = {}
    for name in ("from_storey", "to_storey"):
        value = document.get(name)
        if value is not None and not isinstance(value, str):
            raise RobotError(f"storey change: {name} must be a string or null, got {excerpt(value)}")
        storeys[name] = value
    points: dict[str, Point2] = {}
    for name in ("enter", "leave"):
        value = document.get(name)
        xy = _point(value)
        if xy is None:
            raise RobotError(f"storey change: {name} must be [x, y], two finite numbers [m], got {excerpt(value)}")
        points[name] = xy
    return StoreyChange(
        step=step,
        vertical_id=text["vertical_id"],
        vertical_name=text["vertical_name"],
        kind=text["kind"],
        from_storey=storeys["from_storey"],
        to_storey=storeys["to_storey"],
        from_storey_name=text["from_storey_name"],
        to_storey_name=text["to_storey_name"],
        enter=points["enter"],
        leave=points["leave"],
    )


def _point(value: object) -> Point2 | None:
    """``[x, y]`` as two finite floats, else None."""
    if not isinstance(value, list | tuple) or len(value) != 2:
        return None
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
        return None
    try:
        x, y = float(value[0]), float(value[1])
    except OverflowError:  # an integer beyond a float
        return None
    if not (math.isfinite(x) and math.isfinite(y)):
        return None
    return x, y
