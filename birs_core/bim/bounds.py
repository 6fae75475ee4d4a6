"""Bounding walls of a space.

IfcRelSpaceBoundary says which elements bound a space, when the exporter wrote it and wrote
it well; otherwise the walls standing within a small distance of the footprint's edge, for at
least a short run along it, are taken as its bounds.

The walls near one space are tested together with shapely's array functions, and a wall's
buffered footprint is made once per distance however many spaces it stands beside
(:class:`WallIndex`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import shapely
from shapely import STRtree

from birs_core.bim.doors import BLOCKING_BAND
from birs_core.bim.geometry import as_areal, interior_point, largest_polygon
from birs_core.bim.model import BoundsMethod, Space, Wall

DISTANCE_MARGIN = 1e-6  # above the rounding of a distance to a union of walls, even 1e6 m from the origin [m]


class WallIndex:
    """The walls with their search tree, height ranges and buffered footprints (made when first asked)."""

    def __init__(self, walls: Sequence[Wall], tree: STRtree | None = None) -> None:
        self.walls = walls
        self.footprints = np.array([w.footprint for w in walls], dtype=object)
        self.tree = tree if tree is not None else STRtree(self.footprints)
        self.ids = np.array([w.global_id for w in walls], dtype=str)
        self.z_min = np.array([w.z_min for w in walls], dtype=np.float64)
        self.z_max = np.array([w.z_max for w in walls], dtype=np.float64)
        self._buffered: dict[float, np.ndarray] = {}

    def buffered(self, indices: np.ndarray, distance: float) -> np.ndarray:
        """The footprints of walls ``indices`` grown by ``distance`` [m]."""
        made = self._buffered.setdefault(distance, np.full(len(self.walls), None, dtype=object))
        missing = indices[shapely.is_missing(made[indices])]
        if len(missing):
            made[missing] = shapely.buffer(self.footprints[missing], distance)
        grown: np.ndarray = made[indices]
        return grown

    def blocking(self, indices: np.ndarray, floor_z: float) -> np.ndarray:
        """Which of walls ``indices`` stand in the robot's way on a floor at ``floor_z`` [m] (``doors.blocks_at``)."""
        low, high = BLOCKING_BAND
        mask: np.ndarray = (self.z_min[indices] < floor_z + high) & (self.z_max[indices] > floor_z + low)
        return mask


def walls_near(
    space: Space,
    walls: WallIndex,
    distance: float,
    min_overlap: float,
    among: frozenset[str] | None = None,
) -> list[str]:
    """Walls on the space's floor within ``distance`` of its edge for at least ``min_overlap`` [m].

    ``among``: only these walls are candidates (the ones the space boundaries name); the others'
    overlaps are not computed at all.
    """
    edge = space.footprint.boundary
    near = np.sort(walls.tree.query(edge, predicate="dwithin", distance=distance))
    # not a wall of another floor, nor one hanging overhead
    near = near[(walls.z_max[near] >= space.floor_z + 0.1) & (walls.z_min[near] <= space.floor_z + 2.0)]
    if among is not None:
        near = near[np.isin(walls.ids[near], np.array(sorted(among), dtype=walls.ids.dtype))]
    if not len(near):
        return []
    overlap = shapely.length(shapely.intersection(edge, walls.buffered(near, distance)))
    return [walls.walls[i].global_id for i in near[overlap >= min_overlap].tolist()]


def bounding_walls(
    space: Space,
    walls: WallIndex,
    boundary_elements: Mapping[str, frozenset[str]],
    distance: float,
    min_overlap: float,
) -> tuple[tuple[str, ...], BoundsMethod]:
    """The space's bounding walls and the method that found them.

    Boundaries are trusted when at least one of the walls they name really stands near the
    footprint; the ones that do not are dropped.
    """
    named = boundary_elements.get(space.global_id, frozenset())
    if named:
        trusted = sorted(set(walls_near(space, walls, 3 * distance, min_overlap / 3, among=named)))
        if trusted:
            return tuple(trusted), BoundsMethod.BOUNDARIES
    return tuple(walls_near(space, walls, distance, min_overlap)), BoundsMethod.GEOMETRY


def clear_center(space: Space, walls: WallIndex, floors: set[float], clearance: float) -> tuple[float, float]:
    """The space's centre, moved off any wall that stands inside its footprint.

    Some exporters draw one space across a partition; the robot's waypoint must be floor,
    so the centre is taken from the largest piece of footprint the walls leave free. A wall
    counts when it blocks at the space's own floor or at one of ``floors`` (the storey's
    elevation: the metric map cuts its band from it). The centre stays when it is at least
    ``clearance`` [m] from those walls; the walls are united (and the union tested as before) only
    when a wall comes within ``clearance + DISTANCE_MARGIN``: the distance to a union is the least
    distance to its parts, but for a rounding far below the margin.
    """
    near = walls.tree.query(space.footprint, predicate="intersects")
    mask = np.zeros(len(near), dtype=bool)
    for floor in floors:
        mask |= walls.blocking(near, floor)
    inside = walls.footprints[near[mask]]
    if not len(inside):
        return space.center
    center = shapely.Point(space.center)
    if float(shapely.distance(inside, center).min()) >= clearance + DISTANCE_MARGIN:
        return space.center
    blocked = shapely.union_all(list(inside))
    if blocked.distance(center) >= clearance:
        return space.center
    free = as_areal(space.footprint.difference(blocked))
    if free.is_empty:
        return space.center
    return interior_point(largest_polygon(free))
