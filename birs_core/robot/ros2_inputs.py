"""Goals and pose estimates from the ROS 2 graph: RViz's "2D Goal Pose" and "2D Pose Estimate".

:class:`RosInputs` subscribes, on the node of BIRS's graph (``robot/ros2_graph.py``), to

- ``/goal_pose`` (``geometry_msgs/PoseStamped``): the robot goes to the room holding the pose
  (``robot/point_goals.py``), planned by :meth:`MissionService.goal_at` as any ``cmd/goal``: the
  same ``ack``, status, path and mission record (``requested_by`` ``ros2 /goal_pose``);
- ``/initialpose`` (``geometry_msgs/PoseWithCovarianceStamped``): BIRS's AMCL restarts there, as
  for ``cmd/initialpose``, with the standard deviations of the message's x, y and yaw variances
  (all zero: the default ones).

Both reliable and volatile, depth 10, as RViz publishes and Nav2 subscribes. Each message is
checked as hostile input: the frame must be ``map`` (an empty one is taken as ``map`` with a
``warning`` event; any other is refused: BIRS has no TF to move a pose between frames), every
number finite, the point on the storey's map and, for a goal, inside a room; variances finite
and not negative. A refusal is an ``error`` event naming the command (``goal`` or
``initialpose``) and the reason, never a traceback; events carry an id ``ros2:/goal_pose#n``.
At most :data:`MAX_RATE` messages a second are taken per topic (the rest are dropped, logged):
a flood costs a lookup each, not a plan.

BIRS itself publishes on ``/initialpose`` (where its localisation restarted, for Nav2's amcl)
from this same node. Its own messages are told apart by the publisher's GID, which every
message's ``MessageInfo`` carries and the graph lists for this node's publishers (rclpy does not
expose rmw's ``ignore_local_publications``): they are ignored, never fed back. A separate topic
was the other choice, but Nav2's amcl listens on ``/initialpose`` and RViz publishes there, so
both must stay on it. A pose taken from ``/initialpose`` is not published back on it either
(:func:`from_ros`): the robot's own localisation had it from RViz already.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Quaternion
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.subscription import MessageInfo

from birs_core.errors import BirsError
from birs_core.protocol import messages as msg
from birs_core.robot import ros2_convert as conv
from birs_core.robot.config import Ros2Config
from birs_core.robot.errors import CommandError, excerpt
from birs_core.robot.service import MissionService

__all__ = ["ID_PREFIX", "MAP_FRAME", "MAX_RATE", "RosInputs", "from_ros"]

LOG = logging.getLogger("birs.ros2")

MAP_FRAME = "map"
MAX_RATE = 10.0  # messages taken per second and topic at most [Hz]
ID_PREFIX = "ros2:"  # the command ids of what came from ROS 2

INPUT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def from_ros(command_id: object) -> bool:
    """Whether a command id is one :class:`RosInputs` gave (a pose that came from ROS 2).

    >>> from_ros("ros2:/initialpose#3"), from_ros("p1"), from_ros(None)
    (True, False, False)
    """
    return isinstance(command_id, str) and command_id.startswith(ID_PREFIX)


class RosInputs:
    """``/goal_pose`` and ``/initialpose`` into ``service``, on ``node``; see the module docstring."""

    def __init__(
        self, node: Node, service: MissionService, config: Ros2Config, *, wall: Callable[[], float] = time.monotonic
    ) -> None:
        self._node = node
        self._service = service
        self._wall = wall
        self._lock = threading.Lock()
        self.goal_topic = config.topic("/goal_pose")
        self.pose_topic = config.topic("/initialpose")
        self._count = dict.fromkeys((self.goal_topic, self.pose_topic), 0)  # messages taken, for the ids
        self._last = dict.fromkeys((self.goal_topic, self.pose_topic), -math.inf)  # when the last was taken
        self.dropped = dict.fromkeys((self.goal_topic, self.pose_topic), 0)  # over MAX_RATE
        self.own_ignored = 0  # BIRS's own /initialpose messages seen and ignored
        self._own_gids: set[bytes] = set()
        node.create_subscription(PoseStamped, self.goal_topic, self._on_goal, INPUT_QOS)
        node.create_subscription(PoseWithCovarianceStamped, self.pose_topic, self._on_pose, INPUT_QOS)

    # -- the subscriptions (the executor's thread) -------------------------------------------------

    def _on_goal(self, message: PoseStamped) -> None:
        command_id = self._take(self.goal_topic)
        if command_id is None:
            return
        with self._refusals(command_id, "goal"):
            _, frame, pose = conv.pose_stamped_from_msg(message)
            self._frame(frame, self.goal_topic, command_id, "goal")
            _rotation(message.pose.orientation)
            _finite(pose, "pose")
            self._service.goal_at(float(pose[0]), float(pose[1]), command_id, f"ros2 {self.goal_topic}")

    def _on_pose(self, message: PoseWithCovarianceStamped, info: MessageInfo) -> None:
        if self._is_own(info):
            self.own_ignored += 1
            return
        command_id = self._take(self.pose_topic)
        if command_id is None:
            return
        with self._refusals(command_id, "initialpose"):
            _, frame, pose, cov = conv.pose_cov_from_msg(message)
            self._frame(frame, self.pose_topic, command_id, "initialpose")
            _rotation(message.pose.pose.orientation)
            _finite(pose, "pose")
            _finite(cov, "covariance")
            variances = np.diag(cov)
            if (variances < 0.0).any():
                raise CommandError(f"covariance: a negative variance on the diagonal {excerpt(variances.tolist())}", "std")
            command: msg.InitialPoseCommand = {
                "v": msg.VERSION, "id": command_id, "x": float(pose[0]), "y": float(pose[1]), "yaw": float(pose[2]),
            }  # fmt: skip
            if variances.any():
                command["std"] = [float(v) for v in np.sqrt(variances)]
            self._service.initial_pose(command)

    # -- checks ----------------------------------------------------------------------------------

    def _take(self, topic: str) -> str | None:
        """The id of the next message on ``topic``, or None when it comes faster than :data:`MAX_RATE`."""
        now = self._wall()
        with self._lock:
            if now - self._last[topic] < 1.0 / MAX_RATE:
                self.dropped[topic] += 1
                if self.dropped[topic] <= 3 or self.dropped[topic] % 100 == 0:
                    LOG.warning("%s: dropped (%d so far): more than %g messages a second", topic, self.dropped[topic], MAX_RATE)
                return None
            self._last[topic] = now
            self._count[topic] += 1
            return f"{ID_PREFIX}{topic}#{self._count[topic]}"

    def _frame(self, frame: str, topic: str, command_id: str, command: str) -> None:
        """Refuse a pose in another frame than ``map``; an empty one is taken as ``map``, with a warning."""
        if frame == MAP_FRAME:
            return
        if frame == "":
            self._service.event(
                "warning", f"{topic}: no frame_id, taken as {MAP_FRAME!r}", command_id=command_id, command=command
            )
            return
        raise CommandError(
            f"{topic}: frame {excerpt(frame)}, but only {MAP_FRAME!r} is accepted (BIRS has no TF to move the pose "
            "between frames; set RViz's fixed frame to map)",
            "frame_id",
        )

    def _is_own(self, info: MessageInfo) -> bool:
        """Whether a message on ``/initialpose`` comes from this node's own publisher (BIRS's)."""
        gid = info.get("publisher_gid")
        data = bytes(gid["data"]) if isinstance(gid, dict) and "data" in gid else b""
        if not data:
            return False
        if not self._own_gids:  # this node's publisher is local: listed at once, and for good
            node = self._node
            self._own_gids = {
                bytes(e.endpoint_gid)
                for e in node.get_publishers_info_by_topic(self.pose_topic)
                if e.node_name == node.get_name() and e.node_namespace == node.get_namespace()
            }
        return data in self._own_gids

    @contextmanager
    def _refusals(self, command_id: str, command: str) -> Iterator[None]:
        """A block whose failure is the command's ``error`` event, never a traceback."""
        try:
            yield
        except CommandError as exc:
            self._refuse(command_id, command, str(exc), exc.field)
        except BirsError as exc:
            self._refuse(command_id, command, str(exc), "")
        except Exception as exc:  # a bug must not silence the node: said, not raised
            self._refuse(command_id, command, f"{command}: {type(exc).__name__}: {exc}", "")

    def _refuse(self, command_id: str, command: str, text: str, field: str) -> None:
        LOG.warning("refused %s %s: %s", command, command_id, text)
        self._service.event("error", text, command_id=command_id, command=command, field=field)


def _rotation(q: Quaternion) -> None:
    """Refuse an orientation that is no rotation: a component not finite, or all (nearly) zero."""
    wxyz = np.array([q.w, q.x, q.y, q.z], dtype=np.float64)
    _finite(wxyz, "orientation")
    if float(np.linalg.norm(wxyz)) < 1e-6:
        raise CommandError("orientation: the quaternion (0, 0, 0, 0) is no rotation", "orientation")


def _finite(values: np.ndarray[Any, Any], what: str) -> None:
    if not np.isfinite(values).all():
        raise CommandError(f"{what}: {excerpt(np.asarray(values).tolist())} is not all finite numbers", what)
