"""The occupancy grid shared by mapping, navigation and the robot.

Array convention (the same for every layer): ``cells[iy, ix]`` with row 0 at the *south*
edge, so that the world point of a cell centre is::

    x = origin[0] + (ix + 0.5) * resolution
    y = origin[1] + (iy + 0.5) * resolution

``origin`` is the world position [m] of the grid's lower-left corner, as in ROS map_server's
YAML (whose image is stored the other way up, north row first: ``map_server.py`` flips it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FREE = 0
OCCUPIED = 100
UNKNOWN = -1


@dataclass(frozen=True, slots=True, eq=False)
class OccupancyGrid:
    """One storey's metric map.

    ``cells`` is ``(H, W) int8`` with FREE, OCCUPIED or UNKNOWN (ROS OccupancyGrid values);
    ``glass`` is ``(H, W) bool``, True where the obstacle is glass the lidar cannot see;
    ``doorway`` is ``(H, W) bool`` or None, True on each door's opening and the approach in front
    of it, where the costmap keeps the robot no farther from glass than from an opaque wall (a
    door in a glass partition stays as wide as one in a brick wall); None: no door is known.
    """

    storey: str  # storey GlobalId
    storey_name: str
    resolution: float  # cell size [m]
    origin: tuple[float, float]  # world position of the lower-left corner [m]
    cells: npt.NDArray[np.int8]
    glass: npt.NDArray[np.bool_]
    doorway: npt.NDArray[np.bool_] | None = None

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)`` in cells."""
        h, w = self.cells.shape
        return int(h), int(w)

    def world_to_cell(self, xy: npt.ArrayLike) -> npt.NDArray[np.int64]:
        """World points ``(..., 2) [m]`` to cell indices ``(..., 2)`` as ``(ix, iy)``; may fall outside."""
        p = np.asarray(xy, dtype=np.float64)
        o = np.asarray(self.origin, dtype=np.float64)
        return np.floor((p - o) / self.resolution).astype(np.int64)

    def cell_to_world(self, ixy: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Cell indices ``(..., 2)`` as ``(ix, iy)`` to the world points of their centres ``[m]``."""
        i = np.asarray(ixy, dtype=np.float64)
        return np.asarray(self.origin, dtype=np.float64) + (i + 0.5) * self.resolution

    def contains(self, ixy: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        """Whether cell indices ``(..., 2)`` as ``(ix, iy)`` fall inside the grid."""
        i = np.asarray(ixy)
        h, w = self.shape
        return (i[..., 0] >= 0) & (i[..., 0] < w) & (i[..., 1] >= 0) & (i[..., 1] < h)

    @property
    def occupied(self) -> npt.NDArray[np.bool_]:
        """``(H, W) bool``: True where the cell is an obstacle."""
        mask: npt.NDArray[np.bool_] = self.cells == OCCUPIED
        return mask

    @property
    def free(self) -> npt.NDArray[np.bool_]:
        """``(H, W) bool``: True where the robot may be."""
        mask: npt.NDArray[np.bool_] = self.cells == FREE
        return mask
