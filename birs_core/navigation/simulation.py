"""The simulated Jackal, one :class:`~birs_core.navigation.drive.Drive`, and whole simulated missions.

:class:`SimulatedRobot` is the robot's body in a ground-truth world: the Jackal's dynamics, noisy
odometry, a lidar blind to glass, and a depth camera that looks ahead of the true pose. It is
read and commanded like any drive: :meth:`SimulatedRobot.read` gives the odometry, the depth
camera's flag and, at the lidar rate (10 Hz), a scan cast from the true pose; each
:meth:`SimulatedRobot.command` integrates the command for one control period (50 Hz) and advances
the simulated clock. BIRS's navigation (AMCL, the obstacle layer, the mission executor) is the
:class:`~birs_core.navigation.navigator.Navigator`, the same one that drives a ROS 2 robot; only
the sensors cross from the world to it, never the true pose.

:func:`run_mission` drives one mission to its end. Randomness comes from one
``numpy.random.Generator``, split into independent streams for the lidar, the odometry and the
filter, so a seed fixes the whole run. Wall-clock pacing (``speed``) uses the ``clock`` and
``sleep`` passed in; ``speed=None`` runs as fast as it can.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from birs_core.mapping.costmap import CostmapConfig
from birs_core.mapping.grid import OccupancyGrid
from birs_core.navigation.amcl import AmclConfig
from birs_core.navigation.astar import AStarConfig
from birs_core.navigation.depth_camera import DepthCameraConfig, detection_samples, obstacle_ahead
from birs_core.navigation.drive import LaserReading, Readings
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.free_floor import move_onto_floor
from birs_core.navigation.jackal import Jackal, JackalConfig
from birs_core.navigation.lidar import LidarConfig, beam_angles, scan
from birs_core.navigation.mission import MissionConfig, MissionExecutor, MissionState, RoomMap, RoomVisit
from birs_core.navigation.navigator import (
    Navigator,
    NavigatorConfig,
    SensedScan,
    StepResult,
    default_amcl,
    mode_weight,
    scan_fit,
)
from birs_core.navigation.odometry import Odometry, OdometryConfig, wrap_angle
from birs_core.navigation.pure_pursuit import RPPConfig
from birs_core.navigation.world import Obstacle, World, make_world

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

    @property
    def navigator(self) -> NavigatorConfig:
        """The navigation's part of the configuration, for :class:`~birs_core.navigation.navigator.Navigator`."""
        assert self.amcl is not None
        return NavigatorConfig(
            amcl=self.amcl,
            costmap=self.costmap,
            astar=self.astar,
            mission=self.mission,
            rpp=self.rpp,
            control_period=self.jackal.dt,
            range_max=self.lidar.range_max,
            initial_std=self.initial_std,
            global_localisation=self.global_localisation,
            fit_distance=self.fit_distance,
            reinit_fit=self.reinit_fit,
            reinit_scans=self.reinit_scans,
        )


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
    warnings: tuple[str, ...] = ()  # e.g. the start moved onto drivable floor (navigation/free_floor.py)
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


class SimulatedRobot:
    """The simulated Jackal on one storey's ``grid``: a :class:`~birs_core.navigation.drive.Drive`.

    ``start_pose`` ``(3,)`` is where the robot really stands [m, m, rad]; ``obstacles`` are in the
    world but not in the robot's map. ``world_of`` builds each storey's world from its map and the
    obstacles (a building as built: ``navigation/as_built.py``). The clock advances one control
    period per :meth:`command`.
    """

    def __init__(
        self,
        grid: OccupancyGrid,
        start_pose: npt.ArrayLike,
        rng: np.random.Generator,
        *,
        obstacles: tuple[Obstacle, ...] = (),
        config: SimulationConfig | None = None,
        world_of: Callable[[OccupancyGrid, Sequence[Obstacle]], World] = make_world,
    ) -> None:
        self.config = cfg = config or SimulationConfig()
        self.grid = grid
        self._lidar_rng, self._odom_rng = rng.spawn(2)
        self._world_of = world_of
        self.world = world_of(grid, obstacles)
        self.robot = Jackal(np.asarray(start_pose, dtype=np.float64), cfg.jackal)
        if self.robot.collides(self.world):
            x, y, _ = self.robot.pose
            raise NavigationError(f"the start ({x:.2f}, {y:.2f}) m is inside an obstacle")
        self.odom = Odometry(self.robot.pose, cfg.odometry)
        self.angles = beam_angles(cfg.lidar)  # (B,) [rad]
        self._stop_zone = detection_samples(cfg.depth, cfg.jackal)
        self._scan_every = max(round(cfg.jackal.control_rate / cfg.lidar_rate), 1)
        self._blocked = False
        self.k = 0  # control periods done

    # -- the drive --------------------------------------------------------------------------------

    def read(self) -> Readings:
        """The odometry and the depth camera now, and a scan from the true pose at the lidar rate."""
        cfg = self.config
        laser = None
        if self.k % self._scan_every == 0:
            ranges = scan(
                self.world.visible,
                self.world.resolution,
                self.world.origin,
                self.robot.pose,
                cfg.lidar,
                self._lidar_rng,
            )
            laser = LaserReading(self.time, ranges, self.angles)
        self._blocked = obstacle_ahead(self.world, self.robot.pose, self._stop_zone)
        return Readings(
            t=self.time,
            odometry=self.odom.pose.copy(),
            speed=float(self.robot.v),
            scan=laser,
            blocked=self._blocked,
            truth=self.robot.pose.copy(),
        )

    def command(self, v: float, w: float) -> None:
        """Drive at ``v, w`` for one control period: the Jackal moves, the odometry follows, the clock ticks."""
        dt = self.config.jackal.dt
        self.robot.step(v, w, dt, self.world, forward_blocked=self._blocked)
        self.odom.update(self.robot.pose, self._odom_rng)
        self.k += 1

    def stop(self) -> None:
        """Nothing to do at once: the Jackal moves only inside :meth:`command`, which brakes on (0, 0)."""

    # -- the simulator's own -----------------------------------------------------------------------

    @property
    def time(self) -> float:
        """The simulated clock [s]."""
        return self.k * self.config.jackal.dt

    @property
    def truth(self) -> FloatArray:
        """The true pose ``(3,)`` [m, m, rad]."""
        return self.robot.pose.copy()

    def teleport(self, pose: npt.ArrayLike) -> None:
        """Move the robot to ``pose`` ``(3,)`` behind its sensors' back (a kidnapping, for tests)."""
        self.robot.teleport(np.asarray(pose, dtype=np.float64))
        self.odom.reset_truth(self.robot.pose)

    def change_storey(
        self, grid: OccupancyGrid, pose: npt.ArrayLike, obstacles: tuple[Obstacle, ...] = ()
    ) -> None:
        """Carry the robot onto another storey's ``grid`` at ``pose`` ``(3,)``: a lift ride.

        The world becomes that storey's; the clock runs on and the odometry, like a real one,
        knows nothing of the ride (the navigation restarts its localisation at the lift exit).
        """
        world = self._world_of(grid, obstacles)
        robot = Jackal(np.asarray(pose, dtype=np.float64), self.config.jackal)
        if robot.collides(world):
            x, y, _ = robot.pose
            raise NavigationError(f"the lift exit ({x:.2f}, {y:.2f}) m is inside an obstacle")
        self.grid, self.world = grid, world
        self.teleport(pose)

    def navigator(
        self, rng: np.random.Generator, *, rooms: RoomMap | None = None, pose: npt.ArrayLike | None = None
    ) -> Navigator:
        """BIRS's navigation for this robot, believing it at ``pose`` (default: where it truly is)."""
        return Navigator(
            self.grid,
            self.robot.pose if pose is None else pose,
            rng,
            rooms=rooms,
            config=self.config.navigator,
            odometry=self.odom.pose,
        )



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
    world_of: Callable[[OccupancyGrid, Sequence[Obstacle]], World] = make_world,
    observe: Callable[[Readings, StepResult, MissionExecutor], None] | None = None,
) -> MissionReport:
    """Drive the simulated Jackal along ``waypoints`` ``(K, 2) [m]`` on ``grid``'s storey.

    The robot starts at the first waypoint facing the second, moved onto drivable floor within
    ``MissionConfig.snap_radius`` when the footprint does not fit there (a lift's landing door,
    a room centre by a pillar), with a warning in the report. ``obstacles`` are put in the world
    but not in the robot's map; ``rooms`` names the rooms passed; ``speed`` is the factor over
    real time (``None``: as fast as possible). ``world_of`` builds the world (the building as
    built); ``observe`` sees each cycle's readings and result (the mission's bag).
    """
    cfg = config or SimulationConfig()
    if speed is not None and not speed > 0.0:
        raise NavigationError(f"speed must be > 0 or max, got {speed}")
    wp = np.array(waypoints, dtype=np.float64).reshape(-1, 2)
    if wp.shape[0] < 2:
        raise NavigationError(f"a mission needs at least two waypoints, got {wp.shape[0]}")
    heading = math.atan2(wp[1, 1] - wp[0, 1], wp[1, 0] - wp[0, 0])
    start, moved = move_onto_floor(
        grid, (float(wp[0, 0]), float(wp[0, 1]), heading), cfg.jackal, cfg.mission.snap_radius, obstacles
    )
    if moved is not None:
        wp[0] = start
        heading = math.atan2(wp[1, 1] - wp[0, 1], wp[1, 0] - wp[0, 0])
    # one generator for both: the robot spawns the lidar and odometry streams, the navigator the filter's
    sim = SimulatedRobot(
        grid, (wp[0, 0], wp[0, 1], heading), rng, obstacles=tuple(obstacles), config=cfg, world_of=world_of
    )
    nav = sim.navigator(rng, rooms=rooms)
    nav.start(wp)
    executor = nav.executor
    pos_err2: list[float] = []
    yaw_err2: list[float] = []
    max_err = 0.0
    estops = 0
    kidnapped = False
    wall0 = clock()
    while not executor.done and sim.time < cfg.max_sim_time:
        if kidnap is not None and not kidnapped and sim.time >= kidnap.time:
            sim.teleport(kidnap.pose)
            kidnapped = True
        readings = sim.read()  # nav.cycle(sim), with the readings kept for ``observe``
        result = nav.step(readings)
        sim.command(result.v, result.w)
        if observe is not None:
            observe(readings, result, executor)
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
                    nav.amcl.particles,
                    sensed.ranges,
                    sensed.odometry,
                )
        if speed is not None:
            ahead = sim.time / speed - (clock() - wall0)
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
        reinitialisations=nav.reinitialisations,
        visits=visits,
        warnings=() if moved is None else (f"the start {moved}",),
    )
