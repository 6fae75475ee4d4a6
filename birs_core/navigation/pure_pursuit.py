"""Regulated pure pursuit: the path follower of the mission (Macenski et al. 2023; Coulter 1992).

Pure pursuit (Coulter, "Implementation of the Pure Pursuit Path Tracking Algorithm", CMU-RI-TR-92-01)
steers along the arc through a carrot point a lookahead distance ahead on the path: the curvature
is ``2 * y / L²`` with ``(x, y)`` the carrot in the robot frame. The regulated variant (Macenski,
Singh, Martín & Ginés, "Regulated pure pursuit for robot path tracking", *Autonomous Robots*
2023; Nav2's ``nav2_regulated_pure_pursuit_controller``) adds

- a lookahead that grows with speed (``lookahead_time``), clamped to ``[min, max]_lookahead_dist``;
- curvature regulation: below ``regulated_linear_scaling_min_radius`` the speed falls with the radius;
- proximity regulation: the costmap cost under the robot is turned back into a distance to the
  nearest obstacle (inverting the inflation's exponential decay) and the speed scales with it;
- approach regulation near the end of the path, and a rotate-in-place when the carrot is behind.

Everything here is a pure function of the pose ``(3,)`` ``(x [m], y [m], theta [rad])``, the path
``(N, 2) [m]``, the current speed [m/s] and the costmap cost under the robot (``uint8``, Nav2
values); the carrot is taken by arc length along the path from the robot's projection on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = [
    "Command",
    "PathProjection",
    "RPPConfig",
    "compute_velocity",
    "cost_regulated_speed",
    "curvature_regulated_speed",
    "goal_reached",
    "lookahead_distance",
    "point_at",
    "project_on_path",
]

_INSCRIBED = 253  # Nav2 INSCRIBED_INFLATED_OBSTACLE


class Command(NamedTuple):
    """A velocity command."""

    v: float  # linear [m/s]
    w: float  # angular [rad/s]


class PathProjection(NamedTuple):
    """Where a point falls on a polyline."""

    segment: int  # index of the segment path[segment] -> path[segment + 1]
    arc: float  # arc length from path[0] to the projection [m]
    distance: float  # from the point to the projection [m]
    length: float  # total length of the path [m]


@dataclass(frozen=True, slots=True)
class RPPConfig:
    """Parameters of the regulated pure-pursuit controller, Nav2's names and defaults unless noted."""

    desired_linear_vel: float = 1.0  # cruise speed [m/s] (Nav2 0.5; the Jackal does 2.0)
    lookahead_time: float = 1.5  # lookahead = speed * this [s]
    min_lookahead_dist: float = 0.3  # [m]
    max_lookahead_dist: float = 0.9  # [m]
    use_velocity_scaled_lookahead_dist: bool = True  # else the lookahead is max_lookahead_dist
    use_regulated_linear_velocity_scaling: bool = True  # curvature regulation
    regulated_linear_scaling_min_radius: float = 0.9  # slow down on arcs tighter than this [m]
    regulated_linear_scaling_min_speed: float = 0.25  # regulation never goes below this [m/s]
    use_cost_regulated_linear_velocity_scaling: bool = True  # proximity regulation
    cost_scaling_dist: float = 0.6  # slow down closer than this to an obstacle [m]
    cost_scaling_gain: float = 1.0  # [-], <= 1
    inflation_cost_scaling_factor: float = 3.0  # must match the costmap's inflation [1/m]
    inscribed_radius: float = 0.216  # the costmap's inscribed radius (Jackal: half its width) [m]
    approach_velocity_scaling_dist: float = 0.6  # slow down over the last stretch of path [m]
    min_approach_linear_velocity: float = 0.05  # [m/s]
    goal_tolerance: float = 0.25  # xy_goal_tolerance of the goal checker [m]
    use_rotate_to_heading: bool = True  # turn in place when the carrot is far off the heading
    rotate_to_heading_min_angle: float = 0.785  # [rad]
    rotate_to_heading_angular_vel: float = 1.8  # [rad/s]
    max_angular_vel: float = 4.0  # the base's limit: faster turns scale the speed down [rad/s]

    def __post_init__(self) -> None:
        positive = (
            "desired_linear_vel",
            "lookahead_time",
            "min_lookahead_dist",
            "regulated_linear_scaling_min_radius",
            "cost_scaling_dist",
            "inflation_cost_scaling_factor",
            "approach_velocity_scaling_dist",
            "goal_tolerance",
            "rotate_to_heading_angular_vel",
            "max_angular_vel",
        )
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ValueError(f"RPPConfig.{name} must be > 0")
        if self.max_lookahead_dist < self.min_lookahead_dist:
            raise ValueError("RPPConfig.max_lookahead_dist must be >= min_lookahead_dist")
        if not 0.0 < self.cost_scaling_gain <= 1.0:
            raise ValueError("RPPConfig.cost_scaling_gain must be in (0, 1]")
        if self.inscribed_radius < 0.0 or self.regulated_linear_scaling_min_speed < 0.0:
            raise ValueError("RPPConfig.inscribed_radius and regulated_linear_scaling_min_speed must be >= 0")
        if self.min_approach_linear_velocity < 0.0:
            raise ValueError("RPPConfig.min_approach_linear_velocity must be >= 0")
        if not 0.0 < self.rotate_to_heading_min_angle < math.pi:
            raise ValueError("RPPConfig.rotate_to_heading_min_angle must be in (0, pi) [rad]")


def lookahead_distance(speed: float, config: RPPConfig) -> float:
    """The carrot distance [m] at ``speed [m/s]``.

    >>> from birs_core.navigation.pure_pursuit import RPPConfig, lookahead_distance
    >>> [lookahead_distance(v, RPPConfig()) for v in (0.0, 0.4, 2.0)]
    [0.3, 0.6, 0.9]
    """
    if not config.use_velocity_scaled_lookahead_dist:
        return config.max_lookahead_dist
    return round(
        min(max(abs(speed) * config.lookahead_time, config.min_lookahead_dist), config.max_lookahead_dist), 12
    )


def project_on_path(path: npt.NDArray[np.float64], xy: npt.NDArray[np.float64]) -> PathProjection:
    """The closest point of the polyline ``path`` ``(N, 2)`` to ``xy`` ``(2,)``, vectorised over segments.

    >>> import numpy as np
    >>> from birs_core.navigation.pure_pursuit import project_on_path
    >>> project_on_path(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]), np.array([2.5, 1.0]))
    PathProjection(segment=1, arc=3.0, distance=0.5, length=4.0)
    """
    if path.shape[0] == 1:
        return PathProjection(0, 0.0, float(math.hypot(*(xy - path[0]))), 0.0)
    a = path[:-1]
    d = path[1:] - a
    seg_len2 = np.einsum("ij,ij->i", d, d)
    t = np.einsum("ij,ij->i", xy - a, d) / np.maximum(seg_len2, 1e-18)
    t = np.clip(t, 0.0, 1.0)
    foot = a + d * t[:, None]
    dist2 = np.einsum("ij,ij->i", xy - foot, xy - foot)
    k = int(np.argmin(dist2))
    seg_len = np.sqrt(seg_len2)
    before = float(seg_len[:k].sum())
    return PathProjection(
        k, before + float(t[k] * seg_len[k]), float(math.sqrt(dist2[k])), float(seg_len.sum())
    )


def point_at(path: npt.NDArray[np.float64], arc: float) -> npt.NDArray[np.float64]:
    """The point ``(2,)`` at arc length ``arc [m]`` along ``path`` ``(N, 2)``, clamped to its ends."""
    if path.shape[0] == 1 or arc <= 0.0:
        first: npt.NDArray[np.float64] = path[0].copy()
        return first
    seg_len = np.sqrt(np.einsum("ij,ij->i", np.diff(path, axis=0), np.diff(path, axis=0)))
    cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    if arc >= cum[-1]:
        last: npt.NDArray[np.float64] = path[-1].copy()
        return last
    k = int(np.searchsorted(cum, arc, side="right")) - 1
    t = (arc - cum[k]) / max(seg_len[k], 1e-18)
    out: npt.NDArray[np.float64] = path[k] + t * (path[k + 1] - path[k])
    return out


def curvature_regulated_speed(speed: float, curvature: float, config: RPPConfig) -> float:
    """``speed [m/s]`` lowered in proportion to the turning radius below the minimum radius [m].

    >>> from birs_core.navigation.pure_pursuit import RPPConfig, curvature_regulated_speed
    >>> [curvature_regulated_speed(1.0, k, RPPConfig()) for k in (0.5, 1 / 0.45)]
    [1.0, 0.49999999999999994]
    """
    if not config.use_regulated_linear_velocity_scaling or curvature == 0.0:
        return speed
    radius = abs(1.0 / curvature)
    if radius < config.regulated_linear_scaling_min_radius:
        return speed * radius / config.regulated_linear_scaling_min_radius
    return speed


def cost_regulated_speed(speed: float, cost: int, config: RPPConfig) -> float:
    """``speed [m/s]`` lowered near obstacles, the distance read back from the inflation ``cost``.

    The inflation layer writes ``cost = 252 * exp(-factor * (d - inscribed))``; inverted, the
    distance ``d [m]`` scales the speed by ``gain * d / cost_scaling_dist`` when closer than that.

    >>> from birs_core.navigation.pure_pursuit import RPPConfig, cost_regulated_speed
    >>> cost_regulated_speed(1.0, 0, RPPConfig()), round(cost_regulated_speed(1.0, 120, RPPConfig()), 3)
    (1.0, 0.772)
    """
    if not config.use_cost_regulated_linear_velocity_scaling or cost <= 0:
        return speed
    if cost >= _INSCRIBED:
        distance = config.inscribed_radius
    else:
        distance = (
            config.inscribed_radius - math.log(cost / (_INSCRIBED - 1)) / config.inflation_cost_scaling_factor
        )
    if distance < config.cost_scaling_dist:
        return speed * config.cost_scaling_gain * distance / config.cost_scaling_dist
    return speed


def goal_reached(pose: npt.NDArray[np.float64], path: npt.NDArray[np.float64], config: RPPConfig) -> bool:
    """Whether the robot at ``pose`` ``(3,)`` is within the goal tolerance of the path's last point."""
    return math.hypot(float(path[-1, 0] - pose[0]), float(path[-1, 1] - pose[1])) <= config.goal_tolerance


def compute_velocity(
    pose: npt.NDArray[np.float64],
    path: npt.NDArray[np.float64],
    speed: float,
    cost: int,
    config: RPPConfig,
    approach: bool = True,
) -> Command:
    """The command that follows ``path`` ``(N, 2) [m]`` from ``pose`` ``(3,)``; zero once at the goal.

    ``speed [m/s]`` is the robot's current linear speed (it scales the lookahead) and ``cost`` the
    costmap value under the robot. ``approach=False`` drops the slow-down at the path's end, for a
    leg that the next leg continues.

    >>> import numpy as np
    >>> from birs_core.navigation.pure_pursuit import RPPConfig, compute_velocity
    >>> line = np.array([[0.0, 0.0], [10.0, 0.0]])
    >>> compute_velocity(np.array([1.0, 0.0, 0.0]), line, 1.0, 0, RPPConfig())
    Command(v=1.0, w=0.0)
    >>> compute_velocity(np.array([1.0, 0.0, -np.pi / 2]), line, 0.0, 0, RPPConfig())  # facing south
    Command(v=0.0, w=1.8)
    """
    if goal_reached(pose, path, config):
        return Command(0.0, 0.0)
    proj = project_on_path(path, pose[:2])
    carrot = point_at(path, proj.arc + lookahead_distance(speed, config))
    dx, dy = float(carrot[0] - pose[0]), float(carrot[1] - pose[1])
    c, s = math.cos(pose[2]), math.sin(pose[2])
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    bearing = math.atan2(ly, lx)
    if config.use_rotate_to_heading and abs(bearing) > config.rotate_to_heading_min_angle:
        return Command(0.0, math.copysign(config.rotate_to_heading_angular_vel, bearing))
    dist2 = lx * lx + ly * ly
    curvature = 2.0 * ly / dist2 if dist2 > 1e-12 else 0.0
    v = config.desired_linear_vel
    regulated = min(curvature_regulated_speed(v, curvature, config), cost_regulated_speed(v, cost, config))
    v = max(regulated, min(config.regulated_linear_scaling_min_speed, v))
    remaining = proj.length - proj.arc
    if approach and remaining < config.approach_velocity_scaling_dist:
        approach_v = config.desired_linear_vel * remaining / config.approach_velocity_scaling_dist
        v = min(v, max(approach_v, config.min_approach_linear_velocity))
    w = v * curvature
    if abs(w) > config.max_angular_vel:
        v *= config.max_angular_vel / abs(w)
        w = math.copysign(config.max_angular_vel, w)
    return Command(v, w)
