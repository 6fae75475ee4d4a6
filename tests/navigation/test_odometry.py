"""The odometry's own account of its error: the covariance ``birs ros2-sim`` reports on ``/odom``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from birs_core.navigation.odometry import Odometry, OdometryConfig


def _drive_straight(odom: Odometry, start: float, metres: float, step: float = 0.01) -> None:
    rng = np.random.default_rng(0)
    for k in range(1, round(metres / step) + 1):
        odom.update((start + k * step, 0.0, 0.0), rng)


def test_a_standing_robot_reports_no_drift() -> None:
    odom = Odometry((0.0, 0.0, 0.0))
    odom.update((0.0, 0.0, 0.0), np.random.default_rng(0))
    assert odom.variance.tolist() == [0.0, 0.0, 0.0]


def test_the_variance_grows_with_the_distance_driven_and_the_position_faster_than_linearly() -> None:
    odom = Odometry((0.0, 0.0, 0.0), OdometryConfig.fused())
    _drive_straight(odom, 0.0, 1.0)
    one = odom.variance.copy()
    _drive_straight(odom, 1.0, 1.0)  # a second metre from where the first ended: the same motion again
    assert np.all(one > 0.0) and one[0] == one[1]
    assert odom.variance[2] == pytest.approx(2 * one[2])  # the heading's adds up
    assert odom.variance[0] > 2 * one[0]  # the position's also takes the heading's error swept sideways


def test_the_speeds_variance_follows_the_noise_model_whatever_the_period() -> None:
    c = OdometryConfig(alpha1=0.1, alpha2=0.2, alpha3=0.3, alpha4=0.4)
    var = Odometry((0.0, 0.0, 0.0), c).twist_variance(0.5, 0.2)
    assert var[0] == pytest.approx(0.3 * 0.25 + 0.4 * 0.04)
    assert var[1] == 0.0  # a differential drive does not slide sideways
    assert var[2] == pytest.approx(0.1 * 0.04 + 0.2 * 0.25)
    assert math.isfinite(float(var.sum()))
