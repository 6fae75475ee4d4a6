"""Where a robot may be put down on a storey: the nearest point of drivable floor.

A leg's first waypoint is where the robot stands when the leg begins: a room's centre, or a
lift's landing after a ride, which the model puts at the landing door's centre, within the
robot's radius of the shaft walls. The mission executor moves every *goal* waypoint in a
blocked cell onto free space (``MissionConfig.snap_radius``); a *start* must be moved the same
way before the robot is put there, or the simulation refuses it ("the start is inside an
obstacle"). :func:`move_onto_floor` does that: the point itself when the footprint fits there
at the robot's heading, else the centre of the nearest cell within ``radius`` that is at least
``clearance`` from every cell that is not FREE (an exact Euclidean distance transform of a
window around the point, Maurer et al. 2003 as ``scipy.ndimage.distance_transform_edt``).
A lift shaft is occupied on every storey it serves (``mapping/rasterize.py``), so the point a
lift exit moves to lies on the landing's side of the door.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy import ndimage

from birs_core.bim.model import Point2
from birs_core.mapping.grid import FREE, OccupancyGrid
from birs_core.navigation.jackal import JackalConfig, footprint_points, footprint_samples
from birs_core.navigation.world import Obstacle, make_world

__all__ = ["clearance_of", "move_onto_floor", "nearest_clear"]


def clearance_of(jackal: JackalConfig, resolution: float) -> float:
    """How far [m] a cell centre must lie from every blocked cell for the footprint to fit at any heading.

    The circumscribed radius of the footprint, plus half a cell's diagonal: a blocked cell's
    nearest point may lie that much closer than its centre.

    >>> round(clearance_of(JackalConfig(), 0.05), 3)
    0.369
    """
    return math.hypot(jackal.length, jackal.width) / 2 + resolution * math.sqrt(2) / 2


def nearest_clear(grid: OccupancyGrid, xy: Point2, clearance: float, radius: float) -> Point2 | None:
    """``xy`` [m] if its cell is ``clearance`` [m] from every non-FREE cell, else the nearest such cell's
    centre within ``radius`` [m]; None when there is none (or ``xy`` is not a finite point)."""
    if not (math.isfinite(xy[0]) and math.isfinite(xy[1])):
        return None
    res = grid.resolution
    h, w = grid.shape
    ix, iy = (int(v) for v in np.floor((np.asarray(xy, dtype=np.float64) - np.asarray(grid.origin)) / res))
    reach = math.ceil((radius + clearance) / res) + 1
    x0, x1, y0, y1 = ix - reach, ix + reach + 1, iy - reach, iy + reach + 1
    if x1 <= 0 or y1 <= 0 or x0 >= w or y0 >= h:
        return None
    # the window, padded with blocked cells where it leaves the grid (off the map is no floor)
    free = np.zeros((y1 - y0, x1 - x0), dtype=np.bool_)
    cx0, cx1, cy0, cy1 = max(x0, 0), min(x1, w), max(y0, 0), min(y1, h)
    free[cy0 - y0 : cy1 - y0, cx0 - x0 : cx1 - x0] = grid.cells[cy0:cy1, cx0:cx1] == FREE
    distance = ndimage.distance_transform_edt(free) * res  # [m] to the nearest blocked cell centre
    if distance[reach, reach] >= clearance:
        return xy
    wy, wx = np.nonzero(distance >= clearance)
    d2 = (wx - reach) ** 2 + (wy - reach) ** 2
    if d2.size == 0 or float(d2.min()) * res * res > radius * radius:
        return None
    k = int(np.argmin(d2))
    return (
        float(grid.origin[0] + (wx[k] + x0 + 0.5) * res),
        float(grid.origin[1] + (wy[k] + y0 + 0.5) * res),
    )


def move_onto_floor(
    grid: OccupancyGrid,
    pose: tuple[float, float, float],
    jackal: JackalConfig,
    radius: float,
    obstacles: Sequence[Obstacle] = (),
) -> tuple[Point2, str | None]:
    """Where a leg starting at ``pose`` (x [m], y [m], yaw [rad]) puts the robot, and the warning when
    that is not the pose's point.

    A footprint that fits at ``pose`` among the grid's blocked cells and ``obstacles`` stays where
    it is; otherwise it goes to :func:`nearest_clear` within ``radius`` [m]. Nothing clear there:
    the point unchanged and no warning, so that the caller's own check refuses the start with its
    usual message.
    """
    xy = (pose[0], pose[1])
    if not all(math.isfinite(v) for v in pose):  # no place to look from: the caller refuses it
        return xy, None
    world = make_world(grid, obstacles)
    if not world.occupied_at(footprint_points(np.asarray(pose, dtype=np.float64), footprint_samples(jackal))).any():
        return xy, None
    found = nearest_clear(grid, xy, clearance_of(jackal, grid.resolution), radius)
    if found is None or found == xy:
        return xy, None
    moved = math.hypot(found[0] - xy[0], found[1] - xy[1])
    return found, (
        f"({xy[0]:.2f}, {xy[1]:.2f}) m on {grid.storey_name or grid.storey} lies within the robot's radius of "
        f"an obstacle: moved {moved:.2f} m onto drivable floor at ({found[0]:.2f}, {found[1]:.2f}) m"
    )
