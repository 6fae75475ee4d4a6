"""A Nav2 stand-in for the tests: the NavigateThroughPoses and FollowWaypoints action servers of Nav2 Jazzy.

Nav2 is not a wheel, so the tests serve its two actions themselves, speaking the exact definitions
BIRS builds (``ros2/nav2_msgs``), on the real graph. :class:`FakeNav2` drives the robot of
``birs ros2-sim`` along a goal's poses as Nav2's planner and controller would: it plans and follows
them with BIRS's own :class:`~birs_core.navigation.mission.MissionExecutor` on the latched ``/map``,
localised on the simulator's ``/birs/truth``, publishing ``/cmd_vel`` and the action's feedback
(``current_pose``, the poses left) at 20 Hz. ``mode`` makes it reject goals or abort them with
an error code instead. Its node has its own context and a multi-threaded executor, so a goal
being driven does not hold up the subscriptions.
"""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped, Twist
from nav2_msgs.action import FollowWaypoints, NavigateThroughPoses
from nav_msgs.msg import OccupancyGrid as GridMsg
from rclpy.action.server import ActionServer, CancelResponse, GoalResponse, ServerGoalHandle
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.context import Context
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.signals import SignalHandlerOptions

from birs_core.mapping.grid import OccupancyGrid
from birs_core.navigation.mission import MissionExecutor, MissionState
from birs_core.robot import ros2_convert as conv
from birs_core.robot.ros2_graph import LATCHED

PERIOD = 0.05  # the follower's control period [s]
ABORT_CODE = 105  # FollowPath FAILED_TO_MAKE_PROGRESS
ABORT_MSG = "Failed to make progress\x1b[0m"  # with a control character BIRS must not pass on


class FakeNav2:
    """Nav2's two action servers on their default names; see the module docstring."""

    def __init__(self) -> None:
        self.mode = "follow"  # "follow", "reject" or "abort"
        self.goals: list[tuple[str, list[tuple[str, np.ndarray[Any, np.dtype[np.float64]]]]]] = []
        self.cancels = 0
        self.feedbacks = 0
        self._truth: np.ndarray[Any, np.dtype[np.float64]] | None = None
        self._grid: OccupancyGrid | None = None
        self._lock = threading.Lock()
        self.context = Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node("birs_test_nav2", context=self.context)
        group = ReentrantCallbackGroup()
        self.servers = [
            ActionServer(
                self.node,
                kind,
                name,
                execute_callback=self._execute,
                goal_callback=self._on_goal,
                cancel_callback=self._on_cancel,
                callback_group=group,
            )
            for kind, name in ((NavigateThroughPoses, "/navigate_through_poses"), (FollowWaypoints, "/follow_waypoints"))
        ]
        self.node.create_subscription(PoseStamped, "/birs/truth", self._on_truth, qos_profile_sensor_data, callback_group=group)
        self.node.create_subscription(GridMsg, "/map", self._on_map, LATCHED, callback_group=group)
        self.cmd_vel = self.node.create_publisher(Twist, "/cmd_vel", 10)
        self._executor = MultiThreadedExecutor(num_threads=4, context=self.context)
        self._executor.add_node(self.node)
        self._thread = threading.Thread(target=self._executor.spin, daemon=True)
        self._thread.start()

    def _on_truth(self, message: PoseStamped) -> None:
        with self._lock:
            self._truth = conv.pose_stamped_from_msg(message)[2]

    def _on_map(self, message: GridMsg) -> None:
        with self._lock:
            self._grid = conv.grid_from_msg(message)

    def _on_goal(self, request: Any) -> GoalResponse:
        kind = "follow_waypoints" if hasattr(request, "number_of_loops") else "navigate_through_poses"
        poses = [(str(p.header.frame_id), conv.pose_stamped_from_msg(p)[2]) for p in request.poses]
        self.goals.append((kind, poses))
        return GoalResponse.REJECT if self.mode == "reject" else GoalResponse.ACCEPT

    def _on_cancel(self, handle: ServerGoalHandle) -> CancelResponse:
        self.cancels += 1
        return CancelResponse.ACCEPT

    def _stop_robot(self) -> None:
        self.cmd_vel.publish(Twist())

    def _execute(self, handle: ServerGoalHandle) -> Any:
        request = handle.request
        through = not hasattr(request, "number_of_loops")
        action = NavigateThroughPoses if through else FollowWaypoints
        poses = np.array([conv.pose_stamped_from_msg(p)[2] for p in request.poses]).reshape(-1, 3)
        if self.mode == "abort":
            time.sleep(0.3)
            self._feedback(handle, through, poses.shape[0], 0)
            handle.abort()
            return action.Result(error_code=ABORT_CODE, error_msg=ABORT_MSG)
        time.sleep(0.5)  # after a lift ride BIRS sends the goal a cycle after the new storey's /map: let it land
        deadline = time.monotonic() + 10.0  # the latched /map and the first pose may still be on their way
        with self._lock:
            grid, here = self._grid, self._truth
        while (grid is None or here is None) and time.monotonic() < deadline:
            time.sleep(PERIOD)
            with self._lock:
                grid, here = self._grid, self._truth
        if grid is None or here is None or poses.shape[0] == 0:
            handle.abort()
            return action.Result(error_code=ABORT_CODE if through else 600, error_msg="no map or pose yet")
        executor = MissionExecutor(grid)
        executor.start(np.vstack([here[:2], poses[:, :2]]))
        cov = np.diag([1e-4, 1e-4, 1e-4])
        began = last = time.monotonic()
        while time.monotonic() - began < 240.0:
            if handle.is_cancel_requested:
                self._stop_robot()
                handle.canceled()
                return action.Result()
            if not handle.is_active:
                self._stop_robot()
                return action.Result()
            now = time.monotonic()
            with self._lock:
                pose = self._truth
            assert pose is not None
            command = executor.step(now - last, pose, cov)
            last = now
            self.cmd_vel.publish(conv.twist_msg(command.v, command.w))
            self._feedback(handle, through, poses.shape[0], max(executor.status().leg - 1, 0), pose)
            if executor.state == MissionState.ARRIVED:
                self._stop_robot()
                handle.succeed()
                return action.Result(error_code=0)
            if executor.state == MissionState.FAILED:
                self._stop_robot()
                handle.abort()
                return action.Result(error_code=ABORT_CODE if through else 601, error_msg=executor.message)
            time.sleep(PERIOD)
        self._stop_robot()
        handle.abort()
        return action.Result(error_code=ABORT_CODE if through else 601, error_msg="timed out")

    def _feedback(
        self, handle: ServerGoalHandle, through: bool, poses: int, index: int, pose: Any = None
    ) -> None:
        if through:
            feedback = NavigateThroughPoses.Feedback(number_of_poses_remaining=poses - index)
            if pose is not None:
                feedback.current_pose = conv.pose_stamped_msg(0.0, pose)
        else:
            feedback = FollowWaypoints.Feedback(current_waypoint=index)
        handle.publish_feedback(feedback)
        self.feedbacks += 1

    def close(self) -> None:
        self._executor.shutdown(timeout_sec=2.0)
        for server in self.servers:
            server.destroy()
        self.node.destroy_node()
        self.context.try_shutdown()
        self._thread.join(timeout=5.0)
