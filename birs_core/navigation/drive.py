"""The one interface between BIRS's navigation and a robot: sensor readings in, velocity out, stop.

A :class:`Drive` is the robot's body as the navigation sees it, the way Nav2's controller server
sees a robot only through ``/scan``, ``/odom`` and ``/cmd_vel``. Each control cycle the mission
service reads the drive once (:meth:`Drive.read`: the drive's clock, the odometry, the scan taken
since the last read if any), computes a command from the readings alone and sends it
(:meth:`Drive.command`). :meth:`Drive.stop` commands zero velocity at once, outside the cycle.

Two drives implement it: :class:`~birs_core.navigation.simulation.SimulatedRobot` (the simulated
Jackal; its clock advances one control period per command) and the ROS 2 drive
(``birs_core.robot.ros2_drive``: the topics of a real robot; its clock is the ROS clock). Both
give beams in the robot's base frame; a laser mounted off the base centre is converted with
:func:`laser_to_base`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

__all__ = ["Drive", "ExternalPose", "LaserReading", "Readings", "laser_to_base"]


@dataclass(frozen=True, slots=True, eq=False)
class LaserReading:
    """One scan in the base frame: beams that returned nothing or were rejected are ``inf``."""

    t: float  # stamp on the drive's clock [s]
    ranges: FloatArray  # (B,) distance from the base centre [m]; inf: no usable return
    angles: FloatArray  # (B,) bearing from the base heading [rad]


@dataclass(frozen=True, slots=True, eq=False)
class ExternalPose:
    """A pose estimate made by the robot's own localisation (``/amcl_pose``), in the map frame."""

    t: float  # stamp [s]
    pose: FloatArray  # (3,) [m, m, rad]
    covariance: FloatArray  # (3, 3) over x, y, yaw
    odometry: FloatArray  # (3,) the odometry pose when it arrived, to carry it forward


@dataclass(frozen=True, slots=True, eq=False)
class Readings:
    """What the drive sensed since the last :meth:`Drive.read`."""

    t: float  # the drive's clock now [s]
    odometry: FloatArray  # (3,) latest odometry pose in the odom frame [m, m, rad]
    speed: float  # linear speed measured by the odometry [m/s]
    scan: LaserReading | None = None  # the newest scan since the last read; None: none came
    blocked: bool = False  # a stop zone ahead is occupied (depth camera); False for a drive without one
    pose: ExternalPose | None = None  # the newest external estimate since the last read
    truth: FloatArray | None = None  # (3,) the true pose when the drive knows it (a simulator)
    fault: str = ""  # not empty: the drive's data cannot be trusted (why); the robot must stop


class Drive(Protocol):
    """A robot BIRS can drive: see the module docstring."""

    def read(self) -> Readings:
        """The readings of this control cycle."""
        ...

    def command(self, v: float, w: float) -> None:
        """Drive at ``v`` [m/s] and ``w`` [rad/s] until the next command."""
        ...

    def stop(self) -> None:
        """Command zero velocity now."""
        ...


def laser_to_base(
    ranges: npt.ArrayLike, angles: npt.ArrayLike, mount: tuple[float, float, float]
) -> tuple[FloatArray, FloatArray]:
    """Beams ``(B,)`` of a laser mounted at ``mount`` (x [m], y [m], yaw [rad] on the base) seen from the base centre.

    Only the end points matter to the likelihood-field model and the obstacle layer, so each end
    point is re-expressed as a range and bearing from the base centre; non-finite ranges stay
    ``inf``.

    >>> r, a = laser_to_base([1.0, np.inf], [0.0, 0.0], (0.5, 0.0, 0.0))
    >>> r.tolist(), a.tolist()
    ([1.5, inf], [0.0, 0.0])
    """
    r = np.asarray(ranges, dtype=np.float64).reshape(-1)
    a = np.asarray(angles, dtype=np.float64).reshape(-1)
    mx, my, myaw = mount
    if mx == 0.0 and my == 0.0 and myaw == 0.0:
        return r.copy(), a.copy()
    ok = np.isfinite(r)
    rr = np.where(ok, r, 0.0)
    x = mx + rr * np.cos(myaw + a)
    y = my + rr * np.sin(myaw + a)
    out_a = np.where(ok, np.arctan2(y, x), a + myaw)
    return np.where(ok, np.hypot(x, y), np.inf), out_a
