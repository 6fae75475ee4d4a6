"""Adaptive Monte Carlo Localisation (AMCL) on the storey's occupancy grid.

Thrun, Burgard & Fox, *Probabilistic Robotics* (2005): the odometry motion model (table 5.6,
:mod:`~birs_core.navigation.motion_model`), the likelihood-field laser model (table 6.3,
:mod:`~birs_core.navigation.likelihood_field`) and augmented MCL (table 8.3): short- and long-term
averages of the measurement likelihood (``recovery_alpha_fast`` / ``recovery_alpha_slow``) and, when
the short one falls below the long one, a share ``1 - w_fast / w_slow`` of each resampling drawn
uniformly over the free space, which is how a kidnapped robot is found again. As in Thrun's table
(and unlike Nav2 and Beluga, which zero both averages after every injection and so inject once per
fall) the averages run on; instead they restart at every sensor update for the first
``ceil(1 / recovery_alpha_fast)`` updates after an initialisation, while the initial cloud spreads
out and its likelihood falls to its working level. The sample count adapts by KLD sampling (Fox 2003) with
low-variance resampling (:mod:`~birs_core.navigation.kld`). Parameter names and defaults are Nav2's
``nav2_amcl``.

Particles are one ``(N, 3)`` array ``[x, y, yaw]`` ([m], [m], [rad]) with weights ``(N,)``; every
step works on the whole array (the laser model is one compiled pass), never a Python loop per
particle. The lidar is taken to sit at the robot's pose.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

from birs_core.navigation import kld
from birs_core.navigation.errors import LocalisationError
from birs_core.navigation.likelihood_field import LikelihoodField, beam_subset
from birs_core.navigation.motion_model import angle_diff, sample_odometry, wrap_angle

__all__ = ["MOTION_MODELS", "SENSOR_MODELS", "Amcl", "AmclConfig", "MotionModel", "SensorModel"]


@dataclass(frozen=True, slots=True)
class AmclConfig:
    """Parameters of :class:`Amcl`, with Nav2 ``nav2_amcl`` names and defaults unless noted.

    The recovery rates default to the values Nav2's documentation recommends (0.001, 0.1), so
    augmented MCL is on; Nav2 itself ships them at 0, which switches recovery off.
    """

    min_particles: int = 500  # fewest particles KLD sampling keeps
    max_particles: int = 2000  # most particles kept after a resampling
    global_particles: int = 20000  # poses drawn by a global (re)initialisation, before KLD trims them
    pf_err: float = 0.05  # KLD bound on the Kullback-Leibler error of the sample set
    pf_z: float = 0.99  # probability that the KLD error stays below pf_err (z = its normal quantile)
    alpha1: float = 0.2  # rotation noise from rotation
    alpha2: float = 0.2  # rotation noise from translation
    alpha3: float = 0.2  # translation noise from translation
    alpha4: float = 0.2  # translation noise from rotation
    alpha5: float = 0.2  # strafe noise (omnidirectional model only; the Jackal is differential)
    laser_z_hit: float = 0.5  # weight of the Gaussian hit term of a beam
    laser_z_rand: float = 0.5  # weight of the uniform random term of a beam
    laser_sigma_hit: float = 0.2  # standard deviation of the hit term [m]
    laser_likelihood_max_dist: float = 2.0  # distance field cap [m]
    laser_max_range: float = 30.0  # readings at or beyond are misses [m] (Nav2: 100; set the lidar's)
    laser_min_range: float = 0.1  # readings below are ignored [m] (Nav2: -1, the lidar's own)
    max_beams: int = 60  # beams used per update, evenly spread over the scan
    laser_surface_distance: bool = False  # score an endpoint inside an obstacle by its depth (Nav2: as a hit)
    update_min_d: float = 0.25  # travel before a filter update [m]
    update_min_a: float = 0.2  # rotation before a filter update [rad]
    resample_interval: int = 1  # sensor updates between resamplings
    recovery_alpha_slow: float = 0.001  # long-term likelihood average's rate (Nav2 ships 0 = off)
    recovery_alpha_fast: float = 0.1  # short-term likelihood average's rate (Nav2 ships 0 = off)
    bin_size_x: float = 0.5  # KLD histogram bin along x [m]
    bin_size_y: float = 0.5  # KLD histogram bin along y [m]
    bin_size_yaw: float = math.radians(10.0)  # KLD histogram bin in heading [rad]
    robot_model_type: str = "differential"  # key of MOTION_MODELS
    laser_model_type: str = "likelihood_field"  # key of SENSOR_MODELS

    def __post_init__(self) -> None:
        if not 1 <= self.min_particles <= self.max_particles:
            raise ValueError(
                f"need 1 <= min_particles <= max_particles, got {self.min_particles}, {self.max_particles}"
            )
        if not (0.0 < self.pf_err < 1.0 and 0.5 < self.pf_z < 1.0):
            raise ValueError(f"need 0 < pf_err < 1 and 0.5 < pf_z < 1, got {self.pf_err}, {self.pf_z}")
        alphas = (self.alpha1, self.alpha2, self.alpha3, self.alpha4, self.alpha5)
        if not all(math.isfinite(a) and a >= 0.0 for a in alphas):
            raise ValueError(f"alpha1..alpha5 must be >= 0, got {alphas}")
        if not (
            self.laser_z_hit >= 0.0
            and self.laser_z_rand >= 0.0
            and self.laser_z_hit + self.laser_z_rand > 0.0
        ):
            raise ValueError("laser_z_hit and laser_z_rand must be >= 0 and not both 0")
        if not (self.laser_sigma_hit > 0.0 and self.laser_likelihood_max_dist > 0.0):
            raise ValueError("laser_sigma_hit and laser_likelihood_max_dist must be > 0 [m]")
        if not 0.0 <= self.laser_min_range < self.laser_max_range < math.inf:
            raise ValueError(
                f"need 0 <= laser_min_range < laser_max_range < inf, got {self.laser_min_range}, "
                f"{self.laser_max_range}"
            )
        if self.max_beams < 2:
            raise ValueError(f"max_beams must be >= 2, got {self.max_beams}")
        if not (self.update_min_d >= 0.0 and self.update_min_a >= 0.0 and self.resample_interval >= 1):
            raise ValueError("update_min_d, update_min_a must be >= 0 and resample_interval >= 1")
        slow, fast = self.recovery_alpha_slow, self.recovery_alpha_fast
        if not (0.0 <= slow <= 1.0 and 0.0 <= fast <= 1.0 and (slow == 0.0 or slow < fast)):
            raise ValueError(f"need 0 <= recovery_alpha_slow < recovery_alpha_fast <= 1, got {slow}, {fast}")
        if not (self.bin_size_x > 0.0 and self.bin_size_y > 0.0 and self.bin_size_yaw > 0.0):
            raise ValueError("bin sizes must be > 0")
        if self.robot_model_type not in MOTION_MODELS:
            raise ValueError(
                f"robot_model_type must be one of {sorted(MOTION_MODELS)}, got {self.robot_model_type!r}"
            )
        if self.laser_model_type not in SENSOR_MODELS:
            raise ValueError(
                f"laser_model_type must be one of {sorted(SENSOR_MODELS)}, got {self.laser_model_type!r}"
            )


class MotionModel(Protocol):
    """Moves every particle by an odometry delta (Nav2 ``MotionModel::odometryUpdate``)."""

    def __call__(
        self,
        particles: npt.NDArray[np.float64],
        odom_old: npt.NDArray[np.float64],
        odom_new: npt.NDArray[np.float64],
        config: AmclConfig,
        rng: np.random.Generator,
    ) -> npt.NDArray[np.float64]:
        """New particles ``(N, 3)``."""
        ...


class SensorModel(Protocol):
    """Scores every particle against a scan (Nav2 ``Laser::sensorUpdate``)."""

    def weigh(
        self,
        particles: npt.NDArray[np.float64],
        ranges: npt.NDArray[np.float64],
        angles: npt.NDArray[np.float64],
    ) -> npt.NDArray[np.float64]:
        """Likelihood ``(N,)``, positive, of the valid beams ``(K,)`` from each particle."""
        ...


def _differential(
    particles: npt.NDArray[np.float64],
    odom_old: npt.NDArray[np.float64],
    odom_new: npt.NDArray[np.float64],
    config: AmclConfig,
    rng: np.random.Generator,
) -> npt.NDArray[np.float64]:
    alphas = (config.alpha1, config.alpha2, config.alpha3, config.alpha4)
    return sample_odometry(particles, odom_old, odom_new, alphas, rng)


MOTION_MODELS: dict[str, MotionModel] = {"differential": _differential}
"""Motion models by ``AmclConfig.robot_model_type``."""

SENSOR_MODELS: dict[str, Callable[..., SensorModel]] = {
    "likelihood_field": LikelihoodField.from_map,
    "likelihood_field_prob": functools.partial(LikelihoodField.from_map, product=True),
}
"""Laser model factories by ``AmclConfig.laser_model_type``, each built once per map from
``(occupied, resolution, origin, *, z_hit, z_rand, sigma_hit, max_dist, range_max, surface)``."""


class Amcl:
    """The particle filter of one map; holds the particle set between updates.

    ``map_occupied`` ``(H, W) bool`` are the obstacles the lidar sees (glass excluded), ``free``
    ``(H, W) bool`` where the robot may be (global initialisation and recovery draw from it);
    ``origin`` is the lower-left corner [m] and ``resolution`` the cell size [m]. ``rng`` is the
    only source of randomness: the same seed and inputs give the same particles.
    """

    def __init__(
        self,
        map_occupied: npt.ArrayLike,
        free: npt.ArrayLike,
        resolution: float,
        origin: tuple[float, float],
        config: AmclConfig | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.config = config or AmclConfig()
        self._rng = rng if rng is not None else np.random.default_rng()
        occ = np.asarray(map_occupied, dtype=np.bool_)
        free_cells = np.asarray(free, dtype=np.bool_)
        if occ.ndim != 2 or occ.shape != free_cells.shape:
            raise LocalisationError(
                f"map_occupied {occ.shape} and free {free_cells.shape} must be one (H, W)"
            )
        if not (math.isfinite(resolution) and resolution > 0.0):
            raise LocalisationError(f"resolution must be > 0 [m], got {resolution}")
        self._free_index = np.flatnonzero(free_cells)
        if self._free_index.size == 0:
            raise LocalisationError("the map has no free cell to put a particle in")
        self._width = occ.shape[1]
        self.resolution = float(resolution)
        self.origin = (float(origin[0]), float(origin[1]))
        c = self.config
        self.sensor = SENSOR_MODELS[c.laser_model_type](
            occ,
            self.resolution,
            self.origin,
            z_hit=c.laser_z_hit,
            z_rand=c.laser_z_rand,
            sigma_hit=c.laser_sigma_hit,
            max_dist=c.laser_likelihood_max_dist,
            range_max=c.laser_max_range,
            surface=c.laser_surface_distance,
        )
        self._motion = MOTION_MODELS[c.robot_model_type]
        self._particles = np.zeros((0, 3))
        self._weights = np.zeros(0)
        self._injected = np.zeros(0, np.bool_)  # which particles the last resampling drew at random
        self._odom: npt.NDArray[np.float64] | None = None  # odometry at the last filter update
        self._w_slow = 0.0
        self._w_fast = 0.0
        self._sensor_updates = 0
        # sensor updates after an initialisation before recovery may start: the fast average's span
        self._warm_up = math.ceil(1.0 / c.recovery_alpha_fast) if c.recovery_alpha_fast > 0.0 else 0
        self._estimate: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | None = None

    # -- state -------------------------------------------------------------------------------------

    @property
    def particles(self) -> npt.NDArray[np.float64]:
        """``(N, 3)`` particle poses ``[x, y, yaw]`` (read-only view)."""
        view = self._particles.view()
        view.flags.writeable = False
        return view

    @property
    def weights(self) -> npt.NDArray[np.float64]:
        """``(N,)`` normalised particle weights (read-only view)."""
        view = self._weights.view()
        view.flags.writeable = False
        return view

    @property
    def recovery_probability(self) -> float:
        """Share of the next resampling drawn uniformly over the free space, ``1 - w_fast / w_slow``."""
        c = self.config
        if self._w_slow <= 0.0 or c.recovery_alpha_slow == 0.0 or c.recovery_alpha_fast == 0.0:
            return 0.0
        return max(0.0, 1.0 - self._w_fast / self._w_slow)

    def _reset(self, particles: npt.NDArray[np.float64]) -> None:
        self._particles = particles
        self._weights = np.full(particles.shape[0], 1.0 / particles.shape[0])
        self._injected = np.zeros(particles.shape[0], np.bool_)
        self._odom = None
        self._w_slow = 0.0
        self._w_fast = 0.0
        self._sensor_updates = 0
        self._estimate = None

    def set_pose(self, pose: npt.ArrayLike, cov: npt.ArrayLike) -> None:
        """Start from ``max_particles`` drawn from N(``pose (3,)``, ``cov (3, 3)``) ([m], [rad])."""
        mean = np.asarray(pose, dtype=np.float64).reshape(3)
        sigma = np.asarray(cov, dtype=np.float64).reshape(3, 3)
        if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(sigma))):
            raise LocalisationError("the initial pose and covariance must be finite")
        sigma = 0.5 * (sigma + sigma.T)
        try:
            # eigh tolerates a positive semi-definite covariance (an exactly known heading)
            vals, vecs = np.linalg.eigh(sigma)
        except np.linalg.LinAlgError as exc:
            raise LocalisationError(f"the initial covariance is not usable: {exc}") from exc
        if vals.min() < -1e-12:
            raise LocalisationError("the initial covariance is not positive semi-definite")
        root = vecs * np.sqrt(np.clip(vals, 0.0, None))
        z = self._rng.standard_normal((self.config.max_particles, 3))
        particles = mean + z @ root.T
        particles[:, 2] = wrap_angle(particles[:, 2])
        self._reset(particles)

    def init_global(self) -> None:
        """Start from ``global_particles`` poses uniform over the free cells and every heading.

        A 2000-particle cloud over a whole storey leaves the true pose without a particle near
        it often enough to settle on a mirrored one; ten times as many for the first scan (Thrun
        et al. ch. 8.3) and the first resampling trims the set back to ``max_particles``.
        """
        self._reset(self._uniform_poses(max(self.config.global_particles, self.config.max_particles)))

    def _uniform_poses(self, n: int) -> npt.NDArray[np.float64]:
        cells = self._free_index[self._rng.integers(0, self._free_index.size, n)]
        u = self._rng.random((n, 3))
        poses = np.empty((n, 3))
        poses[:, 0] = self.origin[0] + (cells % self._width + u[:, 0]) * self.resolution
        poses[:, 1] = self.origin[1] + (cells // self._width + u[:, 1]) * self.resolution
        poses[:, 2] = (u[:, 2] * 2.0 - 1.0) * math.pi
        return poses

    # -- the filter --------------------------------------------------------------------------------

    def update(self, odom_pose: npt.ArrayLike, ranges: npt.ArrayLike, angles: npt.ArrayLike) -> bool:
        """Feed one odometry pose ``(3,)`` and its scan ``ranges, angles (B,)``; True if the filter ran.

        The first call after an initialisation only weighs the particles against the scan. Later
        calls wait until the odometry has moved ``update_min_d`` [m] or turned ``update_min_a``
        [rad] since the last filter update, then move every particle by that delta, weigh them and
        (every ``resample_interval`` updates) resample. A scan with no valid beam moves the
        particles but leaves weights and sample set alone.
        """
        if self._particles.shape[0] == 0:
            raise LocalisationError("the filter has no particles: call set_pose() or init_global() first")
        odom = np.asarray(odom_pose, dtype=np.float64).reshape(3)
        if self._odom is not None:
            moved = math.hypot(odom[0] - self._odom[0], odom[1] - self._odom[1])
            turned = abs(angle_diff(odom[2], self._odom[2]))
            if moved < self.config.update_min_d and turned < self.config.update_min_a:
                return False
            self._particles = self._motion(self._particles, self._odom, odom, self.config, self._rng)
        self._odom = odom.copy()
        self._estimate = None
        c = self.config
        r, a = beam_subset(ranges, angles, c.max_beams, c.laser_min_range, c.laser_max_range)
        if r.size == 0:
            return True
        self._sensor_update(r, a)
        self._sensor_updates += 1
        if self._sensor_updates % c.resample_interval == 0:
            self._resample()
        return True

    def _sensor_update(self, ranges: npt.NDArray[np.float64], angles: npt.NDArray[np.float64]) -> None:
        likelihood = self.sensor.weigh(self._particles, ranges, angles)
        prior = self._weights
        weighted = prior * likelihood
        total = float(weighted.sum())
        if not (math.isfinite(total) and total > 0.0):
            raise LocalisationError(f"the particle weights collapsed (total {total})")
        self._weights = weighted / total
        # the expected likelihood of the scan under the tracked belief; the poses injected at random
        # in the last resampling are left out, or their poor fit would lower the short average,
        # which would inject more of them, and so on
        tracked = ~self._injected
        tracked_prior = float(prior[tracked].sum())
        w_avg = float(weighted[tracked].sum()) / tracked_prior if tracked_prior > 0.0 else total
        c = self.config
        if self._sensor_updates < self._warm_up:
            # a fresh cloud scores higher than the spread-out cloud the motion model settles to:
            # restart both averages until it has settled, or the fall would read as a kidnapping
            self._w_slow = self._w_fast = w_avg
        else:
            self._w_slow += c.recovery_alpha_slow * (w_avg - self._w_slow)
            self._w_fast += c.recovery_alpha_fast * (w_avg - self._w_fast)

    def _resample(self) -> None:
        c = self.config
        m = c.max_particles
        picked = kld.low_variance_indices(self._weights, m, self._rng)
        candidates = self._particles[picked[self._rng.permutation(m)]]
        w_diff = self.recovery_probability
        if w_diff > 0.0:
            inject = self._rng.random(m) < w_diff
            count = int(inject.sum())
            if count:
                candidates[inject] = self._uniform_poses(count)
        else:
            inject = np.zeros(m, np.bool_)
        keys = kld.bin_keys(candidates, (c.bin_size_x, c.bin_size_y), c.bin_size_yaw)
        n = kld.kld_count(keys, c.min_particles, c.max_particles, c.pf_err, c.pf_z)
        self._particles = np.ascontiguousarray(candidates[:n])
        self._weights = np.full(n, 1.0 / n)
        self._injected = inject[:n]

    # -- the estimate ------------------------------------------------------------------------------

    def estimate(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """The pose ``(3,)`` and covariance ``(3, 3)`` of the dominant mode of the particle set.

        As Nav2 reports its heaviest cluster: the 1 m x 1 m area with the most weight (summed over
        its 3 x 3 neighbourhood) seeds it, then the weighted mean and covariance are taken over the
        particles within 1 m and 60 deg of that seed's mean. Yaw is averaged on the circle.
        """
        if self._particles.shape[0] == 0:
            raise LocalisationError("the filter has no particles: call set_pose() or init_global() first")
        if self._estimate is None:
            self._estimate = _dominant_mode(self._particles, self._weights)
        pose, cov = self._estimate
        return pose.copy(), cov.copy()


def _weighted_pose(p: npt.NDArray[np.float64], w: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    ws = w / w.sum()
    yaw = math.atan2(float(ws @ np.sin(p[:, 2])), float(ws @ np.cos(p[:, 2])))
    return np.array([float(ws @ p[:, 0]), float(ws @ p[:, 1]), yaw])


def _dominant_mode(
    p: npt.NDArray[np.float64], w: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    cell = 1.0  # seed area [m]
    ij = np.floor(p[:, :2] / cell).astype(np.int64)
    lo = ij.min(axis=0) - 1
    span = ij.max(axis=0) - lo + 2
    hist = np.zeros((span[1], span[0]))
    np.add.at(hist, (ij[:, 1] - lo[1], ij[:, 0] - lo[0]), w)
    box = hist.copy()
    box[1:] += hist[:-1]
    box[:-1] += hist[1:]
    box2 = box.copy()
    box2[:, 1:] += box[:, :-1]
    box2[:, :-1] += box[:, 1:]
    by, bx = np.unravel_index(int(np.argmax(box2)), box2.shape)
    near = (np.abs(ij[:, 0] - lo[0] - bx) <= 1) & (np.abs(ij[:, 1] - lo[1] - by) <= 1)
    seed = _weighted_pose(p[near], w[near])
    d_yaw = wrap_angle(p[:, 2] - seed[2])
    sel = (np.hypot(p[:, 0] - seed[0], p[:, 1] - seed[1]) <= 1.0) & (np.abs(d_yaw) <= math.radians(60.0))
    if not sel.any():
        sel = near
    ps, ws = p[sel], w[sel]
    mean = _weighted_pose(ps, ws)
    d = ps - mean
    d[:, 2] = wrap_angle(d[:, 2])
    ws = ws / ws.sum()
    cov = (d * ws[:, None]).T @ d
    return mean, cov
