"""A simulated Clearpath Jackal: differential-drive kinematics with the real robot's limits.

The Jackal is skid-steered; at the speeds of indoor navigation it moves as a unicycle, so a
``(v [m/s], w [rad/s])`` command is integrated exactly along the arc it describes, after the
command has been limited in speed and acceleration (Clearpath's published limits: 2.0 m/s,
4.0 rad/s, 2.0 m/s² up and 4.0 m/s² down). The footprint is a 0.508 m × 0.432 m rectangle whose
sample points ``(P, 2)`` are checked against the world at once; a step that would overlap an
obstacle is not taken, the robot stops, and a new contact is counted as one collision.

Poses are ``(x [m], y [m], theta [rad])`` in the world frame, theta from +x counter-clockwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from birs_core.navigation.world import World

__all__ = [
    "Jackal",
    "JackalConfig",
    "footprint_points",
    "footprint_samples",
    "integrate_arc",
    "limit_command",
]


@dataclass(frozen=True, slots=True)
class JackalConfig:
    """Limits and footprint of the Jackal (Clearpath's specification sheet)."""

    length: float = 0.508  # footprint along the robot's x axis [m]
    width: float = 0.432  # footprint across [m]
    v_max: float = 2.0  # linear speed limit [m/s]
    w_max: float = 4.0  # angular speed limit [rad/s]
    accel: float = 2.0  # linear acceleration limit [m/s²]
    decel: float = 4.0  # linear deceleration limit [m/s²]
    angular_accel: float = 8.0  # angular acceleration and deceleration limit [rad/s²]
    control_rate: float = 50.0  # command rate of the base controller [Hz]
    sample_spacing: float = 0.04  # spacing of the footprint's collision sample points [m]
    contact_margin: float = 0.05  # a contact lasts until the robot is this far from the obstacle [m]

    def __post_init__(self) -> None:
        for name in ("length", "width", "v_max", "w_max", "accel", "decel", "angular_accel"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"JackalConfig.{name} must be > 0")
        if not self.control_rate > 0.0:
            raise ValueError("JackalConfig.control_rate must be > 0 [Hz]")
        if self.contact_margin < 0.0:
            raise ValueError("JackalConfig.contact_margin must be >= 0 [m]")
        if not 0.0 < self.sample_spacing <= min(self.length, self.width):
            raise ValueError("JackalConfig.sample_spacing must be in (0, min(length, width)] [m]")

    @property
    def dt(self) -> float:
        """One control period [s]."""
        return 1.0 / self.control_rate

    @property
    def inscribed_radius(self) -> float:
        """Radius of the largest circle inside the footprint [m]."""
        return min(self.length, self.width) / 2.0

    @property
    def circumscribed_radius(self) -> float:
        """Radius of the smallest circle around the footprint [m]."""
        return math.hypot(self.length, self.width) / 2.0


def footprint_samples(config: JackalConfig, margin: float = 0.0) -> npt.NDArray[np.float64]:
    """``(P, 2)`` points covering the footprint rectangle (edges and inside), in the robot frame [m].

    ``margin [m]`` grows the rectangle on every side.

    >>> from birs_core.navigation.jackal import JackalConfig, footprint_samples
    >>> pts = footprint_samples(JackalConfig())
    >>> bool(abs(pts[:, 0]).max() == 0.254), bool(abs(pts[:, 1]).max() == 0.216)
    (True, True)
    """
    half_l, half_w = config.length / 2.0 + margin, config.width / 2.0 + margin
    nx = max(math.ceil(2.0 * half_l / config.sample_spacing), 1) + 1
    ny = max(math.ceil(2.0 * half_w / config.sample_spacing), 1) + 1
    xs = np.linspace(-half_l, half_l, nx)
    ys = np.linspace(-half_w, half_w, ny)
    gx, gy = np.meshgrid(xs, ys)
    return np.column_stack([gx.ravel(), gy.ravel()])


def footprint_points(
    pose: npt.NDArray[np.float64], samples: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """The footprint samples ``(P, 2)`` moved to ``pose`` ``(3,)``: world points ``(P, 2) [m]``."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    rot = np.array([[c, s], [-s, c]])
    out: npt.NDArray[np.float64] = samples @ rot + pose[:2]
    return out


def limit_command(
    v: float, w: float, v_cmd: float, w_cmd: float, dt: float, config: JackalConfig
) -> tuple[float, float]:
    """The velocity ``(v [m/s], w [rad/s])`` reached after ``dt [s]`` when ``(v_cmd, w_cmd)`` is asked.

    Speeds are clipped to the limits; a change of linear speed towards zero (or through it) may
    use the deceleration limit, a change away from zero only the acceleration limit.

    >>> from birs_core.navigation.jackal import JackalConfig, limit_command
    >>> limit_command(0.0, 0.0, 5.0, 0.0, 0.02, JackalConfig())
    (0.04, 0.0)
    >>> limit_command(1.0, 0.0, 0.0, 0.0, 0.02, JackalConfig())
    (0.92, 0.0)
    """
    v_cmd = min(max(v_cmd, -config.v_max), config.v_max)
    w_cmd = min(max(w_cmd, -config.w_max), config.w_max)
    dv = v_cmd - v
    if v != 0.0 and dv * v < 0.0:  # slowing down, maybe through zero
        brake = config.decel * dt
        if abs(dv) <= abs(v):
            v_new = v + min(max(dv, -brake), brake)
        elif abs(v) > brake:
            v_new = v - math.copysign(brake, v)
        else:  # stops within this step, then accelerates the other way for the rest of it
            rest = dt - abs(v) / config.decel
            v_new = math.copysign(min(abs(dv) - abs(v), config.accel * rest), dv)
    else:
        step = config.accel * dt
        v_new = v + min(max(dv, -step), step)
    dw = w_cmd - w
    w_step = config.angular_accel * dt
    w_new = w + min(max(dw, -w_step), w_step)
    return round(v_new, 12), round(w_new, 12)


def integrate_arc(pose: npt.NDArray[np.float64], v: float, w: float, dt: float) -> npt.NDArray[np.float64]:
    """The pose ``(3,)`` after driving ``(v [m/s], w [rad/s])`` for ``dt [s]`` from ``pose``: exact arc.

    >>> import numpy as np
    >>> from birs_core.navigation.jackal import integrate_arc
    >>> integrate_arc(np.zeros(3), 1.0, np.pi / 2.0, 1.0).round(4).tolist()
    [0.6366, 0.6366, 1.5708]
    """
    x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
    dth = w * dt
    if abs(dth) < 1e-9:
        x += v * dt * math.cos(th + dth / 2.0)
        y += v * dt * math.sin(th + dth / 2.0)
    else:
        r = v / w
        x += r * (math.sin(th + dth) - math.sin(th))
        y -= r * (math.cos(th + dth) - math.cos(th))
    th = math.atan2(math.sin(th + dth), math.cos(th + dth))
    return np.array([x, y, th])


class Jackal:
    """The simulated base: its true pose and velocity, and the collisions it has had.

    Has a lifecycle (the state evolves with every command), so it is a class; every step is
    ``limit_command`` then ``integrate_arc`` then one vectorised footprint check.
    """

    def __init__(self, pose: npt.ArrayLike, config: JackalConfig | None = None) -> None:
        self.config = config or JackalConfig()
        self.pose = np.asarray(pose, dtype=np.float64).reshape(3).copy()  # true pose [m, m, rad]
        self.v = 0.0  # linear speed [m/s]
        self.w = 0.0  # angular speed [rad/s]
        self.collisions = 0  # contacts counted so far
        self.in_contact = False  # the last step was refused by an obstacle
        self.distance = 0.0  # distance driven [m]
        self._samples = footprint_samples(self.config)
        self._touch = footprint_samples(self.config, self.config.contact_margin)

    def collides(self, world: World, pose: npt.NDArray[np.float64] | None = None) -> bool:
        """Whether the footprint at ``pose`` (default: the current pose) overlaps an obstacle."""
        p = self.pose if pose is None else pose
        return bool(world.occupied_at(footprint_points(p, self._samples)).any())

    def step(
        self, v_cmd: float, w_cmd: float, dt: float, world: World, forward_blocked: bool = False
    ) -> bool:
        """Apply one command for ``dt [s]``; returns whether the move was refused by a collision.

        ``forward_blocked`` (the depth camera's emergency stop) forbids forward motion: the base
        brakes at its deceleration limit but may still turn or back away.
        """
        if forward_blocked and v_cmd > 0.0:
            v_cmd = 0.0
        v, w = limit_command(self.v, self.w, v_cmd, w_cmd, dt, self.config)
        if forward_blocked and v > 0.0:
            v = max(self.v - self.config.decel * dt, 0.0)
        new_pose = integrate_arc(self.pose, v, w, dt)
        if self.collides(world, new_pose):
            if not self.in_contact:
                self.collisions += 1
            self.in_contact = True
            self.v = 0.0
            self.w = 0.0
            return True
        if self.in_contact:  # still touching: the same contact goes on
            self.in_contact = bool(world.occupied_at(footprint_points(new_pose, self._touch)).any())
        self.distance += math.hypot(new_pose[0] - self.pose[0], new_pose[1] - self.pose[1])
        self.pose = new_pose
        self.v, self.w = v, w
        return False

    def teleport(self, pose: npt.ArrayLike) -> None:
        """Put the robot somewhere else at rest (a kidnapping, in tests)."""
        self.pose = np.asarray(pose, dtype=np.float64).reshape(3).copy()
        self.v = 0.0
        self.w = 0.0
        self.in_contact = False
