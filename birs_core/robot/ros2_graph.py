"""BIRS in the ROS 2 graph: its map, rooms, route and pose estimate as ROS messages, for RViz and Nav2.

:class:`RosGraph` is a :class:`~birs_core.robot.service.Sink` of the mission service, with either
drive. It publishes, in frame ``map`` (the building's world frame, metres):

- ``/map`` (``nav_msgs/OccupancyGrid``): the robot's storey, 0 free, 100 occupied, -1 unknown, as
  map_server publishes it, reliable and transient local (a late subscriber gets it);
- ``/birs/glass_map`` (``nav_msgs/OccupancyGrid``): 100 on glass the lidar cannot see, 0 elsewhere;
- ``/birs/rooms`` (``visualization_msgs/MarkerArray``): room footprints and labels, hazard rooms
  red, republished when the site status changes (latched as ``/map``);
- ``/birs/path`` and ``/birs/waypoints`` (``nav_msgs/Path``): the dense route driven and its room
  and door waypoints, cleared when the mission ends (``robot/ros2_route.py``);
- ``/birs/pose`` (``geometry_msgs/PoseWithCovarianceStamped``): BIRS's estimate, at the pose rate;
- ``/initialpose`` (``geometry_msgs/PoseWithCovarianceStamped``, as RViz's "2D Pose Estimate"):
  where BIRS restarted its localisation, the supervisor's pose or the lift exit, for the robot's
  own localisation (Nav2's amcl with ``--localisation external``);
- ``/birs/lift`` (``std_msgs/String``, latched): while a mission waits at a lift or ramp, the
  storey change awaited as JSON (the status's ``lift``: ``to_storey``, ``leave`` ...), else ``""``;
  ``birs ros2-sim --lift-delay`` carries its robot when it reads one, as people do.

It takes RViz's ``/goal_pose`` and ``/initialpose`` as goals and pose estimates
(``robot/ros2_inputs.py``), ignoring its own ``/initialpose``, and serves the ``GoToRoom`` action
on ``/birs/go_to_room`` (``robot/ros2_goto.py``), which follows its goals through these same
publications.

After a ride (``storey_changed``) ``/map``, ``/birs/glass_map`` and ``/birs/rooms`` are the new
storey's, latched, so a late subscriber gets the storey the robot is on; ``/map`` comes before
``/initialpose``, as Nav2's amcl wants them. Stamps are the node's clock: with ``--ros-args -p
use_sim_time:=true`` the simulated time of ``/clock`` (``birs ros2-sim``'s), and then ``/map`` waits
for the first ``/clock`` rather than go out stamped 0. Topics sit under ``--ros-namespace`` like
the drive's.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid as GridMsg
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from birs_core.robot import ros2_convert as conv
from birs_core.robot.config import Ros2Config
from birs_core.robot.ros2_goto import GoToRoomServer
from birs_core.robot.ros2_inputs import RosInputs, from_ros
from birs_core.robot.ros2_route import RouteTopics
from birs_core.robot.ros2_session import RosSession
from birs_core.robot.service import MissionService

__all__ = ["LATCHED", "RosGraph", "room_shapes"]

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""map_server's QoS: reliable, and kept for subscribers that join later."""


def room_shapes(building: Mapping[str, Any], storey: str) -> list[conv.RoomShape]:
    """The rooms of ``storey`` in a ``birs/<id>/building`` reply, to draw."""
    return [
        conv.RoomShape(
            name=str(room["display_name"]),
            ring=room["footprint"],
            center=(float(room["center"][0]), float(room["center"][1])),
            hazard=bool(room.get("hazard", False)),
        )
        for room in building["rooms"]
        if room.get("storey") == storey
    ]


class RosGraph:
    """BIRS's publications on a ROS 2 node of its own; see the module docstring."""

    def __init__(self, service: MissionService, config: Ros2Config) -> None:
        self._service = service
        self._config = config
        self._session = RosSession(f"{config.node_name}_graph", config.namespace.strip("/"), config.ros_args)
        node = self._session.node
        topic = config.topic
        self._map = node.create_publisher(GridMsg, topic("/map"), LATCHED)
        self._glass = node.create_publisher(GridMsg, topic("/birs/glass_map"), LATCHED)
        self._rooms = node.create_publisher(MarkerArray, topic("/birs/rooms"), LATCHED)
        self._route = RouteTopics(node, topic, self._now)  # /birs/path, /birs/waypoints
        self._pose = node.create_publisher(PoseWithCovarianceStamped, topic("/birs/pose"), 10)
        self._initial = node.create_publisher(PoseWithCovarianceStamped, topic("/initialpose"), 10)
        self._lift = node.create_publisher(String, topic("/birs/lift"), LATCHED)
        self._lift_text: str | None = None  # what /birs/lift says now
        self.inputs = RosInputs(node, service, config)  # /goal_pose, /initialpose (after the publisher above)
        try:
            self.goto = GoToRoomServer(service, config)  # the GoToRoom action, on a node of its own
        except BaseException:
            self._session.close()
            raise
        self._storey_due = True  # /map and the rooms wait for a clock (use_sim_time: the first /clock)
        self._publish_storey_when_timed()
        self._publish_lift("")

    def _publish_storey_when_timed(self) -> None:
        """Publish the storey once the node's clock runs: under ``use_sim_time`` it reads 0 until ``/clock``."""
        if self._storey_due and self._session.node.get_clock().now().nanoseconds > 0:
            self._storey_due = False
            self._publish_storey()

    def _publish_storey(self) -> None:
        """The storey the robot is on: its map, its glass and its rooms."""
        grid = self._service.grid
        now = self._now()
        self._map.publish(conv.grid_to_msg(grid, now))
        self._glass.publish(conv.grid_to_msg(grid, now, glass=True))
        self._publish_rooms()

    def _publish_lift(self, text: str) -> None:
        if text != self._lift_text:
            self._lift_text = text
            self._lift.publish(String(data=text))

    def _now(self) -> float:
        return float(self._session.node.get_clock().now().nanoseconds) * 1e-9

    def _publish_rooms(self) -> None:
        shapes = room_shapes(self._service.building_reply(), self._service.storey)
        self._rooms.publish(conv.room_markers(shapes, self._now()))

    def publish(self, name: str, message: Mapping[str, object]) -> None:
        """Republish the service's pose, path and site changes (a :class:`~birs_core.robot.service.Sink`)."""
        self._route.publish(name, message)
        self.goto.publish(name, message)
        self._publish_storey_when_timed()
        if name == "pose":
            est: Any = message["estimate"]
            pose = (est["x"], est["y"], est["yaw"])
            self._pose.publish(conv.pose_cov_msg(self._now(), pose, est["cov"]))
        elif name == "status":
            lift = message.get("lift")
            self._publish_lift("" if lift is None else json.dumps(lift, ensure_ascii=False))
        elif name == "initialpose" and not from_ros(message.get("id")):  # RViz's went to the robot already
            given: Any = message
            std = np.asarray(given["std"], dtype=np.float64)
            pose = (float(given["x"]), float(given["y"]), float(given["yaw"]))
            self._initial.publish(conv.pose_cov_msg(self._now(), pose, np.diag(std**2)))
        elif name == "events" and message.get("kind") == "storey_changed":
            self._publish_storey()
        elif name == "events" and message.get("command") == "site" and message.get("kind") == "ack":
            self._publish_rooms()

    def close(self) -> None:
        """End the action's goals, destroy the nodes; safe to call twice."""
        self.goto.close()
        self._session.close()
