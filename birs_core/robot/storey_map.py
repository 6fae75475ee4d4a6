"""The storey the robot drives, as the mission service holds it, and the room it plans from there.

A robot drives one storey's map at a time (``robot/lift.py``): :class:`StoreyMap` is that storey's
occupancy grid with its rooms labelled on it, rebuilt at every lift ride. A goal or a round is
planned from the room the robot stands in (:func:`current_space`); stopped in a doorway, from the
nearest room it can reach.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from scipy import ndimage

from birs_core.bim.model import Building, Space
from birs_core.mapping.grid import OccupancyGrid
from birs_core.navigation.mission import RoomMap, label_rooms

__all__ = ["StoreyMap", "current_space", "storey_map"]


@dataclass(frozen=True, slots=True, eq=False)
class StoreyMap:
    """One storey as the robot drives it: its grid, its rooms labelled on it, and their spaces."""

    storey: str  # GlobalId of the storey
    grid: OccupancyGrid
    rooms: RoomMap  # the rooms of ``spaces``, in their order, labelled on ``grid``
    spaces: tuple[Space, ...]


def storey_map(building: Building, grids: Mapping[str, OccupancyGrid], storey: str) -> StoreyMap:
    """The map of ``storey`` (one of ``grids``) with the building's rooms on it labelled."""
    grid = grids[storey]
    spaces = building.spaces_on(storey)
    rooms = label_rooms(
        grid, [s.global_id for s in spaces], [s.display_name for s in spaces], [s.footprint for s in spaces]
    )
    return StoreyMap(storey, grid, rooms, spaces)


def current_space(building: Building, here: StoreyMap, room: int, estimate: Sequence[float]) -> Space:
    """The room the estimate is in (``room``, an index of ``here.rooms``, -1 for none), else the nearest it reaches."""
    if room >= 0:
        return building.space(here.rooms.space_ids[room])
    return nearest_reachable_space(here, estimate)


def nearest_reachable_space(here: StoreyMap, estimate: Sequence[float]) -> Space:
    """The room of the storey nearest ``estimate`` (x, y [m], yaw) among those its free space reaches.

    Stopped in a doorway, the estimate is in no room; the rooms on the far side of a wall are
    near too, but not reachable: only rooms with a cell in the estimate's free component count.
    """
    x, y = float(estimate[0]), float(estimate[1])
    point = shapely.Point(x, y)
    candidates: Sequence[Space] = here.spaces
    free = here.grid.free
    ix, iy = (int(v) for v in here.grid.world_to_cell((x, y)))
    h, w = free.shape
    if 0 <= ix < w and 0 <= iy < h and free[iy, ix]:
        components, _ = ndimage.label(free)
        mine = components == components[iy, ix]
        reached = {int(k) for k in np.unique(here.rooms.labels[mine]) if k >= 0}
        ids = {here.rooms.space_ids[k] for k in reached}
        near = [s for s in here.spaces if s.global_id in ids]
        candidates = near or candidates
    return min(candidates, key=lambda s: s.footprint.distance(point))
