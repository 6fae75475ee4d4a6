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
from birs_core.navigation.astar import AStarConfig
from birs_core.navigation.depth_camera import DepthCameraConfig, detection_samples, obstacle_ahead
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.jackal import Jackal, JackalConfig
from birs_core.navigation.lidar import LidarConfig, beam_angles, scan, scan_points
from birs_core.navigation.mission import MissionConfig, MissionExecutor, MissionState, RoomMap, RoomVisit
from birs_core.navigation.odometry import Odometry, OdometryConfig, compose, inverse, wrap_angle
from birs_core.navigation.pure_pursuit import RPPConfig
from birs_core.navigation.world import Obstacle, make_world

__all__ = [
    "Kidnap",
    "LocalisationReport",
    "MissionReport",
    "Recorder",
    "SimulationConfig",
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
    lidar_rng, odom_rng, amcl_rng, init_rng = rng.spawn(4)
    world = make_world(grid, obstacles)
    heading = math.atan2(wp[1, 1] - wp[0, 1], wp[1, 0] - wp[0, 0])
    robot = Jackal((wp[0, 0], wp[0, 1], heading), cfg.jackal)
    if robot.collides(world):
        raise NavigationError(f"the start ({wp[0, 0]:.2f}, {wp[0, 1]:.2f}) m is inside an obstacle")
    odom = Odometry(robot.pose, cfg.odometry)
    angles = beam_angles(cfg.lidar)
    amcl_config = cfg.amcl or default_amcl(cfg.odometry)
    amcl = Amcl(grid.occupied & ~grid.glass, grid.free, grid.resolution, grid.origin, amcl_config, amcl_rng)
    std = np.asarray(cfg.initial_std)
    if cfg.global_localisation:
        amcl.init_global()
    else:
        guess = robot.pose + std * init_rng.standard_normal(3)  # the supervisor's "2D pose estimate"
        amcl.set_pose(guess, np.diag(std**2))
    est, cov = amcl.estimate()
    share = mode_weight(amcl.particles, amcl.weights, est)
    map_from_odom = compose(est, inverse(odom.pose))
    fit_field = (
        ndimage.distance_transform_edt(~(grid.occupied & ~grid.glass)) * grid.resolution <= cfg.fit_distance
    )
    unfit = 0
    reinits = 0
    executor = MissionExecutor(grid, cfg.costmap, cfg.mission, cfg.rpp, cfg.astar, rooms)
    executor.start(wp)
    stop_zone = detection_samples(cfg.depth, cfg.jackal)
    dt = cfg.jackal.dt
    scan_every = max(round(cfg.jackal.control_rate / cfg.lidar_rate), 1)
    pos_err2: list[float] = []
    yaw_err2: list[float] = []
    max_err = 0.0
    estops = 0
    blocked_before = False
    kidnapped = False
    t = 0.0
    k = 0
    wall0 = clock()
    while not executor.done and t < cfg.max_sim_time:
        if kidnap is not None and not kidnapped and t >= kidnap.time:
            robot.teleport(kidnap.pose)
            odom.reset_truth(robot.pose)
            kidnapped = True
        pose_est = compose(map_from_odom, odom.pose)
        if k % scan_every == 0:
            ranges = scan(world.visible, world.resolution, world.origin, robot.pose, cfg.lidar, lidar_rng)
            if amcl.update(odom.pose, ranges, angles):
                est, cov = amcl.estimate()
                share = mode_weight(amcl.particles, amcl.weights, est)
                map_from_odom = compose(est, inverse(odom.pose))
                pose_est = compose(map_from_odom, odom.pose)
            hits = scan_points(pose_est, angles, ranges, cfg.lidar.range_max)
            executor.observe(hits, pose_est[:2])
            if cfg.reinit_scans and share >= cfg.mission.min_mode_weight:
                unfit = unfit + 1 if scan_fit(fit_field, grid, hits) < cfg.reinit_fit else 0
                if unfit >= cfg.reinit_scans:  # Nav2's reinitialize_global_localization
                    amcl.init_global()
                    reinits += 1
                    unfit = 0
                    est, cov = amcl.estimate()
                    share = mode_weight(amcl.particles, amcl.weights, est)
            if t >= cfg.convergence_time:
                e2 = float((pose_est[0] - robot.pose[0]) ** 2 + (pose_est[1] - robot.pose[1]) ** 2)
                pos_err2.append(e2)
                yaw_err2.append(wrap_angle(float(pose_est[2] - robot.pose[2])) ** 2)
                max_err = max(max_err, math.sqrt(e2))
            if recorder is not None:
                recorder.add(t, robot.pose, pose_est, amcl.particles, ranges, odom.pose)
        blocked = obstacle_ahead(world, robot.pose, stop_zone)
        if blocked and not blocked_before:
            estops += 1
        blocked_before = blocked
        cmd = executor.step(dt, pose_est, cov, robot.v, blocked, share)
        robot.step(cmd.v, cmd.w, dt, world, forward_blocked=blocked)
        odom.update(robot.pose, odom_rng)
        k += 1
        t = k * dt
        if speed is not None:
            ahead = t / speed - (clock() - wall0)
            if ahead > 0.0:
                sleep(ahead)
    wall = clock() - wall0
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
    return MissionReport(
        reached=executor.state == MissionState.ARRIVED,
        state=state,
        message=message,
        final_error_m=float(math.hypot(robot.pose[0] - goal[0], robot.pose[1] - goal[1])),
        sim_time_s=t,
        wall_time_s=wall,
        path_length_m=robot.distance,
        rooms_visited=tuple(v.name for v in visits),
        collisions=robot.collisions,
        emergency_stops=estops,
        replans=executor.counters.replans,
        localisation=loc,
        reinitialisations=reinits,
        visits=visits,
    )
