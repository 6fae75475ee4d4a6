"""ROS 2 messages to BIRS's arrays and back: every conversion is a round trip (no DDS needed)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from geometry_msgs.msg import Twist, TwistStamped
from visualization_msgs.msg import Marker

from birs_core.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from birs_core.robot import ros2_convert as conv


@pytest.mark.parametrize("t", [0.0, 1.5, 1234.000000001, 1e9 + 0.25])
def test_a_time_survives_the_trip_to_a_stamp(t: float) -> None:
    assert conv.seconds(conv.stamp(t)) == pytest.approx(t, abs=1e-9 * max(1.0, t))


@pytest.mark.parametrize("yaw", [0.0, 0.5, -2.0, math.pi - 1e-6, -math.pi + 1e-6])
def test_a_yaw_survives_the_trip_through_a_quaternion(yaw: float) -> None:
    assert conv.quaternion_yaw(conv.yaw_quaternion(yaw)) == pytest.approx(yaw)


def test_a_laserscan_round_trip_keeps_ranges_angles_frame_and_stamp() -> None:
    ranges = np.array([0.5, 1.25, math.inf, 29.0])
    message = conv.laserscan_msg(3.5, "base_laser", ranges, -1.0, 0.25, 0.1, 30.0)
    assert message.angle_max == pytest.approx(-1.0 + 3 * 0.25)
    back = conv.scan_from_msg(message)
    assert back.t == 3.5 and back.frame == "base_laser"
    assert back.ranges.tolist() == ranges.tolist()
    assert np.allclose(back.angles, [-1.0, -0.75, -0.5, -0.25])
    assert (back.range_min, back.range_max) == pytest.approx((0.1, 30.0))


def test_an_odometry_round_trip_keeps_pose_twist_and_stamp() -> None:
    message = conv.odometry_msg(2.25, (1.5, -2.0, 0.75), 0.4, -0.1)
    assert (message.header.frame_id, message.child_frame_id) == ("odom", "base_link")
    t, pose, v, w = conv.odometry_from_msg(message)
    assert t == 2.25 and np.allclose(pose, (1.5, -2.0, 0.75)) and (v, w) == pytest.approx((0.4, -0.1))


@pytest.mark.parametrize("stamped", [False, True])
def test_a_twist_round_trip_keeps_the_velocities(stamped: bool) -> None:
    message = conv.twist_msg(0.7, -0.3, stamped=stamped, t=4.0)
    assert isinstance(message, TwistStamped if stamped else Twist)
    assert conv.twist_from_msg(message) == pytest.approx((0.7, -0.3))


def test_a_pose_with_covariance_round_trip_keeps_x_y_yaw_and_their_covariance() -> None:
    cov = np.array([[0.04, 0.01, 0.002], [0.01, 0.09, 0.003], [0.002, 0.003, 0.01]])
    message = conv.pose_cov_msg(7.0, (3.0, 4.0, -1.0), cov)
    full = np.asarray(message.pose.covariance).reshape(6, 6)
    assert full[5, 5] == 0.01 and full[0, 1] == 0.01 and full[2, 2] == 0.0  # z untouched
    t, frame, pose, back = conv.pose_cov_from_msg(message)
    assert (t, frame) == (7.0, "map") and np.allclose(pose, (3.0, 4.0, -1.0)) and np.allclose(back, cov)


def test_a_pose_stamped_round_trip_keeps_the_pose() -> None:
    t, frame, pose = conv.pose_stamped_from_msg(conv.pose_stamped_msg(1.0, (1.0, 2.0, 3.0)))
    assert (t, frame) == (1.0, "map") and np.allclose(pose, (1.0, 2.0, 3.0))


def _grid() -> OccupancyGrid:
    cells = np.array([[FREE, OCCUPIED, UNKNOWN], [FREE, FREE, OCCUPIED]], dtype=np.int8)  # row 0: south
    glass = np.array([[False, True, False], [False, False, False]])
    return OccupancyGrid("S1", "Ground", 0.05, (-1.0, 2.5), cells, glass)


def test_an_occupancy_grid_round_trip_keeps_cells_rows_origin_and_resolution() -> None:
    grid = _grid()
    message = conv.grid_to_msg(grid, 1.0)
    assert (message.info.width, message.info.height) == (3, 2)
    assert list(message.data) == [0, 100, -1, 0, 0, 100]  # row-major from the origin: row 0 first, as ROS
    back = conv.grid_from_msg(message, "S1", "Ground")
    assert np.array_equal(back.cells, grid.cells)
    assert back.resolution == pytest.approx(0.05) and back.origin == pytest.approx((-1.0, 2.5))


def test_the_glass_layer_is_a_grid_of_100_on_glass() -> None:
    message = conv.grid_to_msg(_grid(), glass=True)
    assert list(message.data) == [0, 100, 0, 0, 0, 0]


def test_a_path_round_trip_keeps_the_points_and_faces_each_pose_to_the_next() -> None:
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    message = conv.path_msg(1.0, points)
    assert np.allclose(conv.path_from_msg(message), points)
    yaws = [conv.quaternion_yaw(p.pose.orientation) for p in message.poses]
    assert yaws == pytest.approx([0.0, math.pi / 2, math.pi / 2])


def test_room_markers_draw_footprints_and_labels_and_hazard_rooms_red() -> None:
    rooms = [
        conv.RoomShape("BUREAU 101", [[0, 0], [4, 0], [4, 3], [0, 3]], (2.0, 1.5), False),
        conv.RoomShape("SALLE 103", [[5, 0], [9, 0], [9, 3], [5, 0]], (7.0, 1.5), True),
    ]
    markers = conv.room_markers(rooms).markers
    assert markers[0].action == Marker.DELETEALL
    outlines = [m for m in markers if m.type == Marker.LINE_STRIP]
    labels = [m for m in markers if m.type == Marker.TEXT_VIEW_FACING]
    assert len(outlines) == 2 and len(labels) == 2
    assert len(outlines[0].points) == 5  # closed
    assert [m.text for m in labels] == ["BUREAU 101", "SALLE 103 (hazard)"]
    assert outlines[1].color.r > 0.8 and outlines[1].color.g < 0.2 and outlines[0].color.r < 0.5
    assert len({m.id for m in markers[1:]}) == 4
