"""The mission record under way: opened when a goal or a round begins, closed once into the missions file.

The service opens a :class:`~birs_core.robot.mission_run.MissionRun` here when a mission begins
(:meth:`Recorder.open_goal`, :meth:`Recorder.open_round`), hands it every event published
meanwhile, and closes it once at the mission's end: arrived, failed, stopped, replaced by a new
mission or interrupted by the robot shutting down (:meth:`Recorder.close`). The record is one
line appended to ``<model>.missions.jsonl`` beside the site file (``robot/mission_record.py``);
a line that cannot be written is one error event, and the robot drives on. Each mission has an
id, and what the robot sensed during it goes to its ROS 2 bag (``robot/mission_bag.py``), one
sample a control cycle (:meth:`Recorder.sample`). A mission with a bag is kept by the bag's
thread once the bag is closed, in the order the missions ended: closing a bag takes tens of
milliseconds the control loop must not wait for.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import threading
from collections.abc import Callable, Sequence
from pathlib import Path

from birs_core.navigation.drive import Readings
from birs_core.navigation.mission import RoomVisit
from birs_core.navigation.navigator import StepResult
from birs_core.protocol import messages as msg
from birs_core.robot.mission_bag import BagConfig, MissionBag, bags_folder, new_mission_id
from birs_core.robot.mission_record import (
    BagRef,
    MissionKind,
    MissionRecord,
    MissionRecordError,
    Outcome,
    RoomRef,
    append_mission,
    encode_record,
    read_missions,
)
from birs_core.robot.mission_run import MissionRun
from birs_core.robot.planning import Goal
from birs_core.robot.publications import Announce
from birs_core.topology.hypergraph import Hypergraph
from birs_core.topology.tours import Tour

__all__ = ["Recorder"]


class Recorder:
    """One robot's missions file (``path``) and the mission under way, if any (loop thread).

    ``announce`` publishes the ``recorded`` event, or the error of a record lost. ``bag``
    configures the missions' bags (None: none), ``storeys`` names the storeys by GlobalId.
    ``kept`` is given each record once it is in the file (the comparison with the model follows).
    """

    def __init__(
        self,
        robot_id: str,
        path: Path,
        announce: Announce,
        bag: BagConfig | None = None,
        storeys: dict[str, str] | None = None,
        kept: Callable[[MissionRecord], None] | None = None,
    ) -> None:
        self._robot_id = robot_id
        self.path = path
        self._announce = announce
        self._bag_config = bag
        self._storeys = storeys or {}
        self._kept = kept
        self.run: MissionRun | None = None
        self.bag: MissionBag | None = None
        self._last: threading.Thread | None = None  # the bag thread that keeps the last record

    def _open_bag(self, mission_id: str, started: dt.datetime, now: float) -> None:
        """The bag of the mission beginning; its thread says what goes wrong."""
        cfg = self._bag_config
        if cfg is None or not cfg.enabled:
            return

        def announce(kind: str, message: str) -> None:
            self._announce(kind, message)

        self.bag = MissionBag(
            bags_folder(self.path), mission_id, started=started, clock_start=now, config=cfg,
            announce=announce, relative_to=self.path.parent, storeys=self._storeys,
        )  # fmt: skip

    def sample(self, readings: Readings | None, result: StepResult, visits: Sequence[RoomVisit], storey: str) -> None:
        """One control cycle of the mission under way for its bag (loop thread: microseconds)."""
        bag = self.bag
        if bag is None or readings is None:
            return
        room = visits[-1] if visits and visits[-1].left is None else None
        bag.sample(result.t, readings, result, room, storey)

    def open_goal(self, goal: Goal, graph: Hypergraph, now: float) -> None:
        """A goal's mission begins at ``now`` (mission clock [s]), planned on ``graph``."""
        dest = goal.plan.best.rooms[-1]
        started = dt.datetime.now(dt.UTC)
        mission_id = new_mission_id(self._robot_id, started)
        self.run = MissionRun(
            kind=MissionKind.GOAL,
            targets=(RoomRef(dest.global_id, dest.display_name),),
            paths=[goal.plan.best],
            planned_weight=goal.plan.best.total_weight,
            graph=graph,
            requested_by=goal.requested_by,
            command_id=goal.command_id,
            plan_id=goal.plan_id,
            started=started,
            clock_start=now,
            mission_id=mission_id,
        )
        self._open_bag(mission_id, started, now)

    def open_round(
        self, tour: Tour, graph: Hypergraph, command_id: msg.CommandId | None, requested_by: str, now: float
    ) -> None:
        """A scan round begins at ``now`` as one mission; each leg adds its path when it starts."""
        started = dt.datetime.now(dt.UTC)
        mission_id = new_mission_id(self._robot_id, started)
        self.run = MissionRun(
            kind=MissionKind.TOUR,
            targets=tuple(RoomRef(r.global_id, r.display_name) for r in tour.order),
            paths=[],
            planned_weight=tour.total_weight,
            graph=graph,
            requested_by=requested_by,
            command_id=command_id,
            plan_id=None,
            started=started,
            clock_start=now,
            mission_id=mission_id,
        )
        self._open_bag(mission_id, started, now)

    def add_event(self, event: msg.Event) -> None:
        """Keep an event published during the mission under way (none: nothing to keep)."""
        run = self.run
        if run is not None:
            run.add_event(event)

    def elapsed(self, now: float) -> float:
        """How long the mission under way has taken at ``now``, on the mission clock [s]; 0 without one."""
        return 0.0 if self.run is None else now - self.run.clock_start

    def close(self, visits: Sequence[RoomVisit], outcome: Outcome, message: str, said: str = "") -> None:
        """Record the mission under way, if any, with the executor's ``visits`` of its last leg.

        ``said`` is added to the ``recorded`` event (a round's summary, when it ended unannounced).
        """
        run, self.run = self.run, None
        bag, self.bag = self.bag, None
        if run is None:
            return
        record = run.record(self._robot_id, visits, outcome, message)
        if bag is None:
            self._keep(record, run.command_id, said)
            return
        end = visits[-1].left if visits and visits[-1].left is not None else None  # the last stay's end

        def keep(ref: BagRef) -> None:  # on the bag's thread, once it is closed
            self._keep(dataclasses.replace(record, bag=ref), run.command_id, said)

        self._last = bag.finish(keep, end, self._last)

    def flush(self, timeout: float = 10.0) -> None:
        """Wait until the last mission's bag is closed and its record kept (the process ends)."""
        last = self._last
        if last is not None:
            last.join(timeout)

    def _keep(self, record: MissionRecord, command_id: msg.CommandId | None, said: str) -> None:
        """Append ``record`` and say so; a line lost is one error event."""
        try:
            append_mission(self.path, record)
        except MissionRecordError as exc:
            self._announce("error", str(exc))  # a record lost must not stop the robot
            return
        bag = record.bag
        sensed = "" if bag is None or bag.closed == "not written" else f"; what the robot sensed is in {bag.path}"
        self._announce(
            "recorded",
            f"the mission ({record.outcome.value}) is kept in the mission log{said}{sensed}",
            command_id=command_id,
        )
        if self._kept is not None:
            self._kept(record)

    def reply(self, request: msg.MissionsQuery | None) -> msg.MissionsReply:
        """The newest mission records (``birs/<id>/missions``), oldest first."""
        last = 20 if request is None else request.get("last", 20)
        log = read_missions(self.path)
        records = log.records[-last:]
        return {
            "v": msg.VERSION,
            "missions": [dict(encode_record(r)) for r in records],
            "skipped": list(log.skipped),
        }
