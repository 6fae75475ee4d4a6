"""Goals given as a point on the map (RViz's "2D Goal Pose"): the room that holds the point.

BIRS's missions go to rooms, planned on the building's topology; a point is turned into the room
whose footprint holds it on the storey the robot drives, and that room is planned as any
``cmd/goal`` is. A point that is not finite, lies off the storey's map, or in no room (a wall, a
shaft, outside) is refused with a :class:`~birs_core.robot.errors.CommandError` saying which,
naming the nearest room.
"""

from __future__ import annotations

import shapely

from birs_core.bim.model import Space
from birs_core.protocol import messages as msg
from birs_core.robot.commands import check_pose
from birs_core.robot.errors import CommandError
from birs_core.robot.storey_map import StoreyMap

__all__ = ["room_holding"]


def room_holding(here: StoreyMap, x: float, y: float) -> Space:
    """The room of ``here``'s storey whose footprint holds ``(x, y)`` [m] (the smallest, where footprints overlap)."""
    pose: msg.InitialPoseCommand = {"v": msg.VERSION, "x": x, "y": y, "yaw": 0.0}
    check_pose(pose, here.grid, (0.0, 0.0, 0.0))  # finite, on the storey's map
    point = shapely.Point(x, y)
    holding = [s for s in here.spaces if s.footprint.covers(point)]
    if holding:
        return min(holding, key=lambda s: s.footprint.area)
    storey = here.grid.storey_name or here.grid.storey
    if not here.spaces:
        raise CommandError(f"({x:.2f}, {y:.2f}) m: storey {storey} has no rooms", "x")
    near = min(here.spaces, key=lambda s: s.footprint.distance(point))
    gap = near.footprint.distance(point)
    raise CommandError(
        f"({x:.2f}, {y:.2f}) m is in no room of storey {storey} (nearest: {near.display_name}, "
        f"{gap:.2f} m away): a goal is a point inside a room",
        "x",
    )
