"""The simulated robot and its sensors: Jackal kinematics and limits, the world, odometry, depth camera."""

from __future__ import annotations

import math

import numpy as np
import pytest

from birs_core.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from birs_core.navigation.depth_camera import DepthCameraConfig, detection_samples, obstacle_ahead
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.jackal import (
    Jackal,
    JackalConfig,
    footprint_points,
    footprint_samples,
    integrate_arc,
    limit_command,
)
from birs_core.navigation.odometry import Odometry, OdometryConfig, compose, inverse, relative
from birs_core.navigation.world import (
    Obstacle,
    RandomObstaclesConfig,
    make_world,
    obstacles_from_document,
    random_obstacles,
)

RES = 0.05  # [m]


def room_grid(width: float = 6.0, height: float = 4.0, glass_east: bool = False) -> OccupancyGrid:
    """A walled room (walls 0.15 m thick), its east wall glass when asked."""
    h, w = round(height / RES), round(width / RES)
    cells = np.full((h, w), FREE, dtype=np.int8)
    cells[:3, :] = OCCUPIED
    cells[-3:, :] = OCCUPIED
    cells[:, :3] = OCCUPIED
    cells[:, -3:] = OCCUPIED
    glass = np.zeros((h, w), dtype=bool)
    if glass_east:
        glass[3:-3, -3:] = True
    return OccupancyGrid("s", "S", RES, (0.0, 0.0), cells, glass)


# -- kinematics -------------------------------------------------------------------------------


def test_speed_ramps_at_the_acceleration_limit_and_stops_at_v_max() -> None:
    cfg = JackalConfig()
    v, w = 0.0, 0.0
    speeds = []
    for _ in range(100):  # 2 s at 50 Hz
        v, w = limit_command(v, w, 10.0, 10.0, cfg.dt, cfg)
        speeds.append(v)
    assert speeds[0] == pytest.approx(cfg.accel * cfg.dt)
    assert speeds[49] == pytest.approx(2.0)  # 2.0 m/s after 1 s at 2.0 m/s²
    assert max(speeds) == cfg.v_max
    assert w == cfg.w_max


def test_braking_uses_the_deceleration_limit() -> None:
    cfg = JackalConfig()
    v, steps = 2.0, 0
    while v > 0.0:
        v, _ = limit_command(v, 0.0, 0.0, 0.0, cfg.dt, cfg)
        steps += 1
    assert steps == 25  # 2.0 m/s at 4.0 m/s²: 0.5 s


def test_reversing_brakes_through_zero_before_accelerating_backwards() -> None:
    cfg = JackalConfig()
    v, _ = limit_command(0.05, 0.0, -1.0, 0.0, cfg.dt, cfg)
    # 0.0125 s of braking, then 0.0075 s of acceleration backwards
    assert v == pytest.approx(-cfg.accel * (cfg.dt - 0.05 / cfg.decel))
    v, _ = limit_command(1.0, 0.0, -1.0, 0.0, cfg.dt, cfg)
    assert v == pytest.approx(1.0 - cfg.decel * cfg.dt)


@pytest.mark.parametrize(("v", "w"), [(1.0, 0.0), (0.5, 1.0), (1.5, -3.0), (0.0, 2.0), (-0.3, 0.4)])
def test_arc_integration_matches_fine_euler_steps(v: float, w: float) -> None:
    pose = np.array([1.0, -2.0, 0.3])
    exact = integrate_arc(pose, v, w, 0.5)
    p = pose.copy()
    for _ in range(20000):
        p = p + 0.5 / 20000 * np.array([v * math.cos(p[2]), v * math.sin(p[2]), w])
    assert exact[:2] == pytest.approx(p[:2], abs=1e-4)
    assert math.cos(exact[2] - p[2]) == pytest.approx(1.0, abs=1e-8)


def test_footprint_samples_span_the_rectangle_edges_and_inside() -> None:
    cfg = JackalConfig()
    pts = footprint_samples(cfg)
    assert pts[:, 0].min() == -cfg.length / 2 and pts[:, 0].max() == cfg.length / 2
    assert pts[:, 1].min() == -cfg.width / 2 and pts[:, 1].max() == cfg.width / 2
    assert np.diff(np.unique(pts[:, 0])).max() <= cfg.sample_spacing
    moved = footprint_points(np.array([2.0, 3.0, math.pi / 2]), pts)
    assert np.ptp(moved[:, 0]) == pytest.approx(cfg.width)
    assert np.ptp(moved[:, 1]) == pytest.approx(cfg.length)


def test_driving_into_a_wall_stops_the_robot_and_counts_one_collision() -> None:
    world = make_world(room_grid())
    robot = Jackal((3.0, 2.0, 0.0))
    for _ in range(300):  # 6 s towards the east wall at x = 5.85
        robot.step(1.0, 0.0, robot.config.dt, world)
    assert robot.collisions == 1
    assert robot.in_contact and robot.v == 0.0
    assert not robot.collides(world)
    assert 5.85 - 0.254 - 0.1 < robot.pose[0] < 5.85 - 0.254
    for _ in range(100):  # back away, then hit it again: a second contact
        robot.step(-0.5, 0.0, robot.config.dt, world)
    assert not robot.in_contact
    for _ in range(200):
        robot.step(1.0, 0.0, robot.config.dt, world)
    assert robot.collisions == 2


def test_emergency_stop_forbids_forward_motion_but_not_turning() -> None:
    world = make_world(room_grid())
    robot = Jackal((3.0, 2.0, 0.0))
    robot.v = 1.0
    for _ in range(50):
        robot.step(1.0, 1.0, robot.config.dt, world, forward_blocked=True)
    assert robot.v == 0.0
    assert robot.w == pytest.approx(1.0)
    assert robot.pose[0] < 3.0 + 1.0 * 0.25 / 2 + 1e-9  # braked at 4 m/s² from 1 m/s: 0.125 m


@pytest.mark.parametrize(
    "kwargs",
    [{"length": 0.0}, {"v_max": -1.0}, {"control_rate": 0.0}, {"sample_spacing": 1.0}, {"decel": 0.0}],
)
def test_jackal_config_rejects_invalid_values(kwargs: dict[str, float]) -> None:
    with pytest.raises(ValueError, match="JackalConfig"):
        JackalConfig(**kwargs)


# -- world ------------------------------------------------------------------------------------


def test_glass_stops_the_robot_but_not_the_lidar() -> None:
    world = make_world(room_grid(glass_east=True))
    east = np.array([[5.9, 2.0]])
    assert world.occupied_at(east).all()
    assert not world.visible_at(east).any()
    assert world.visible_at(np.array([[0.05, 2.0]])).all()


def test_unknown_cells_stop_the_robot_and_let_the_lidar_through() -> None:
    grid = room_grid()
    cells = grid.cells.copy()
    cells[40:50, 0:3] = UNKNOWN  # a gap in the west wall onto unmapped ground
    world = make_world(OccupancyGrid("s", "S", RES, (0.0, 0.0), cells, grid.glass))
    gap = np.array([[0.05, 2.2]])
    assert world.occupied_at(gap).all() and not world.visible_at(gap).any()
    assert world.occupied_at(np.array([[-1.0, 2.0], [3.0, 9.0]])).all()  # outside the map


def test_obstacles_are_rasterised_rotated() -> None:
    grid = room_grid()
    ob = Obstacle("pallet", (3.0, 2.0), (1.2, 0.8), yaw=math.pi / 2)
    world = make_world(grid, [ob])
    assert world.occupied_at(np.array([[3.0, 2.55], [3.35, 2.0]])).all()  # along +y now
    assert not world.occupied_at(np.array([[3.55, 2.0]])).any()
    assert world.visible_at(np.array([[3.0, 2.0]])).all()
    area = (world.occupied & ~(grid.cells != FREE)).sum() * RES**2
    assert area == pytest.approx(1.2 * 0.8, rel=0.1)


def test_obstacles_document_gives_defaults_and_rejects_bad_entries() -> None:
    obs = obstacles_from_document(
        {
            "obstacles": [
                {"kind": "lift", "center": [1, 2], "yaw": 0.5},
                {"center": [3.0, 4.0], "size": [0.5, 0.5]},
            ]
        }
    )
    assert obs[0].size == (2.5, 1.2) and obs[0].yaw == 0.5
    assert obs[1].kind == "box" and obs[1].size == (0.5, 0.5)
    bad: object
    for bad in (
        [],
        {"obstacles": {}},
        {"obstacles": [{"kind": "crane", "center": [0, 0]}]},
        {"obstacles": [{"center": [0]}]},
        {"obstacles": [{"center": [0, 0], "size": [-1, 1]}]},
        {"obstacles": [{"center": [0, 0], "yaw": "north"}]},
    ):
        with pytest.raises(NavigationError):
            obstacles_from_document(bad)


def test_random_obstacles_keep_clear_of_walls_and_given_points() -> None:
    grid = room_grid(12.0, 8.0)
    keep = np.array([[2.0, 2.0], [10.0, 6.0]])
    cfg = RandomObstaclesConfig(clearance=2.0)
    obs = random_obstacles(grid, 5, np.random.default_rng(3), keep, cfg)
    assert len(obs) == 5
    world = make_world(grid, obs)
    for ob in obs:
        assert min(math.dist(ob.center, p) for p in keep) >= 2.0
        assert 0.15 + 0.3 < ob.center[0] < 11.85 - 0.3
    assert not world.occupied_at(keep).any()
    again = random_obstacles(grid, 5, np.random.default_rng(3), keep, cfg)
    assert again == obs


# -- odometry ---------------------------------------------------------------------------------


def test_pose_composition_round_trips() -> None:
    a = np.array([1.0, 2.0, 0.7])
    b = np.array([-0.5, 0.3, -2.0])
    assert compose(a, inverse(a)) == pytest.approx(np.zeros(3), abs=1e-12)
    assert compose(a, relative(a, b)) == pytest.approx(b)


def test_noise_free_odometry_follows_the_truth_in_its_own_frame() -> None:
    start = np.array([4.0, 1.0, 1.0])
    odom = Odometry(start, OdometryConfig(0.0, 0.0, 0.0, 0.0))
    rng = np.random.default_rng(0)
    pose = start
    for k in range(200):
        pose = integrate_arc(pose, 0.8 if k < 150 else -0.4, 0.5, 0.02)
        odom.update(pose, rng)
    assert odom.pose == pytest.approx(relative(start, pose), abs=1e-9)


def test_wheel_odometry_drifts_more_than_the_fused_tracking_camera() -> None:
    def drift(config: OdometryConfig, seed: int) -> float:
        rng = np.random.default_rng(seed)
        odom = Odometry(np.zeros(3), config)
        pose = np.zeros(3)
        for _ in range(500):  # 10 m along a gentle arc
            pose = integrate_arc(pose, 1.0, 0.1, 0.02)
            odom.update(pose, rng)
        return float(np.hypot(*(odom.pose[:2] - pose[:2])))

    wheel = np.mean([drift(OdometryConfig(), s) for s in range(20)])
    fused = np.mean([drift(OdometryConfig.fused(), s) for s in range(20)])
    assert wheel > 5 * fused
    assert fused < 0.3  # under 3 % of the 10 m driven


# -- depth camera -----------------------------------------------------------------------------


@pytest.mark.parametrize(("distance", "expected"), [(0.3, True), (0.39, True), (0.55, False)])
def test_depth_camera_stops_for_an_obstacle_within_its_range(distance: float, expected: bool) -> None:
    front = JackalConfig().length / 2
    box = Obstacle("box", (3.0 + front + distance + 0.2, 2.0), (0.4, 0.4))
    world = make_world(room_grid(), [box])
    zone = detection_samples(DepthCameraConfig(), JackalConfig())
    assert obstacle_ahead(world, np.array([3.0, 2.0, 0.0]), zone) is expected
    assert obstacle_ahead(world, np.array([3.0, 2.0, math.pi]), zone) is False


def test_depth_camera_does_not_see_glass() -> None:
    world = make_world(room_grid(glass_east=True))
    zone = detection_samples(DepthCameraConfig(), JackalConfig())
    assert not obstacle_ahead(world, np.array([5.4, 2.0, 0.0]), zone)
    assert obstacle_ahead(world, np.array([0.6, 2.0, math.pi]), zone)
