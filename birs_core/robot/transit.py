"""Rooms a route merely crosses are driven door to door, not to their centre and back.

The planner's waypoints alternate room centres and door centres (Karimi et al., §III-C). In a room
the route only crosses, the centre sends the robot past the next door to the middle of the room and
back again. A room between the first and the last of a path is crossed door to door when the
straight line between its two doors stays on its floor: its footprint widened by
:data:`DOOR_REACH`, since a door's centre lies in its wall, outside the footprint. Where that line
leaves the room (an L-shaped corridor, a room round a core), the centre is kept, so the robot still
turns inside that room and not through a neighbour the planner chose to avoid. A room reached or
left by a lift or ramp keeps its centre too: that leg starts at the landing.
"""

from __future__ import annotations

from collections.abc import Mapping

from shapely.geometry import LineString
from shapely.geometry.base import BaseGeometry

from birs_core.topology.hypergraph import HyperEdgeKind
from birs_core.topology.planner import SemanticPath

__all__ = ["DOOR_REACH", "crossed_rooms"]

DOOR_REACH = 0.4  # [m] how far outside a room's footprint its doors' centres may lie (half a thick wall)


def crossed_rooms(path: SemanticPath, footprints: Mapping[str, BaseGeometry]) -> frozenset[int]:
    """Indices into ``path.rooms`` of the rooms driven door to door (their centre left out).

    ``footprints`` maps a space's GlobalId to its floor plan [m]; a room without one keeps its centre.
    """
    crossed = set()
    for i in range(1, len(path.rooms) - 1):
        into, out = path.hyperedges[i - 1], path.hyperedges[i]
        if HyperEdgeKind.VERTICAL in (into.kind, out.kind):
            continue
        footprint = footprints.get(path.rooms[i].global_id)
        if footprint is None or footprint.is_empty:
            continue
        line = LineString([into.center, out.center])
        if line.length == 0.0 or footprint.buffer(DOOR_REACH).covers(line):
            crossed.add(i)
    return frozenset(crossed)
