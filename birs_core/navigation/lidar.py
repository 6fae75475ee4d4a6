"""A simulated 2D lidar (the horizontally mounted Velodyne) by exact ray casting on a grid.

Each beam walks the grid cell by cell with Amanatides & Woo (1987), "A Fast Voxel Traversal
Algorithm for Ray Tracing", so the range is the exact distance [m] from the sensor to the boundary
of the first obstacle cell the beam enters; a beam that leaves the map or runs past ``range_max``
is a miss and returns ``range_max`` (the ROS LaserScan convention for no return). All beams are
cast in one compiled kernel (numba ``@njit(cache=True)``).

Glass is handled by the caller: ``visible`` holds only the obstacles the lidar sees, so beams pass
through glass as they pass through a real curtain wall. The sensor sits at the robot's pose.
Grid convention as :mod:`birs_core.mapping.grid`: ``visible[iy, ix]``, row 0 at the south edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

__all__ = ["LidarConfig", "beam_angles", "cast", "scan", "scan_points"]


@dataclass(frozen=True, slots=True)
class LidarConfig:
    """The simulated lidar (ROS ``sensor_msgs/LaserScan`` names)."""

    beams: int = 720  # number of beams over the field of view
    range_max: float = 30.0  # longest range [m]; misses return exactly this
    range_min: float = 0.1  # shortest range [m]; nearer hits are reported at range_min
    noise_std: float = 0.01  # standard deviation of the Gaussian range noise on hits [m]
    angle_min: float = -math.pi  # first beam, relative to the robot heading [rad]
    angle_max: float = math.pi  # end of the field of view [rad] (excluded for a full turn)

    def __post_init__(self) -> None:
        if self.beams < 1:
            raise ValueError(f"beams must be >= 1, got {self.beams}")
        if not (0.0 <= self.range_min < self.range_max and math.isfinite(self.range_max)):
            raise ValueError(f"need 0 <= range_min < range_max < inf, got {self.range_min}, {self.range_max}")
        if not (math.isfinite(self.noise_std) and self.noise_std >= 0.0):
            raise ValueError(f"noise_std must be >= 0 [m], got {self.noise_std}")
        span = self.angle_max - self.angle_min
        if not 0.0 < span <= 2.0 * math.pi + 1e-9:
            raise ValueError(f"need 0 < angle_max - angle_min <= 2 pi, got {span}")


def beam_angles(config: LidarConfig) -> npt.NDArray[np.float64]:
    """The ``(B,)`` beam bearings [rad] relative to the heading, evenly spaced from ``angle_min``.

    A full turn excludes ``angle_max`` (it is ``angle_min`` again); a partial field includes it.

    >>> beam_angles(LidarConfig(beams=4)).round(4).tolist()
    [-3.1416, -1.5708, 0.0, 1.5708]
    >>> beam_angles(LidarConfig(beams=3, angle_min=-1.0, angle_max=1.0)).tolist()
    [-1.0, 0.0, 1.0]
    """
    full_turn = config.angle_max - config.angle_min >= 2.0 * math.pi - 1e-9
    return np.linspace(config.angle_min, config.angle_max, config.beams, endpoint=not full_turn)


@numba.njit(cache=True, nogil=True)
def _cast(
    visible: np.ndarray,
    resolution: float,
    ox: float,
    oy: float,
    px: float,
    py: float,
    yaw: float,
    angles: np.ndarray,
    range_max: float,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    height, width = visible.shape
    gx = (px - ox) / resolution  # sensor position in cell units
    gy = (py - oy) / resolution
    t_limit = range_max / resolution
    for b in range(angles.shape[0]):
        out[b] = range_max
        dx = math.cos(yaw + angles[b])
        dy = math.sin(yaw + angles[b])
        # enter the grid (slab clipping) if the sensor is outside it
        t_enter = 0.0
        t_exit = t_limit
        for lo, p, d, hi in ((0.0, gx, dx, float(width)), (0.0, gy, dy, float(height))):
            if d == 0.0:
                if p < lo or p >= hi:
                    t_exit = -1.0
            else:
                t0 = (lo - p) / d
                t1 = (hi - p) / d
                if t0 > t1:
                    t0, t1 = t1, t0
                t_enter = max(t_enter, t0)
                t_exit = min(t_exit, t1)
        if t_enter > t_exit or t_exit < 0.0:
            continue
        sx = gx + t_enter * dx
        sy = gy + t_enter * dy
        ix = min(max(math.floor(sx), 0), width - 1)
        iy = min(max(math.floor(sy), 0), height - 1)
        if visible[iy, ix]:
            out[b] = t_enter * resolution
            continue
        step_x = 1 if dx > 0.0 else -1
        step_y = 1 if dy > 0.0 else -1
        if dx != 0.0:
            delta_x = abs(1.0 / dx)
            t_max_x = t_enter + ((ix + 1 - sx) / dx if dx > 0.0 else (ix - sx) / dx)
        else:
            delta_x = math.inf
            t_max_x = math.inf
        if dy != 0.0:
            delta_y = abs(1.0 / dy)
            t_max_y = t_enter + ((iy + 1 - sy) / dy if dy > 0.0 else (iy - sy) / dy)
        else:
            delta_y = math.inf
            t_max_y = math.inf
        while True:
            if t_max_x < t_max_y:
                t = t_max_x
                ix += step_x
                t_max_x += delta_x
            else:
                t = t_max_y
                iy += step_y
                t_max_y += delta_y
            if t > t_limit or ix < 0 or iy < 0 or ix >= width or iy >= height:
                break
            if visible[iy, ix]:
                out[b] = t * resolution
                break


def cast(
    visible: npt.ArrayLike,
    resolution: float,
    origin: tuple[float, float],
    pose: npt.ArrayLike,
    angles: npt.ArrayLike,
    range_max: float,
) -> npt.NDArray[np.float64]:
    """Noise-free ranges ``(B,) [m]`` of beams at bearings ``angles (B,) [rad]`` from ``pose``.

    ``visible`` is ``(H, W) bool``, the obstacles the lidar sees; ``pose`` is ``(3,)`` ``[x, y, yaw]``
    ([m], [m], [rad]); ``origin`` the grid's lower-left corner [m]. A sensor inside an obstacle
    reads 0; a miss reads ``range_max``.

    >>> room = np.zeros((10, 10), bool)
    >>> room[:, 9] = True  # a wall whose west face is at x = 9 * 0.1 m
    >>> cast(room, 0.1, (0.0, 0.0), [0.25, 0.5, 0.0], [0.0, np.pi], 5.0).round(6).tolist()
    [0.65, 5.0]
    """
    grid = np.ascontiguousarray(visible, dtype=np.bool_)
    if grid.ndim != 2:
        raise ValueError(f"visible must be (H, W), got shape {grid.shape}")
    p = np.asarray(pose, dtype=np.float64).reshape(3)
    a = np.ascontiguousarray(angles, dtype=np.float64).reshape(-1)
    out = np.empty(a.shape[0], np.float64)
    _cast(
        grid,
        float(resolution),
        float(origin[0]),
        float(origin[1]),
        p[0],
        p[1],
        p[2],
        a,
        float(range_max),
        out,
    )
    return out


def scan(
    visible: npt.ArrayLike,
    resolution: float,
    origin: tuple[float, float],
    pose: npt.ArrayLike,
    config: LidarConfig,
    rng: np.random.Generator,
) -> npt.NDArray[np.float64]:
    """One noisy scan ``(B,) [m]`` at :func:`beam_angles` from ``pose`` ``(3,)``.

    Hits get Gaussian noise (``noise_std``) and are clipped to ``[range_min, range_max]``; misses stay
    exactly ``range_max``. Draws ``B`` normals from ``rng`` whatever the geometry, so the random
    stream does not depend on what the lidar sees.
    """
    ranges = cast(visible, resolution, origin, pose, beam_angles(config), config.range_max)
    noise = rng.standard_normal(ranges.shape[0]) * config.noise_std
    hit = ranges < config.range_max
    noisy = np.clip(ranges + noise, config.range_min, config.range_max)
    return np.where(hit, noisy, config.range_max)


def scan_points(
    pose: npt.ArrayLike, angles: npt.ArrayLike, ranges: npt.ArrayLike, range_max: float
) -> npt.NDArray[np.float64]:
    """World points ``(M, 2) [m]`` of the returns of a scan; misses (``>= range_max``) are dropped.

    >>> scan_points([1.0, 2.0, np.pi / 2], [0.0, 0.5], [3.0, 30.0], 30.0).round(6).tolist()
    [[1.0, 5.0]]
    """
    p = np.asarray(pose, dtype=np.float64).reshape(3)
    a = np.asarray(angles, dtype=np.float64).reshape(-1)
    r = np.asarray(ranges, dtype=np.float64).reshape(-1)
    hit = np.isfinite(r) & (r < range_max)
    bearing = p[2] + a[hit]
    points: npt.NDArray[np.float64] = np.column_stack(
        (p[0] + r[hit] * np.cos(bearing), p[1] + r[hit] * np.sin(bearing))
    )
    return points
