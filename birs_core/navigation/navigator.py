"""BIRS's navigation on any drive: AMCL (or the robot's own localisation), the obstacle layer and the mission executor.

:class:`Navigator` turns one cycle's :class:`~birs_core.navigation.drive.Readings` into one velocity
command, whatever the drive: :meth:`Navigator.cycle` reads the drive, localises, steps the
:class:`~birs_core.navigation.mission.MissionExecutor` and commands the drive. With BIRS's AMCL a
scan feeds the filter with the odometry (it updates itself only after 0.25 m or 0.2 rad of
motion, as Nav2's does); between filter updates the estimate is the last AMCL pose carried
forward by the odometry (the map→odom correction). With external localisation the robot's own
estimate takes AMCL's place, carried forward the same way. The scan's hits, placed with the
estimate, feed the executor's local obstacle layer. The navigator never sees the true pose.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from birs_core.mapping.costmap import CostmapConfig
from birs_core.mapping.grid import OccupancyGrid
from birs_core.navigation.amcl import Amcl, AmclConfig
from birs_core.navigation.astar import AStarConfig, plan_world
from birs_core.navigation.drive import Drive, Readings
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.lidar import scan_points
from birs_core.navigation.mission import MissionConfig, MissionExecutor, MissionStatus, RoomMap
from birs_core.navigation.odometry import OdometryConfig, compose, inverse
from birs_core.navigation.pure_pursuit import RPPConfig

FloatArray = npt.NDArray[np.float64]

ExecutorFactory = Callable[
    [OccupancyGrid, CostmapConfig, MissionConfig, "RPPConfig | None", AStarConfig, "RoomMap | None"], MissionExecutor
]
"""Builds a storey's mission executor: ``MissionExecutor`` itself, or one handing the legs to another stack (Nav2)."""

__all__ = [
    "ExecutorFactory",
    "Localisation",
    "Navigator",
    "NavigatorConfig",
    "SensedScan",
    "StepResult",
    "default_amcl",
    "mode_weight",
    "scan_fit",
]

Localisation = Literal["amcl", "external"]


def default_amcl(odometry: OdometryConfig) -> AmclConfig:
    """AMCL for BIRS: Nav2's defaults, its motion noise matched to the odometry source.

    The laser model is Nav2's ``likelihood_field_prob``, the textbook product over the beams:
    Nav2's default ``1 + sum(pz ** 3)`` is so flat along a corridor that the estimate trailed the
    robot by 0.1-0.2 m there (RMSE 0.08-0.09 m on the sample mission against 0.027 m with the
    product; ``bench/localisation.py``). The filter's ``alpha1..4`` are the odometry's own (0.2 for wheels) or, for the fused tracking
    camera, 0.02, ten times the simulated value since the filter applies them per 0.25 m update
    rather than per 50 Hz increment. Augmented recovery is off, as Nav2 ships it
    (``recovery_alpha_* = 0``); a kidnapped robot is found again by the navigator's global
    re-initialisation when the scans stop fitting the map (Nav2's
    ``reinitialize_global_localization``). Pass an :class:`AmclConfig` with non-zero recovery
    alphas to use augmented MCL instead.

    The field measures an endpoint inside a wall to the wall's surface
    (``laser_surface_distance``), where Nav2 scores it as a hit: along a corridor glazed on one
    side, with nothing behind the glass bounding the robot, the estimate otherwise sat up to half
    the opaque wall's thickness into it (RMSE 0.05-0.07 m against 0.007-0.02 m on the 34 m glass
    corridor of ``bench/localisation.py``; issue 22, item 8).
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
        laser_surface_distance=True,
    )


@dataclass(frozen=True, slots=True)
class NavigatorConfig:
    """The navigation's parameters, each part keeping its own defaults."""

    amcl: AmclConfig = field(default_factory=lambda: default_amcl(OdometryConfig.fused()))
    costmap: CostmapConfig = field(default_factory=CostmapConfig)
    astar: AStarConfig = field(default_factory=AStarConfig)
    mission: MissionConfig = field(default_factory=MissionConfig)
    rpp: RPPConfig | None = None  # None: Nav2 defaults matched to the costmap's inflation
    control_period: float = 0.02  # nominal time between two cycles, used for the first one [s]
    range_max: float = 30.0  # hits at or beyond this are misses [m]
    localisation: Localisation = "amcl"  # BIRS's AMCL, or the drive's external estimate
    initial_std: tuple[float, float, float] = (0.1, 0.1, 0.05)  # initial pose given to AMCL [m, m, rad]
    global_localisation: bool = False  # start AMCL spread over the whole free space instead
    fit_distance: float = 0.2  # a scan hit this close to a mapped obstacle fits the map [m]
    reinit_fit: float = 0.7  # a scan with fewer of its hits fitting (from the estimate) is unfit [-]
    reinit_scans: int = 20  # this many unfit scans in a row: re-initialise AMCL globally (0: never)
    executor: ExecutorFactory = MissionExecutor  # who drives the legs: BIRS's executor, or a hand-off to Nav2

    def __post_init__(self) -> None:
        if not self.control_period > 0.0 or not self.range_max > 0.0:
            raise ValueError("NavigatorConfig.control_period [s] and range_max [m] must be > 0")
        if self.localisation not in ("amcl", "external"):
            raise ValueError(f"NavigatorConfig.localisation must be amcl or external, got {self.localisation!r}")
        if any(s < 0.0 for s in self.initial_std):
            raise ValueError("NavigatorConfig.initial_std must be >= 0")
        if self.reinit_scans < 0:
            raise ValueError("NavigatorConfig.reinit_scans must be >= 0")
        if not self.fit_distance > 0.0 or not 0.0 <= self.reinit_fit <= 1.0:
            raise ValueError("NavigatorConfig.fit_distance must be > 0 [m] and reinit_fit in [0, 1]")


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
    truth: FloatArray  # (3,) true pose [m, m, rad]; the estimate when the drive knows no truth
    estimate: FloatArray  # (3,) the estimate after the filter saw this scan [m, m, rad]
    odometry: FloatArray  # (3,) raw odometry pose, in the odometry frame
    ranges: FloatArray  # (B,) [m]


@dataclass(frozen=True, slots=True, eq=False)
class StepResult:
    """What one control cycle produced, for the robot process to publish."""

    t: float  # robot clock after the step [s]
    truth: FloatArray  # (3,) true pose [m, m, rad]; the estimate when the drive knows no truth
    estimate: FloatArray  # (3,) the pose the robot drives on [m, m, rad]
    covariance: FloatArray  # (3, 3) the localisation's covariance of the estimate
    hits: FloatArray | None  # (M, 2) lidar hits placed with the estimate [m]; None without a scan
    emergency_stop: bool  # the depth camera's stop zone just became occupied
    v: float  # commanded linear speed [m/s]
    w: float  # commanded angular speed [rad/s]
    scan: SensedScan | None = None  # the scan of this cycle and the poses at its instant
    has_truth: bool = True  # whether ``truth`` is the drive's ground truth


class Navigator:
    """Localisation and the mission executor on one storey's ``grid``; see the module docstring.

    ``start_pose`` ``(3,)`` [m, m, rad] is where the robot is believed to stand: AMCL starts around
    it with the configuration's ``initial_std`` (drawn from ``rng``, since a supervisor's click is
    never exact), or over the whole free space with ``global_localisation``. ``odometry`` is the
    drive's odometry pose at that instant.
    """

    def __init__(
        self,
        grid: OccupancyGrid,
        start_pose: npt.ArrayLike,
        rng: np.random.Generator,
        *,
        rooms: RoomMap | None = None,
        config: NavigatorConfig | None = None,
        odometry: npt.ArrayLike = (0.0, 0.0, 0.0),
    ) -> None:
        self.config = cfg = config or NavigatorConfig()
        self.grid = grid
        self.rooms = rooms
        amcl_rng, self._init_rng = rng.spawn(2)
        seen = grid.occupied & ~grid.glass  # the walls the lidar sees
        self.amcl = Amcl(seen, grid.free, grid.resolution, grid.origin, cfg.amcl, amcl_rng)
        self.executor = cfg.executor(grid, cfg.costmap, cfg.mission, cfg.rpp, cfg.astar, rooms)
        self._fit_field = (
            ndimage.distance_transform_edt(~seen) * grid.resolution <= cfg.fit_distance
        )  # (H, W) bool: cells near a mapped wall the lidar sees
        self._odom: FloatArray = np.asarray(odometry, dtype=np.float64).reshape(3).copy()
        self._t: float | None = None
        self._blocked_before = False
        self._unfit = 0
        self.reinitialisations = 0
        self.time = 0.0  # the drive's clock at the last cycle [s]
        start = np.asarray(start_pose, dtype=np.float64).reshape(3)
        self._map_from_odom: FloatArray = compose(start, inverse(self._odom))
        self._cov: FloatArray = np.diag(np.maximum(np.asarray(cfg.initial_std), 1e-6) ** 2)
        self._share = 1.0
        if cfg.localisation == "external":
            return
        if cfg.global_localisation:
            self.amcl.init_global()
            self._refilter()
        else:
            self.set_pose(start, cfg.initial_std, noisy=True)

    # -- the supervisor's commands ----------------------------------------------------------------

    def set_pose(
        self, pose: npt.ArrayLike, std: tuple[float, float, float] | FloatArray, *, noisy: bool = False
    ) -> None:
        """Restart AMCL around ``pose`` ``(3,)`` with standard deviations ``std`` [m, m, rad].

        ``noisy`` draws the guess around ``pose`` (the start: the robot is really there and the
        supervisor's click is not exact); otherwise ``pose`` is the supervisor's guess itself.
        With external localisation the guess is taken as the estimate until the robot's own
        localisation publishes again.
        """
        s = np.asarray(std, dtype=np.float64)
        guess = np.asarray(pose, dtype=np.float64).copy()
        if noisy:
            guess += s * self._init_rng.standard_normal(3)
        if self.config.localisation == "external":
            self._map_from_odom = compose(guess, inverse(self._odom))
            self._cov = np.diag(np.maximum(s, 1e-6) ** 2)
            return
        self.amcl.set_pose(guess, np.diag(np.maximum(s, 1e-6) ** 2))
        self._refilter()
        self._unfit = 0

    def start(self, waypoints: npt.ArrayLike, *, legs_before: int = 0, legs_after: int = 0) -> None:
        """Drive through ``waypoints`` ``(K, 2) [m]`` from where the robot is; replaces any mission.

        The first waypoint is replaced by the estimate's position, so a mission planned from a
        room's centre starts where the robot actually stands. ``legs_before`` and ``legs_after``
        count the mission's legs on other storeys (the status numbers the whole mission's legs).
        """
        wp = np.asarray(waypoints, dtype=np.float64).reshape(-1, 2)
        if wp.shape[0] == 0:
            raise NavigationError("a mission needs at least one waypoint")
        here = self.estimate[:2][None, :]
        rest = wp[1:] if wp.shape[0] > 1 else wp
        self.executor.start(np.vstack([here, rest]), now=self.time, legs_before=legs_before, legs_after=legs_after)

    def stop(self) -> None:
        """Stop the mission; the next cycle commands zero velocity."""
        self.executor.stop()

    def fail(self, message: str) -> None:
        """End the mission as failed (the drive's data cannot be trusted); zero velocity from now on."""
        self.executor.fail(message)

    # -- state ------------------------------------------------------------------------------------

    @property
    def estimate(self) -> FloatArray:
        """The pose ``(3,)`` the robot drives on: the last filter pose carried by the odometry."""
        return compose(self._map_from_odom, self._odom)

    @property
    def odometry(self) -> FloatArray:
        """The drive's odometry pose ``(3,)`` at the last cycle, in the odometry frame [m, m, rad]."""
        return self._odom.copy()

    @property
    def covariance(self) -> FloatArray:
        """``(3, 3)`` covariance of the estimate."""
        return self._cov.copy()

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

    def cycle(self, drive: Drive) -> StepResult:
        """One control cycle: read ``drive``, compute the command from the readings, send it."""
        result = self.step(drive.read())
        drive.command(result.v, result.w)
        return result

    def step(self, readings: Readings) -> StepResult:
        """The command for ``readings``: localise, mark obstacles, step the executor.

        A reading with a ``fault`` fails the mission under way with the fault as its message.
        """
        cfg = self.config
        dt = cfg.control_period if self._t is None else max(readings.t - self._t, 0.0)
        self._t = readings.t
        self.time = readings.t
        self._odom = np.asarray(readings.odometry, dtype=np.float64).reshape(3).copy()
        if readings.fault:
            self.executor.fail(readings.fault)
        if cfg.localisation == "external" and readings.pose is not None:
            p = readings.pose
            self._map_from_odom = compose(p.pose, inverse(p.odometry))
            self._cov = np.asarray(p.covariance, dtype=np.float64).reshape(3, 3).copy()
            self._share = 1.0
        hits: FloatArray | None = None
        sensed: SensedScan | None = None
        pose_est = self.estimate
        laser = readings.scan
        if laser is not None:
            if cfg.localisation == "amcl" and self.amcl.update(self._odom, laser.ranges, laser.angles):
                self._refilter()
                pose_est = self.estimate
            hits = scan_points(pose_est, laser.angles, laser.ranges, cfg.range_max)
            self.executor.observe(hits, pose_est[:2])
            if cfg.localisation == "amcl":
                self._check_fit(hits)
            truth = pose_est if readings.truth is None else readings.truth
            sensed = SensedScan(laser.t, truth.copy(), pose_est.copy(), self._odom.copy(), laser.ranges)
        blocked = readings.blocked
        estop = blocked and not self._blocked_before
        self._blocked_before = blocked
        cmd = self.executor.step(dt, pose_est, self._cov, readings.speed, blocked, self._share)
        estimate = self.estimate
        return StepResult(
            t=readings.t,
            truth=estimate.copy() if readings.truth is None else readings.truth.copy(),
            estimate=estimate,
            covariance=self._cov.copy(),
            hits=hits,
            emergency_stop=estop,
            v=float(cmd.v),
            w=float(cmd.w),
            scan=sensed,
            has_truth=readings.truth is not None,
        )

    def _refilter(self) -> None:
        """Take AMCL's estimate as the new map→odom correction."""
        est, cov = self.amcl.estimate()
        self._cov = cov
        self._share = mode_weight(self.amcl.particles, self.amcl.weights, est)
        self._map_from_odom = compose(est, inverse(self._odom))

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
