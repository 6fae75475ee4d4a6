"""A steppable simulated Jackal: world, odometry, lidar, depth camera, AMCL and the mission executor.

``navigation.simulation.run_mission`` runs one whole mission in a batch loop; the robot process
needs the same cascade one control cycle at a time, with missions that start, stop and replace
each other while it runs, and a pose the supervisor can set. :class:`Driver` composes the same
navigation modules and helpers (``default_amcl``, ``mode_weight``, ``scan_fit``,
``SimulationConfig``) around that: every :meth:`Driver.step` is one control period of the
Jackal's rate (50 Hz), with a lidar scan, an AMCL update and a local-obstacle observation at the
lidar rate (10 Hz), and the estimate carried between filter updates by the odometry (the
map→odom correction). Only the sensors cross from the world to the navigation.

No clock: the caller paces the steps (the node in real time or ``--speed`` times faster, the
tests as fast as they like). Randomness comes from the ``numpy.random.Generator`` passed in, split
into independent streams for the lidar, the odometry and the filter.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from birs_core.mapping.grid import OccupancyGrid
from birs_core.navigation.amcl import Amcl
from birs_core.navigation.astar import plan_world
from birs_core.navigation.depth_camera import detection_samples, obstacle_ahead
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.jackal import Jackal
from birs_core.navigation.lidar import beam_angles, scan, scan_points
from birs_core.navigation.mission import MissionExecutor, MissionStatus, RoomMap
from birs_core.navigation.odometry import Odometry, compose, inverse
from birs_core.navigation.simulation import SimulationConfig, default_amcl, mode_weight, scan_fit
from birs_core.navigation.world import Obstacle, make_world

__all__ = ["Driver", "StepResult", "heading_towards"]

FloatArray = npt.NDArray[np.float64]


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


class Driver:
    """The simulated robot on one storey's ``grid``, one control cycle per :meth:`step`.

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


def heading_towards(a: npt.ArrayLike, b: npt.ArrayLike) -> float:
    """The heading [rad] from point ``a`` to point ``b`` (both ``(2,) [m]``).

    >>> round(heading_towards((0, 0), (0, 1)), 4)
    1.5708
    """
    pa = np.asarray(a, dtype=np.float64)
    pb = np.asarray(b, dtype=np.float64)
    return math.atan2(float(pb[1] - pa[1]), float(pb[0] - pa[0]))
