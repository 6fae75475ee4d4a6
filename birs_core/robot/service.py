"""The mission service: one robot's building, missions and control loop, whatever transport carries it.

:class:`MissionService` knows nothing of Zenoh or ROS 2. It coordinates collaborators that each
own one job and its state, as Nav2's ``bt_navigator`` asks its planner, controller and waypoint
follower (docs/protocol.md, "Threads and timing"):

- ``robot/commands.py``: the commands checked at the door (room names, poses) and queued;
- ``robot/planning.py``: goals planned from where the robot stands, the paths offered (plan book);
- ``robot/rounds.py``: scan rounds ordered from where the robot stands, driven leg by leg;
- ``robot/lift_ride.py``: a mission's storey legs and the wait at a lift or ramp between them;
- ``robot/site_keeper.py``: the site status and weights, their files, the scan dates, the save retry;
- ``robot/recorder.py``: the mission record under way, closed into the missions file;
- ``robot/publications.py``: the pose, scan, status, path and event messages, their sinks and rates;
- ``robot/pacing.py``: when the control loop runs its next cycle (:data:`~birs_core.robot.pacing.MAX_LEAD`).

Each cycle the loop reads a :class:`~birs_core.navigation.drive.Drive` (the simulated Jackal, or a
ROS 2 robot, from ``robot/drives.py``), lets the :class:`~birs_core.navigation.navigator.Navigator`
compute a command and sends it to the drive: ``Navigator.cycle(drive)``, the same cycle
:func:`~birs_core.navigation.simulation.run_mission` (``birs simulate``, the benchmarks) steps.
What it has to say goes out as ``protocol.messages`` documents to the :class:`Sink` objects
attached: the Zenoh node (``robot/node.py``) puts them on their keys, the ROS 2 graph
(``robot/ros2_graph.py``) republishes the pose and the path as ROS messages.

Threads. The control loop is one thread and owns the drive, the navigator and the mission under
way. The transports' threads call the command methods, which only check the command at the door
and queue it; the loop takes the queue at the start of every cycle and applies the commands in
arrival order (:meth:`MissionService._apply`): a goal is planned there, so a stop sent just after
a goal always wins, a goal or round a later motion command of the same cycle replaces is
acknowledged unplanned, and of the pose estimates of one cycle only the last is set. A failure
while applying a command or stepping a cycle is an error event naming the command (a cycle's
failure fails the mission under way, announced); it never stops the loop. Site edits and weights
are saved, then swapped whole under the keeper's lock; queries read the current swap without
waiting for the loop.

A mission starts in exactly one place, :meth:`MissionService._start_mission` (a goal, or a round's
leg; a mission across storeys drives its first storey leg), and ends in exactly one place,
:meth:`MissionService._end_mission` (once per mission, with its final state: arrived, failed or
stopped; a leg with storeys left begins the wait at the lift instead, a round's leg drives on to
the next room, and the scan dates are written). A goal that replaces a mission under way ends it
without an end state: its record closes as replaced. A new command kind is a new record in
``robot/commands.py`` and a branch of ``_apply``; ``cli/route.py`` plans with :func:`weigh_site`
and :func:`plan_goal`, as the planner here does.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import math
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Unpack

import numpy as np

from birs_core.bim.load import load_building
from birs_core.bim.model import Building, Space
from birs_core.bim.site_file import default_site_path
from birs_core.errors import BirsError
from birs_core.mapping.drivable import cached_drivable_building
from birs_core.mapping.grid import OccupancyGrid
from birs_core.mapping.rasterize import rasterize_building
from birs_core.navigation.as_built import WorldMaker, world_maker
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.free_floor import move_onto_floor
from birs_core.navigation.mission import MissionState, RoomMap, scanned_rooms
from birs_core.navigation.navigator import Navigator, StepResult
from birs_core.navigation.simulation import SimulatedRobot
from birs_core.navigation.world import make_world
from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from birs_core.protocol.documents import PlanJson
from birs_core.robot import commands as cmd
from birs_core.robot.commands import MAX_NAME
from birs_core.robot.config import RobotConfig
from birs_core.robot.drives import DriveSite, open_drive, start_pose, start_space
from birs_core.robot.errors import CommandError, RobotConfigError, RobotError
from birs_core.robot.kernels import warm_kernels
from birs_core.robot.lift import exit_pose, lift_message
from birs_core.robot.lift_ride import LiftRide
from birs_core.robot.mission_bag import ReadingsTap
from birs_core.robot.mission_compare import Comparer
from birs_core.robot.mission_record import Outcome, missions_path
from birs_core.robot.mission_run import RoundProgress
from birs_core.robot.pacing import Pacer
from birs_core.robot.planning import Goal, GoalPlanner
from birs_core.robot.point_goals import room_holding
from birs_core.robot.publications import (
    MAX_MESSAGE,
    EventAbout,
    Publisher,
    Sink,
    event_message,
    goal_warning,
    initial_pose_message,
    mission_plan_document,
    path_message,
    status_message,
)
from birs_core.robot.recorder import Recorder
from birs_core.robot.replies import building_reply, map_reply
from birs_core.robot.rounds import leg_goal, order_round, round_ack
from birs_core.robot.site_keeper import (
    SAVE_RETRY,
    SiteKeeper,
    check_writable,
    saved_weights,
    weights_path_beside,
)
from birs_core.robot.storey_map import StoreyMap, current_space, storey_map
from birs_core.robot.transit import crossed_rooms
from birs_core.topology.planner import PlannerConfig
from birs_core.topology.site_plan import SiteWeights, plan_goal, weigh_site
from birs_core.topology.tours import tour_to_json

__all__ = [
    "MAX_MESSAGE",
    "MAX_NAME",
    "SAVE_RETRY",
    "MissionService",
    "Sink",
    "SiteWeights",
    "plan_goal",
    "saved_weights",
    "weigh_site",
    "weights_path_beside",
]

ERROR_REPEAT = 1.0  # the same control-loop error is published at most this often [s]

_ENDS = {MissionState.ARRIVED: "arrived", MissionState.FAILED: "failed", MissionState.STOPPED: "stopped"}


class MissionService:
    """One robot: the building, its maps, a drive and the loop that drives it. See the module docstring.

    ``clock`` paces the loop in wall-clock time; ``today`` dates the scan ages.
    """

    def __init__(
        self,
        config: RobotConfig,
        *,
        clock: Callable[[], float] = time.monotonic,
        today: Callable[[], dt.date] = dt.date.today,
    ) -> None:
        self.config = config
        self.robot_id = config.robot_id
        self._clock = clock
        self._today = today
        model = config.model
        if model is None:
            from birs_core.bim.sample_path import default_sample_path

            model = default_sample_path()
        self.model_path = Path(model)
        self.site_path = config.site or default_site_path(self.model_path)
        check_writable(self.site_path, "site file")  # now, not when the first mission ends
        # plan only through the doors and passages the robot can drive on the map (mapping.drivable)
        self.building: Building = cached_drivable_building(self.model_path, load_building(self.model_path)).building
        self._room_names = cmd.RoomNames(self.building)
        self._footprints = {s.global_id: s.footprint for s in self.building.spaces}
        self.weights_path = config.weights or weights_path_beside(self.site_path)
        self._keeper = SiteKeeper(
            self.building, self.site_path, self.weights_path, weights_given=config.weights is not None,
            today=today, clock=clock, record_scans=config.record_scans, announce=self.event,
            resolve=self._room_names.resolve,
        )  # fmt: skip
        self.grids: dict[str, OccupancyGrid] = rasterize_building(self.building)
        if not self.grids:
            raise RobotError(f"{self.model_path}: no storey has anything to map")
        start = start_space(self.building, self.grids, config.start_room, self.model_path)
        assert start.storey is not None
        self._drive_on(storey_map(self.building, self.grids, start.storey))
        self._maps = {gid: map_reply(g) for gid, g in self.grids.items()}
        self._pacer = Pacer(clock, config.max_lag)
        self._inbox = cmd.Inbox(self._pacer.wake)
        self._thread: threading.Thread | None = None
        self._eager = False  # a motion command was applied this cycle: run the next one at once (simulated clock)
        rng = np.random.default_rng(config.seed)  # the drive spawns its streams first, then the navigator
        pose = start_pose(start)
        site = DriveSite(
            config, self.grid, pose, rng, self._pacer.wake, announce=self.event, world_of=self._world_of()
        )
        opened = open_drive(config.drive, site)
        self._drive, self.pace, self._close_drive = opened.drive, opened.pace, opened.close
        self._refusal = opened.refusal  # a drive that would not obey a mission says why (ROS 2: /cmd_vel)
        self._stepped = opened.stepped
        self._tap = ReadingsTap(self._drive)  # the readings of each cycle, for the mission's bag
        self._nav = Navigator(
            self.grid, pose, rng, rooms=self.rooms, config=opened.navigation, odometry=opened.odometry
        )
        self._pub = Publisher(config, self.pace.period, clock, np.asarray(pose, dtype=np.float64))
        self._estimate: tuple[float, float, float] = tuple(float(v) for v in self._nav.estimate)  # type: ignore[assignment]
        self._room = self._nav.room_at(self._nav.estimate[:2])
        self._goal: Goal | None = None
        self._path_due = False
        self._crossed: frozenset[int] = frozenset()  # the mission's rooms driven door to door
        self._plan_document: PlanJson | None = None  # its plan as its path messages carry it
        self._path_after = 0  # the path message waits for this cycle (a mission's first: its A* legs cost ms)
        self._last_state = MissionState.IDLE
        self._replans = 0
        self._cycles = 0
        self._last_error: tuple[str, float] = ("", -math.inf)  # the last control-loop error, when
        self._ride = LiftRide()  # missions across storeys (robot/lift.py)
        # issue 13: the plans offered by plan_id, the mission under way (its record), a scan round
        self._planner = GoalPlanner(lambda: self._keeper.site, today, self._footprints)
        # issue 23: each mission's scans compared with the model once its bag is closed, off the loop
        self._comparer = Comparer(self.building, missions_path(self.site_path), self.event)
        self._recorder = Recorder(
            self.robot_id, missions_path(self.site_path), self.event, config.bag,
            {s.global_id: s.name for s in self.building.storeys}, kept=self._comparer.submit,
        )  # fmt: skip
        self._round: RoundProgress | None = None
        self._round_end: str | None = None  # how the last round ended, said by the status until the next mission

    def _world_of(self) -> WorldMaker:
        """The simulated world: the model's, or the building as built (``--as-built``; checked against the model)."""
        if self.config.as_built is None:
            return make_world
        try:
            return world_maker(self.building, self.config.as_built)
        except NavigationError as exc:
            raise RobotConfigError(f"--as-built: {exc}") from None

    # -- where the robot is -----------------------------------------------------------------------

    def _drive_on(self, here: StoreyMap) -> None:
        """The storey the robot drives from now on (at the start, and after a lift ride)."""
        self._here = here
        self.storey: str = here.storey  # GlobalId
        self.grid: OccupancyGrid = here.grid  # its map
        self.rooms: RoomMap = here.rooms  # its rooms, labelled on the map

    @property
    def time(self) -> float:
        """The drive's clock at the last cycle [s]."""
        return self._nav.time

    def _room_name(self) -> str | None:
        return None if self._room < 0 else self.rooms.names[self._room]

    def _current_space(self) -> Space:
        """The room the estimate is in, else the nearest room it can reach (stopped in a doorway)."""
        return current_space(self.building, self._here, self._room, self._estimate)

    # -- lifecycle --------------------------------------------------------------------------------

    def attach(self, sink: Sink) -> None:
        """Send every publication to ``sink`` from now on (before :meth:`start`)."""
        self._pub.attach(sink)

    def warm_up(self, progress: Callable[[str], None] | None = None) -> float:
        """Compile, or load from numba's cache, the kernels of planning and driving now, not on the
        first query (:mod:`birs_core.robot.kernels`); the seconds it took. Before :meth:`start`.
        ``progress`` is told each kernel before it is compiled."""
        assert self._thread is None, "warm up before the loop starts: the navigator is the loop's"
        try:
            start = self._current_space()
        except CommandError:  # the robot is in no room it can leave: the first query says so anyway
            return 0.0
        return warm_kernels(self._keeper.site, start, self._here.spaces, self._nav, self._today(), progress)

    def start(self) -> None:
        """Start the control loop in a background thread."""
        self._thread = threading.Thread(target=self._loop, name=f"birs-robot-{self.robot_id}", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop the loop and the robot, close the drive, write what the site file lacks, publish a last status.

        Every change of the site status is saved when it is made (``robot/site_keeper.py``), so
        the site file is written here only for the scan dates a failed write left in memory: a
        robot stopped with nothing changed leaves the user's model folder as it was (no new file
        beside the model, an existing one untouched).
        """
        self._pacer.stop()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        self._drive.stop()
        self._close_run(Outcome.INTERRUPTED, "the robot shut down during the mission")
        self._close_drive()
        if self._goal is not None and not self._nav.executor.done:
            self._nav.stop()  # shutting down mid-mission ends it as a stop does: announced, rooms dated
            self._last_state = MissionState.STOPPED
            self._end_mission(MissionState.STOPPED)
        self._recorder.flush()  # the last mission's bag closed and its record kept
        self._comparer.close()  # and its scans compared with the model
        self._keeper.flush()
        self._publish_status(force=True)
        self._pub.detach_all()

    # -- the control loop (its own thread) --------------------------------------------------------

    def _loop(self) -> None:
        """One cycle per ``pace.period`` of wall-clock time, or sooner when woken (``robot/pacing.py``)."""
        self._pacer.run(self.pace, self._paced_cycle, lambda: self._cycles)

    def _paced_cycle(self) -> bool:
        """One cycle of the loop, never raising; whether it applied a motion command (run the next now)."""
        try:
            self.cycle()
        except Exception as exc:  # the process must outlive any bug in one cycle
            self._cycle_failed(exc)
        eager, self._eager = self._eager, False
        return eager

    def cycle(self) -> StepResult:
        """One control cycle: apply the queued commands, read the drive, command it, publish."""
        self._apply()
        self._lift_tick()
        result = self._nav.cycle(self._tap)
        self._stepped(result)
        self._recorder.sample(self._tap.last, result, self._nav.executor.visits, self.storey)
        self._cycles += 1
        self._publish_step(result)
        self._keeper.retry_save(self._room_name())
        return result

    def _cycle_failed(self, exc: Exception) -> None:
        """A cycle raised: stop the drive, fail the mission under way, say so naming its goal."""
        self._drive.stop()
        goal = self._goal
        under_way = goal is not None and not self._nav.executor.done
        text = f"control loop: {type(exc).__name__}: {exc}"
        if under_way:
            assert goal is not None
            text += f"; the mission to {goal.destination} is failed"
            self._nav.fail(text)
        now = self._clock()
        if under_way or text != self._last_error[0] or now - self._last_error[1] >= ERROR_REPEAT:
            self._last_error = (text, now)
            self._event(
                "error",
                text,
                command_id=None if goal is None else goal.command_id,
                command=None if goal is None else "goal",
            )
        with contextlib.suppress(Exception):  # the status is published again at the next cycle
            self._publish_status()

    def _apply(self) -> None:
        """Apply the queued commands in arrival order, each failure an error event naming its command."""
        commands = self._inbox.take()
        last_motion = cmd.last_of(commands, cmd.MOTION)
        last_pose = cmd.last_of(commands, cmd.InitialPose)
        self._eager = last_motion >= 0
        for i, command in enumerate(commands):
            name = cmd.COMMAND_NAMES[type(command)]
            try:
                if isinstance(command, cmd.Stop):
                    self._lift_cancel()
                    self._nav.stop()
                    self._drive.stop()
                    self._event("ack", "stopped", command_id=command.command_id, command="stop")
                elif isinstance(command, cmd.InitialPose) and i < last_pose:  # one filter restart a cycle
                    self._event("ack", "pose estimate replaced by a later one before it was set",
                                command_id=command.command_id, command=name)  # fmt: skip
                elif isinstance(command, cmd.InitialPose):
                    self._nav.set_pose(command.pose, command.std)
                    self._event("ack", "pose estimate set", command_id=command.command_id, command=name)
                    self._pub.publish("initialpose", initial_pose_message(command.pose, command.std, command.command_id))
                elif isinstance(command, cmd.LiftDone):
                    self._lift_done(command.command_id)
                elif isinstance(command, cmd.TourRequest) and i < last_motion:
                    self._event("ack", "scan round: replaced by a later command before it started",
                                command_id=command.command_id, command=name)  # fmt: skip
                elif isinstance(command, cmd.TourRequest):
                    self._start_round(command)
                elif i < last_motion:  # a later goal or stop of this cycle replaces it: not planned
                    self._event(
                        "ack",
                        f"going to {command.goal.display_name}: replaced by a later command before it started",
                        command_id=command.command_id,
                        command=name,
                        room=command.goal.display_name,
                    )
                else:
                    self._begin_goal(self._plan(command))
            except CommandError as exc:
                self._event("error", str(exc), command_id=command.command_id, command=name, field=exc.field)
            except BirsError as exc:
                self._event("error", str(exc), command_id=command.command_id, command=name)
            except Exception as exc:  # a bug applying one command: the loop and the mission carry on
                self._event("error", f"{name}: {type(exc).__name__}: {exc}", command_id=command.command_id,
                            command=name)  # fmt: skip

    def _plan(self, request: cmd.GoalRequest) -> Goal:
        """The path of a goal from where the robot is now (loop thread); CommandError naming the field."""
        self._check_drive()
        start = request.start if request.start is not None else self._current_space()
        return self._planner.plan(request, start, self.storey)

    def _check_drive(self) -> None:
        """Refuse a mission the drive would not obey (nobody takes its commands): CommandError saying why."""
        why = self._refusal()
        if why:
            raise CommandError(why)

    # -- missions: their one start and one end (loop thread) --------------------------------------

    def _begin_goal(self, goal: Goal) -> None:
        """A goal begins: the mission before it is recorded as replaced, this one opens."""
        self._close_run(Outcome.REPLACED, "replaced by a new mission")
        self._round, self._round_end = None, None
        self._recorder.open_goal(goal, self._keeper.site.graph, self.time)
        self._start_mission(goal)

    def _start_round(self, command: cmd.TourRequest) -> None:
        """A scan round begins: ordered from where the robot is, opened as one mission, driven leg by leg."""
        self._check_drive()
        site = self._keeper.site
        tour = order_round(  # a refusal leaves the mission under way as it is
            site, command.command, self._current_space(), self._here, self._today(), self._room_names.resolve
        )
        self._close_run(Outcome.REPLACED, "replaced by a new mission")
        self._recorder.open_round(tour, site.graph, command.command_id, command.requested_by, self.time)
        self._round, self._round_end = RoundProgress(tour), None
        self._event("ack", round_ack(tour), command_id=command.command_id, command="tour")
        self._start_leg()

    def _start_leg(self) -> None:
        """Drive the round's leg under way, as one mission of the executor."""
        progress, run = self._round, self._recorder.run
        assert progress is not None and run is not None
        goal = leg_goal(progress, run.command_id, run.requested_by)
        run.paths.append(goal.plan.best)
        self._start_mission(goal)

    def _start_mission(self, goal: Goal) -> None:
        """The one place a mission starts: a new goal replaces the mission under way."""
        replaced = self._goal is not None and (not self._nav.executor.done or self._ride.wait is not None)
        crossed = crossed_rooms(goal.plan.best, self._footprints)  # driven door to door
        self._crossed, self._plan_document = crossed, None  # the path message's, made when first sent
        leg, before, after = self._ride.begin(goal.plan.best, crossed)  # the first storey leg; the others wait
        self._nav.start(leg.waypoints, legs_before=before, legs_after=after)
        # the new mission's own state from here: one that arrives in its first cycle (a room's centre
        # where the robot already stands) is an end even though the mission before it arrived too
        self._last_state = self._nav.executor.state
        self._goal = goal
        self._path_due = True
        self._path_after = self._cycles + 1  # the cycle after this one's: its motion's pose goes out first
        self._replans = 0
        self._pub.mission_started(replaced=replaced)
        best = goal.plan.best
        via = " → ".join(r.display_name for r in best.rooms)
        self._event(
            "ack",
            f"going to {goal.destination} via {via}" + (" (replaces the previous goal)" if replaced else ""),
            command_id=goal.command_id,
            command="goal",
            room=goal.destination,
        )
        if best.warning.active:
            self._event("hazard_warning", best.warning.message, command_id=goal.command_id, command="goal")

    def _end_mission(self, state: MissionState) -> None:
        """The one place a mission ends (once per mission): announce it, date the rooms scanned."""
        goal_id = None if self._goal is None else self._goal.command_id
        if state == MissionState.ARRIVED and self._lift_begin(goal_id):
            return  # at a lift or ramp: the mission goes on on the next storey
        self._path_due = False  # an ended mission's path is not sent after its end (ROS 2 clears /birs/path)
        scanned = self._scanned_now()
        message = self._nav.executor.message
        progress = self._round
        if progress is not None and (state != MissionState.ARRIVED or progress.last()):
            message = progress.summary(Outcome(_ENDS[state]), self._recorder.elapsed(self.time), message)
            self._round_end = message  # the status says it until the next mission
        self._event(_ENDS[state], message, command_id=goal_id, room=self._room_name())
        self._keeper.record_scans(goal_id, scanned, self._room_name())
        progress, run = self._round, self._recorder.run
        if progress is not None and run is not None and state == MissionState.ARRIVED and not progress.last():
            run.end_leg(self._nav.executor.visits, self.time)  # a round drives on to its next room
            progress.leg += 1
            self._start_leg()
            return
        self._close_run(Outcome(_ENDS[state]), self._nav.executor.message)

    def _scanned_now(self) -> list[str]:
        """The rooms the mission under way stayed in long enough to scan (GlobalIds); a round keeps them."""
        scanned = scanned_rooms(self._nav.executor.visits, self.config.scan_min_stay)
        if self._round is not None:
            self._round.scanned.update(scanned)
        return scanned

    def _close_run(self, outcome: Outcome, message: str) -> None:
        """Record the mission under way, if any, with ``outcome`` (loop thread, or ``close`` after it).

        A round ended by another mission or by the shutdown says here what it scanned and what not;
        one that arrived, stopped or failed has said it in its last event.
        """
        progress, self._round = self._round, None
        said = ""
        if progress is not None and outcome in (Outcome.REPLACED, Outcome.INTERRUPTED):
            said = f" ({progress.summary(outcome, self._recorder.elapsed(self.time), message)})"
        self._recorder.close(self._nav.executor.visits, outcome, message, said)

    # -- missions across storeys (loop thread; robot/lift.py, robot/lift_ride.py) ------------------

    def _lift_begin(self, goal_id: msg.CommandId | None) -> bool:
        """At the end of a leg: wait for the lift or ramp to the next one, if there is one."""
        if not self._ride.legs_left:
            return False
        # this storey's rooms; the navigator is replaced next
        self._keeper.record_scans(goal_id, self._scanned_now(), self._room_name())
        change = self._ride.wait_at(self.time, self._estimate[2], float(self._nav.odometry[2]))
        self._event("waiting_lift", lift_message(change), command_id=goal_id, room=self._room_name())
        self._publish_status(force=True)
        return True

    def _lift_tick(self) -> None:
        """The simulation's own lift: with ``lift_delay``, the ride happens when no one answers."""
        wait = self._ride.wait
        if wait is not None and isinstance(self._drive, SimulatedRobot) and wait.due(self.time, self.config.lift_delay):
            self._lift_done(None)

    def _lift_done(self, command_id: msg.CommandId | None) -> None:
        """The robot is on the next storey: its map, rooms and AMCL (at the lift exit), then the next leg."""
        wait = self._ride.wait
        if wait is None:
            self._event(
                "error", "the robot is not waiting at a lift", command_id=command_id, command="lift_done"
            )
            return
        leg = self._ride.next_leg()
        goal_id = None if self._goal is None else self._goal.command_id
        if leg.storey is None or leg.storey not in self.grids:
            self._ride.cancel()
            self._event(
                "failed", f"no map of {wait.change.to_storey_name}, where the lift leads", command_id=goal_id
            )
            return
        here = storey_map(self.building, self.grids, leg.storey)
        odometry = self._nav.odometry  # a lift moves the robot behind the odometry's back: it runs on
        pose, moved = self._exit_onto_floor(here.grid, exit_pose(wait, float(odometry[2])))
        if isinstance(self._drive, SimulatedRobot):
            self._drive.change_storey(here.grid, pose)
        rng = np.random.default_rng([self.config.seed, self._ride.arrive()])
        clock = self._nav.time
        self._nav = Navigator(here.grid, pose, rng, rooms=here.rooms, config=self._nav.config, odometry=odometry)
        self._nav.time = clock  # the drive's clock runs on; the new filter reads it at its first cycle
        self._drive_on(here)
        self._estimate = pose
        self._room = self._nav.room_at(np.asarray(pose[:2]))
        self._last_state = MissionState.IDLE
        before, after = self._ride.numbering()
        self._nav.start(leg.waypoints, legs_before=before, legs_after=after)
        self._path_due = True
        self._event(
            "storey_changed",
            f"on {wait.change.to_storey_name} by {wait.change.kind} {wait.change.vertical_name}"
            + ("" if command_id is not None or self.config.lift_delay is None else " (simulated lift)")
            + ("" if moved is None else f"; the lift exit {moved}"),
            command_id=goal_id if command_id is None else command_id,
            command=None if command_id is None else "lift_done",
            room=self._room_name(),
        )
        # after the event: the new map first
        self._pub.publish("initialpose", initial_pose_message(pose, self._nav.config.initial_std))

    def _exit_onto_floor(
        self, grid: OccupancyGrid, pose: tuple[float, float, float]
    ) -> tuple[tuple[float, float, float], str | None]:
        """The lift exit moved onto the drivable floor of the storey reached, and why when it moved.

        The exit is the landing door's centre, within the robot's radius of the shaft walls: the
        next leg starts at the nearest free floor instead, on the landing's side (the shaft is
        occupied on every storey it serves), as the mission moves its waypoints.
        """
        xy, moved = move_onto_floor(
            grid, pose, self.config.simulation.jackal, self._nav.config.mission.snap_radius
        )
        return (xy[0], xy[1], pose[2]), moved

    def _lift_cancel(self) -> None:
        """A stop while waiting at a lift ends the mission there."""
        if self._ride.cancel() is None:
            return
        goal_id = None if self._goal is None else self._goal.command_id
        self._event("stopped", "stopped while waiting at a lift", command_id=goal_id, room=self._room_name())

    # -- publications -----------------------------------------------------------------------------

    def _publish_step(self, result: StepResult) -> None:
        """Publish what a cycle produced, and act on a change of the mission's state."""
        self._estimate = (float(result.estimate[0]), float(result.estimate[1]), float(result.estimate[2]))
        self._room = self._nav.room_at(result.estimate[:2])
        executor = self._nav.executor
        state = executor.state
        changed = state != self._last_state
        self._pub.step(result, self._room_name(), self.storey, changed=changed, cycle=self._cycles)
        if result.emergency_stop:
            self._event(
                "emergency_stop",
                "something is close in front of the robot (its depth camera's stop zone): it waits and goes "
                "on by itself once the way is clear",
                room=self._room_name(),
            )
        replans = executor.counters.replans
        if replans > self._replans and self._goal is not None:
            self._replans = replans
            self._event("replanned", executor.message, room=self._room_name())
            self._path_due = True
        if changed:
            before, self._last_state = self._last_state, state
            if state == MissionState.BLOCKED:
                goal_id = None if self._goal is None else self._goal.command_id
                self._event("blocked", executor.message, command_id=goal_id, room=self._room_name())
            elif state in _ENDS and before != state:
                self._end_mission(state)
        self._publish_status()
        if self._path_due and self._goal is not None and self._cycles > self._path_after:
            self._path_due = False
            if self._plan_document is None:
                self._plan_document = mission_plan_document(self._goal, self._footprints, self._crossed)
            self._pub.publish("path", path_message(self.time, self._goal, self._nav, self._round, self._plan_document))

    def _publish_status(self, *, force: bool = False) -> None:
        status = self._nav.status()
        goal = self._goal
        key = (status.state, status.leg, status.legs, self._room, None if goal is None else id(goal),
               goal_warning(goal), self.storey, self._ride.wait)  # fmt: skip
        if not self._pub.status_due(key, force=force):
            return
        storey_name = next((s.name for s in self.building.storeys if s.global_id == self.storey), "")
        message = status_message(
            self.time, status, room=self._room_name(), goal=goal, storey=self.storey, storey_name=storey_name,
            lift=self._ride.wait, round_progress=self._round, round_end=self._round_end,
        )  # fmt: skip
        self._pub.publish("status", message)

    def _event(self, kind: str, message: str, **about: Unpack[EventAbout]) -> None:
        event = event_message(self.time, kind, message, **about)
        self._recorder.add_event(event)
        self._pub.publish("events", event)

    event = _event  # publish one event (``birs/<id>/events``) from any thread: the transports' and the drive's

    # -- commands (the transports' threads): checked here, applied by the loop --------------------

    def goal(self, command: msg.GoalCommand) -> None:
        """Check ``command``'s rooms and weights; the loop plans it and starts the mission at its next cycle."""
        self._inbox.put(cmd.goal_request(command, self._room_names.resolve, self.storey))

    def goal_at(self, x: float, y: float, command_id: msg.CommandId | None = None, requested_by: str = "") -> None:
        """A goal given as a point of the robot's storey (RViz's 2D Goal Pose): the room holding it, as ``cmd/goal``."""
        room = room_holding(self._here, x, y)
        command: msg.GoalCommand = {"v": msg.VERSION, "to": room.global_id, "requested_by": requested_by}
        if command_id is not None:
            command["id"] = command_id
        self.goal(command)

    def stop(self, command: msg.StopCommand) -> None:
        """Stop at the next cycle."""
        self._inbox.put(cmd.Stop(command.get("id")))

    def initial_pose(self, command: msg.InitialPoseCommand) -> None:
        """Restart the localisation around the pose given, at the next cycle."""
        pose, std = cmd.check_pose(command, self.grid, self.config.simulation.initial_std)
        self._inbox.put(cmd.InitialPose(pose, std, command.get("id")))

    def lift_done(self, command: msg.LiftDoneCommand) -> None:
        """The supervisor has taken the robot to the storey it waits for: drive on there, next cycle."""
        self._inbox.put(cmd.LiftDone(command.get("id")))

    def tour(self, command: msg.TourCommand) -> None:
        """Check a scan round's rooms; the loop orders it from where the robot stands and drives it.

        Ordered on the loop, as a goal is planned there: a flood of rounds orders at most one a
        cycle (the last), and the transport's thread never spends a round's SBTs per command.
        """
        if "rooms" in command:
            cmd.round_rooms(command["rooms"], self._room_names.resolve, self.storey)
        self._inbox.put(cmd.TourRequest(command, command.get("id"), command.get("requested_by", "")))

    def set_weights(self, command: msg.WeightsCommand) -> None:
        """Replace the weights; acknowledged once in force (``robot/site_keeper.py``)."""
        self._keeper.set_weights(command)

    def set_weights_many(self, commands: Sequence[msg.WeightsCommand]) -> None:
        """Weights commands taken together (a burst): the last valid one is put in force."""
        self._keeper.set_weights_many(commands)

    def set_site(self, command: msg.SiteCommand) -> None:
        """Edit one room's site status: saved to the site file, then planned with, then acknowledged."""
        self._keeper.set_site(command)

    def set_site_many(self, commands: Sequence[msg.SiteCommand]) -> None:
        """Site edits taken together (a burst), in order: saved once and planned with once."""
        self._keeper.set_site_many(commands)

    # -- queries (the transports' threads) --------------------------------------------------------

    def map_reply(self, chunk: str) -> msg.MapReply:
        """The map of one storey, by its key chunk (``keys.storey_key``)."""
        reply = self._maps.get(keys.storey_id(chunk))
        if reply is None:
            known = ", ".join(keys.storey_key(g) for g in self._maps)
            raise CommandError(f"no map of storey {chunk!r} (maps: {known})", "storey")
        return reply

    def weights_reply(self) -> msg.WeightsReply:
        """The weights in force."""
        return {"v": msg.VERSION, "weights": msg.weights_json(self._keeper.site.weights_config)}

    def plan_reply(self, request: msg.PlanQuery) -> msg.PlanReply:
        """The plan ``birs/<id>/plan`` answers: the best path and its alternatives, not driven."""
        start = self._room_names.resolve(request["from"], "from") if "from" in request else self._current_space()
        goal = self._room_names.resolve(request["to"], "to")
        own = msg.weights_config(request["weights"]) if "weights" in request else None
        alternatives = request.get("alternatives", PlannerConfig().alternatives)
        return self._planner.reply(start, goal, alternatives=alternatives, weights=own)

    def tour_reply(self, request: msg.TourQuery) -> msg.TourReply:
        """The round ``birs/<id>/tour`` answers: ordered from where the robot stands, not driven."""
        tour = order_round(
            self._keeper.site, request, self._current_space(), self._here, self._today(), self._room_names.resolve
        )
        return {"v": msg.VERSION, **tour_to_json(tour)}

    def missions_reply(self, request: msg.MissionsQuery | None) -> msg.MissionsReply:
        """The newest mission records (``birs/<id>/missions``), oldest first."""
        return self._recorder.reply(request)

    def deviations_reply(self, request: msg.DeviationsQuery | None) -> msg.DeviationsReply:
        """A mission's comparison with the model (``birs/<id>/deviations``): the last compared by default."""
        return self._comparer.reply(request)

    def building_reply(self) -> msg.BuildingReply:
        """The building as ``birs/<id>/building`` answers it, with the site status and weights in force."""
        return building_reply(self.robot_id, self.building, self._keeper.site)
