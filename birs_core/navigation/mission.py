"""The mission executor: the paper's cascade from semantic waypoints to velocity commands.

The semantic planner gives the rooms to pass and a list of waypoints ``(K, 2) [m]`` (room and
door centres). The executor plans each leg, waypoint ``i`` to ``i + 1``, with A* on the BIM
costmap plus a *local layer* of lidar hits on obstacles the BIM does not know, follows the leg
with regulated pure pursuit from the AMCL estimate (never the ground truth), and replans when a
new obstacle blocks the leg, when the depth camera's emergency stop holds, when the robot leaves
its path or stops making progress. It reports its state (Nav2's ``NavigateThroughPoses``
feedback, in BIRS's words) and records the rooms it passes with their times, so that a
data-collection mission can update those rooms' last scan date.

The executor has no clock and no sensors of its own: :meth:`MissionExecutor.step` is called with
the time step, the pose estimate and its covariance, so the robot process, the simulation and
the tests can run it at any speed.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
import numpy.typing as npt
import shapely
from scipy import ndimage
from shapely.geometry import Polygon

from birs_core.bim.model import Building, SpaceStatus
from birs_core.bim.site_status import with_scan
from birs_core.mapping.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    NO_INFORMATION,
    CostmapConfig,
    inflate,
)
from birs_core.mapping.grid import FREE, OCCUPIED, OccupancyGrid
from birs_core.navigation.astar import AStarConfig, plan_world
from birs_core.navigation.errors import GoalOccupied, NavigationError, NoPathFound, StartOccupied
from birs_core.navigation.pure_pursuit import Command, RPPConfig, compute_velocity, project_on_path

__all__ = [
    "MissionConfig",
    "MissionExecutor",
    "MissionState",
    "MissionStatus",
    "RoomMap",
    "RoomVisit",
    "label_rooms",
    "scanned_rooms",
    "scanned_status",
    "storey_rooms",
]


class MissionState(StrEnum):
    """What the executor is doing."""

    IDLE = "idle"  # no mission
    PLANNING = "planning"  # about to plan the current leg
    MOVING = "moving"  # following leg ``leg`` of ``legs``
    BLOCKED = "blocked"  # no way found, or re-localising; retrying
    ARRIVED = "arrived"  # within the goal tolerance of the last waypoint
    FAILED = "failed"  # gave up; ``message`` says why
    STOPPED = "stopped"  # stopped by the supervisor


@dataclass(frozen=True, slots=True)
class MissionStatus:
    """A snapshot of the executor for the GUI and the report."""

    state: MissionState
    leg: int  # current leg, 1-based; 0 before the start
    legs: int  # number of legs
    room: str | None  # display name of the room the estimate is in
    message: str
    time: float  # mission clock [s]


@dataclass(frozen=True, slots=True)
class RoomVisit:
    """One stay of the robot in a room, as the robot's own estimate saw it."""

    space_id: str  # GlobalId
    name: str  # display name
    entered: float  # mission clock [s]
    left: float | None  # mission clock [s]; None while the robot is still there


@dataclass(frozen=True, slots=True, eq=False)
class RoomMap:
    """Which room each cell of the grid belongs to: ``labels (H, W) int32``, -1 for none."""

    labels: npt.NDArray[np.int32]
    space_ids: tuple[str, ...]
    names: tuple[str, ...]


def label_rooms(
    grid: OccupancyGrid, space_ids: Sequence[str], names: Sequence[str], footprints: Sequence[Polygon]
) -> RoomMap:
    """The room of every cell centre of ``grid``, tested against each footprint inside its bounding box.

    >>> import numpy as np
    >>> from shapely.geometry import box
    >>> from birs_core.mapping.grid import OccupancyGrid
    >>> g = OccupancyGrid("s", "S", 1.0, (0.0, 0.0), np.zeros((2, 4), np.int8), np.zeros((2, 4), bool))
    >>> label_rooms(g, ["a", "b"], ["A", "B"], [box(0, 0, 2, 2), box(2, 0, 4, 2)]).labels.tolist()
    [[0, 0, 1, 1], [0, 0, 1, 1]]
    """
    h, w = grid.shape
    labels = np.full((h, w), -1, dtype=np.int32)
    res = grid.resolution
    for k, poly in enumerate(footprints):  # one vectorised test per room
        x0, y0, x1, y1 = poly.bounds
        ix0 = max(math.floor((x0 - grid.origin[0]) / res), 0)
        ix1 = min(math.ceil((x1 - grid.origin[0]) / res), w)
        iy0 = max(math.floor((y0 - grid.origin[1]) / res), 0)
        iy1 = min(math.ceil((y1 - grid.origin[1]) / res), h)
        if ix0 >= ix1 or iy0 >= iy1:
            continue
        xs = grid.origin[0] + (np.arange(ix0, ix1) + 0.5) * res
        ys = grid.origin[1] + (np.arange(iy0, iy1) + 0.5) * res
        gx, gy = np.meshgrid(xs, ys)
        inside = shapely.contains_xy(poly, gx, gy)
        window = labels[iy0:iy1, ix0:ix1]
        window[inside & (window < 0)] = k
    return RoomMap(labels=labels, space_ids=tuple(space_ids), names=tuple(names))


def storey_rooms(building: Building, grid: OccupancyGrid) -> RoomMap:
    """The :class:`RoomMap` of the spaces on ``grid``'s storey, named by display name."""
    spaces = building.spaces_on(grid.storey)
    return label_rooms(
        grid, [s.global_id for s in spaces], [s.display_name for s in spaces], [s.footprint for s in spaces]
    )


def scanned_rooms(visits: Sequence[RoomVisit], min_stay: float = 0.0) -> list[str]:
    """GlobalIds of the rooms visited for at least ``min_stay [s]`` (an open visit lasts on), once each.

    >>> v = [RoomVisit("A", "Room A", 0.0, 5.0), RoomVisit("B", "Room B", 5.0, 5.5), RoomVisit("A", "Room A", 6.0, None)]
    >>> scanned_rooms(v, min_stay=1.0)
    ['A']
    """
    rooms: dict[str, None] = {}
    for visit in visits:
        stay = (visit.left if visit.left is not None else math.inf) - visit.entered
        if stay >= min_stay:
            rooms[visit.space_id] = None
    return list(rooms)


def scanned_status(
    status: Mapping[str, SpaceStatus], visits: Sequence[RoomVisit], day: dt.date, min_stay: float = 0.0
) -> dict[str, SpaceStatus]:
    """``status`` with ``day`` as the last scan date of every room visited for at least ``min_stay [s]``.

    >>> import datetime as dt
    >>> v = [RoomVisit("A", "Room A", 0.0, 5.0), RoomVisit("B", "Room B", 5.0, 5.5)]
    >>> sorted(scanned_status({}, v, dt.date(2026, 12, 13), min_stay=1.0))
    ['A']
    """
    out = dict(status)
    for space_id in scanned_rooms(visits, min_stay):
        out = with_scan(out, space_id, day)
    return out


@dataclass(frozen=True, slots=True)
class MissionConfig:
    """Parameters of the mission executor."""

    waypoint_tolerance: float = 0.5  # an intermediate waypoint is passed this close [m]
    goal_tolerance: float = 0.25  # the last waypoint is reached this close [m]
    obstacle_range: float = 4.0  # lidar hits farther than this are not marked (Nav2 obstacle_max_range) [m]
    known_margin: float = 0.2  # hits this close to a mapped obstacle are the map's own [m]
    block_margin: float = 0.05  # a leg is blocked by a new obstacle within inscribed radius + this [m]
    snap_radius: float = 1.0  # a start or waypoint in a lethal cell moves to free space this near [m]
    replan_period: float = 1.0  # retry period while blocked [s]
    max_blocked_time: float = 20.0  # blocked this long: the mission fails [s]
    clear_after: float = 2.0  # blocked this long: clear the local layer once per leg and retry [s]
    max_replans: int = 40  # more replans than this: the mission fails
    estop_replan_time: float = 1.0  # an emergency stop held this long marks the obstacle and replans [s]
    backup_time: float = 1.0  # after that, back away for this long [s]
    backup_speed: float = 0.2  # [m/s]
    stuck_time: float = 10.0  # no progress of 0.1 m for this long: replan [s]
    max_deviation: float = 1.0  # farther than this from the path: replan [m]
    lost_std: float = 0.5  # position standard deviation above which the robot stops to re-localise [m]
    min_mode_weight: float = 0.5  # the estimate's mode holding less of the particle weight: lost [-]
    relocalise_angular_vel: float = 0.8  # turn in place at this rate while re-localising [rad/s]
    max_relocalise_time: float = 60.0  # re-localising this long: the mission fails [s]
    settle_time: float = 3.0  # after re-localising, keep turning this long before trusting the estimate [s]
    max_mission_time: float = 1800.0  # [s]
    # the mission's route left not 0.1 m shorter for this long: the mission fails instead of
    # replanning on (time spent re-localising does not count) [s]; None: never (a replan per stuck_time)
    max_no_progress_time: float | None = None

    def __post_init__(self) -> None:
        positive = (
            "waypoint_tolerance",
            "goal_tolerance",
            "obstacle_range",
            "replan_period",
            "max_blocked_time",
            "estop_replan_time",
            "stuck_time",
            "max_deviation",
            "lost_std",
            "max_relocalise_time",
            "max_mission_time",
        )
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ValueError(f"MissionConfig.{name} must be > 0")
        for name in (
            "settle_time",
            "known_margin",
            "block_margin",
            "snap_radius",
            "backup_time",
            "backup_speed",
        ):
            if getattr(self, name) < 0.0:
                raise ValueError(f"MissionConfig.{name} must be >= 0")
        if not 0.0 <= self.min_mode_weight <= 1.0:
            raise ValueError("MissionConfig.min_mode_weight must be in [0, 1]")
        if self.max_replans < 0:
            raise ValueError("MissionConfig.max_replans must be >= 0")
        if self.waypoint_tolerance < self.goal_tolerance:
            raise ValueError("MissionConfig.waypoint_tolerance must be >= goal_tolerance")
        limit = self.max_no_progress_time
        if limit is not None and not (math.isfinite(limit) and limit > 0.0):
            raise ValueError("MissionConfig.max_no_progress_time must be a finite number > 0, or None")


@dataclass(slots=True)
class _Leg:
    """The path being followed and the progress made along it."""

    index: int  # 0-based leg number: waypoint index -> index + 1
    path: npt.NDArray[np.float64]  # (N, 2) [m]
    dense: npt.NDArray[np.float64]  # (M, 2) the path resampled at the grid resolution [m]
    best_remaining: float = math.inf  # closest the robot has been to the leg's end along the path [m]
    progress_time: float = 0.0  # mission clock of the last progress [s]
    segment: int = 0  # the robot's segment along ``path``


@dataclass(slots=True)
class _Counters:
    replans: int = 0
    estops: int = 0
    plans: int = 0
    relocalisations: int = 0
    local_cells: int = 0
    legs_done: list[float] = field(default_factory=list)


class MissionExecutor:
    """Runs one semantic path at a time; see the module docstring.

    ``grid`` is the robot's map of the storey (the BIM's), ``costmap_config`` the inflation that
    built its costmap; local obstacles are inflated the same way when a leg is replanned.
    """

    def __init__(
        self,
        grid: OccupancyGrid,
        costmap_config: CostmapConfig | None = None,
        config: MissionConfig | None = None,
        rpp: RPPConfig | None = None,
        astar: AStarConfig | None = None,
        rooms: RoomMap | None = None,
    ) -> None:
        self.grid = grid
        self.costmap_config = costmap_config or CostmapConfig()
        self.config = config or MissionConfig()
        self.rpp = rpp or RPPConfig(
            inflation_cost_scaling_factor=self.costmap_config.cost_scaling_factor,
            inscribed_radius=self.costmap_config.inscribed_radius,
            goal_tolerance=self.config.goal_tolerance,
        )
        self.astar = astar or AStarConfig()
        self.rooms = rooms
        self.base_cost = inflate(grid, self.costmap_config).cost  # (H, W) uint8
        self.cost = self.base_cost  # base plus the local layer, inflated
        self.local = np.zeros(grid.shape, dtype=np.bool_)  # (H, W): unknown obstacles seen
        known = grid.cells != FREE
        margin = ndimage.distance_transform_edt(~known) * grid.resolution
        self._markable = (grid.cells == FREE) & (margin > self.config.known_margin)  # (H, W)
        self.state = MissionState.IDLE
        self.message = ""
        self.time = 0.0  # mission clock [s]
        self.waypoints = np.zeros((0, 2))
        self.visits: list[RoomVisit] = []
        self.counters = _Counters()
        self._leg: _Leg | None = None
        self._leg_index = 0  # 0-based: waypoint index -> index + 1
        self.legs_before = 0  # legs of the same mission driven before these waypoints (other storeys)
        self._legs_after = 0  # legs of the same mission still to drive after them
        self._blocked_since: float | None = None
        self._last_attempt = -math.inf
        self._estop_since: float | None = None
        self._backup_until = -math.inf
        self._lost_since: float | None = None
        self._found_since: float | None = None
        self._cleared_leg = -1  # the leg whose local layer was last cleared by the recovery
        self._local_dirty = False
        self._least_left = math.inf  # the shortest the route left has been this mission [m]
        self._progress_since = 0.0  # mission clock when it last got 0.1 m shorter [s]

    # -- commands from the supervisor -------------------------------------------------------------

    def start(
        self, waypoints: npt.ArrayLike, now: float = 0.0, *, legs_before: int = 0, legs_after: int = 0
    ) -> None:
        """Begin a mission through ``waypoints`` ``(K, 2) [m]``, K >= 2, the first being the start.

        ``legs_before`` and ``legs_after`` are the legs of the same mission driven on other storeys
        before these waypoints and after them: the status and the messages number the legs of the
        whole mission ("leg 4 of 6"), while the executor drives these.
        """
        wp = np.asarray(waypoints, dtype=np.float64).reshape(-1, 2)
        if wp.shape[0] < 2:
            raise NavigationError(f"a mission needs at least two waypoints, got {wp.shape[0]}")
        if legs_before < 0 or legs_after < 0:
            raise NavigationError(f"legs before and after the waypoints must be >= 0, got {legs_before}, {legs_after}")
        self.waypoints = wp
        self.legs_before, self._legs_after = legs_before, legs_after
        self.time = float(now)
        self.visits = []
        self.counters = _Counters()
        self._leg = None
        self._blocked_since = None
        self._estop_since = None
        self._lost_since = None
        self._found_since = None
        self._backup_until = -math.inf
        self._cleared_leg = -1
        self._leg_index = 0
        self._least_left = math.inf
        self._progress_since = self.time
        self._set(MissionState.PLANNING, f"planning leg {self._leg_number}")

    def stop(self) -> None:
        """Stop where the robot is; the mission cannot be resumed."""
        if self.state not in (MissionState.ARRIVED, MissionState.FAILED):
            self._set(MissionState.STOPPED, "stopped by the supervisor")
        self._close_visit()

    def fail(self, message: str) -> None:
        """End the mission under way as failed with ``message`` (the robot's data cannot be trusted)."""
        if not self.done and self.state != MissionState.IDLE:
            self._fail(message)

    # -- what the executor reports ----------------------------------------------------------------

    @property
    def legs(self) -> int:
        """Number of legs of the current mission."""
        return max(self.waypoints.shape[0] - 1, 0)

    @property
    def mission_legs(self) -> int:
        """Number of legs of the whole mission, across storeys."""
        return self.legs_before + self.legs + self._legs_after

    @property
    def _leg_number(self) -> int:
        """The current leg's number in the whole mission, 1-based."""
        return self.legs_before + self._leg_index + 1

    @property
    def path(self) -> npt.NDArray[np.float64] | None:
        """The path ``(N, 2) [m]`` of the current leg, if any."""
        return None if self._leg is None else self._leg.path

    @property
    def done(self) -> bool:
        """Whether the mission is over (arrived, failed or stopped)."""
        return self.state in (MissionState.ARRIVED, MissionState.FAILED, MissionState.STOPPED)

    def status(self) -> MissionStatus:
        """The current state, leg and room; the legs are counted over the whole mission."""
        leg = 0 if self.state == MissionState.IDLE else self.legs_before + min(self._leg_index + 1, self.legs)
        room = self.visits[-1].name if self.visits and self.visits[-1].left is None else None
        return MissionStatus(self.state, leg, self.mission_legs, room, self.message, self.time)

    # -- sensing ----------------------------------------------------------------------------------

    def observe(self, points: npt.NDArray[np.float64], robot_xy: npt.NDArray[np.float64]) -> int:
        """Mark lidar hits ``(M, 2) [m]`` (map frame, from the estimate) on unknown obstacles.

        Hits farther than ``obstacle_range`` from ``robot_xy`` or near a mapped obstacle are
        ignored. Returns the number of newly marked cells; a new cell on the current leg's
        path makes the leg blocked, and it is replanned at the next step.
        """
        if points.shape[0] == 0 or self.done or self._lost_since is not None:
            return 0
        d = points - robot_xy
        near = points[np.einsum("ij,ij->i", d, d) <= self.config.obstacle_range**2]
        cells = np.floor((near - np.asarray(self.grid.origin)) / self.grid.resolution).astype(np.int64)
        h, w = self.grid.shape
        inside = (cells[:, 0] >= 0) & (cells[:, 0] < w) & (cells[:, 1] >= 0) & (cells[:, 1] < h)
        cells = cells[inside]
        ix, iy = cells[:, 0], cells[:, 1]
        new = self._markable[iy, ix] & ~self.local[iy, ix]
        if not new.any():
            return 0
        ix, iy = ix[new], iy[new]
        self.local[iy, ix] = True
        count = int(np.unique(iy * w + ix).size)
        self.counters.local_cells += count
        self._local_dirty = True
        if self._leg is not None and self.state == MissionState.MOVING:
            centres = (np.column_stack([ix, iy]) + 0.5) * self.grid.resolution + np.asarray(self.grid.origin)
            ahead = self._leg.dense[self._dense_start() :]
            if ahead.shape[0]:
                gap = ahead[:, None, :] - centres[None, :, :]
                reach = self.costmap_config.inscribed_radius + self.config.block_margin
                if bool((np.einsum("ijk,ijk->ij", gap, gap) < reach * reach).any()):
                    self._replan("an unknown obstacle blocks the path")
        return count

    # -- the control step -------------------------------------------------------------------------

    def step(
        self,
        dt: float,
        pose: npt.NDArray[np.float64],
        covariance: npt.NDArray[np.float64],
        speed: float = 0.0,
        emergency_stop: bool = False,
        mode_weight: float = 1.0,
    ) -> Command:
        """Advance the mission clock by ``dt [s]`` and return the next velocity command.

        ``pose`` ``(3,)`` and ``covariance`` ``(3, 3)`` are the localisation's estimate in the map
        frame; ``speed [m/s]`` is the odometry's linear speed; ``emergency_stop`` the depth camera's;
        ``mode_weight`` the share of the particle weight in the estimate's mode (low after a
        kidnapping, while recovery spreads particles over the map).
        """
        self.time += dt
        if self.state in (MissionState.IDLE, MissionState.ARRIVED, MissionState.FAILED, MissionState.STOPPED):
            return Command(0.0, 0.0)
        if self.time > self.config.max_mission_time:
            return self._fail(f"the mission took longer than {self.config.max_mission_time:.0f} s")
        std = math.sqrt(max(float(covariance[0, 0]), float(covariance[1, 1]), 0.0))
        if std > self.config.lost_std or mode_weight < self.config.min_mode_weight:
            return self._relocalise(std, mode_weight)
        self._track_room(pose)
        if self._no_progress(pose):
            limit = self.config.max_no_progress_time
            return self._fail(
                f"no progress for {limit:g} s ({self._least_left:.1f} m of the route left): the robot does not "
                "get closer (held, or driven by something else?)"
            )
        if self._lost_since is not None:
            if self._found_since is None:
                self._found_since = self.time
            if self.time - self._found_since < self.config.settle_time:  # keep turning: make sure
                self._set(MissionState.BLOCKED, "re-localising: checking the estimate")
                return Command(0.0, self.config.relocalise_angular_vel)
            self._lost_since = None
            self._found_since = None
            self.local[:] = False  # start the local layer afresh from the new estimate
            self._local_dirty = True
            self._replan("re-localised")
            if self.done:
                return Command(0.0, 0.0)
        if self.state == MissionState.BLOCKED:
            if self.time - self._last_attempt < self.config.replan_period:
                return Command(0.0, 0.0)
            self.state = MissionState.PLANNING
        if self.state == MissionState.PLANNING:
            self._plan(pose)
            if self._leg is None:
                return Command(0.0, 0.0)
        return self._follow(pose, speed, emergency_stop)

    # -- internals --------------------------------------------------------------------------------

    def _set(self, state: MissionState, message: str) -> None:
        self.state = state
        self.message = message

    def _fail(self, message: str) -> Command:
        self._set(MissionState.FAILED, message)
        self._close_visit()
        return Command(0.0, 0.0)

    def _no_progress(self, pose: npt.NDArray[np.float64]) -> bool:
        """Whether the route left has not got 0.1 m shorter for ``max_no_progress_time``.

        The route left is measured straight from the robot to the next waypoint and on through the
        others, so replanning a leg does not reset it, as it resets the leg's own ``stuck_time``.
        """
        limit = self.config.max_no_progress_time
        if limit is None:
            return False
        ahead = self.waypoints[min(self._leg_index + 1, self.legs) :]
        left = float(np.hypot(*(ahead[0] - pose[:2]))) + float(np.linalg.norm(np.diff(ahead, axis=0), axis=1).sum())
        if left < self._least_left - 0.1:
            self._least_left, self._progress_since = left, self.time
        return self.time - self._progress_since > limit

    def _relocalise(self, std: float, mode_weight: float) -> Command:
        self._progress_since = self.time  # re-localising has its own limit: the time lost does not count
        self._found_since = None
        if self._lost_since is None:
            self._lost_since = self.time
            self.counters.relocalisations += 1
            self.local[:] = False  # marks made from a wrong estimate are not to be trusted
            self._local_dirty = True
            self._leg = None
        if self.time - self._lost_since > self.config.max_relocalise_time:
            return self._fail(f"localisation lost for {self.config.max_relocalise_time:.0f} s")
        self._set(
            MissionState.BLOCKED, f"re-localising (position std {std:.2f} m, mode weight {mode_weight:.2f})"
        )
        return Command(0.0, self.config.relocalise_angular_vel)

    def _replan(self, why: str) -> None:
        self.counters.replans += 1
        if self.counters.replans > self.config.max_replans:
            self._fail(f"gave up after {self.config.max_replans} replans ({why})")
            return
        self._set(MissionState.PLANNING, f"replanning leg {self._leg_number}: {why}")

    def _refresh_cost(self) -> None:
        if not self._local_dirty:
            return
        self._local_dirty = False
        if not self.local.any():
            self.cost = self.base_cost
            return
        cells = np.where(self.local, np.int8(OCCUPIED), self.grid.cells)
        merged = dataclasses.replace(self.grid, cells=cells)  # the glass and doorway layers kept
        self.cost = inflate(merged, self.costmap_config).cost

    def _snap(self, xy: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """``xy`` ``(2,)`` or the centre of the nearest traversable cell within ``snap_radius``."""
        res = self.grid.resolution
        h, w = self.grid.shape
        ix, iy = (int(v) for v in np.floor((xy - np.asarray(self.grid.origin)) / res))
        limit = self.astar.lethal_threshold

        def ok(c: int) -> bool:
            return c < limit and c != NO_INFORMATION

        if 0 <= ix < w and 0 <= iy < h and ok(int(self.cost[iy, ix])):
            return xy
        r = max(int(self.config.snap_radius / res), 1)
        x0, x1, y0, y1 = max(ix - r, 0), min(ix + r + 1, w), max(iy - r, 0), min(iy + r + 1, h)
        if x0 >= x1 or y0 >= y1:
            return xy
        window = self.cost[y0:y1, x0:x1]
        free = (window < min(limit, INSCRIBED_INFLATED_OBSTACLE)) & (window != NO_INFORMATION)
        if not free.any():
            return xy
        wy, wx = np.nonzero(free)
        d2 = (wx + x0 - ix) ** 2 + (wy + y0 - iy) ** 2
        k = int(np.argmin(d2))
        if d2[k] > r * r:
            return xy
        snapped: npt.NDArray[np.float64] = (
            np.array([wx[k] + x0, wy[k] + y0], dtype=np.float64) + 0.5
        ) * res + np.asarray(self.grid.origin)
        return snapped

    def _plan(self, pose: npt.NDArray[np.float64]) -> None:
        self._refresh_cost()
        self._last_attempt = self.time
        goal = self._snap(self.waypoints[self._leg_index + 1])
        start = self._snap(pose[:2].copy())
        self.counters.plans += 1
        try:
            path = plan_world(self.cost, self.grid.resolution, self.grid.origin, start, goal, self.astar)
        except (StartOccupied, GoalOccupied, NoPathFound) as exc:
            if self._blocked_since is None:
                self._blocked_since = self.time
            waited = self.time - self._blocked_since
            if (
                waited >= self.config.clear_after
                and self.local.any()
                and self._cleared_leg != self._leg_index
            ):
                # Nav2's ClearEntireCostmap recovery, once per leg: marks from a wrong estimate go,
                # real obstacles come back with the next scans
                self._cleared_leg = self._leg_index
                self.local[:] = False
                self._local_dirty = True
                self._plan(pose)
                return
            if waited > self.config.max_blocked_time:
                self._fail(f"leg {self._leg_number} of {self.mission_legs} is blocked: {exc}")
            else:
                self._set(MissionState.BLOCKED, f"leg {self._leg_number} of {self.mission_legs} is blocked: {exc}")
            self._leg = None
            return
        self._blocked_since = None
        path = np.vstack([pose[:2], path[1:-1], goal])  # from the robot itself to the exact waypoint
        self._leg = _Leg(
            self._leg_index, path, _resample(path, self.grid.resolution), progress_time=self.time
        )
        self._set(MissionState.MOVING, f"leg {self._leg_number} of {self.mission_legs}")

    def _dense_start(self) -> int:
        leg = self._leg
        if leg is None or leg.path.shape[0] < 2:
            return 0
        done = float(np.linalg.norm(np.diff(leg.path[: leg.segment + 1], axis=0), axis=1).sum())
        return int(done / self.grid.resolution)

    def _follow(self, pose: npt.NDArray[np.float64], speed: float, emergency_stop: bool) -> Command:
        leg = self._leg
        if leg is None:  # defensive: nothing to follow, plan at the next step
            self._set(MissionState.PLANNING, f"planning leg {self._leg_number}")
            return Command(0.0, 0.0)
        last = self._leg_index == self.legs - 1
        goal = self.waypoints[self._leg_index + 1]
        to_goal = math.hypot(float(goal[0] - pose[0]), float(goal[1] - pose[1]))
        to_end = math.hypot(float(leg.path[-1, 0] - pose[0]), float(leg.path[-1, 1] - pose[1]))
        reached = min(to_goal, to_end)
        if last and reached <= self.config.goal_tolerance:
            self._set(MissionState.ARRIVED, f"arrived after {self.legs_before + self.legs} legs")
            self.counters.legs_done.append(self.time)
            self._close_visit()
            return Command(0.0, 0.0)
        if not last and reached <= self.config.waypoint_tolerance:
            self.counters.legs_done.append(self.time)
            self._leg_index += 1
            self._set(MissionState.PLANNING, f"planning leg {self._leg_number}")
            self._plan(pose)
            if self._leg is None:
                return Command(0.0, 0.0)
            leg = self._leg
            last = self._leg_index == self.legs - 1
        # the robot's place on the leg: search forward from the last segment only
        sub = leg.path[leg.segment :]
        proj = project_on_path(sub, pose[:2])
        leg.segment += proj.segment
        remaining = proj.length - proj.arc
        if remaining < leg.best_remaining - 0.1:
            leg.best_remaining = remaining
            leg.progress_time = self.time
        if proj.distance > self.config.max_deviation:
            self._replan(f"{proj.distance:.2f} m off the path")
            return Command(0.0, 0.0)
        if self.time - leg.progress_time > self.config.stuck_time:
            self._replan(f"no progress for {self.config.stuck_time:.0f} s")
            return Command(0.0, 0.0)
        if self.time < self._backup_until:
            return Command(-self.config.backup_speed, 0.0)
        if emergency_stop:
            if self._estop_since is None:
                self._estop_since = self.time
                self.counters.estops += 1
            elif self.time - self._estop_since > self.config.estop_replan_time:
                self._estop_since = None
                self._mark_ahead(pose)
                self._backup_until = self.time + self.config.backup_time
                self._replan("emergency stop: something is right ahead")
                return Command(0.0, 0.0)
        else:
            self._estop_since = None
        cost = self._cost_at(pose)
        return compute_velocity(pose, leg.path[leg.segment :], speed, cost, self.rpp, approach=last)

    def _mark_ahead(self, pose: npt.NDArray[np.float64]) -> None:
        """Mark the spot just ahead of the bumper: the depth camera saw something there."""
        reach = 0.45  # bumper (0.25 m) plus half the camera's stop zone [m]
        c, s = math.cos(pose[2]), math.sin(pose[2])
        offsets = np.linspace(-0.15, 0.15, 5)
        pts = np.column_stack([pose[0] + reach * c - offsets * s, pose[1] + reach * s + offsets * c])
        self.observe(pts, pose[:2])

    def _cost_at(self, pose: npt.NDArray[np.float64]) -> int:
        ix = math.floor((pose[0] - self.grid.origin[0]) / self.grid.resolution)
        iy = math.floor((pose[1] - self.grid.origin[1]) / self.grid.resolution)
        h, w = self.grid.shape
        if 0 <= ix < w and 0 <= iy < h:
            return int(self.cost[iy, ix])
        return INSCRIBED_INFLATED_OBSTACLE

    def _track_room(self, pose: npt.NDArray[np.float64]) -> None:
        if self.rooms is None:
            return
        ix = math.floor((pose[0] - self.grid.origin[0]) / self.grid.resolution)
        iy = math.floor((pose[1] - self.grid.origin[1]) / self.grid.resolution)
        h, w = self.grid.shape
        label = int(self.rooms.labels[iy, ix]) if 0 <= ix < w and 0 <= iy < h else -1
        if label < 0:
            return  # in a doorway or a wall: still in the last room
        current = self.visits[-1] if self.visits and self.visits[-1].left is None else None
        space_id = self.rooms.space_ids[label]
        if current is not None and current.space_id == space_id:
            return
        self._close_visit()
        self.visits.append(RoomVisit(space_id, self.rooms.names[label], self.time, None))

    def _close_visit(self) -> None:
        if self.visits and self.visits[-1].left is None:
            v = self.visits[-1]
            self.visits[-1] = RoomVisit(v.space_id, v.name, v.entered, self.time)


def _resample(path: npt.NDArray[np.float64], spacing: float) -> npt.NDArray[np.float64]:
    """``path`` ``(N, 2)`` as points every ``spacing [m]`` along it ``(M, 2)``, ends included."""
    seg = np.diff(path, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    if cum[-1] <= 0.0:
        return path[:1].copy()
    s = np.append(np.arange(0.0, cum[-1], spacing), cum[-1])
    x = np.interp(s, cum, path[:, 0])
    y = np.interp(s, cum, path[:, 1])
    return np.column_stack([x, y])
