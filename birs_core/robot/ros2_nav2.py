"""``--drive nav2``: BIRS's semantic route handed to Nav2 as action goals (``robot/nav2_handoff.py``).

The robot's ``/scan`` and ``/odom`` are read as with ``--drive ros2`` (BIRS's AMCL or the robot's
own estimate, its TF, its faults), but BIRS publishes no ``/cmd_vel``: each storey's waypoints go
to Nav2's ``bt_navigator`` as one ``nav2_msgs/action/NavigateThroughPoses`` goal (or to
``waypoint_follower`` as ``FollowWaypoints``, ``--nav2-action follow_waypoints``), written as Nav2
Jazzy defines them (``ros2/nav2_msgs``). :class:`Nav2ActionClient` is the
:class:`~birs_core.robot.nav2_handoff.Nav2Client` on rclpy's ``ActionClient``: goals are sent
without blocking the control loop, and every callback runs on the session's executor thread and
only stores what it got, checked, under a lock. Feedback from another goal than the newest (a
cancelled one) is ignored; a pose that is not finite or not in the map frame is dropped with a
warning (the leg number is still taken); an error message is cleaned of control characters and
clipped. No action server within ``nav2_server_timeout``, a rejection, an abort or a cancel by
another client are outcomes the executor turns into a failed mission naming them.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt
from nav2_msgs.action import FollowWaypoints, NavigateThroughPoses
from rclpy.action.client import ActionClient
from rclpy.node import Node

from birs_core.robot import ros2_convert as conv
from birs_core.robot.drive_site import DriveSite, OpenedDrive, Pace
from birs_core.robot.nav2_handoff import ACTIONS, GoalStatus, Nav2Executor, Nav2Feedback, Nav2Outcome
from birs_core.robot.ros2_drive import Ros2Drive, ros2_navigation
from birs_core.robot.ros2_session import RosSession
from birs_core.robot.ros2_tf import MAP_FRAME

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "Nav2ActionClient",
    "feedback_from_msg",
    "goal_msg",
    "open_nav2_drive",
    "outcome_from_result",
]

LOG = logging.getLogger("birs.ros2")

MAX_ERROR_MSG = 200  # characters of Nav2's error_msg kept in a message
_TYPES: dict[str, Any] = {"navigate_through_poses": NavigateThroughPoses, "follow_waypoints": FollowWaypoints}


def goal_msg(action: str, poses: npt.ArrayLike, t: float, *, behavior_tree: str = "", frame: str = MAP_FRAME) -> Any:
    """The goal of ``action`` (an :data:`ACTIONS` key) through ``poses`` ``(K, 3)`` [m, m, rad] stamped ``t`` [s]."""
    p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    stamped = [conv.pose_stamped_msg(t, row, frame) for row in p]
    if action == "follow_waypoints":
        return FollowWaypoints.Goal(number_of_loops=0, goal_index=0, poses=stamped)
    return NavigateThroughPoses.Goal(poses=stamped, behavior_tree=behavior_tree)


def feedback_from_msg(action: str, feedback: Any, poses: int, frame: str = MAP_FRAME) -> Nav2Feedback:
    """The checked feedback of a goal of ``poses`` poses: the pose being driven to, Nav2's pose if usable.

    ``NavigateThroughPoses`` counts the poses left, the one under way included; ``FollowWaypoints``
    names the waypoint under way. Either is clamped into the goal's poses.
    """
    if action == "follow_waypoints":
        index = int(feedback.current_waypoint)
        return Nav2Feedback(None, min(max(index, 0), max(poses - 1, 0)))
    index = poses - int(feedback.number_of_poses_remaining)
    _, pose_frame, pose = conv.pose_stamped_from_msg(feedback.current_pose)
    usable = pose_frame.lstrip("/") == frame and bool(np.isfinite(pose).all())
    if not usable:
        LOG.warning("Nav2 feedback: current_pose in frame %r or not finite: not used", pose_frame[:40])
    return Nav2Feedback(pose if usable else None, min(max(index, 0), max(poses - 1, 0)))


def _clean(text: str) -> str:
    """``text`` on one line of printable characters, clipped: Nav2's error_msg is anyone's string."""
    kept = "".join(c if c.isprintable() else " " for c in text).strip()
    return kept if len(kept) <= MAX_ERROR_MSG else kept[: MAX_ERROR_MSG - 1] + "…"


def outcome_from_result(action: str, status: int, result: Any) -> Nav2Outcome:
    """The outcome of a goal from its final ``status`` (``action_msgs/GoalStatus``) and ``result``."""
    try:
        state: GoalStatus = GoalStatus(int(status))
    except ValueError:
        state = GoalStatus.UNKNOWN
    missed: tuple[int, ...] = ()
    if action == "follow_waypoints":
        missed = tuple(int(m.index) for m in result.missed_waypoints)
    return Nav2Outcome(state, int(result.error_code), _clean(str(result.error_msg)), missed=missed)


class Nav2ActionClient:
    """A :class:`~birs_core.robot.nav2_handoff.Nav2Client` on ``node``'s rclpy ``ActionClient``.

    ``wall`` measures ``server_timeout`` [s] (how long a goal waits for the action server).
    """

    def __init__(
        self,
        node: Node,
        action: str,
        server: str,
        *,
        server_timeout: float = 5.0,
        behavior_tree: str = "",
        wake: Callable[[], None] = lambda: None,
        wall: Callable[[], float] = time.monotonic,
    ) -> None:
        if action not in ACTIONS:
            raise ValueError(f"unknown Nav2 action {action!r} (actions: {', '.join(ACTIONS)})")
        self.kind = action
        self.action = ACTIONS[action]
        self.server = server
        self._node = node
        self._client: ActionClient[Any, Any, Any] = ActionClient(node, _TYPES[action], server)
        self._timeout = server_timeout
        self._behavior_tree = behavior_tree
        self._wake = wake
        self._wall = wall
        self._lock = threading.Lock()
        self._generation = 0  # the newest goal's number; callbacks of older ones are ignored
        self._handle: Any = None  # the accepted goal's ClientGoalHandle
        self._waiting: tuple[int, FloatArray, float] | None = None  # (generation, poses, since) for a server
        self._poses = 0
        self._feedback: Nav2Feedback | None = None
        self._outcome: Nav2Outcome | None = None

    # -- the control loop's side ------------------------------------------------------------------

    def send(self, poses: FloatArray) -> None:
        """Send ``poses`` ``(K, 3)`` as a new goal once the server is there, cancelling any before it."""
        self.cancel()
        with self._lock:
            self._generation += 1
            self._poses = int(np.asarray(poses).reshape(-1, 3).shape[0])
            self._feedback, self._outcome = None, None
            self._waiting = (self._generation, np.asarray(poses, dtype=np.float64).reshape(-1, 3).copy(), self._wall())
        self._dispatch()

    def cancel(self) -> None:
        """Cancel the goal under way; nothing of it is reported from now on."""
        with self._lock:
            handle, self._handle = self._handle, None
            self._generation += 1
            self._waiting = None
        if handle is not None:
            handle.cancel_goal_async()

    def poll(self) -> tuple[Nav2Feedback | None, Nav2Outcome | None]:
        """The newest feedback since the last poll, and the goal's outcome once it ended."""
        self._dispatch()
        with self._lock:
            feedback, self._feedback = self._feedback, None
            return feedback, self._outcome

    def _dispatch(self) -> None:
        """Send the goal waiting for the server when it is there; give up after the timeout."""
        with self._lock:
            waiting = self._waiting
        if waiting is None:
            return
        generation, poses, since = waiting
        if not self._client.server_is_ready():
            if self._wall() - since > self._timeout:
                with self._lock:
                    if self._generation == generation:
                        self._waiting = None
                        self._outcome = Nav2Outcome(
                            None,
                            why=f"no {self.action} action server on {self.server} within {self._timeout:g} s "
                            "(is Nav2 up and active, on this ROS domain and namespace?)",
                        )
            return
        with self._lock:
            if self._generation != generation or self._waiting is None:
                return
            self._waiting = None
        t = self._node.get_clock().now().nanoseconds * 1e-9
        goal = goal_msg(self.kind, poses, t, behavior_tree=self._behavior_tree)
        future = self._client.send_goal_async(goal, feedback_callback=functools.partial(self._on_feedback, generation))
        future.add_done_callback(functools.partial(self._on_response, generation))

    # -- the executor thread's side (callbacks) ---------------------------------------------------

    def _on_response(self, generation: int, future: Any) -> None:
        try:
            handle = future.result()
        except Exception as exc:  # the goal service failed: say so, as an outcome
            self._end(generation, Nav2Outcome(None, why=f"sending the goal failed: {type(exc).__name__}: {exc}"))
            return
        if handle is None or not handle.accepted:
            self._end(generation, Nav2Outcome(None, why=f"{self.server} rejected the goal"))
            return
        with self._lock:
            current = self._generation == generation
            if current:
                self._handle = handle
        if not current:  # cancelled or replaced while the server was answering
            handle.cancel_goal_async()
            return
        handle.get_result_async().add_done_callback(functools.partial(self._on_result, generation))

    def _on_feedback(self, generation: int, message: Any) -> None:
        with self._lock:
            if self._generation != generation:
                return
            poses = self._poses
        try:
            feedback = feedback_from_msg(self.kind, message.feedback, poses)
        except (ValueError, TypeError, AttributeError) as exc:
            LOG.warning("Nav2 feedback refused: %s", exc)
            return
        with self._lock:
            if self._generation == generation:
                self._feedback = feedback
        self._wake()

    def _on_result(self, generation: int, future: Any) -> None:
        try:
            response = future.result()
            outcome = outcome_from_result(self.kind, int(response.status), response.result)
        except Exception as exc:  # the result service failed, or a result BIRS cannot read
            outcome = Nav2Outcome(GoalStatus.UNKNOWN, why="", error_msg=_clean(f"no result: {type(exc).__name__}: {exc}"))
        self._end(generation, outcome)

    def _end(self, generation: int, outcome: Nav2Outcome) -> None:
        with self._lock:
            if self._generation != generation:
                return
            self._handle = None
            self._outcome = outcome
        if outcome.status is not None and outcome.status != GoalStatus.SUCCEEDED:
            LOG.warning("Nav2 %s goal ended %s, error code %d %s", self.action, outcome.status.name,
                        outcome.error_code, outcome.error_msg)  # fmt: skip
        self._wake()

    def close(self) -> None:
        """Cancel the goal under way and destroy the action client."""
        self.cancel()
        self._client.destroy()


def open_nav2_drive(site: DriveSite) -> OpenedDrive:
    """The drive of ``--drive nav2`` (``robot.drives.DRIVES["nav2"]``): the ROS 2 drive's readings, no
    ``/cmd_vel``, and a navigation whose executor hands each storey's waypoints to Nav2."""
    cfg = site.config.ros2
    session = RosSession(cfg.node_name, cfg.namespace.strip("/"), cfg.ros_args)
    drive = Ros2Drive(session, cfg, wake=site.wake, publish_commands=False)
    server = cfg.nav2_server or f"/{cfg.nav2_action}"
    client = Nav2ActionClient(
        session.node, cfg.nav2_action, cfg.topic(server), server_timeout=cfg.nav2_server_timeout,
        behavior_tree=cfg.behavior_tree, wake=site.wake,
    )  # fmt: skip
    navigation = dataclasses.replace(ros2_navigation(site), executor=functools.partial(Nav2Executor, client=client))

    def close() -> None:
        client.close()
        drive.close()
        session.close()

    pace = Pace(1.0 / cfg.control_rate, catch_up=False)
    return OpenedDrive(drive, pace, navigation, np.zeros(3), close, stepped=drive.localised)

