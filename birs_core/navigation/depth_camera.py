"""The front depth camera (the Jackal's RealSense D435i) as an emergency-stop sensor.

The paper uses the D435i's depth image only to detect an obstacle immediately in front of the
robot and stop. Here the camera sees the world's ``visible`` layer (it is as blind to glass as
the lidar) inside a rectangle ahead of the front bumper: ``stop_distance`` deep and as wide as
the footprint plus a margin. Its sample points ``(P, 2)`` are tested at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from birs_core.navigation.jackal import JackalConfig, footprint_points
from birs_core.navigation.world import World

__all__ = ["DepthCameraConfig", "detection_samples", "obstacle_ahead"]


@dataclass(frozen=True, slots=True)
class DepthCameraConfig:
    """The stop zone of the front depth camera."""

    stop_distance: float = 0.4  # depth of the stop zone ahead of the front bumper [m]
    width_margin: float = 0.0  # added to the footprint width on each side [m]
    sample_spacing: float = 0.04  # spacing of the zone's sample points [m]

    def __post_init__(self) -> None:
        if not self.stop_distance > 0.0:
            raise ValueError("DepthCameraConfig.stop_distance must be > 0 [m]")
        if self.width_margin < 0.0:
            raise ValueError("DepthCameraConfig.width_margin must be >= 0 [m]")
        if not self.sample_spacing > 0.0:
            raise ValueError("DepthCameraConfig.sample_spacing must be > 0 [m]")


def detection_samples(config: DepthCameraConfig, robot: JackalConfig) -> npt.NDArray[np.float64]:
    """``(P, 2)`` points of the stop zone in the robot frame [m], from the bumper forward.

    >>> from birs_core.navigation.depth_camera import DepthCameraConfig, detection_samples
    >>> from birs_core.navigation.jackal import JackalConfig
    >>> pts = detection_samples(DepthCameraConfig(), JackalConfig())
    >>> round(float(pts[:, 0].min()), 3), round(float(pts[:, 0].max()), 3)
    (0.264, 0.654)
    """
    front = robot.length / 2.0
    half_w = robot.width / 2.0 + config.width_margin
    nx = max(math.ceil(config.stop_distance / config.sample_spacing), 1)
    ny = max(math.ceil(2.0 * half_w / config.sample_spacing), 1) + 1
    gap = min(0.01, config.stop_distance / 2.0)  # the zone starts just ahead of the bumper [m]
    xs = front + np.linspace(gap, config.stop_distance, nx + 1)
    ys = np.linspace(-half_w, half_w, ny)
    gx, gy = np.meshgrid(xs, ys)
    return np.column_stack([gx.ravel(), gy.ravel()])


def obstacle_ahead(world: World, pose: npt.NDArray[np.float64], samples: npt.NDArray[np.float64]) -> bool:
    """Whether anything the camera sees lies in the stop zone ``samples`` at ``pose`` ``(3,)``."""
    return bool(world.visible_at(footprint_points(pose, samples)).any())
