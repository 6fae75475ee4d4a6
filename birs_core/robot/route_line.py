"""A route as the map draws it: on the floor of the rooms it goes through, never outside them.

The planner's waypoints are room centres and door centres; joined by straight lines they cut
across a neighbour, a courtyard or the outside wherever a room is not convex (an L-shaped
corridor, a hall round a core), and a dashed alternative drawn that way "runs outside the
building". Each stretch of the route lies in one room (between a door and the room's centre, or
between two doors of a room crossed: :mod:`birs_core.robot.transit`), so it is drawn straight when
that line stays on the room's floor, and otherwise along the shortest line that does: through the
room's inner corners (:data:`CORNER_INSET` in from its walls), found on the visibility graph of
those corners with one vectorised shapely test for all its edges and one Dijkstra (scipy).

The lines only draw the route; the robot drives A* on the costmap between the same waypoints.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import shapely
from scipy.sparse import csr_array
from scipy.sparse.csgraph import shortest_path
from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry

from birs_core.bim.model import Point2
from birs_core.protocol.documents import PlanJson, RouteLineJson
from birs_core.robot.transit import DOOR_REACH, crossed_rooms
from birs_core.topology.planner import Plan, SemanticPath

__all__ = ["CORNER_INSET", "MAX_CORNERS", "floor_lines", "inside_route", "with_floor_lines"]

CORNER_INSET = 0.25  # [m] how far inside its walls a line round a room's corner runs
MAX_CORNERS = 256  # a footprint with more inner corners than this is drawn straight (a survey mesh)


def _corners(floor: BaseGeometry) -> list[tuple[float, float]]:
    """The corners of ``floor`` shrunk by :data:`CORNER_INSET`: where a line round it turns."""
    inner = floor.buffer(-CORNER_INSET, join_style="mitre").simplify(0.02)
    if inner.is_empty:
        return []
    rings = [g.exterior for g in getattr(inner, "geoms", [inner])]
    rings += [r for g in getattr(inner, "geoms", [inner]) for r in g.interiors]
    return [(float(x), float(y)) for ring in rings for x, y in list(ring.coords)[:-1]]


def inside_route(a: Point2, b: Point2, floor: BaseGeometry | None) -> list[Point2]:
    """From ``a`` to ``b`` on ``floor`` [m]: the points after ``a``, ``b`` last.

    ``a`` and ``b`` may lie up to :data:`~birs_core.robot.transit.DOOR_REACH` outside the floor (a
    door's centre is in its wall). Straight when no floor is known or no line on it joins them.
    """
    if floor is None or floor.is_empty:
        return [b]
    allowed = shapely.union_all([floor, Point(a).buffer(DOOR_REACH + 0.05), Point(b).buffer(DOOR_REACH + 0.05)])
    if allowed.covers(shapely.LineString([a, b])):
        return [b]
    corners = _corners(floor)
    if not corners or len(corners) > MAX_CORNERS:
        return [b]
    nodes = np.array([a, b, *corners], dtype=np.float64)
    i, j = np.triu_indices(len(nodes), k=1)
    lines = shapely.linestrings(np.stack([nodes[i], nodes[j]], axis=1))
    seen = shapely.covers(allowed, lines)
    length = np.hypot(*(nodes[i] - nodes[j]).T)[seen]
    n = len(nodes)
    graph = csr_array((np.concatenate([length, length]), (np.concatenate([i[seen], j[seen]]),
                       np.concatenate([j[seen], i[seen]]))), shape=(n, n))  # fmt: skip
    distances, before = shortest_path(graph, indices=0, return_predecessors=True)
    if not np.isfinite(distances[1]):
        return [b]
    out: list[Point2] = []
    k = 1
    while k != 0:
        out.append((float(nodes[k, 0]), float(nodes[k, 1])))
        k = int(before[k])
    out.reverse()
    out[-1] = b
    return out


def floor_lines(
    path: SemanticPath, footprints: Mapping[str, BaseGeometry], crossed: frozenset[int] = frozenset()
) -> list[RouteLineJson]:
    """``path`` drawn on the floor, one line per storey it is driven on, in order.

    The centres of the rooms ``crossed`` are left out, as the robot drives them; a lift or ramp
    ends one storey's line at its landing and starts the next at the exit.
    """
    points = path.waypoints
    changes = {c.step: c for c in path.storey_changes}
    skipped = {2 * i for i in crossed}
    storey, line = path.rooms[0].storey, [points[0]]
    lines: list[RouteLineJson] = []

    def extend(q: Point2, room: int) -> None:  # the stretch ending at waypoint q lies in rooms[room]
        line.extend(inside_route(line[-1], q, footprints.get(path.rooms[room].global_id)))

    for k in range(1, len(points)):
        room = k // 2  # k even: the centre of rooms[k // 2]; k odd: the door out of it
        if k % 2 == 1 and room in changes:
            change = changes[room]
            extend(change.enter, room)
            lines.append({"storey": storey, "points": _rounded(line)})
            storey, line = change.to_storey, [change.leave]
        elif k not in skipped:
            extend(points[k], room)
    lines.append({"storey": storey, "points": _rounded(line)})
    return lines


def with_floor_lines(
    document: PlanJson,
    plan: Plan,
    footprints: Mapping[str, BaseGeometry],
    best_crossed: frozenset[int] | None = None,
) -> PlanJson:
    """``document`` (``plan_to_json(plan)``) with each path's ``lines``: the route as the map draws it.

    ``best_crossed``: the best path's :func:`~birs_core.robot.transit.crossed_rooms`, when the caller
    has it already (a mission's start): on a large building each costs milliseconds.
    """
    paths = [document, *document["alternatives"]]
    for i, (json_path, path) in enumerate(zip(paths, plan.paths, strict=True)):
        crossed = best_crossed if i == 0 and best_crossed is not None else crossed_rooms(path, footprints)
        json_path["lines"] = floor_lines(path, footprints, crossed)
    return document


def _rounded(points: list[Point2]) -> list[list[float]]:
    return [[round(float(x), 3), round(float(y), 3)] for x, y in points]
