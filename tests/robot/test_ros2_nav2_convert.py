"""The Nav2 messages BIRS writes and reads (``robot/ros2_nav2.py``), checked without a graph."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")
pytest.importorskip("nav2_msgs", reason="nav2_msgs is not built: bash scripts/setup.sh")

from action_msgs.msg import GoalStatus as GoalStatusMsg
from nav2_msgs.action import FollowWaypoints, NavigateThroughPoses
from nav2_msgs.msg import MissedWaypoint

from birs_core.robot import ros2_convert as conv
from birs_core.robot.nav2_handoff import GoalStatus
from birs_core.robot.ros2_nav2 import MAX_ERROR_MSG, feedback_from_msg, goal_msg, outcome_from_result

POSES = np.array([[1.0, 2.0, 0.5], [3.0, -1.0, -math.pi / 2]])


def test_the_goal_status_values_are_action_msgs_ones() -> None:
    assert GoalStatus.SUCCEEDED == GoalStatusMsg.STATUS_SUCCEEDED
    assert GoalStatus.ABORTED == GoalStatusMsg.STATUS_ABORTED
    assert GoalStatus.CANCELED == GoalStatusMsg.STATUS_CANCELED


@pytest.mark.parametrize("action", ["navigate_through_poses", "follow_waypoints"])
def test_a_goal_carries_the_poses_in_the_map_frame(action: str) -> None:
    goal = goal_msg(action, POSES, 12.5, behavior_tree="")
    assert isinstance(goal, NavigateThroughPoses.Goal if action == "navigate_through_poses" else FollowWaypoints.Goal)
    back = [conv.pose_stamped_from_msg(p) for p in goal.poses]
    assert [frame for _, frame, _ in back] == ["map", "map"] and back[0][0] == pytest.approx(12.5)
    np.testing.assert_allclose([pose for _, _, pose in back], POSES, atol=1e-9)


def test_feedback_counts_the_poses_left_and_drops_a_pose_it_cannot_use() -> None:
    feedback = NavigateThroughPoses.Feedback(number_of_poses_remaining=1)
    feedback.current_pose = conv.pose_stamped_msg(1.0, (2.0, 3.0, 0.1))
    got = feedback_from_msg("navigate_through_poses", feedback, 2)
    assert got.next_pose == 1 and got.pose is not None and np.allclose(got.pose, (2.0, 3.0, 0.1))
    feedback.current_pose = conv.pose_stamped_msg(1.0, (2.0, 3.0, 0.1), frame="odom")
    feedback.number_of_poses_remaining = -7  # hostile: clamped into the goal
    assert feedback_from_msg("navigate_through_poses", feedback, 2).pose is None
    assert feedback_from_msg("navigate_through_poses", feedback, 2).next_pose == 1
    feedback.current_pose = conv.pose_stamped_msg(1.0, (math.nan, 3.0, 0.1))
    assert feedback_from_msg("navigate_through_poses", feedback, 2).pose is None
    waypoint = FollowWaypoints.Feedback(current_waypoint=4_000_000_000)
    assert feedback_from_msg("follow_waypoints", waypoint, 2).next_pose == 1


def test_a_result_names_its_status_and_code_and_its_message_is_cleaned_and_clipped() -> None:
    result = NavigateThroughPoses.Result(error_code=204, error_msg="bad\n\x1b[31mgoal" + "x" * 500)
    outcome = outcome_from_result("navigate_through_poses", GoalStatusMsg.STATUS_ABORTED, result)
    assert outcome.status == GoalStatus.ABORTED and outcome.error_code == 204
    assert outcome.error_msg.startswith("bad  [31mgoal") and len(outcome.error_msg) == MAX_ERROR_MSG
    assert outcome_from_result("navigate_through_poses", 99, result).status == GoalStatus.UNKNOWN
    missed = FollowWaypoints.Result(error_code=601, missed_waypoints=[MissedWaypoint(index=1, error_code=601)])
    assert outcome_from_result("follow_waypoints", GoalStatusMsg.STATUS_SUCCEEDED, missed).missed == (1,)


def test_a_goal_with_no_action_server_ends_after_the_timeout_naming_the_server() -> None:
    from birs_core.robot.ros2_nav2 import Nav2ActionClient
    from birs_core.robot.ros2_session import RosSession
    from tests.robot.ros2_harness import in_domain, random_domain, until

    with in_domain(random_domain()):
        session = RosSession("birs_test_nav2_nobody")
    try:
        client = Nav2ActionClient(session.node, "navigate_through_poses", "/nobody_serves_this", server_timeout=0.3)
        client.send(POSES)
        outcome = until(lambda: client.poll()[1], 10.0, "the outcome")
        assert outcome.status is None
        assert outcome.why.startswith("no NavigateThroughPoses action server on /nobody_serves_this within 0.3 s")
        client.close()
    finally:
        session.close()
