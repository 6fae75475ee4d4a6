"""The JSON documents of a building's rooms and of a plan, as ``birs plan --json`` and the robot send them.

``topology.export`` builds them from the planner's results; the robot's replies
(``protocol.messages``) carry them; the dashboard reads them. They live here, in the protocol, so
that a reader needs no planner to know their fields. (No ``from __future__ import annotations``:
``protocol.messages`` extends these classes and reads their keys at run time.)
"""

from typing import NotRequired, TypedDict

__all__ = ["HyperEdgeJson", "NodeJson", "PathJson", "PlanJson", "RouteLineJson", "StoreyChangeJson", "TourJson", "WallJson", "WarningJson"]


class HyperEdgeJson(TypedDict):
    """A hyperedge on a path."""

    kind: str  # door | passage | vertical
    global_id: str | None  # None for a passage
    name: str
    center: list[float]  # [x, y] [m]
    push: bool | None  # doors: true push, false pull, null neutral; null off doors


class WarningJson(TypedDict):
    """The planner's warning."""

    active: bool
    message: str
    rooms: list[str]  # display names


class StoreyChangeJson(TypedDict):
    """Where a path changes storey, and what the supervisor is asked."""

    step: int  # index into the path's hyperedges
    vertical_id: str
    vertical_name: str
    kind: str  # lift | ramp
    from_storey: str | None
    to_storey: str | None
    from_storey_name: str
    to_storey_name: str
    enter: list[float]  # [x, y] [m]: the lift door on the storey left
    leave: list[float]  # [x, y] [m]: where the robot gets off
    message: str  # "take the robot to Erdgeschoss by lift A"


class RouteLineJson(TypedDict):
    """A path as the map draws it on one storey: on the floor of its rooms (``robot/route_line.py``)."""

    storey: str | None  # GlobalId of the storey
    points: list[list[float]]  # [[x, y], ...] [m]


class PathJson(TypedDict):
    """One path of a plan; ``storey_changes`` only when it changes storey."""

    rooms: list[str]  # display names
    room_ids: list[str]  # GlobalIds
    hyperedges: list[HyperEdgeJson]
    waypoints: list[list[float]]  # [[x, y], ...] [m]
    total_weight: float
    breakdown: dict[str, float]  # w_m, w_a, w_s, w_h, w_d
    warning: WarningJson
    storey_changes: NotRequired[list[StoreyChangeJson]]  # the lifts and ramps taken, in order
    plan_id: NotRequired[str]  # the robot's plan replies only: cmd/goal's plan_id drives exactly this path
    lines: NotRequired[list[RouteLineJson]]  # the robot's replies only: the path drawn on the floor, per storey


class PlanJson(PathJson):
    """The optimal path, and the alternatives to it (paths 2..k)."""

    alternatives: list[PathJson]


class WallJson(TypedDict):
    """A bounding wall of a node."""

    global_id: str
    name: str
    ifc_class: str
    materials: list[str]
    is_glass: bool


class NodeJson(TypedDict):
    """A node of the map with every attribute it carries."""

    global_id: str
    name: str
    long_name: str | None
    display_name: str
    storey: str | None
    center: list[float]  # [x, y] [m]
    area_m2: float
    walls: list[WallJson]
    has_glass: bool
    last_scan_date: str | None  # YYYY-MM-DD
    hazard: bool
    hazard_description: str


class TourJson(TypedDict):
    """``birs tour --json``: a scan round."""

    start: str  # display name
    order: list[str]  # display names, in visiting order
    order_ids: list[str]  # GlobalIds
    legs: list[PlanJson]  # one plan per leg (no alternatives)
    total_weight: float
    warning: WarningJson
    unreachable: list[str]  # display names of the rooms left out
    method: str  # exact | heuristic
    here: bool  # the start was asked for: order[0], scanned first where the robot stands
