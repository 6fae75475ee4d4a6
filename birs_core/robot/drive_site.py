"""What a drive factory is given and gives back: the records shared by ``robot/drives.py`` and each drive.

A drive (:class:`~birs_core.navigation.drive.Drive`) is built from the robot's site
(:class:`DriveSite`: its map, start pose, noise and the loop's waker) and handed back with what
the control loop needs to step it (:class:`OpenedDrive`, its :class:`Pace`). The records live
here, below both the registry (``robot/drives.py``) and the drives it imports lazily (the ROS 2
one, ``robot/ros2_drive.py``), so that neither imports the other's module to name them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from birs_core.mapping.grid import OccupancyGrid
from birs_core.navigation.drive import Drive
from birs_core.navigation.navigator import NavigatorConfig, StepResult
from birs_core.navigation.world import Obstacle, World, make_world
from birs_core.robot.config import RobotConfig

__all__ = ["DriveFactory", "DriveSite", "OpenedDrive", "Pace"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Pace:
    """How the loop keeps time: its wall-clock period, and whether it catches up after a delay."""

    period: float  # wall-clock time of one control cycle [s]
    catch_up: bool  # True: in step with the wall clock (a simulated clock); False: each wake realigns


@dataclass(frozen=True, slots=True, eq=False)
class DriveSite:
    """What a drive factory gets: the robot's map, where it starts, its noise and the loop's waker."""

    config: RobotConfig
    grid: OccupancyGrid
    start_pose: tuple[float, float, float]  # [m, m, rad]
    rng: np.random.Generator
    wake: Callable[[], None]  # wakes the control loop (fresh data)
    announce: Callable[[str, str], None] = field(default=lambda kind, text: None)  # an event (kind, message)
    world_of: Callable[[OccupancyGrid, Sequence[Obstacle]], World] = make_world  # sim: the world as built


@dataclass(frozen=True, slots=True, eq=False)
class OpenedDrive:
    """A drive ready to be stepped, and what the service needs to know to step it."""

    drive: Drive
    pace: Pace
    navigation: NavigatorConfig  # the navigation's configuration for this drive
    odometry: FloatArray  # (3,) the drive's odometry pose now, where the start pose is anchored
    close: Callable[[], None]  # releases the drive (joins its threads, closes its node)
    refusal: Callable[[], str] = field(default=lambda: "")  # why a mission cannot start now; "" it can
    stepped: Callable[[StepResult], None] = lambda result: None  # told each cycle's result (the ROS 2 drive's TF)


DriveFactory = Callable[[DriveSite], OpenedDrive]
"""Builds a drive from the robot's site."""
