"""The guard of the cmd_vel topic: BIRS alone drives the robot, and the robot takes what BIRS publishes.

Two failures that used to pass silently (issue 21): a second node publishing on ``/cmd_vel`` (a
joystick, another stack, a forgotten ``ros2 topic pub`` of zero twists at 20 Hz) fights BIRS's
commands and stalls the mission; and ``--cmd-vel-stamped`` against a base that takes ``Twist``
(or the reverse) matches no subscriber, so the robot stands still with nothing said. Both are read
from the ROS graph (the endpoints on the topic, their node and type), as ``ros2 topic info -v``
shows them:

- :func:`cmd_vel_refusal`, asked before a mission starts: nobody subscribes to the topic, or every
  subscriber takes the other type; the reason names the topic, the types and the nodes. In the
  first :data:`DISCOVERY_GRACE` seconds of BIRS's node, no subscriber is said to be not discovered
  *yet*: DDS finds each endpoint on its own (a goal put the moment ``/scan`` is heard was refused in
  a test run), and "check --cmd-vel-topic" would send the user after a setting that is right;
- :class:`CmdVelWatch`, asked at the drive's graph check: another publisher on the topic is a
  ``warning`` event when it appears (naming its node), and with ``cmd_vel_others="stop"`` (the
  default) a fault for as long as it stays: the robot is stopped, the mission under way fails and
  new ones are refused. ``"warn"`` only warns (a twist_mux downstream arbitrates).

A node's own endpoints are told apart by its name and namespace: the ROS graph gives no other
handle on a publisher of one's own (rclpy exposes no publisher GID).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Sequence

from rclpy.node import Node
from rclpy.topic_endpoint_info import TopicEndpointInfo

from birs_core.robot.errors import clip

__all__ = ["DISCOVERY_GRACE", "STAMPED", "TWIST", "CmdVelWatch", "cmd_vel_refusal", "endpoint_nodes"]

LOG = logging.getLogger("birs.ros2")

TWIST = "geometry_msgs/msg/Twist"
STAMPED = "geometry_msgs/msg/TwistStamped"
MAX_NAMED = 4  # nodes named in a message at most
UNKNOWN_NAME = "_NODE_NAME_UNKNOWN_"  # rmw's name of a node not discovered yet, or not a ROS node
NAME_WAIT = 1.0  # how long an endpoint whose node has no name yet is given to get one [s]
DISCOVERY_GRACE = 5.0  # a node younger than this may not have discovered a subscriber yet [s]


def _short(kind: str) -> str:
    return kind.rsplit("/", 1)[-1]


def endpoint_nodes(endpoints: Sequence[TopicEndpointInfo]) -> str:
    """The nodes of ``endpoints`` as ``ros2 node list`` names them (``/ns/name``), a few at most."""
    names = sorted(
        {"a node not named yet" if e.node_name == UNKNOWN_NAME else f"{e.node_namespace.rstrip('/')}/{e.node_name}"
         for e in endpoints}
    )  # fmt: skip
    shown = ", ".join(clip(n, 80) for n in names[:MAX_NAMED])
    return shown + (f" and {len(names) - MAX_NAMED} more" if len(names) > MAX_NAMED else "")


def _own(node: Node, endpoint: TopicEndpointInfo) -> bool:
    return endpoint.node_name == node.get_name() and endpoint.node_namespace == node.get_namespace()


def cmd_vel_refusal(node: Node, topic: str, *, stamped: bool, age: float = math.inf) -> str:
    """Why a mission cannot start on ``topic`` ("" when it can): no subscriber, or none of BIRS's type.

    ``age``: how long ``node`` has been in the graph [s].
    """
    ours = STAMPED if stamped else TWIST
    subscribers = node.get_subscriptions_info_by_topic(topic)
    if not subscribers and age < DISCOVERY_GRACE:
        return (
            f"no subscriber to {topic} discovered yet: BIRS's ROS 2 node joined the graph {age:.1f} s ago "
            "and discovery takes a few seconds; try again in a moment; mission refused"
        )
    if not subscribers:
        return (
            f"nobody subscribes to {topic}: no robot base would take BIRS's {_short(ours)} "
            "(check --cmd-vel-topic and --ros-namespace, and that the robot's drivers run); mission refused"
        )
    if any(s.topic_type == ours for s in subscribers):
        return ""
    theirs = ", ".join(sorted({_short(s.topic_type) for s in subscribers}))
    hint = "drop --cmd-vel-stamped" if stamped else "add --cmd-vel-stamped"
    return (
        f"{topic}: the robot ({endpoint_nodes(subscribers)}) takes {theirs}, BIRS publishes {_short(ours)}: "
        f"{hint}; mission refused"
    )


class CmdVelWatch:
    """Other publishers on BIRS's cmd_vel ``topic``; see the module docstring. Called from one thread."""

    def __init__(
        self,
        node: Node,
        topic: str,
        policy: str,
        announce: Callable[[str, str], None],
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self._node = node
        self._topic = topic
        self._stop = policy == "stop"
        self._announce = announce
        self._seen: frozenset[bytes] = frozenset()  # the other publishers last seen (GIDs)
        self._unnamed: dict[bytes, float] = {}  # endpoints seen before their node's name: since when [s]
        self._clock = clock
        self.fault = ""  # not empty while another publisher stops the robot

    def check(self) -> str:
        """Count the topic's publishers now; the fault while another one is there (policy stop), else ""."""
        endpoints = self._node.get_publishers_info_by_topic(self._topic)
        own = [e for e in endpoints if _own(self._node, e)]
        others = [e for e in endpoints if not _own(self._node, e)] + own[1:]  # BIRS has one publisher there
        # discovery lists an endpoint a moment before its node's name: wait NAME_WAIT for the name
        now = self._clock()
        self._unnamed = {
            gid: self._unnamed.get(gid, now)
            for gid in (bytes(e.endpoint_gid) for e in others if e.node_name == UNKNOWN_NAME)
        }
        others = [
            e for e in others if e.node_name != UNKNOWN_NAME or now - self._unnamed[bytes(e.endpoint_gid)] >= NAME_WAIT
        ]
        seen = frozenset(bytes(e.endpoint_gid) for e in others)
        if not seen <= self._seen:
            what = (
                "robot stopped, missions refused while it publishes (--cmd-vel-others warn drives on)"
                if self._stop
                else "BIRS drives on (--cmd-vel-others warn)"
            )
            text = (
                f"another node publishes on {self._topic} ({endpoint_nodes(others)}): its commands and BIRS's "
                f"fight over the robot; {what}"
            )
            LOG.warning("%s", text)
            self._announce("warning", text)
        elif self._seen and not seen:
            LOG.info("%s: BIRS is its only publisher again", self._topic)
        self._seen = seen
        self.fault = (
            f"another node publishes on {self._topic} ({endpoint_nodes(others)}): robot stopped"
            if seen and self._stop
            else ""
        )
        return self.fault
