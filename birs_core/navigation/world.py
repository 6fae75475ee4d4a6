"""The simulated ground-truth world: what the robot's body meets and what its lidar sees.

The world is made from the same :class:`~birs_core.mapping.grid.OccupancyGrid` the robot is
given, plus site clutter the BIM does not know (boxes, pallets, a parked lift), either read from
an obstacles document or seeded at random in free space. Two layers differ on purpose:

- ``occupied`` stops the robot: walls, glass and clutter (and anything outside the map);
- ``visible`` stops lidar beams: walls and clutter, but not glass, which real beams pass through,
  nor the unknown cells outside the building.

Both are ``(H, W) bool`` in the grid's array convention (row 0 south). Obstacles are rectangles
``(center [m], size (length, width) [m], yaw [rad])``.

The obstacles document (JSON, read by the command line)::

    {"obstacles": [{"kind": "pallet", "center": [12.0, 11.5], "size": [1.2, 0.8], "yaw": 0.3}]}

``size`` and ``yaw`` are optional; a missing size takes the kind's default.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from birs_core.mapping.grid import FREE, OCCUPIED, OccupancyGrid
from birs_core.navigation.errors import NavigationError

__all__ = [
    "DEFAULT_SIZES",
    "Obstacle",
    "RandomObstaclesConfig",
    "World",
    "make_world",
    "obstacles_from_document",
    "random_obstacles",
    "rasterize_obstacles",
]

DEFAULT_SIZES: Mapping[str, tuple[float, float]] = {
    "box": (0.6, 0.4),  # a carton of fittings [m]
    "pallet": (1.2, 0.8),  # a EUR pallet [m]
    "lift": (2.5, 1.2),  # a parked scissor lift, stowed [m]
}
"""Footprint ``(length, width) [m]`` of each kind of clutter, when a document gives no size."""


@dataclass(frozen=True, slots=True)
class Obstacle:
    """One rectangle of site clutter the BIM does not know."""

    kind: str  # one of DEFAULT_SIZES
    center: tuple[float, float]  # [m]
    size: tuple[float, float]  # (length along yaw, width) [m]
    yaw: float = 0.0  # heading of the length axis [rad]

    def __post_init__(self) -> None:
        if self.kind not in DEFAULT_SIZES:
            raise NavigationError(f"obstacle kind {self.kind!r} is not one of {sorted(DEFAULT_SIZES)}")
        if not (self.size[0] > 0.0 and self.size[1] > 0.0):
            raise NavigationError(f"obstacle size must be positive, got {self.size}")
        if not all(math.isfinite(v) for v in (*self.center, *self.size, self.yaw)):
            raise NavigationError("obstacle center, size and yaw must be finite numbers")


@dataclass(frozen=True, slots=True)
class RandomObstaclesConfig:
    """How clutter is seeded at random."""

    kinds: tuple[str, ...] = ("box", "pallet")  # drawn uniformly
    clearance: float = 1.5  # distance kept from the start, goal and waypoints [m]
    wall_margin: float = 0.3  # free distance kept between a rectangle's centre and the map's walls [m]

    def __post_init__(self) -> None:
        unknown = set(self.kinds) - set(DEFAULT_SIZES)
        if not self.kinds or unknown:
            raise ValueError(f"random obstacle kinds must be among {sorted(DEFAULT_SIZES)}")
        if self.clearance < 0.0 or self.wall_margin < 0.0:
            raise ValueError("clearance and wall_margin must be >= 0")


@dataclass(frozen=True, slots=True, eq=False)
class World:
    """Ground truth for one simulated run; the robot's navigation never reads it."""

    resolution: float  # cell size [m]
    origin: tuple[float, float]  # world position of the lower-left corner [m]
    occupied: npt.NDArray[np.bool_]  # (H, W): walls, glass, clutter, unknown cells
    visible: npt.NDArray[np.bool_]  # (H, W): what lidar beams stop at (walls minus glass, clutter)
    obstacles: tuple[Obstacle, ...]

    def occupied_at(self, xy: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """Whether points ``(N, 2) [m]`` are in an occupied cell; outside the map counts as occupied."""
        h, w = self.occupied.shape
        ix = np.floor((xy[:, 0] - self.origin[0]) / self.resolution).astype(np.int64)
        iy = np.floor((xy[:, 1] - self.origin[1]) / self.resolution).astype(np.int64)
        inside = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
        hit: npt.NDArray[np.bool_] = ~inside
        hit[inside] = self.occupied[iy[inside], ix[inside]]
        return hit

    def visible_at(self, xy: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """Whether points ``(N, 2) [m]`` are in a cell a camera or lidar sees; outside: False."""
        h, w = self.visible.shape
        ix = np.floor((xy[:, 0] - self.origin[0]) / self.resolution).astype(np.int64)
        iy = np.floor((xy[:, 1] - self.origin[1]) / self.resolution).astype(np.int64)
        inside = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
        hit = np.zeros(xy.shape[0], dtype=np.bool_)
        hit[inside] = self.visible[iy[inside], ix[inside]]
        return hit


def rasterize_obstacles(
    shape: tuple[int, int],
    resolution: float,
    origin: tuple[float, float],
    obstacles: Sequence[Obstacle],
) -> npt.NDArray[np.bool_]:
    """``(H, W) bool``: True at cells whose centre lies inside any obstacle rectangle.

    >>> from birs_core.navigation.world import Obstacle, rasterize_obstacles
    >>> layer = rasterize_obstacles((10, 10), 0.1, (0.0, 0.0), [Obstacle("box", (0.5, 0.5), (0.4, 0.2))])
    >>> int(layer.sum()), bool(layer[5, 5]), bool(layer[7, 5])
    (8, True, False)
    """
    h, w = shape
    layer = np.zeros(shape, dtype=np.bool_)
    for ob in obstacles:  # a handful of rectangles: each one is vectorised over its cells
        c, s = math.cos(ob.yaw), math.sin(ob.yaw)
        half_l, half_w = ob.size[0] / 2.0, ob.size[1] / 2.0
        reach = math.hypot(half_l, half_w)
        ix0 = max(math.floor((ob.center[0] - reach - origin[0]) / resolution), 0)
        ix1 = min(math.ceil((ob.center[0] + reach - origin[0]) / resolution), w)
        iy0 = max(math.floor((ob.center[1] - reach - origin[1]) / resolution), 0)
        iy1 = min(math.ceil((ob.center[1] + reach - origin[1]) / resolution), h)
        if ix0 >= ix1 or iy0 >= iy1:
            continue
        xs = origin[0] + (np.arange(ix0, ix1) + 0.5) * resolution - ob.center[0]
        ys = origin[1] + (np.arange(iy0, iy1) + 0.5) * resolution - ob.center[1]
        dx, dy = np.meshgrid(xs, ys)
        along = dx * c + dy * s
        across = -dx * s + dy * c
        inside = (np.abs(along) <= half_l) & (np.abs(across) <= half_w)
        layer[iy0:iy1, ix0:ix1] |= inside
    return layer


def make_world(grid: OccupancyGrid, obstacles: Sequence[Obstacle] = ()) -> World:
    """The ground truth of ``grid`` with ``obstacles`` added; unknown cells stop the robot but not the lidar."""
    clutter = rasterize_obstacles(grid.shape, grid.resolution, grid.origin, obstacles)
    blocked = (grid.cells != FREE) | clutter
    # unknown cells are outside the building: open air to the lidar, a cliff or fence to the robot
    visible = ((grid.cells == OCCUPIED) & ~grid.glass) | clutter
    return World(
        resolution=grid.resolution,
        origin=grid.origin,
        occupied=blocked,
        visible=visible,
        obstacles=tuple(obstacles),
    )


def _pair(value: object, what: str) -> tuple[float, float]:
    if not (isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 2):
        raise NavigationError(f"{what} must be a list of two numbers, got {value!r}")
    a, b = value
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in (a, b)):
        raise NavigationError(f"{what} must be a list of two numbers, got {value!r}")
    return float(a), float(b)


def obstacles_from_document(document: object) -> tuple[Obstacle, ...]:
    """Obstacles from a parsed obstacles document (see the module docstring); checked field by field.

    >>> from birs_core.navigation.world import obstacles_from_document
    >>> obstacles_from_document({"obstacles": [{"kind": "pallet", "center": [1, 2]}]})[0].size
    (1.2, 0.8)
    """
    if not isinstance(document, Mapping) or not isinstance(document.get("obstacles"), list):
        raise NavigationError('an obstacles document is an object with an "obstacles" list')
    result = []
    for i, item in enumerate(document["obstacles"]):
        if not isinstance(item, Mapping):
            raise NavigationError(f"obstacle {i} is not an object")
        kind = item.get("kind", "box")
        if not isinstance(kind, str):
            raise NavigationError(f"obstacle {i}: kind must be a string")
        if kind not in DEFAULT_SIZES:
            raise NavigationError(f"obstacle {i}: kind {kind!r} is not one of {sorted(DEFAULT_SIZES)}")
        center = _pair(item.get("center"), f"obstacle {i} center")
        size = _pair(item["size"], f"obstacle {i} size") if "size" in item else DEFAULT_SIZES[kind]
        yaw = item.get("yaw", 0.0)
        if not isinstance(yaw, int | float) or isinstance(yaw, bool):
            raise NavigationError(f"obstacle {i}: yaw must be a number [rad]")
        result.append(Obstacle(kind=kind, center=center, size=size, yaw=float(yaw)))
    return tuple(result)


def random_obstacles(
    grid: OccupancyGrid,
    count: int,
    rng: np.random.Generator,
    keep_clear: npt.ArrayLike = (),
    config: RandomObstaclesConfig | None = None,
) -> tuple[Obstacle, ...]:
    """``count`` rectangles at random free places, away from walls and from ``keep_clear`` ``(K, 2) [m]``.

    A rectangle is placed only where its whole footprint (plus ``wall_margin``) is free of walls
    and of the rectangles placed before it. Fewer than ``count`` come back when there is no room.
    """
    cfg = config or RandomObstaclesConfig()
    if count < 0:
        raise NavigationError(f"count must be >= 0, got {count}")
    # distance from each free cell to the nearest non-free cell [m]
    clearance = ndimage.distance_transform_edt(grid.cells == FREE) * grid.resolution
    h, w = grid.shape
    iy, ix = np.mgrid[0:h, 0:w]
    cx = grid.origin[0] + (ix + 0.5) * grid.resolution
    cy = grid.origin[1] + (iy + 0.5) * grid.resolution
    away = np.ones(grid.shape, dtype=np.bool_)
    keep = np.asarray(keep_clear, dtype=np.float64).reshape(-1, 2)
    for px, py in keep:
        away &= np.hypot(cx - px, cy - py) >= cfg.clearance
    placed: list[Obstacle] = []
    taken = np.zeros(grid.shape, dtype=np.bool_)
    for _ in range(count):
        kind = cfg.kinds[int(rng.integers(len(cfg.kinds)))]
        size = DEFAULT_SIZES[kind]
        need = math.hypot(*size) / 2.0 + cfg.wall_margin
        room_for = away & (clearance >= need) & ~taken
        candidates = np.flatnonzero(room_for)
        if candidates.size == 0:
            break
        cell = int(candidates[int(rng.integers(candidates.size))])
        ob = Obstacle(
            kind=kind,
            center=(float(cx.flat[cell]), float(cy.flat[cell])),
            size=size,
            yaw=float(rng.uniform(-math.pi, math.pi)),
        )
        placed.append(ob)
        near = np.hypot(cx - ob.center[0], cy - ob.center[1]) < need * 2.0
        taken |= near
    return tuple(placed)
