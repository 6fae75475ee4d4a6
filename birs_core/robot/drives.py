"""The drives the mission service steps, and where the robot starts.

A drive (:class:`~birs_core.navigation.drive.Drive`) is what the control loop reads and commands:
the simulated Jackal, or a ROS 2 robot's topics. :func:`open_drive` builds the one
``RobotConfig.drive`` names from :data:`DRIVES`, given the robot's map and start pose
(:class:`DriveSite`), and hands back what the loop needs to step it (:class:`OpenedDrive`); those
records live in ``robot/drive_site.py``, which the drives import. The ROS 2 drive is imported
only when asked for, so the library works without ``rclpy``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from birs_core.bim.errors import AmbiguousSpaceError, UnknownSpaceError
from birs_core.bim.model import Building, Space
from birs_core.bim.rooms import resolve_space
from birs_core.mapping.grid import OccupancyGrid
from birs_core.navigation.simulation import SimulatedRobot
from birs_core.robot.config import require_ros2
from birs_core.robot.drive_site import DriveFactory, DriveSite, OpenedDrive, Pace
from birs_core.robot.errors import RobotConfigError, RobotError

__all__ = [
    "DRIVES",
    "DriveFactory",
    "DriveSite",
    "OpenedDrive",
    "Pace",
    "open_drive",
    "start_pose",
    "start_space",
]


def _sim_drive(site: DriveSite) -> OpenedDrive:
    cfg = site.config
    robot = SimulatedRobot(site.grid, site.start_pose, site.rng, config=cfg.simulation, world_of=site.world_of)
    pace = Pace(cfg.dt / cfg.speed, catch_up=True)
    return OpenedDrive(robot, pace, cfg.simulation.navigator, robot.odom.pose.copy(), lambda: None)


def _ros2_drive(site: DriveSite) -> OpenedDrive:
    require_ros2("--drive ros2")
    from birs_core.robot.ros2_drive import open_ros2_drive  # rclpy only when asked for

    return open_ros2_drive(site)


def _nav2_drive(site: DriveSite) -> OpenedDrive:
    require_ros2("--drive nav2")
    from birs_core.robot.ros2_nav2 import open_nav2_drive  # rclpy only when asked for

    return open_nav2_drive(site)


DRIVES: dict[str, DriveFactory] = {"sim": _sim_drive, "ros2": _ros2_drive, "nav2": _nav2_drive}
"""The drives ``birs robot --drive`` offers."""


def open_drive(name: str, site: DriveSite) -> OpenedDrive:
    """The drive called ``name``; :class:`RobotConfigError` for an unknown one."""
    factory = DRIVES.get(name)
    if factory is None:
        raise RobotConfigError(f"unknown drive {name!r} (drives: {', '.join(DRIVES)})")
    return factory(site)


def start_space(
    building: Building, grids: Mapping[str, OccupancyGrid], start_room: str | None, model: Path
) -> Space:
    """The room the robot starts in: ``start_room`` (``--start``), else the first room on a mapped storey."""
    if start_room is not None:
        try:
            space = resolve_space(building, start_room)
        except (UnknownSpaceError, AmbiguousSpaceError) as exc:
            raise RobotConfigError(f"--start: {exc}") from exc
        if space.storey not in grids:
            raise RobotConfigError(f"--start: {space.display_name} is on no mapped storey")
        return space
    for space in building.spaces:
        if space.storey in grids:
            return space
    raise RobotError(f"{model}: no room on a mapped storey to start in")


def start_pose(space: Space) -> tuple[float, float, float]:
    """Where a robot starting in ``space`` stands: its centre, facing east (+x) [m, m, rad]."""
    return (float(space.center[0]), float(space.center[1]), 0.0)
