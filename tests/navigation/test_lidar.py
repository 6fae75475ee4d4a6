"""The simulated lidar: exact ranges on known geometry, misses at range_max, noise on hits only."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pytest

from birs_core.navigation.lidar import LidarConfig, beam_angles, cast, scan, scan_points

RES = 0.05  # [m]


def box_room() -> npt.NDArray[np.bool_]:
    """A 4 m x 3 m room (80 x 60 cells) whose walls are one cell thick; inner faces at 0.05 m and
    3.95 m in x, 0.05 m and 2.95 m in y."""
    room = np.zeros((60, 80), bool)
    room[0, :] = room[-1, :] = True
    room[:, 0] = room[:, -1] = True
    return room


def expected_box_range(x: float, y: float, bearing: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Distance from (x, y) to the inner faces of the box room along each world bearing."""
    c, s = np.cos(bearing), np.sin(bearing)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (3.95 - x) / c, np.where(c < 0, (0.05 - x) / c, np.inf))
        ty = np.where(s > 0, (2.95 - y) / s, np.where(s < 0, (0.05 - y) / s, np.inf))
    return np.minimum(tx, ty)


@pytest.mark.parametrize("pose", [(1.0, 1.0, 0.0), (2.3, 0.7, 1.1), (3.5, 2.6, -2.8), (0.4, 2.2, math.pi)])
def test_ranges_are_the_distances_to_the_walls_of_a_box_room(pose: tuple[float, float, float]) -> None:
    angles = beam_angles(LidarConfig(beams=360))
    ranges = cast(box_room(), RES, (0.0, 0.0), pose, angles, 30.0)
    np.testing.assert_allclose(ranges, expected_box_range(pose[0], pose[1], pose[2] + angles), atol=1e-9)


def test_origin_shifts_the_geometry() -> None:
    angles = beam_angles(LidarConfig(beams=8))
    a = cast(box_room(), RES, (0.0, 0.0), (1.0, 1.0, 0.3), angles, 30.0)
    b = cast(box_room(), RES, (-7.5, 12.0), (-6.5, 13.0, 0.3), angles, 30.0)
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_beams_that_leave_the_map_or_outrun_range_max_return_range_max() -> None:
    open_map = np.zeros((40, 40), bool)
    open_map[20, 30] = True  # one obstacle 1.0 m east of the sensor face
    angles = np.array([0.0, math.pi / 2, math.pi])
    pose = (1.025, 1.025, 0.0)  # centre of cell (20, 20)
    ranges = cast(open_map, RES, (0.0, 0.0), pose, angles, 30.0)
    assert ranges[0] == pytest.approx(0.475)
    assert ranges[1] == 30.0 and ranges[2] == 30.0
    assert cast(open_map, RES, (0.0, 0.0), pose, angles[:1], 0.4)[0] == 0.4


def test_a_sensor_inside_an_obstacle_reads_zero() -> None:
    ranges = cast(box_room(), RES, (0.0, 0.0), (0.02, 1.0, 0.0), np.array([0.0, 1.0]), 30.0)
    assert ranges.tolist() == [0.0, 0.0]


def test_a_sensor_outside_the_map_sees_the_map_from_outside() -> None:
    ranges = cast(box_room(), RES, (0.0, 0.0), (-1.0, 1.0, 0.0), np.array([0.0, math.pi]), 30.0)
    assert ranges[0] == pytest.approx(1.0) and ranges[1] == 30.0


def test_beam_angles_cover_the_full_turn_once() -> None:
    angles = beam_angles(LidarConfig())
    assert angles.shape == (720,)
    assert angles[0] == -math.pi and angles[-1] < math.pi
    np.testing.assert_allclose(np.diff(angles), 2 * math.pi / 720)


def test_scan_adds_noise_to_hits_only_and_is_reproducible() -> None:
    config = LidarConfig(beams=90, noise_std=0.02, range_max=3.0)
    room = box_room()
    room[:, 60:] = False  # open the east side: those beams miss
    room[:, -1] = False
    truth = cast(room, RES, (0.0, 0.0), (1.0, 1.5, 0.0), beam_angles(config), config.range_max)
    a = scan(room, RES, (0.0, 0.0), (1.0, 1.5, 0.0), config, np.random.default_rng(3))
    b = scan(room, RES, (0.0, 0.0), (1.0, 1.5, 0.0), config, np.random.default_rng(3))
    np.testing.assert_array_equal(a, b)
    miss = truth >= config.range_max
    assert miss.any() and (a[miss] == config.range_max).all()
    error = a[~miss] - truth[~miss]
    assert 0.01 < error.std() < 0.03 and abs(error.mean()) < 0.01
    assert (a >= config.range_min).all() and (a <= config.range_max).all()


def test_scan_points_are_the_hit_positions_in_the_world() -> None:
    angles = beam_angles(LidarConfig(beams=36))
    pose = np.array([2.0, 1.2, 0.4])
    ranges = cast(box_room(), RES, (0.0, 0.0), pose, angles, 30.0)
    points = scan_points(pose, angles, ranges, 30.0)
    assert points.shape == (36, 2)
    on_x_face = np.isclose(points[:, 0], 0.05) | np.isclose(points[:, 0], 3.95)
    on_y_face = np.isclose(points[:, 1], 0.05) | np.isclose(points[:, 1], 2.95)
    assert (on_x_face | on_y_face).all()


def test_scan_points_drop_misses() -> None:
    points = scan_points([0.0, 0.0, 0.0], [0.0, 1.0, 2.0], [1.0, 30.0, np.inf], 30.0)
    np.testing.assert_allclose(points, [[1.0, 0.0]])


def test_glass_left_out_of_visible_lets_beams_through() -> None:
    room = box_room()
    glass = np.zeros_like(room)
    glass[:, 40] = True  # a glass partition at x = 2.0 m
    pose = (1.0, 1.5, 0.0)
    seen = cast(room, RES, (0.0, 0.0), pose, np.array([0.0]), 30.0)
    blocked = cast(room | glass, RES, (0.0, 0.0), pose, np.array([0.0]), 30.0)
    assert seen[0] == pytest.approx(2.95) and blocked[0] == pytest.approx(1.0)


@pytest.mark.parametrize(
    "field", [{"beams": 0}, {"range_min": 2.0, "range_max": 1.0}, {"noise_std": -0.1}, {"angle_max": -4.0}]
)
def test_config_rejects_invalid_values(field: dict[str, float]) -> None:
    with pytest.raises(ValueError):
        LidarConfig(**field)  # type: ignore[arg-type]
