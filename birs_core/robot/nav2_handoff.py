"""The Nav2 hand-off: BIRS plans the rooms and waypoints, Nav2 drives each storey's leg.

``birs robot --drive nav2`` keeps BIRS's semantic planner (Gallo's SBT, the room and door
waypoints), its localisation, rooms, lifts and Zenoh face, and gives the driving to the robot's
own navigation stack, as the paper's architecture has it: each storey's waypoints go to Nav2 as
one ``NavigateThroughPoses`` goal (or ``FollowWaypoints``), Nav2's planner, controller and
recoveries drive them, and BIRS follows the action's feedback for the current leg and room.

:class:`Nav2Executor` is the storey's mission executor in that mode: a
:class:`~birs_core.navigation.mission.MissionExecutor` whose legs are driven by a
:class:`Nav2Client` (the rclpy one is ``robot/ros2_nav2.py``; this module imports no rclpy) and
which never commands a velocity itself. Its states are the executor's, so the mission service,
the status, the recorder and the lift rides work unchanged: Nav2's success is ``arrived`` (at a
lift, the ride begins), a rejection, an abort or a cancel by someone else is ``failed`` with a
message naming the action, Nav2's status and its error code; a stop cancels the goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum
from typing import Protocol

import numpy as np
import numpy.typing as npt

from birs_core.mapping.costmap import CostmapConfig
from birs_core.mapping.grid import OccupancyGrid
from birs_core.navigation.astar import AStarConfig
from birs_core.navigation.mission import MissionConfig, MissionExecutor, MissionState, RoomMap
from birs_core.navigation.pure_pursuit import Command, RPPConfig

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "ACTIONS",
    "ERROR_CODES",
    "GoalStatus",
    "Nav2Client",
    "Nav2Executor",
    "Nav2Feedback",
    "Nav2Outcome",
    "describe_error",
    "leg_poses",
]

ACTIONS = {"navigate_through_poses": "NavigateThroughPoses", "follow_waypoints": "FollowWaypoints"}
"""``--nav2-action`` choices (``config.NAV2_ACTIONS``) and the action type each names."""


class GoalStatus(IntEnum):
    """``action_msgs/GoalStatus``'s states, as a goal's result reports them."""

    UNKNOWN = 0
    ACCEPTED = 1
    EXECUTING = 2
    CANCELING = 3
    SUCCEEDED = 4
    CANCELED = 5
    ABORTED = 6


ERROR_CODES: dict[int, str] = {
    # nav2_msgs 1.3 (Jazzy): the results' error codes, by the action that raises them; the
    # navigators pass on the lowest code of the tree's failed action
    100: "FollowPath UNKNOWN", 101: "FollowPath INVALID_CONTROLLER", 102: "FollowPath TF_ERROR",
    103: "FollowPath INVALID_PATH", 104: "FollowPath PATIENCE_EXCEEDED", 105: "FollowPath FAILED_TO_MAKE_PROGRESS",
    106: "FollowPath NO_VALID_CONTROL", 107: "FollowPath CONTROLLER_TIMED_OUT",
    200: "ComputePathToPose UNKNOWN", 201: "ComputePathToPose INVALID_PLANNER", 202: "ComputePathToPose TF_ERROR",
    203: "ComputePathToPose START_OUTSIDE_MAP", 204: "ComputePathToPose GOAL_OUTSIDE_MAP",
    205: "ComputePathToPose START_OCCUPIED", 206: "ComputePathToPose GOAL_OCCUPIED", 207: "ComputePathToPose TIMEOUT",
    208: "ComputePathToPose NO_VALID_PATH",
    300: "ComputePathThroughPoses UNKNOWN", 301: "ComputePathThroughPoses INVALID_PLANNER",
    302: "ComputePathThroughPoses TF_ERROR", 303: "ComputePathThroughPoses START_OUTSIDE_MAP",
    304: "ComputePathThroughPoses GOAL_OUTSIDE_MAP", 305: "ComputePathThroughPoses START_OCCUPIED",
    306: "ComputePathThroughPoses GOAL_OCCUPIED", 307: "ComputePathThroughPoses TIMEOUT",
    308: "ComputePathThroughPoses NO_VALID_PATH", 309: "ComputePathThroughPoses NO_VIAPOINTS_GIVEN",
    500: "SmoothPath UNKNOWN", 501: "SmoothPath INVALID_SMOOTHER", 502: "SmoothPath TIMEOUT",
    503: "SmoothPath SMOOTHED_PATH_IN_COLLISION", 504: "SmoothPath FAILED_TO_SMOOTH_PATH", 505: "SmoothPath INVALID_PATH",
    600: "FollowWaypoints UNKNOWN", 601: "FollowWaypoints TASK_EXECUTOR_FAILED",
    700: "Spin UNKNOWN", 701: "Spin TIMEOUT", 702: "Spin TF_ERROR", 703: "Spin COLLISION_AHEAD",
    710: "BackUp UNKNOWN", 711: "BackUp TIMEOUT", 712: "BackUp TF_ERROR", 713: "BackUp INVALID_INPUT",
    714: "BackUp COLLISION_AHEAD",
    720: "DriveOnHeading UNKNOWN", 721: "DriveOnHeading TIMEOUT", 722: "DriveOnHeading TF_ERROR",
    723: "DriveOnHeading COLLISION_AHEAD", 724: "DriveOnHeading INVALID_INPUT",
}  # fmt: skip
"""What Nav2's error codes mean, so a failure names the cause and not only a number."""


@dataclass(frozen=True, slots=True, eq=False)
class Nav2Feedback:
    """The newest feedback of the goal under way, checked: a pose BIRS cannot use is ``None``."""

    pose: FloatArray | None  # (3,) Nav2's current_pose in the map frame [m, m, rad]; None: none usable
    next_pose: int  # 0-based index, in the goal's poses, of the pose being driven to


@dataclass(frozen=True, slots=True)
class Nav2Outcome:
    """How a goal ended: its status, or ``status is None`` when Nav2 never took it (rejected, no server)."""

    status: GoalStatus | None  # SUCCEEDED, ABORTED, CANCELED ...; None: not accepted
    error_code: int = 0  # the result's error_code (0: NONE)
    error_msg: str = ""  # the result's error_msg, cleaned and clipped
    why: str = ""  # not accepted: why ("rejected", "no action server ...")
    missed: tuple[int, ...] = ()  # FollowWaypoints: indices of the waypoints it missed


class Nav2Client(Protocol):
    """A Nav2 action server BIRS sends one storey's poses to: see ``robot/ros2_nav2.py``."""

    action: str  # the action's type name, for messages ("NavigateThroughPoses")
    server: str  # the action server's name ("/navigate_through_poses")

    def send(self, poses: FloatArray) -> None:
        """Send ``poses`` ``(K, 3)`` [m, m, rad] in the map frame as a new goal, replacing any; returns at once."""
        ...

    def cancel(self) -> None:
        """Cancel the goal under way, if any; its later feedback and result are ignored."""
        ...

    def poll(self) -> tuple[Nav2Feedback | None, Nav2Outcome | None]:
        """The newest feedback since the last poll (or None), and the outcome once the goal has ended."""
        ...


def describe_error(code: int) -> str:
    """``code`` with its name when Nav2 defines one.

    >>> describe_error(105)
    '105 (FollowPath FAILED_TO_MAKE_PROGRESS)'
    >>> describe_error(9999)
    '9999'
    """
    name = ERROR_CODES.get(code)
    return str(code) if name is None else f"{code} ({name})"


def leg_poses(waypoints: npt.ArrayLike) -> FloatArray:
    """The goal poses ``(K - 1, 3)`` of waypoints ``(K, 2)`` [m]: each after the first, facing the way it is approached.

    The first waypoint is where the robot stands. A waypoint on the previous one (zero-length
    leg) keeps the previous heading.

    >>> leg_poses([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]).round(3).tolist()
    [[1.0, 0.0, 0.0], [1.0, 2.0, 1.571]]
    """
    wp = np.asarray(waypoints, dtype=np.float64).reshape(-1, 2)
    out = np.zeros((max(wp.shape[0] - 1, 0), 3))
    yaw = 0.0
    for i in range(1, wp.shape[0]):
        d = wp[i] - wp[i - 1]
        if math.hypot(float(d[0]), float(d[1])) > 1e-6:
            yaw = math.atan2(float(d[1]), float(d[0]))
        out[i - 1] = (wp[i, 0], wp[i, 1], yaw)
    return out


class Nav2Executor(MissionExecutor):
    """One storey's legs handed to Nav2 through ``client``; see the module docstring.

    The arguments before ``client`` are :class:`MissionExecutor`'s, so that
    ``functools.partial(Nav2Executor, client=c)`` is a ``NavigatorConfig.executor``. The base
    class keeps the costmap (for the route drawn on ``/birs/path``), the room visits and the
    mission clock; the velocity commands are always zero: Nav2 publishes ``/cmd_vel``.
    """

    def __init__(
        self,
        grid: OccupancyGrid,
        costmap_config: CostmapConfig | None = None,
        config: MissionConfig | None = None,
        rpp: RPPConfig | None = None,
        astar: AStarConfig | None = None,
        rooms: RoomMap | None = None,
        *,
        client: Nav2Client,
    ) -> None:
        super().__init__(grid, costmap_config, config, rpp, astar, rooms)
        self.client = client
        self.sent = 0  # goals sent to Nav2 by this executor
        self._poses: FloatArray = np.zeros((0, 3))
        self._under_way = False  # a goal of this mission is with Nav2

    def start(
        self, waypoints: npt.ArrayLike, now: float = 0.0, *, legs_before: int = 0, legs_after: int = 0
    ) -> None:
        """Begin a mission; its poses go to Nav2 at the next step (the first waypoint is where the robot stands)."""
        if self._under_way:
            self.client.cancel()
            self._under_way = False
        super().start(waypoints, now, legs_before=legs_before, legs_after=legs_after)
        self._poses = leg_poses(self.waypoints)

    def stop(self) -> None:
        """Cancel the goal with Nav2 (Nav2 stops the robot), then stop as the executor does."""
        self._cancel()
        super().stop()

    def fail(self, message: str) -> None:
        """Cancel the goal with Nav2 and fail the mission (the drive's data cannot be trusted)."""
        self._cancel()
        super().fail(message)

    def observe(self, points: FloatArray, robot_xy: FloatArray) -> int:
        """Nothing to mark: Nav2's own costmaps see the obstacles."""
        return 0

    def step(
        self,
        dt: float,
        pose: FloatArray,
        covariance: FloatArray,
        speed: float = 0.0,
        emergency_stop: bool = False,
        mode_weight: float = 1.0,
    ) -> Command:
        """Send the storey's poses once, then follow Nav2's feedback and outcome; always zero velocity."""
        self.time += dt
        if self.state in (MissionState.IDLE, MissionState.ARRIVED, MissionState.FAILED, MissionState.STOPPED):
            return Command(0.0, 0.0)
        if self.time > self.config.max_mission_time:
            self._cancel()
            return self._fail(f"the mission took longer than {self.config.max_mission_time:.0f} s")
        if not self._under_way:
            self.client.send(self._poses)
            self.sent += 1
            self._under_way = True
            self._leg_index = 0
            self._set(MissionState.MOVING, self._moving_message())
        feedback, outcome = self.client.poll()
        seen = pose
        if feedback is not None:
            self._leg_index = min(max(feedback.next_pose, 0), max(self.legs - 1, 0))
            if feedback.pose is not None:
                seen = feedback.pose
            self._set(MissionState.MOVING, self._moving_message())
        self._track_room(seen)
        if outcome is not None:
            self._under_way = False
            self._end(outcome)
        return Command(0.0, 0.0)

    def _moving_message(self) -> str:
        return f"leg {self._leg_number} of {self.mission_legs}: driven by Nav2 ({self.client.action})"

    def _cancel(self) -> None:
        if self._under_way:
            self.client.cancel()
            self._under_way = False

    def _end(self, outcome: Nav2Outcome) -> None:
        """Nav2's outcome as the mission's end: arrived, or failed naming the status and the error code."""
        action = self.client.action
        if outcome.status is None:
            self._fail(f"Nav2 did not take the {action} goal: {outcome.why}")
            return
        if outcome.status == GoalStatus.SUCCEEDED and not outcome.missed:
            self._leg_index = max(self.legs - 1, 0)
            self.counters.legs_done.append(self.time)
            self._set(MissionState.ARRIVED, f"arrived after {self.legs_before + self.legs} legs (Nav2 {action})")
            self._close_visit()
            return
        text = f"Nav2's {action} goal ended {outcome.status.name}, error code {describe_error(outcome.error_code)}"
        if outcome.error_msg:
            text += f": {outcome.error_msg}"
        if outcome.missed:
            text += f"; missed waypoints {', '.join(str(i + 1) for i in outcome.missed)}"
        self._fail(text)
