"""The mission under way, as its record will need it, and a scan round's progress (issue 13).

The service opens a :class:`MissionRun` when a goal or a round begins and closes it once, at its
end (arrived, failed, stopped, replaced by a new mission, interrupted by the robot shutting down),
into one line of ``<model>.missions.jsonl`` (``robot/mission_record.py``). A round drives its
legs one after the other as missions of the executor; the run keeps the room visits of the legs
already driven (the executor restarts its own at every leg) and the events published meanwhile
(at most :data:`MAX_EVENTS`: a long round must not grow without bound).
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from birs_core.bim.model import Space, SpaceStatus
from birs_core.bim.site_status import scan_age_days
from birs_core.navigation.mission import RoomVisit
from birs_core.protocol import messages as msg
from birs_core.robot.mission_record import (
    BagRef,
    MissionKind,
    MissionRecord,
    Outcome,
    RoomRef,
    record_mission,
)
from birs_core.topology.hypergraph import Hypergraph
from birs_core.topology.planner import SemanticPath
from birs_core.topology.tours import Tour

__all__ = ["MAX_EVENTS", "MissionRun", "RoundProgress", "duration_text", "stale_spaces"]

MAX_EVENTS = 2000
"""Events one record keeps; later ones are dropped (the record's own cap trims further)."""


@dataclass(slots=True, eq=False)
class MissionRun:
    """What one mission's record needs, gathered while it runs (loop thread only)."""

    kind: MissionKind
    targets: tuple[RoomRef, ...]
    paths: list[SemanticPath]  # the path of each leg driven or under way, in order
    planned_weight: float
    graph: Hypergraph  # the map the plan was made on
    requested_by: str
    command_id: msg.CommandId | None
    plan_id: str | None
    started: dt.datetime  # wall clock, UTC
    clock_start: float  # mission clock when it began [s]
    mission_id: str = ""  # robot/mission_bag.new_mission_id
    visits: list[RoomVisit] = field(default_factory=list)  # the legs already driven
    events: list[msg.Event] = field(default_factory=list)

    def add_event(self, event: msg.Event) -> None:
        """Keep an event published during the mission."""
        if len(self.events) < MAX_EVENTS:
            self.events.append(event)

    def end_leg(self, visits: Sequence[RoomVisit], now: float) -> None:
        """Keep a finished leg's visits, the last one closed at ``now`` (the next leg reopens it)."""
        for v in visits:
            self.visits.append(v if v.left is not None else RoomVisit(v.space_id, v.name, v.entered, now))

    def record(
        self, robot_id: str, visits: Sequence[RoomVisit], outcome: Outcome, message: str, bag: BagRef | None = None
    ) -> MissionRecord:
        """The record, with the visits of the leg under way (``visits``), how it ended and its ``bag``."""
        return record_mission(
            graph=self.graph,
            paths=self.paths,
            kind=self.kind,
            targets=self.targets,
            robot_id=robot_id,
            requested_by=self.requested_by,
            command_id=self.command_id,
            plan_id=self.plan_id,
            planned_weight=self.planned_weight,
            started=self.started,
            ended=dt.datetime.now(dt.UTC),
            clock_start=self.clock_start,
            visits=[*self.visits, *visits],
            events=self.events,
            outcome=outcome,
            message=message,
            mission_id=self.mission_id,
            bag=bag,
        )


@dataclass(slots=True, eq=False)
class RoundProgress:
    """A scan round being driven: its tour, the leg under way (0-based) and the rooms scanned so far.

    Every room the round names ends either scanned (the robot stayed in it long enough to collect
    data: ``RobotConfig.scan_min_stay``) or named in the round's end as not scanned, with why
    (:meth:`summary`): a room is never dropped because the robot was taken to stand in it.
    """

    tour: Tour
    leg: int = 0
    scanned: set[str] = field(default_factory=set)  # GlobalIds of every room scanned during the round

    @property
    def rooms(self) -> int:
        """The rooms of the round (its legs: the round does not return to its start)."""
        return len(self.tour.legs)

    @property
    def order(self) -> list[str]:
        """Display names of the rooms in visiting order."""
        return [r.display_name for r in self.tour.order]

    def last(self) -> bool:
        """Whether the leg under way is the round's last."""
        return self.leg + 1 >= self.rooms

    def summary(self, outcome: Outcome, elapsed: float, why: str = "") -> str:
        """The round's end in plain words: what was scanned, in how long, and each room that was not.

        ``why`` says how a round that did not arrive ended ("stopped by the supervisor").
        """
        done = [r.display_name for r in self.tour.order if r.global_id in self.scanned]
        missed = [r.display_name for r in self.tour.order if r.global_id not in self.scanned]
        took = f"in {duration_text(elapsed)}"
        if outcome == Outcome.ARRIVED and not missed:
            text = f"round done: {_rooms(len(done))} scanned {took} ({', '.join(done)})"
        else:
            head = "round done" if outcome == Outcome.ARRIVED else f"round {outcome.value}"
            text = f"{head}: {len(done)} of {_rooms(len(self.tour.order))} scanned {took}"
            if done:
                text += f" ({', '.join(done)})"
            reason = "the robot stayed too briefly to scan" if outcome == Outcome.ARRIVED else why or outcome.value
            text += f"; not scanned: {', '.join(missed)} ({reason})"
        if self.tour.unreachable:
            names = ", ".join(r.display_name for r in self.tour.unreachable)
            text += f"; not scanned: {names} (cannot be reached from {self.tour.start.display_name})"
        return text


def _rooms(n: int) -> str:
    return f"{n} room{'' if n == 1 else 's'}"


def duration_text(seconds: float) -> str:
    """A duration as a supervisor reads it.

    >>> duration_text(42.4), duration_text(372.0), duration_text(3725.0)
    ('42 s', '6 min 12 s', '1 h 2 min')
    """
    total = round(max(seconds, 0.0))
    hours, rest = divmod(total, 3600)
    minutes, secs = divmod(rest, 60)
    if hours:
        return f"{hours} h {minutes} min"
    return f"{minutes} min {secs} s" if minutes else f"{secs} s"


def stale_spaces(
    spaces: Sequence[Space], status: Mapping[str, SpaceStatus], days: float, today: dt.date
) -> list[Space]:
    """The spaces not scanned for ``days`` days or more on ``today``, or never scanned.

    >>> stale_spaces([], {}, 7, dt.date(2026, 12, 13))
    []
    """
    out = []
    for space in spaces:
        age = scan_age_days(status.get(space.global_id, SpaceStatus()), today)
        if age is None or age >= days:
            out.append(space)
    return out
