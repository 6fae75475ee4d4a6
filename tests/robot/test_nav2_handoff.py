"""The Nav2 hand-off's executor alone (``robot/nav2_handoff.py``), with a scripted client: no rclpy, no graph."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest
from shapely.geometry import box

from birs_core.mapping.grid import FREE, OccupancyGrid
from birs_core.navigation.mission import MissionState, RoomMap, label_rooms
from birs_core.navigation.navigator import Navigator, NavigatorConfig
from birs_core.robot.config import Ros2Config
from birs_core.robot.errors import RobotConfigError
from birs_core.robot.nav2_handoff import GoalStatus, Nav2Executor, Nav2Feedback, Nav2Outcome, leg_poses

FloatArray = npt.NDArray[np.float64]


class ScriptedClient:
    """A Nav2 client whose feedback and outcome the test sets; it records what it was sent."""

    action = "NavigateThroughPoses"
    server = "/navigate_through_poses"

    def __init__(self) -> None:
        self.sent: list[FloatArray] = []
        self.cancels = 0
        self.feedback: Nav2Feedback | None = None
        self.outcome: Nav2Outcome | None = None

    def send(self, poses: FloatArray) -> None:
        self.sent.append(np.array(poses))

    def cancel(self) -> None:
        self.cancels += 1

    def poll(self) -> tuple[Nav2Feedback | None, Nav2Outcome | None]:
        feedback, self.feedback = self.feedback, None
        return feedback, self.outcome


def _grid() -> OccupancyGrid:
    cells = np.full((40, 80), FREE, dtype=np.int8)  # 8 m x 4 m of free floor, 0.1 m cells
    return OccupancyGrid("s", "storey", 0.1, (0.0, 0.0), cells, np.zeros(cells.shape, dtype=np.bool_))


def _rooms(grid: OccupancyGrid) -> RoomMap:
    return label_rooms(grid, ["W", "E"], ["WEST", "EAST"], [box(0.0, 0.0, 4.0, 4.0), box(4.0, 0.0, 8.0, 4.0)])


def _executor(client: ScriptedClient) -> Nav2Executor:
    grid = _grid()
    return Nav2Executor(grid, rooms=_rooms(grid), client=client)


WAYPOINTS = np.array([[1.0, 2.0], [4.0, 2.0], [7.0, 2.0]])
HERE = np.array([1.0, 2.0, 0.0])
COV = np.eye(3) * 1e-4


def test_the_storeys_waypoints_go_to_nav2_once_as_poses_facing_the_way_they_are_approached() -> None:
    client = ScriptedClient()
    ex = _executor(client)
    ex.start(WAYPOINTS)
    for _ in range(3):
        assert ex.step(0.05, HERE, COV) == (0.0, 0.0)  # Nav2 drives, never BIRS
    assert len(client.sent) == 1
    np.testing.assert_allclose(client.sent[0], [[4.0, 2.0, 0.0], [7.0, 2.0, 0.0]])
    assert ex.state == MissionState.MOVING and "Nav2 (NavigateThroughPoses)" in ex.message


def test_the_leg_and_the_room_follow_nav2s_feedback() -> None:
    client = ScriptedClient()
    ex = _executor(client)
    ex.start(WAYPOINTS)
    ex.step(0.05, HERE, COV)
    client.feedback = Nav2Feedback(np.array([6.0, 2.0, 0.0]), 1)  # Nav2's pose, in EAST, on the second pose
    ex.step(0.05, HERE, COV)  # BIRS's own estimate still says WEST
    assert ex.status().leg == 2 and ex.visits[-1].name == "EAST"
    client.feedback = Nav2Feedback(None, 99)  # a count out of range is clamped; no pose: BIRS's estimate
    ex.step(0.05, HERE, COV)
    assert ex.status().leg == 2 and ex.visits[-1].name == "WEST"


def test_nav2s_success_is_an_arrival() -> None:
    client = ScriptedClient()
    ex = _executor(client)
    ex.start(WAYPOINTS)
    ex.step(0.05, HERE, COV)
    client.outcome = Nav2Outcome(GoalStatus.SUCCEEDED)
    ex.step(0.05, HERE, COV)
    assert ex.state == MissionState.ARRIVED and ex.status().leg == 2


@pytest.mark.parametrize(
    ("outcome", "said"),
    [
        (Nav2Outcome(None, why="/navigate_through_poses rejected the goal"), "did not take the NavigateThroughPoses goal: /navigate_through_poses rejected"),
        (Nav2Outcome(GoalStatus.ABORTED, 304, "goal off the map"), "ended ABORTED, error code 304 (ComputePathThroughPoses GOAL_OUTSIDE_MAP): goal off the map"),
        (Nav2Outcome(GoalStatus.CANCELED), "ended CANCELED, error code 0"),
        (Nav2Outcome(GoalStatus.SUCCEEDED, missed=(1,)), "missed waypoints 2"),
    ],
)  # fmt: skip
def test_a_rejection_an_abort_or_a_cancel_by_someone_else_fails_the_mission_naming_it(
    outcome: Nav2Outcome, said: str
) -> None:
    client = ScriptedClient()
    ex = _executor(client)
    ex.start(WAYPOINTS)
    ex.step(0.05, HERE, COV)
    client.outcome = outcome
    ex.step(0.05, HERE, COV)
    assert ex.state == MissionState.FAILED and said in ex.message


def test_stop_cancels_the_goal_and_a_new_mission_cancels_the_one_before() -> None:
    client = ScriptedClient()
    ex = _executor(client)
    ex.start(WAYPOINTS)
    ex.step(0.05, HERE, COV)
    ex.start(WAYPOINTS[::-1])
    assert client.cancels == 1
    ex.step(0.05, HERE, COV)
    ex.stop()
    assert client.cancels == 2 and ex.state == MissionState.STOPPED
    ex.stop()
    assert client.cancels == 2  # nothing under way: nothing to cancel


def test_a_navigator_configured_with_the_hand_off_builds_it_on_each_storey() -> None:
    client = ScriptedClient()
    config = NavigatorConfig(executor=functools.partial(Nav2Executor, client=client))
    nav = Navigator(_grid(), HERE, np.random.default_rng(0), config=config)
    assert isinstance(nav.executor, Nav2Executor) and nav.executor.client is client


def test_leg_poses_keep_the_heading_over_a_zero_length_leg() -> None:
    np.testing.assert_allclose(leg_poses([[0.0, 0.0], [0.0, 1.0], [0.0, 1.0]])[:, 2], [np.pi / 2, np.pi / 2])
    assert leg_poses([[0.0, 0.0]]).shape == (0, 3)


@pytest.mark.parametrize(
    ("options", "said"),
    [
        ({"nav2_action": "navigate_to_pose"}, "--nav2-action"),
        ({"nav2_server": "not a name"}, "--nav2-server"),
        ({"behavior_tree": "tree\nrm -rf"}, "--behavior-tree"),
        ({"nav2_server_timeout": float("nan")}, "nav2_server_timeout"),
    ],
)
def test_bad_nav2_options_are_refused_in_one_line(options: dict[str, object], said: str) -> None:
    with pytest.raises(RobotConfigError, match=said) as caught:
        Ros2Config(**options)  # type: ignore[arg-type]
    assert "\n" not in str(caught.value)


def test_the_nav2_params_file_serves_both_actions_with_the_jackals_footprint_and_birs_tolerance() -> None:
    import yaml

    from birs_core.navigation.jackal import JackalConfig
    from birs_core.navigation.mission import MissionConfig

    params = yaml.safe_load((Path(__file__).resolve().parents[2] / "ros2" / "nav2_params.yaml").read_text("utf-8"))
    assert "navigate_through_poses" in params["bt_navigator"]["ros__parameters"]["navigators"]
    assert "waypoint_follower" in params
    jackal = JackalConfig()
    half = (jackal.length / 2.0, jackal.width / 2.0)
    for costmap in ("local_costmap", "global_costmap"):
        corners = yaml.safe_load(params[costmap][costmap]["ros__parameters"]["footprint"])
        assert len(corners) == 4 and all((abs(x), abs(y)) == pytest.approx(half, abs=1e-3) for x, y in corners)
    checker = params["controller_server"]["ros__parameters"]["goal_checker"]
    assert checker["xy_goal_tolerance"] == MissionConfig().goal_tolerance
