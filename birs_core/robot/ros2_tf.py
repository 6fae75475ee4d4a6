"""TF (REP 105) on a BIRS node: ``/tf`` and ``/tf_static`` as tf2_ros's broadcasters send them.

There is no tf2_ros wheel, so this is the little of it BIRS needs: a broadcaster of
``tf2_msgs/TFMessage`` on ``/tf`` (reliable, volatile, depth 100: tf2_ros's
``DynamicBroadcasterQoS``) and on ``/tf_static`` (reliable, transient local, depth 1:
``StaticBroadcasterQoS``, so a listener that joins later still gets the laser's mount). As
tf2_ros's ``StaticTransformBroadcaster`` does, every static transform sent so far goes out again
in each ``/tf_static`` message, one per child frame, since a latched topic keeps only the last.

Frames are REP 105's: ``map`` → ``odom`` (the localisation's correction: BIRS's AMCL, or the
robot's own), ``odom`` → ``base_link`` (the robot's odometry; ``birs ros2-sim`` broadcasts it),
``base_link`` → the laser (its mount). Every transform is planar, ``(x, y, yaw)``.
"""

from __future__ import annotations

import threading

import numpy.typing as npt
from geometry_msgs.msg import TransformStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from tf2_msgs.msg import TFMessage

from birs_core.robot import ros2_convert as conv

__all__ = ["MAP_FRAME", "TF_QOS", "TF_STATIC_QOS", "TfBroadcaster"]

MAP_FRAME = "map"  # the building's world frame, the frame of /map (docs/ros2.md)

TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""tf2_ros's ``DynamicBroadcasterQoS``."""

TF_STATIC_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""tf2_ros's ``StaticBroadcasterQoS``: kept for listeners that join later."""


class TfBroadcaster:
    """Publishes transforms on ``tf_topic`` and static ones on ``static_topic`` from ``node``; any thread."""

    def __init__(self, node: Node, tf_topic: str = "/tf", static_topic: str = "/tf_static") -> None:
        self._tf = node.create_publisher(TFMessage, tf_topic, TF_QOS)
        self._static = node.create_publisher(TFMessage, static_topic, TF_STATIC_QOS)
        self._statics: dict[str, TransformStamped] = {}  # child frame -> its TransformStamped
        self._lock = threading.Lock()

    def send(self, t: float, parent: str, child: str, pose: npt.ArrayLike) -> None:
        """``child``'s pose ``(3,)`` in ``parent`` at ``t`` [s], on ``/tf``."""
        self._tf.publish(conv.tf_message(conv.transform_msg(t, parent, child, pose)))

    def send_static(self, t: float, parent: str, child: str, pose: npt.ArrayLike) -> None:
        """A transform that does not change, on ``/tf_static`` with every other static one."""
        with self._lock:
            self._statics[child] = conv.transform_msg(t, parent, child, pose)
            message = conv.tf_message(*self._statics.values())
        self._static.publish(message)
