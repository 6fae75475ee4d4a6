"""Regulated pure pursuit as pure functions, and closed-loop on the Jackal's kinematics."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
import pytest

from birs_core.navigation.jackal import JackalConfig, integrate_arc, limit_command
from birs_core.navigation.pure_pursuit import (
    Command,
    RPPConfig,
    compute_velocity,
    cost_regulated_speed,
    curvature_regulated_speed,
    goal_reached,
    lookahead_distance,
    point_at,
    project_on_path,
)

CFG = RPPConfig()
LINE = np.array([[0.0, 0.0], [10.0, 0.0]])


def test_lookahead_grows_with_speed_between_its_bounds() -> None:
    distances = [lookahead_distance(v, CFG) for v in (0.0, 0.1, 0.3, 0.5, 1.0, 2.0)]
    assert distances == sorted(distances)
    assert distances[0] == CFG.min_lookahead_dist
    assert distances[-1] == CFG.max_lookahead_dist
    assert lookahead_distance(0.4, CFG) == pytest.approx(0.4 * CFG.lookahead_time)
    fixed = RPPConfig(use_velocity_scaled_lookahead_dist=False)
    assert lookahead_distance(0.0, fixed) == fixed.max_lookahead_dist


def test_projection_and_arc_points_on_a_polyline() -> None:
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 3.0]])
    proj = project_on_path(path, np.array([1.0, -0.5]))
    assert (proj.segment, proj.arc, proj.distance, proj.length) == (0, 1.0, 0.5, 5.0)
    assert point_at(path, 3.5).tolist() == [2.0, 1.5]
    assert point_at(path, -1.0).tolist() == [0.0, 0.0]
    assert point_at(path, 99.0).tolist() == [2.0, 3.0]


def test_on_a_straight_path_the_robot_drives_straight_at_the_desired_speed() -> None:
    cmd = compute_velocity(np.array([2.0, 0.0, 0.0]), LINE, 1.0, 0, CFG)
    assert cmd == Command(CFG.desired_linear_vel, 0.0)


def test_the_robot_steers_back_towards_the_path() -> None:
    left_of_path = compute_velocity(np.array([2.0, 0.3, 0.0]), LINE, 1.0, 0, CFG)
    right_of_path = compute_velocity(np.array([2.0, -0.3, 0.0]), LINE, 1.0, 0, CFG)
    assert left_of_path.w < 0.0 < right_of_path.w
    assert left_of_path.w == pytest.approx(-right_of_path.w)


@pytest.mark.parametrize(("heading", "sign"), [(math.pi / 2, -1.0), (-math.pi / 2, 1.0), (2.5, -1.0)])
def test_a_carrot_far_off_the_heading_turns_the_robot_in_place(heading: float, sign: float) -> None:
    cmd = compute_velocity(np.array([2.0, 0.0, heading]), LINE, 0.0, 0, CFG)
    assert cmd.v == 0.0
    assert cmd.w == sign * CFG.rotate_to_heading_angular_vel


def test_curvature_regulation_slows_only_below_the_minimum_radius() -> None:
    r_min = CFG.regulated_linear_scaling_min_radius
    assert curvature_regulated_speed(1.0, 1.0 / (2.0 * r_min), CFG) == 1.0
    assert curvature_regulated_speed(1.0, 1.0 / (r_min / 2.0), CFG) == pytest.approx(0.5)
    assert curvature_regulated_speed(1.0, -1.0 / (r_min / 4.0), CFG) == pytest.approx(0.25)
    off = RPPConfig(use_regulated_linear_velocity_scaling=False)
    assert curvature_regulated_speed(1.0, 10.0, off) == 1.0


def test_proximity_regulation_slows_more_the_higher_the_cost() -> None:
    speeds = [cost_regulated_speed(1.0, c, CFG) for c in (0, 1, 20, 60, 120, 200, 252, 253)]
    assert speeds[0] == 1.0
    assert all(a >= b for a, b in itertools.pairwise(speeds))
    # cost 252 is the inscribed radius itself: speed scales with inscribed / cost_scaling_dist
    assert speeds[-2] == pytest.approx(CFG.inscribed_radius / CFG.cost_scaling_dist)
    # a cost whose distance is past cost_scaling_dist does not slow down
    far = 252 * math.exp(
        -CFG.inflation_cost_scaling_factor * (CFG.cost_scaling_dist + 0.05 - CFG.inscribed_radius)
    )
    assert cost_regulated_speed(1.0, int(far), CFG) == 1.0


def test_regulated_speed_never_drops_below_the_minimum_speed() -> None:
    tight = np.array([[0.0, 0.0], [0.2, 0.0], [0.2, 5.0]])
    cmd = compute_velocity(np.array([0.0, 0.0, 0.6]), tight, 0.3, 250, CFG)
    assert cmd.v >= CFG.regulated_linear_scaling_min_speed - 1e-12


def test_the_robot_slows_on_the_approach_and_stops_within_the_goal_tolerance() -> None:
    far = compute_velocity(np.array([8.0, 0.0, 0.0]), LINE, 1.0, 0, CFG)
    near = compute_velocity(np.array([9.6, 0.0, 0.0]), LINE, 1.0, 0, CFG)
    continuing = compute_velocity(np.array([9.6, 0.0, 0.0]), LINE, 1.0, 0, CFG, approach=False)
    assert far.v == CFG.desired_linear_vel
    assert near.v == pytest.approx(CFG.desired_linear_vel * 0.4 / CFG.approach_velocity_scaling_dist)
    assert continuing.v == CFG.desired_linear_vel
    at_goal = np.array([9.8, 0.1, 0.0])
    assert goal_reached(at_goal, LINE, CFG)
    assert compute_velocity(at_goal, LINE, 1.0, 0, CFG) == Command(0.0, 0.0)


def test_turn_rate_is_capped_by_slowing_down() -> None:
    cfg = RPPConfig(desired_linear_vel=2.0, max_angular_vel=1.0, use_regulated_linear_velocity_scaling=False)
    arc = np.array([[0.0, 0.0], [0.3, 0.15], [0.5, 0.5]])
    cmd = compute_velocity(np.array([0.0, 0.0, 0.3]), arc, 0.0, 0, cfg)
    assert abs(cmd.w) == pytest.approx(1.0)
    assert cmd.v < 2.0


@pytest.mark.parametrize(
    "kwargs",
    [
        {"desired_linear_vel": 0.0},
        {"max_lookahead_dist": 0.1},
        {"cost_scaling_gain": 1.5},
        {"goal_tolerance": -1.0},
    ],
)
def test_rpp_config_rejects_invalid_values(kwargs: dict[str, Any]) -> None:
    with pytest.raises(ValueError, match="RPPConfig"):
        RPPConfig(**kwargs)


def test_closed_loop_follows_an_l_shaped_path_to_its_end() -> None:
    path = np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 5.0]])
    jackal = JackalConfig()
    pose = np.array([0.0, 0.3, 0.4])  # off the path, facing away from it
    v = w = 0.0
    worst = 0.0
    for _ in range(2000):  # 40 s at 50 Hz
        cmd = compute_velocity(pose, path, v, 0, CFG)
        if cmd == Command(0.0, 0.0):
            break
        v, w = limit_command(v, w, cmd.v, cmd.w, jackal.dt, jackal)
        pose = integrate_arc(pose, v, w, jackal.dt)
        if pose[0] > 1.0:
            worst = max(worst, project_on_path(path, pose[:2]).distance)
    assert goal_reached(pose, path, CFG)
    assert worst < 0.35  # corner cut by at most the carrot's reach [m]
