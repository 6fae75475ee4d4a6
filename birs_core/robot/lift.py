"""Missions across storeys: a path cut at its lifts and ramps into one leg per storey, and the wait between.

The planner's path runs through every storey at once (its waypoints alternate room centres and
hyperedge centres, a lift's being its landing on the storey left). A robot drives one storey's
map at a time, so :func:`storey_legs` cuts the waypoints at each :class:`StoreyChange`: a leg ends
where the robot gets on (``enter``), the next begins where it gets off (``leave``). Between two
legs the mission is ``waiting_lift`` (:class:`LiftWait`) until the supervisor says the robot is on
the next storey (``cmd/lift_done``) or, in a simulation with a lift delay, until that much
simulated time has passed. A ramp is waited at like a lift: the simulation drives one storey's
2-D map and cannot drive between two (docs/protocol.md, "Missions across storeys").
"""

from __future__ import annotations

from dataclasses import dataclass

from birs_core.bim.model import Point2
from birs_core.topology.planner import SemanticPath, StoreyChange

__all__ = ["LiftWait", "StoreyLeg", "lift_message", "storey_legs"]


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


def storey_legs(path: SemanticPath) -> tuple[StoreyLeg, ...]:
    """``path`` cut into one leg per storey driven, in order (one leg when it changes no storey).

    Waypoint ``2 * step + 1`` is the centre of ``hyperedges[step]``: the leg before a change ends
    at the change's ``enter``, the leg after it starts at its ``leave`` and goes on from the
    centre of ``rooms[step + 1]``.
    """
    points = list(path.waypoints)
    legs: list[StoreyLeg] = []
    begin, arrive_by = 0, None
    storey = path.rooms[0].storey
    head: list[Point2] = []
    for change in path.storey_changes:
        cut = 2 * change.step + 1
        legs.append(StoreyLeg(storey, (*head, *points[begin:cut], change.enter), arrive_by))
        begin, arrive_by, head, storey = cut + 1, change, [change.leave], change.to_storey
    legs.append(StoreyLeg(storey, (*head, *points[begin:]), arrive_by))
    return tuple(legs)


def lift_message(change: StoreyChange) -> str:
    """What the supervisor is asked while the robot waits: a ramp is a request too, like a lift.

    The planner's message says a robot "drives" up a ramp; BIRS's simulation cannot (one 2-D map
    per storey), so the mission asks for the robot to be taken there either way.
    """
    if change.kind == "lift":
        return change.message
    return f"take the robot to {change.to_storey_name or change.to_storey} by ramp {change.vertical_name}"
