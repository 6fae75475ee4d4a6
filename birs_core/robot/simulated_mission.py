"""``birs simulate``'s mission, recorded as the robot records its own: a record and a bag (issue 23).

The robot's service records each mission (``robot/recorder.py``); ``birs simulate`` drives
:func:`~birs_core.navigation.simulation.run_mission` storey leg by storey leg without the
service, so :class:`SimulatedMission` keeps the same things for it: one mission id, one bag fed
from every cycle's readings (``observe``), the legs' room visits on one mission clock (each leg's
simulated clock starts at 0; a lift ride takes ``lift_delay`` between them), and at the end one
line in the missions file beside the site file, naming the bag. What goes wrong with the bag or
the record is said (``announce``) and never stops the run.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Callable
from pathlib import Path

from birs_core.bim.model import Building
from birs_core.navigation.drive import Readings
from birs_core.navigation.mission import MissionExecutor, RoomVisit
from birs_core.navigation.navigator import StepResult
from birs_core.navigation.simulation import MissionReport
from birs_core.robot.mission_bag import BagConfig, MissionBag, bags_folder, new_mission_id
from birs_core.robot.mission_record import (
    MissionKind,
    MissionRecordError,
    Outcome,
    RoomRef,
    append_mission,
    missions_path,
    record_mission,
)
from birs_core.topology.build import build_hypergraph
from birs_core.topology.planner import SemanticPath

__all__ = ["SimulatedMission"]

Observer = Callable[[Readings, StepResult, MissionExecutor], None]


class SimulatedMission:
    """One ``birs simulate`` run as a mission: see the module docstring."""

    def __init__(
        self,
        site_path: Path,
        building: Building,
        path: SemanticPath,
        bag: BagConfig,
        announce: Callable[[str, str], None],
        robot_id: str = "jackal",
    ) -> None:
        self.missions = missions_path(site_path)
        self._building = building
        self._path = path
        self._announce = announce
        self._robot_id = robot_id
        self.started = dt.datetime.now(dt.UTC)
        self.mission_id = new_mission_id(robot_id, self.started)
        self.bag: MissionBag | None = None
        if bag.enabled:
            self.bag = MissionBag(
                bags_folder(self.missions), self.mission_id, started=self.started, clock_start=0.0, config=bag,
                announce=announce, relative_to=self.missions.parent,
                storeys={s.global_id: s.name for s in building.storeys},
            )  # fmt: skip
        self.offset = 0.0  # the mission clock when the leg under way began [s]
        self.visits: list[RoomVisit] = []

    def observer(self, storey: str) -> Observer:
        """What :func:`run_mission` calls each cycle of a leg on ``storey`` (GlobalId): the bag's sample."""
        bag, offset = self.bag, self.offset

        def observe(readings: Readings, result: StepResult, executor: MissionExecutor) -> None:
            if bag is None:
                return
            visits = executor.visits
            room = None
            if visits and visits[-1].left is None:
                v = visits[-1]
                room = RoomVisit(v.space_id, v.name, v.entered + offset, None)
            bag.sample(result.t + offset, readings, result, room, storey)

        return observe

    def end_leg(self, report: MissionReport, lift_delay: float) -> None:
        """A leg is driven: keep its visits on the mission clock; the next one begins after the ride."""
        off = self.offset
        for v in report.visits:
            self.visits.append(RoomVisit(v.space_id, v.name, v.entered + off, None if v.left is None else v.left + off))
        self.offset = off + report.sim_time_s + lift_delay

    def close(self, report: MissionReport) -> str:
        """Close the bag, append the record, and give the mission's id (said even when the record is lost)."""
        end = self.visits[-1].left if self.visits and self.visits[-1].left is not None else None
        ref = None if self.bag is None else self.bag.close(end)
        dest = self._path.rooms[-1]
        record = record_mission(
            graph=build_hypergraph(self._building),
            paths=[self._path],
            kind=MissionKind.GOAL,
            targets=[RoomRef(dest.global_id, dest.display_name)],
            robot_id=self._robot_id,
            requested_by="birs simulate",
            command_id=None,
            plan_id=None,
            planned_weight=self._path.total_weight,
            started=self.started,
            ended=dt.datetime.now(dt.UTC),
            clock_start=0.0,
            visits=self.visits,
            events=[],
            outcome=Outcome.ARRIVED if report.reached else Outcome.FAILED,
            message=report.message,
            mission_id=self.mission_id,
            bag=ref,
        )
        try:
            append_mission(self.missions, record)
        except MissionRecordError as exc:
            self._announce("error", str(exc))
        return self.mission_id
