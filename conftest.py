"""Collection rules for the whole checkout: the modules that talk to ROS 2 are doctested only where rclpy imports."""

from __future__ import annotations

import importlib.util

collect_ignore_glob = [] if importlib.util.find_spec("rclpy") is not None else ["birs_core/robot/ros2_*.py"]
