"""AMCL: tracking from an initial pose, global localisation, kidnapping recovery, KLD and determinism."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pytest

from birs_core.navigation import kld
from birs_core.navigation.amcl import Amcl, AmclConfig
from birs_core.navigation.errors import LocalisationError
from birs_core.navigation.lidar import LidarConfig, beam_angles, scan
from birs_core.navigation.likelihood_field import LikelihoodField, beam_subset
from birs_core.navigation.motion_model import sample_odometry, wrap_angle

RES = 0.05  # [m]
LIDAR = LidarConfig(beams=360)
ANGLES = beam_angles(LIDAR)


def asymmetric_room() -> npt.NDArray[np.bool_]:
    """A 10 m x 6 m room with a pillar, a partition and a cabinet, so that no two poses look alike."""
    occ = np.zeros((120, 200), bool)
    occ[:3, :] = occ[-3:, :] = True
    occ[:, :3] = occ[:, -3:] = True
    occ[90:110, 20:30] = True  # pillar at x 1.0-1.5, y 4.5-5.5
    occ[80:, 140:143] = True  # partition from the north wall at x = 7 m
    occ[20:30, 150:180] = True  # cabinet at x 7.5-9, y 1.0-1.5
    return occ


ROOM = asymmetric_room()


def loop_path(n: int, laps: float = 1.0) -> npt.NDArray[np.float64]:
    """``(n, 3)`` poses [m, m, rad] round an ellipse in the free middle of the room."""
    t = np.linspace(0.0, 2.0 * math.pi * laps, n)
    x = 4.5 + 2.5 * np.cos(t)
    y = 3.0 + 1.2 * np.sin(t)
    yaw = np.arctan2(1.2 * np.cos(t), -2.5 * np.sin(t))
    return np.column_stack([x, y, yaw])


def noisy_odometry(
    truth: npt.NDArray[np.float64], rng: np.random.Generator, teleport_at: int = -1
) -> npt.NDArray[np.float64]:
    """Odometry poses integrating the true body-frame increments with 2 % noise (and its drift).

    At ``teleport_at`` the robot is carried off: the wheels do not turn, the odometry stands still.
    """
    odom = np.empty_like(truth)
    odom[0] = truth[0] + [5.0, -3.0, 0.7]  # an odometry frame unrelated to the map frame
    for k in range(1, len(truth)):
        if k == teleport_at:
            odom[k] = odom[k - 1]
            continue
        d = truth[k, :2] - truth[k - 1, :2]
        c, s = math.cos(truth[k - 1, 2]), math.sin(truth[k - 1, 2])
        fwd, side = c * d[0] + s * d[1], -s * d[0] + c * d[1]
        dyaw = float(wrap_angle(truth[k, 2] - truth[k - 1, 2]))
        fwd, side, dyaw = (v * (1.0 + 0.02 * rng.standard_normal()) for v in (fwd, side, dyaw))
        c, s = math.cos(odom[k - 1, 2]), math.sin(odom[k - 1, 2])
        odom[k, 0] = odom[k - 1, 0] + c * fwd - s * side
        odom[k, 1] = odom[k - 1, 1] + s * fwd + c * side
        odom[k, 2] = float(wrap_angle(odom[k - 1, 2] + dyaw))
    return odom


def run(
    amcl: Amcl, truth: npt.NDArray[np.float64], odom: npt.NDArray[np.float64], rng: np.random.Generator
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], list[int]]:
    """Feed the filter; per filter update: position error [m], heading error [rad], particle count."""
    pos, head, counts = [], [], []
    for p, o in zip(truth, odom, strict=True):
        ranges = scan(ROOM, RES, (0.0, 0.0), p, LIDAR, rng)
        if amcl.update(o, ranges, ANGLES):
            est, _ = amcl.estimate()
            pos.append(math.hypot(est[0] - p[0], est[1] - p[1]))
            head.append(abs(float(wrap_angle(est[2] - p[2]))))
            counts.append(amcl.particles.shape[0])
    return np.array(pos), np.array(head), counts


def make_filter(seed: int, config: AmclConfig | None = None) -> Amcl:
    return Amcl(ROOM, ~ROOM, RES, (0.0, 0.0), config, np.random.default_rng(seed))


def test_converges_from_an_initial_pose_with_covariance() -> None:
    rng = np.random.default_rng(1)
    truth = loop_path(500)
    amcl = make_filter(2)
    amcl.set_pose(truth[0] + [0.3, -0.25, 0.15], np.diag([0.3**2, 0.3**2, 0.2**2]))
    pos, head, _ = run(amcl, truth, noisy_odometry(truth, rng), rng)
    assert pos[0] > 0.1  # it did start off
    assert np.median(pos[-15:]) < 0.1 and pos[-15:].max() < 0.2
    assert np.median(head[-15:]) < 0.05
    _, cov = amcl.estimate()
    assert cov.shape == (3, 3) and np.all(np.linalg.eigvalsh(cov) >= -1e-12)
    assert math.sqrt(cov[0, 0]) < 0.3


def test_global_localisation_converges_in_a_distinctive_room() -> None:
    rng = np.random.default_rng(5)
    truth = loop_path(700, laps=1.5)
    amcl = make_filter(6)
    amcl.init_global()
    assert amcl.particles.shape == (AmclConfig().global_particles, 3)  # dense at first, trimmed by KLD
    assert not ROOM[(amcl.particles[:, 1] / RES).astype(int), (amcl.particles[:, 0] / RES).astype(int)].any()
    pos, head, _ = run(amcl, truth, noisy_odometry(truth, rng), rng)
    assert pos[0] > 0.5  # at first it does not know
    assert np.median(pos[-10:]) < 0.15 and np.median(head[-10:]) < 0.1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_recovers_from_kidnapping_by_random_injection(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    before = loop_path(400)
    after = loop_path(1350, laps=3.0)[::-1].copy()  # the other way round, from the north side
    after[:, 2] = wrap_angle(after[:, 2] + math.pi)
    kidnap = np.vstack([before, after[np.argmin(np.hypot(*(after[:, :2] - [4.5, 4.2]).T)) :]])
    jump = len(before)
    odom = noisy_odometry(kidnap, rng, teleport_at=jump)
    amcl = make_filter(200 + seed)
    amcl.set_pose(before[0], np.diag([0.1**2, 0.1**2, 0.05**2]))
    pos, _, _ = run(amcl, kidnap[:jump], odom[:jump], rng)
    assert np.median(pos[-5:]) < 0.1
    pos, _, _ = run(amcl, kidnap[jump:], odom[jump:], rng)
    assert pos[:2].min() > 1.0  # the estimate stayed where the robot was
    assert (pos[-20:] < 0.3).all() and np.median(pos[-20:]) < 0.1


def test_same_seed_gives_the_same_particles() -> None:
    truth = loop_path(120)
    results = []
    for _ in range(2):
        rng = np.random.default_rng(21)
        amcl = make_filter(22)
        amcl.set_pose(truth[0], np.diag([0.2**2, 0.2**2, 0.1**2]))
        run(amcl, truth, noisy_odometry(truth, rng), rng)
        results.append((amcl.particles.copy(), amcl.weights.copy(), amcl.estimate()[0]))
    np.testing.assert_array_equal(results[0][0], results[1][0])
    np.testing.assert_array_equal(results[0][1], results[1][1])
    np.testing.assert_array_equal(results[0][2], results[1][2])


@pytest.mark.parametrize("recovery", [True, False])
def test_kld_shrinks_the_particle_count_once_converged(recovery: bool) -> None:
    rng = np.random.default_rng(31)
    truth = loop_path(300)
    config = AmclConfig() if recovery else AmclConfig(recovery_alpha_slow=0.0, recovery_alpha_fast=0.0)
    amcl = make_filter(32, config)
    amcl.set_pose(truth[0], np.diag([0.5**2, 0.5**2, 0.3**2]))
    pos, _, counts = run(amcl, truth, noisy_odometry(truth, rng), rng)
    assert counts[0] == 2000
    settled = np.array(counts[len(counts) // 2 :])
    assert pos[len(counts) // 2 :].max() < 0.15
    assert settled.min() >= 500 and np.median(settled) < 1300
    assert amcl.weights.sum() == pytest.approx(1.0)


def test_update_waits_for_update_min_d_or_update_min_a() -> None:
    amcl = make_filter(41)
    pose = np.array([4.0, 3.0, 0.0])
    amcl.set_pose(pose, np.diag([0.01, 0.01, 0.01]))
    ranges = scan(ROOM, RES, (0.0, 0.0), pose, LIDAR, np.random.default_rng(0))
    assert amcl.update(pose, ranges, ANGLES)  # the first scan after an initialisation is used
    assert not amcl.update(pose + np.array([0.2, 0.0, 0.0]), ranges, ANGLES)
    assert not amcl.update(pose + np.array([0.0, 0.0, 0.15]), ranges, ANGLES)
    assert amcl.update(pose + np.array([0.0, 0.26, 0.0]), ranges, ANGLES)
    assert amcl.update(pose + np.array([0.0, 0.26, 0.21]), ranges, ANGLES)


def test_a_scan_without_returns_moves_but_keeps_the_particle_set() -> None:
    amcl = make_filter(42)
    amcl.set_pose([4.0, 3.0, 0.0], np.diag([0.01, 0.01, 0.01]))
    misses = np.full(ANGLES.shape, LIDAR.range_max)
    assert amcl.update([0.0, 0.0, 0.0], misses, ANGLES)
    assert amcl.update([1.0, 0.0, 0.0], misses, ANGLES)
    assert amcl.particles.shape == (2000, 3)
    assert abs(float(np.mean(amcl.particles[:, 0])) - 5.0) < 0.1


def test_update_before_initialisation_is_an_error() -> None:
    with pytest.raises(LocalisationError, match="set_pose"):
        make_filter(0).update([0.0, 0.0, 0.0], np.ones(4), np.zeros(4))
    with pytest.raises(LocalisationError):
        make_filter(0).estimate()


def test_rejects_a_map_without_free_cells_and_a_bad_covariance() -> None:
    with pytest.raises(LocalisationError, match="free"):
        Amcl(np.ones((4, 4), bool), np.zeros((4, 4), bool), 0.1, (0.0, 0.0), rng=np.random.default_rng(0))
    with pytest.raises(LocalisationError, match="semi-definite"):
        make_filter(0).set_pose([1.0, 1.0, 0.0], np.diag([0.1, -0.1, 0.1]))


@pytest.mark.parametrize(
    "field",
    [
        {"min_particles": 3000},
        {"pf_err": 0.0},
        {"alpha1": -0.1},
        {"laser_sigma_hit": 0.0},
        {"max_beams": 1},
        {"recovery_alpha_slow": 0.2, "recovery_alpha_fast": 0.1},
        {"robot_model_type": "omni"},
    ],
)
def test_config_rejects_invalid_values(field: dict[str, object]) -> None:
    with pytest.raises(ValueError):
        AmclConfig(**field)  # type: ignore[arg-type]


def test_config_defaults_are_nav2s() -> None:
    c = AmclConfig()
    assert (c.min_particles, c.max_particles, c.pf_err, c.pf_z) == (500, 2000, 0.05, 0.99)
    assert (c.alpha1, c.alpha2, c.alpha3, c.alpha4, c.alpha5) == (0.2,) * 5
    assert (c.laser_z_hit, c.laser_z_rand, c.laser_sigma_hit, c.laser_likelihood_max_dist) == (
        0.5,
        0.5,
        0.2,
        2.0,
    )
    assert (c.max_beams, c.update_min_d, c.update_min_a, c.resample_interval) == (60, 0.25, 0.2, 1)
    assert (c.recovery_alpha_slow, c.recovery_alpha_fast) == (0.001, 0.1)
    assert (c.bin_size_x, c.bin_size_y) == (0.5, 0.5)
    assert c.bin_size_yaw == pytest.approx(math.radians(10))


# -- the models, one by one --------------------------------------------------------------------------


def test_motion_model_without_noise_moves_each_particle_in_its_own_frame() -> None:
    particles = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, math.pi / 2]])
    moved = sample_odometry(
        particles, [5.0, 5.0, 0.0], [6.0, 5.0, math.pi / 2], (0.0,) * 4, np.random.default_rng(0)
    )
    np.testing.assert_allclose(moved, [[1.0, 0.0, math.pi / 2], [1.0, 2.0, -math.pi]], atol=1e-12)


def test_motion_model_spread_grows_with_the_alphas() -> None:
    particles = np.zeros((4000, 3))
    rng = np.random.default_rng(1)
    small = sample_odometry(particles, [0, 0, 0], [1.0, 0, 0], (0.01,) * 4, rng)
    large = sample_odometry(particles, [0, 0, 0], [1.0, 0, 0], (0.2,) * 4, rng)
    assert small[:, 0].std() == pytest.approx(0.1, rel=0.1)  # sqrt(alpha3) * 1 m
    assert large[:, 0].std() == pytest.approx(math.sqrt(0.2), rel=0.1)
    assert small[:, 0].mean() == pytest.approx(1.0, abs=0.01)


def test_likelihood_field_prefers_the_true_pose() -> None:
    field = LikelihoodField.from_map(
        ROOM, RES, (0.0, 0.0), z_hit=0.5, z_rand=0.5, sigma_hit=0.2, max_dist=2.0, range_max=30.0
    )
    pose = np.array([3.0, 2.0, 0.3])
    ranges = scan(ROOM, RES, (0.0, 0.0), pose, LIDAR, np.random.default_rng(0))
    r, a = beam_subset(ranges, ANGLES, 60, 0.1, 30.0)
    shifted = pose + np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, -0.3, 0.0], [0.0, 0.0, 0.2]])
    w = field.weigh(shifted, r, a)
    assert w.argmax() == 0
    assert (w >= 1.0).all() and w[0] <= 1.0 + len(r) * (0.5 + 0.5 / 30.0) ** 3 + 1e-9


def _one_wall() -> npt.NDArray[np.bool_]:
    """A 0.3 m wall along y = 1 m, 20 m long, and nothing else: a corridor glazed on its other side."""
    occ = np.zeros((round(4 / RES), round(20 / RES)), np.bool_)
    occ[round(0.7 / RES) : round(1.0 / RES), :] = True
    return occ


@pytest.mark.parametrize(("surface", "inside_scores_as_well"), [(False, True), (True, False)])
def test_an_endpoint_inside_a_wall_scores_by_its_depth_only_with_surface_distances(
    surface: bool, inside_scores_as_well: bool
) -> None:
    occ = _one_wall()
    field = LikelihoodField.from_map(
        occ, RES, (0.0, 0.0), z_hit=0.5, z_rand=0.5, sigma_hit=0.2, max_dist=2.0, range_max=30.0,
        product=True, surface=surface,
    )
    pose = np.array([10.0, 2.0, 0.0])
    ranges = scan(occ, RES, (0.0, 0.0), pose, LidarConfig(noise_std=0.0), np.random.default_rng(0))
    r, a = beam_subset(ranges, beam_angles(LidarConfig()), 60, 0.1, 30.0)
    # the true pose, then moved 0.1 m into the wall (every endpoint inside it) and 0.1 m away
    w = field.weigh(pose + np.array([[0.0, 0.0, 0.0], [0.0, -0.1, 0.0], [0.0, 0.1, 0.0]]), r, a)
    assert w[0] == pytest.approx(1.0, abs=1e-6)  # a perfect scan
    assert w[2] < 0.5
    assert bool(w[1] == pytest.approx(w[0], abs=1e-6)) is inside_scores_as_well
    if surface:
        assert w[1] == pytest.approx(w[2], rel=0.05)  # as far off inside as outside


@pytest.mark.parametrize(("surface", "off_by_more_than"), [(False, 0.05), (True, None)])
def test_the_estimate_stays_off_the_only_wall_the_lidar_sees_with_surface_distances(
    surface: bool, off_by_more_than: float | None
) -> None:
    occ = _one_wall()
    config = AmclConfig(
        alpha1=0.02, alpha2=0.02, alpha3=0.02, alpha4=0.02,  # as navigator.default_amcl for fused odometry
        laser_model_type="likelihood_field_prob",
        laser_surface_distance=surface,
    )
    amcl = Amcl(occ, ~occ, RES, (0.0, 0.0), config, np.random.default_rng(3))
    pose = np.array([3.0, 2.0, 0.0])
    amcl.set_pose(pose, np.diag([0.05, 0.05, 0.01]) ** 2)
    lidar, angles = LidarConfig(), beam_angles(LidarConfig())
    rng = np.random.default_rng(4)
    errors = []
    for _ in range(40):  # 10 m along the wall, a filter update every 0.25 m
        amcl.update(pose, scan(occ, RES, (0.0, 0.0), pose, lidar, rng), angles)
        errors.append(amcl.estimate()[0][1] - pose[1])
        pose = pose + np.array([0.25, 0.0, 0.0])
    bias = -float(np.mean(errors[10:]))  # towards the wall
    if off_by_more_than is None:
        assert abs(bias) < 0.02
    else:
        assert bias > off_by_more_than  # Nav2's field: every endpoint inside the wall scores as a hit


def test_kld_count_needs_more_particles_for_more_bins() -> None:
    few = kld.kld_count(np.tile(np.arange(5), 400), 10, 2000, 0.05, 0.99)
    many = kld.kld_count(np.tile(np.arange(200), 10), 10, 2000, 0.05, 0.99)
    assert few < many <= 2000
    assert few == math.ceil(float(kld.kld_limit(5, 0.05, 0.99)))  # the first n above the bound


def test_low_variance_resampling_keeps_proportions() -> None:
    idx = kld.low_variance_indices([0.1, 0.6, 0.3], 1000, np.random.default_rng(0))
    counts = np.bincount(idx, minlength=3)
    assert np.all(np.abs(counts - [100, 600, 300]) <= 1)
