"""One simulated mission: world, Jackal, odometry, lidar, depth camera, AMCL and the mission executor.

The loop runs at the Jackal's control rate (50 Hz). Every step the depth camera looks ahead of
the true pose, the executor turns the localisation's estimate into a command and the Jackal
integrates it against the ground-truth world; the odometry accumulates noisy increments. At the
lidar rate (10 Hz) a scan is cast from the true pose, AMCL is fed the odometry and the scan (it
updates itself only after 0.25 m or 0.2 rad of motion, as Nav2's does) and the scan's hits,
placed with the estimate, feed the executor's local obstacle layer. Between filter updates the
estimate is the last AMCL pose carried forward by the odometry (the map→odom correction).

Only the robot's sensors cross from the world to the navigation: the executor never sees the
true pose. Randomness comes from one ``numpy.random.Generator``, split into independent streams
for the lidar, the odometry and the filter, so a seed fixes the whole run. Wall-clock pacing
(``speed``) uses the ``clock`` and ``sleep`` passed in; ``speed=None`` runs as fast as it can.
"""

from __future__ import annotations

import itertools
import json
import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from birs_core.mapping.costmap import CostmapConfig
from birs_core.mapping.grid import OccupancyGrid
from birs_core.navigation.amcl import Amcl, AmclConfig
from birs_core.navigation.astar import AStarConfig, plan_world
from birs_core.navigation.depth_camera import DepthCameraConfig, detection_samples, obstacle_ahead
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.jackal import Jackal, JackalConfig
from birs_core.navigation.lidar import LidarConfig, beam_angles, scan, scan_points
from birs_core.navigation.mission import (
    MissionConfig,
    MissionExecutor,
    MissionState,
    MissionStatus,
    RoomMap,
    RoomVisit,
)
from birs_core.navigation.odometry import Odometry, OdometryConfig, compose, inverse, wrap_angle
from birs_core.navigation.pure_pursuit import RPPConfig
from birs_core.navigation.world import Obstacle, make_world

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "Kidnap",
    "LocalisationReport",
    "MissionReport",
    "Recorder",
    "SensedScan",
    "SimulatedRobot",
    "SimulationConfig",
    "StepResult",
    "default_amcl",
    "mode_weight",
    "run_mission",
    "scan_fit",
]


def default_amcl(odometry: OdometryConfig) -> AmclConfig:
    """AMCL for the simulation: Nav2's defaults, its motion noise matched to the odometry source.

    The laser model is Nav2's ``likelihood_field_prob``, the textbook product over the beams:
    Nav2's default ``1 + sum(pz ** 3)`` is so flat along a corridor that the estimate trailed the
    robot by 0.1-0.2 m there (RMSE 0.08-0.09 m on the sample mission against 0.027 m with the
    product; ``bench/localisation.py``). The filter's ``alpha1..4`` are the odometry's own (0.2 for wheels) or, for the fused tracking
    camera, 0.02, ten times the simulated value since the filter applies them per 0.25 m update
    rather than per 50 Hz increment. Augmented recovery is off, as Nav2 ships it
    (``recovery_alpha_* = 0``); a kidnapped robot is found again by :func:`run_mission`'s global
    re-initialisation when the scans stop fitting the map (Nav2's
    ``reinitialize_global_localization``). Pass an :class:`AmclConfig` with non-zero recovery
    alphas to use augmented MCL instead.
    """
    fused = max(odometry.alpha1, odometry.alpha2, odometry.alpha3, odometry.alpha4) < 0.2
    alpha = 0.02 if fused else 0.2
    return AmclConfig(
        alpha1=alpha,
        alpha2=alpha,
        alpha3=alpha,
        alpha4=alpha,
        recovery_alpha_slow=0.0,
        recovery_alpha_fast=0.0,
        laser_model_type="likelihood_field_prob",
    )


@dataclass(frozen=True, slots=True)
class SimulationConfig:
    """Everything one run needs; each part keeps its own defaults."""

    jackal: JackalConfig = field(default_factory=JackalConfig)
    odometry: OdometryConfig = field(default_factory=OdometryConfig.fused)  # the paper's T265 + wheels
    lidar: LidarConfig = field(default_factory=LidarConfig)
    amcl: AmclConfig | None = None  # None: default_amcl(odometry), filled in at construction
    depth: DepthCameraConfig = field(default_factory=DepthCameraConfig)
    costmap: CostmapConfig = field(default_factory=CostmapConfig)
    astar: AStarConfig = field(default_factory=AStarConfig)
    mission: MissionConfig = field(default_factory=MissionConfig)
    rpp: RPPConfig | None = None  # None: Nav2 defaults matched to the costmap's inflation
    lidar_rate: float = 10.0  # scans per second [Hz]
    initial_std: tuple[float, float, float] = (0.1, 0.1, 0.05)  # initial pose given to AMCL [m, m, rad]
    global_localisation: bool = False  # start AMCL spread over the whole free space instead
    convergence_time: float = 5.0  # localisation errors count after this [s]
    max_sim_time: float = 900.0  # give up after this much simulated time [s]
    record_particles: int = 200  # particles kept per recorded frame
    fit_distance: float = 0.2  # a scan hit this close to a mapped obstacle fits the map [m]
    reinit_fit: float = 0.7  # a scan with fewer of its hits fitting (from the estimate) is unfit [-]
    reinit_scans: int = 20  # this many unfit scans in a row: re-initialise AMCL globally (0: never)

    def __post_init__(self) -> None:
        if self.amcl is None:  # resolved once here, so every consumer of the config sees the same filter
            object.__setattr__(self, "amcl", default_amcl(self.odometry))
        if not 0.0 < self.lidar_rate <= self.jackal.control_rate:
            raise ValueError("SimulationConfig.lidar_rate must be in (0, control_rate] [Hz]")
        if any(s < 0.0 for s in self.initial_std):
            raise ValueError("SimulationConfig.initial_std must be >= 0")
        if self.convergence_time < 0.0 or not self.max_sim_time > 0.0:
            raise ValueError("SimulationConfig.convergence_time must be >= 0 and max_sim_time > 0 [s]")
        if self.record_particles < 0 or self.reinit_scans < 0:
            raise ValueError("SimulationConfig.record_particles and reinit_scans must be >= 0")
        if not self.fit_distance > 0.0 or not 0.0 <= self.reinit_fit <= 1.0:
            raise ValueError("SimulationConfig.fit_distance must be > 0 [m] and reinit_fit in [0, 1]")


@dataclass(frozen=True, slots=True)
class Kidnap:
    """Teleport the robot during the run, unknown to its odometry and filter (a test of recovery)."""

    time: float  # simulated time of the teleport [s]
    pose: tuple[float, float, float]  # where the robot lands [m, m, rad]


@dataclass(frozen=True, slots=True)
class LocalisationReport:
    """How far the estimate the robot drove on was from the truth, at every scan after convergence."""

    rmse_m: float  # position [m]
    max_error_m: float  # position [m]
    heading_rmse_deg: float  # heading [deg]
    samples: int  # scans counted


@dataclass(frozen=True, slots=True)
class MissionReport:
    """The outcome of one simulated mission."""

    reached: bool
    state: str  # the executor's final state
    message: str  # the executor's final message
    final_error_m: float  # true distance from the last waypoint at the end [m]
    sim_time_s: float  # [s]
    wall_time_s: float  # [s]
    path_length_m: float  # distance driven by the true robot [m]
    rooms_visited: tuple[str, ...]  # display names, in order
    collisions: int
    emergency_stops: int  # times the depth camera's stop zone became occupied
    replans: int
    localisation: LocalisationReport
    reinitialisations: int = 0  # global re-initialisations of AMCL after the scans stopped fitting
    visits: tuple[RoomVisit, ...] = ()  # rooms with their times

    def summary(self) -> dict[str, object]:
        """The command line's JSON: the fields of the issue, in its order."""
        return {
            "reached": self.reached,
            "final_error_m": round(self.final_error_m, 3),
            "sim_time_s": round(self.sim_time_s, 2),
            "wall_time_s": round(self.wall_time_s, 3),
            "path_length_m": round(self.path_length_m, 2),
            "rooms_visited": list(self.rooms_visited),
            "collisions": self.collisions,
            "emergency_stops": self.emergency_stops,
            "replans": self.replans,
            "localisation": {
                "rmse_m": round(self.localisation.rmse_m, 4),
                "max_error_m": round(self.localisation.max_error_m, 4),
                "heading_rmse_deg": round(self.localisation.heading_rmse_deg, 3),
            },
            "state": self.state,
            "message": self.message,
            "reinitialisations": self.reinitialisations,
        }


class Recorder:
    """Frames of a run, one per scan: time, true pose, estimate, particles (subsampled), ranges.

    Kept in memory; :meth:`arrays` gives ``npz``-ready arrays and :meth:`json_lines` one JSON
    object per frame. Writing the file is the caller's business (the command line).
    """

    def __init__(self, angles: npt.NDArray[np.float64], particles: int = 200) -> None:
        self.angles = np.asarray(angles, dtype=np.float64)  # (B,) beam bearings [rad]
        self.particles = particles
        self._t: list[float] = []
        self._truth: list[npt.NDArray[np.float64]] = []
        self._estimate: list[npt.NDArray[np.float64]] = []
        self._odometry: list[npt.NDArray[np.float64]] = []
        self._particles: list[npt.NDArray[np.float32]] = []
        self._scans: list[npt.NDArray[np.float32]] = []

    def __len__(self) -> int:
        return len(self._t)

    def add(
        self,
        t: float,
        truth: npt.NDArray[np.float64],
        estimate: npt.NDArray[np.float64],
        particles: npt.NDArray[np.float64],
        ranges: npt.NDArray[np.float64],
        odometry: npt.NDArray[np.float64] | None = None,
    ) -> None:
        """One frame; ``particles`` ``(N, 3)`` are thinned to ``self.particles`` evenly spaced ones.

        ``odometry`` ``(3,)`` is the raw odometry pose, in the odometry frame (NaN when not given).
        """
        self._t.append(float(t))
        self._truth.append(np.array(truth, dtype=np.float64))
        self._estimate.append(np.array(estimate, dtype=np.float64))
        self._odometry.append(
            np.full(3, np.nan) if odometry is None else np.array(odometry, dtype=np.float64)
        )
        k = min(self.particles, particles.shape[0])
        pick = (
            np.linspace(0, particles.shape[0] - 1, self.particles).astype(np.int64) if k else np.zeros(0, int)
        )
        thin = np.full((self.particles, 3), np.nan, dtype=np.float32)
        if k:
            thin[:] = particles[pick]
        self._particles.append(thin)
        self._scans.append(np.asarray(ranges, dtype=np.float32))

    def arrays(self) -> dict[str, npt.NDArray[np.generic]]:
        """``t (T,)``, ``truth``, ``estimate``, ``odometry (T, 3)``, ``particles (T, P, 3)``, ``scans (T, B)``, ``angles (B,)``."""
        n_beams = self.angles.shape[0]
        return {
            "t": np.asarray(self._t, dtype=np.float64),
            "truth": np.asarray(self._truth, dtype=np.float64).reshape(-1, 3),
            "estimate": np.asarray(self._estimate, dtype=np.float64).reshape(-1, 3),
            "odometry": np.asarray(self._odometry, dtype=np.float64).reshape(-1, 3),
            "particles": np.asarray(self._particles, dtype=np.float32).reshape(
                len(self._t), self.particles, 3
            ),
            "scans": np.asarray(self._scans, dtype=np.float32).reshape(-1, n_beams),
            "angles": self.angles,
        }

    def json_lines(self) -> Iterator[str]:
        """A header line with the beam angles, then one line per frame."""
        yield json.dumps({"angles": [round(float(a), 6) for a in self.angles]})
        for t, truth, est, parts, ranges in zip(
            self._t, self._truth, self._estimate, self._particles, self._scans, strict=True
        ):
            yield json.dumps(
                {
                    "t": round(t, 3),
                    "truth": [round(float(v), 4) for v in truth],
                    "estimate": [round(float(v), 4) for v in est],
                    "particles": np.round(parts[~np.isnan(parts[:, 0])], 3).tolist(),
                    "scan": np.round(ranges, 3).tolist(),
                }
            )


def mode_weight(
    particles: npt.NDArray[np.float64], weights: npt.NDArray[np.float64], pose: npt.NDArray[np.float64]
) -> float:
    """Share of the weight of ``particles`` ``(N, 3)`` within 1 m of ``pose`` ``(3,)`` (AMCL's cluster size)."""
    d = particles[:, :2] - pose[:2]
    near = np.einsum("ij,ij->i", d, d) <= 1.0
    return float(weights[near].sum() / max(float(weights.sum()), 1e-300))


def scan_fit(near: npt.NDArray[np.bool_], grid: OccupancyGrid, hits: npt.NDArray[np.float64]) -> float:
    """Share of scan hits ``(M, 2) [m]`` falling on ``near`` ``(H, W) bool`` (cells close to a mapped wall).

    1.0 for a scan without hits: nothing contradicts the map.
    """
    if hits.shape[0] == 0:
        return 1.0
    cells = np.floor((hits - np.asarray(grid.origin)) / grid.resolution).astype(np.int64)
    h, w = near.shape
    inside = (cells[:, 0] >= 0) & (cells[:, 0] < w) & (cells[:, 1] >= 0) & (cells[:, 1] < h)
    good = np.zeros(hits.shape[0], dtype=np.bool_)
    good[inside] = near[cells[inside, 1], cells[inside, 0]]
    return float(good.mean())


@dataclass(frozen=True, slots=True, eq=False)
class SensedScan:
    """One lidar scan and the poses at the instant it was taken, before the cycle's motion."""

    t: float  # robot clock [s]
    truth: FloatArray  # (3,) true pose [m, m, rad]
    estimate: FloatArray  # (3,) the estimate after the filter saw this scan [m, m, rad]
    odometry: FloatArray  # (3,) raw odometry pose, in the odometry frame
    ranges: FloatArray  # (B,) [m]


@dataclass(frozen=True, slots=True, eq=False)
class StepResult:
    """What one control cycle produced, for the node to publish."""

    t: float  # robot clock after the step [s]
    truth: FloatArray  # (3,) true pose [m, m, rad]
    estimate: FloatArray  # (3,) the pose the robot drives on [m, m, rad]
    covariance: FloatArray  # (3, 3) AMCL's covariance of the estimate
    hits: FloatArray | None  # (M, 2) lidar hits placed with the estimate [m]; None without a scan
    emergency_stop: bool  # the depth camera's stop zone just became occupied
    v: float  # commanded linear speed [m/s]
    w: float  # commanded angular speed [rad/s]
    scan: SensedScan | None = None  # the scan of this cycle and the poses at its instant


class SimulatedRobot:
    """The simulated robot on one storey's ``grid``, one control cycle per :meth:`step`.

    The one stepper of the cascade: :func:`run_mission` drives it through a whole mission, the
    robot process (``robot.node``) one cycle at a time with missions that start, stop and
    replace each other and a pose the supervisor can set.

    ``start_pose`` ``(3,)`` is where the robot stands [m, m, rad]; AMCL starts around it with the
    configuration's ``initial_std``. ``obstacles`` are in the world but not in the robot's map.
    """

    def __init__(
        self,
        grid: OccupancyGrid,
        start_pose: npt.ArrayLike,
        rng: np.random.Generator,
        *,
        rooms: RoomMap | None = None,
        obstacles: tuple[Obstacle, ...] = (),
        config: SimulationConfig | None = None,
    ) -> None:
        self.config = cfg = config or SimulationConfig()
        self.grid = grid
        self.rooms = rooms
        self._lidar_rng, self._odom_rng, amcl_rng, self._init_rng = rng.spawn(4)
        self.world = make_world(grid, obstacles)
        self.robot = Jackal(np.asarray(start_pose, dtype=np.float64), cfg.jackal)
        if self.robot.collides(self.world):
            x, y, _ = self.robot.pose
            raise NavigationError(f"the start ({x:.2f}, {y:.2f}) m is inside an obstacle")
        self.odom = Odometry(self.robot.pose, cfg.odometry)
        self.angles = beam_angles(cfg.lidar)  # (B,) [rad]
        amcl_config = cfg.amcl or default_amcl(cfg.odometry)
        self.amcl = Amcl(
            grid.occupied & ~grid.glass, grid.free, grid.resolution, grid.origin, amcl_config, amcl_rng
        )
        self.executor = MissionExecutor(grid, cfg.costmap, cfg.mission, cfg.rpp, cfg.astar, rooms)
        self._fit_field = (
            ndimage.distance_transform_edt(~(grid.occupied & ~grid.glass)) * grid.resolution
            <= cfg.fit_distance
        )  # (H, W) bool: cells near a mapped wall the lidar sees
        self._stop_zone = detection_samples(cfg.depth, cfg.jackal)
        self._scan_every = max(round(cfg.jackal.control_rate / cfg.lidar_rate), 1)
        self._blocked_before = False
        self._unfit = 0
        self.reinitialisations = 0
        self.k = 0  # control cycles done
        if cfg.global_localisation:
            self.amcl.init_global()
            self._refilter()
        else:
            self.set_pose(self.robot.pose, cfg.initial_std, noisy=True)

    # -- the supervisor's commands ----------------------------------------------------------------

    def set_pose(
        self, pose: npt.ArrayLike, std: tuple[float, float, float] | FloatArray, *, noisy: bool = False
    ) -> None:
        """Restart AMCL around ``pose`` ``(3,)`` with standard deviations ``std`` [m, m, rad].

        ``noisy`` draws the guess around ``pose`` (the start: the robot is really there and the
        supervisor's click is not exact); otherwise ``pose`` is the supervisor's guess itself.
        """
        s = np.asarray(std, dtype=np.float64)
        guess = np.asarray(pose, dtype=np.float64).copy()
        if noisy:
            guess += s * self._init_rng.standard_normal(3)
        self.amcl.set_pose(guess, np.diag(np.maximum(s, 1e-6) ** 2))
        self._refilter()
        self._unfit = 0

    def start(self, waypoints: npt.ArrayLike) -> None:
        """Drive through ``waypoints`` ``(K, 2) [m]`` from where the robot is; replaces any mission.

        The first waypoint is replaced by the estimate's position, so a mission planned from a
        room's centre starts where the robot actually stands.
        """
        wp = np.asarray(waypoints, dtype=np.float64).reshape(-1, 2)
        if wp.shape[0] == 0:
            raise NavigationError("a mission needs at least one waypoint")
        here = self.estimate[:2][None, :]
        rest = wp[1:] if wp.shape[0] > 1 else wp
        self.executor.start(np.vstack([here, rest]), now=self.time)

    def stop(self) -> None:
        """Stop the mission; the next step commands zero velocity."""
        self.executor.stop()

    def teleport(self, pose: npt.ArrayLike) -> None:
        """Move the robot to ``pose`` ``(3,)`` behind its sensors' back (a kidnapping, for tests)."""
        self.robot.teleport(np.asarray(pose, dtype=np.float64))
        self.odom.reset_truth(self.robot.pose)

    # -- state ------------------------------------------------------------------------------------

    @property
    def time(self) -> float:
        """The robot clock [s]."""
        return self.k * self.config.jackal.dt

    @property
    def estimate(self) -> FloatArray:
        """The pose ``(3,)`` the robot drives on: the last AMCL pose carried by the odometry."""
        return compose(self._map_from_odom, self.odom.pose)

    def status(self) -> MissionStatus:
        """The executor's status."""
        return self.executor.status()

    def room_at(self, xy: npt.ArrayLike) -> int:
        """Index into ``rooms`` of the room of point ``xy`` ``(2,) [m]``; -1 outside every room."""
        if self.rooms is None:
            return -1
        ix, iy = self.grid.world_to_cell(xy)
        h, w = self.grid.shape
        if not (0 <= ix < w and 0 <= iy < h):
            return -1
        return int(self.rooms.labels[iy, ix])

    def leg_paths(self, waypoints: npt.ArrayLike) -> list[FloatArray]:
        """A* paths ``(N, 2) [m]`` of every leg of ``waypoints`` ``(K, 2)`` on the current costmap.

        A leg A* cannot join (a waypoint in a lethal cell) is drawn straight, for display only: the
        executor plans each leg itself when it gets there.
        """
        wp = np.asarray(waypoints, dtype=np.float64).reshape(-1, 2)
        cost = self.executor.cost
        out: list[FloatArray] = []
        for a, b in itertools.pairwise(wp):
            try:
                out.append(plan_world(cost, self.grid.resolution, self.grid.origin, a, b, self.config.astar))
            except NavigationError:
                out.append(np.vstack([a, b]))
        return out

    # -- the control cycle ------------------------------------------------------------------------

    def step(self) -> StepResult:
        """One control period: sense, localise, command and move the simulated robot."""
        cfg = self.config
        hits: FloatArray | None = None
        sensed: SensedScan | None = None
        pose_est = self.estimate
        if self.k % self._scan_every == 0:
            ranges = scan(
                self.world.visible,
                self.world.resolution,
                self.world.origin,
                self.robot.pose,
                cfg.lidar,
                self._lidar_rng,
            )
            if self.amcl.update(self.odom.pose, ranges, self.angles):
                self._refilter()
                pose_est = self.estimate
            hits = scan_points(pose_est, self.angles, ranges, cfg.lidar.range_max)
            self.executor.observe(hits, pose_est[:2])
            self._check_fit(hits)
            sensed = SensedScan(
                self.time, self.robot.pose.copy(), pose_est.copy(), self.odom.pose.copy(), ranges
            )
        blocked = obstacle_ahead(self.world, self.robot.pose, self._stop_zone)
        estop = blocked and not self._blocked_before
        self._blocked_before = blocked
        cmd = self.executor.step(cfg.jackal.dt, pose_est, self._cov, self.robot.v, blocked, self._share)
        self.robot.step(cmd.v, cmd.w, cfg.jackal.dt, self.world, forward_blocked=blocked)
        self.odom.update(self.robot.pose, self._odom_rng)
        self.k += 1
        return StepResult(
            t=self.time,
            truth=self.robot.pose.copy(),
            estimate=self.estimate,
            covariance=self._cov.copy(),
            hits=hits,
            emergency_stop=estop,
            v=float(cmd.v),
            w=float(cmd.w),
            scan=sensed,
        )

    def _refilter(self) -> None:
        """Take AMCL's estimate as the new map→odom correction."""
        est, cov = self.amcl.estimate()
        self._cov: FloatArray = cov
        self._share = mode_weight(self.amcl.particles, self.amcl.weights, est)
        self._map_from_odom: FloatArray = compose(est, inverse(self.odom.pose))

    def _check_fit(self, hits: FloatArray) -> None:
        """Re-initialise AMCL globally after enough scans in a row stop fitting the map (Nav2's recovery)."""
        cfg = self.config
        if not cfg.reinit_scans or self._share < cfg.mission.min_mode_weight:
            return
        self._unfit = self._unfit + 1 if scan_fit(self._fit_field, self.grid, hits) < cfg.reinit_fit else 0
        if self._unfit >= cfg.reinit_scans:
            self.amcl.init_global()
            self.reinitialisations += 1
            self._unfit = 0
            est, cov = self.amcl.estimate()
            self._cov = cov
            self._share = mode_weight(self.amcl.particles, self.amcl.weights, est)


def run_mission(
    grid: OccupancyGrid,
    waypoints: npt.ArrayLike,
    rng: np.random.Generator,
    *,
    obstacles: Sequence[Obstacle] = (),
    rooms: RoomMap | None = None,
    config: SimulationConfig | None = None,
    speed: float | None = None,
    recorder: Recorder | None = None,
    kidnap: Kidnap | None = None,
    clock: Callable[[], float] = time.perf_counter,
    sleep: Callable[[float], None] = time.sleep,
) -> MissionReport:
    """Drive the simulated Jackal along ``waypoints`` ``(K, 2) [m]`` on ``grid``'s storey.

    The robot starts at the first waypoint facing the second. ``obstacles`` are put in the world
    but not in the robot's map; ``rooms`` names the rooms passed; ``speed`` is the factor over
    real time (``None``: as fast as possible).
    """
    cfg = config or SimulationConfig()
    if speed is not None and not speed > 0.0:
        raise NavigationError(f"speed must be > 0 or max, got {speed}")
    wp = np.asarray(waypoints, dtype=np.float64).reshape(-1, 2)
    if wp.shape[0] < 2:
        raise NavigationError(f"a mission needs at least two waypoints, got {wp.shape[0]}")
    heading = math.atan2(wp[1, 1] - wp[0, 1], wp[1, 0] - wp[0, 0])
    sim = SimulatedRobot(
        grid, (wp[0, 0], wp[0, 1], heading), rng, rooms=rooms, obstacles=tuple(obstacles), config=cfg
    )
    sim.start(wp)
    pos_err2: list[float] = []
    yaw_err2: list[float] = []
    max_err = 0.0
    estops = 0
    kidnapped = False
    wall0 = clock()
    while not sim.executor.done and sim.time < cfg.max_sim_time:
        if kidnap is not None and not kidnapped and sim.time >= kidnap.time:
            sim.teleport(kidnap.pose)
            kidnapped = True
        result = sim.step()
        estops += result.emergency_stop
        sensed = result.scan
        if sensed is not None:
            if sensed.t >= cfg.convergence_time:
                e2 = float(
                    (sensed.estimate[0] - sensed.truth[0]) ** 2 + (sensed.estimate[1] - sensed.truth[1]) ** 2
                )
                pos_err2.append(e2)
                yaw_err2.append(wrap_angle(float(sensed.estimate[2] - sensed.truth[2])) ** 2)
                max_err = max(max_err, math.sqrt(e2))
            if recorder is not None:
                recorder.add(
                    sensed.t,
                    sensed.truth,
                    sensed.estimate,
                    sim.amcl.particles,
                    sensed.ranges,
                    sensed.odometry,
                )
        if speed is not None:
            ahead = sim.time / speed - (clock() - wall0)
            if ahead > 0.0:
                sleep(ahead)
    wall = clock() - wall0
    executor = sim.executor
    if not executor.done:
        executor.stop()
        state, message = MissionState.FAILED.value, f"no arrival within {cfg.max_sim_time:.0f} s"
    else:
        state, message = executor.state.value, executor.message
    goal = wp[-1]
    n = len(pos_err2)
    loc = LocalisationReport(
        rmse_m=math.sqrt(sum(pos_err2) / n) if n else math.nan,
        max_error_m=max_err if n else math.nan,
        heading_rmse_deg=math.degrees(math.sqrt(sum(yaw_err2) / n)) if n else math.nan,
        samples=n,
    )
    visits = tuple(executor.visits)
    robot = sim.robot
    return MissionReport(
        reached=executor.state == MissionState.ARRIVED,
        state=state,
        message=message,
        final_error_m=float(math.hypot(robot.pose[0] - goal[0], robot.pose[1] - goal[1])),
        sim_time_s=sim.time,
        wall_time_s=wall,
        path_length_m=robot.distance,
        rooms_visited=tuple(v.name for v in visits),
        collisions=robot.collisions,
        emergency_stops=estops,
        replans=executor.counters.replans,
        localisation=loc,
        reinitialisations=sim.reinitialisations,
        visits=visits,
    )
