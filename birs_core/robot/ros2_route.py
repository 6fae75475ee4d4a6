"""The route in the ROS 2 graph: ``/birs/path``, the dense path driven, and ``/birs/waypoints``, the rooms and doors.

:class:`RouteTopics` republishes the mission service's ``path`` message (docs/protocol.md) as two
``nav_msgs/Path`` in frame ``map``, reliable and transient local (a late RViz gets them):

- ``/birs/path``: the A* path of every leg of the storey driven, joined and resampled
  (:func:`dense_route`) so that no two poses are more than :data:`SPACING` apart, as a Nav2
  planner's path is (a controller or RViz reading it needs no interpolation); each pose faces the
  next. Republished on every replan.
- ``/birs/waypoints``: the semantic waypoints of that storey, where the robot started, then the
  door and room centres it drives through, what Nav2's ``NavigateThroughPoses`` would take.

Both are cleared (an empty ``Path``) when the mission ends, arrived, failed or stopped (the
status says so), so RViz does not show a finished route as if it were still driven; a wait at a
lift keeps them, and the next storey's replace them after the ride.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from nav_msgs.msg import Path
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from birs_core.robot import ros2_convert as conv

__all__ = ["ENDED", "SPACING", "RouteTopics", "dense_route"]

FloatArray = npt.NDArray[np.float64]

SPACING = 0.1  # the most two consecutive poses of /birs/path are apart [m]
ENDED = frozenset({"arrived", "failed", "stopped", "idle"})  # status states with no route driven

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""map_server's QoS, as ``ros2_graph.LATCHED`` (which imports this module)."""


def dense_route(legs: Sequence[npt.ArrayLike], spacing: float = SPACING) -> FloatArray:
    """``legs`` (each ``(N_k, 2)`` [m]) joined into one ``(M, 2)`` path, no two points more than ``spacing`` apart.

    Every corner is kept; each segment is cut into equal parts. A point repeated where two legs
    meet is kept once.

    >>> dense_route([[[0.0, 0.0], [0.25, 0.0]], [[0.25, 0.0], [0.25, 0.1]]]).tolist()
    [[0.0, 0.0], [0.08333333333333333, 0.0], [0.16666666666666666, 0.0], [0.25, 0.0], [0.25, 0.1]]
    >>> dense_route([]).shape
    (0, 2)
    """
    parts = [np.asarray(leg, dtype=np.float64).reshape(-1, 2) for leg in legs]
    points: FloatArray = np.vstack(parts) if parts else np.zeros((0, 2))
    if points.shape[0] == 0:
        return points
    keep = np.concatenate([[True], np.any(np.diff(points, axis=0) != 0.0, axis=1)])
    points = np.asarray(points[keep], dtype=np.float64)
    if points.shape[0] == 1:
        return points
    seg = np.diff(points, axis=0)
    cuts = np.maximum(np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / spacing), 1).astype(np.int64)  # (S,)
    which = np.repeat(np.arange(seg.shape[0]), cuts)
    step = np.arange(which.shape[0]) - np.repeat(np.cumsum(cuts) - cuts, cuts)
    dense: FloatArray = np.vstack([points[which] + seg[which] * (step / cuts[which])[:, None], points[-1:]])
    return dense


class RouteTopics:
    """``/birs/path`` and ``/birs/waypoints`` on ``node``; ``topic`` puts a name under the namespace, ``now`` stamps [s]."""

    def __init__(self, node: Node, topic: Callable[[str], str], now: Callable[[], float]) -> None:
        self._now = now
        self._path = node.create_publisher(Path, topic("/birs/path"), LATCHED)
        self._waypoints = node.create_publisher(Path, topic("/birs/waypoints"), LATCHED)
        self._shown = False  # a route is on the topics now
        self.published = 0  # routes published (not counting the clearing ones)

    def publish(self, name: str, message: Mapping[str, object]) -> None:
        """A ``path`` message is the route; a ``status`` of a mission that ended clears it."""
        if name == "path":
            given: Any = message
            now = self._now()
            self._path.publish(conv.path_msg(now, dense_route(given["legs"])))
            waypoints = np.asarray(given.get("waypoints", []), dtype=np.float64).reshape(-1, 2)
            self._waypoints.publish(conv.path_msg(now, waypoints))
            self._shown = True
            self.published += 1
        elif name == "status" and message.get("state") in ENDED and self._shown:
            self.clear()

    def clear(self) -> None:
        """Publish both topics empty."""
        now = self._now()
        empty = conv.path_msg(now, np.zeros((0, 2)))
        self._path.publish(empty)
        self._waypoints.publish(empty)
        self._shown = False
