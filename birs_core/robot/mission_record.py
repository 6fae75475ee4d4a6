"""Mission records: every mission the robot drove, one JSON line each in ``<model>.missions.jsonl``.

Karimi et al.: "the as-built data can be directly compared to the as-planned since the path is
recorded semantically". A :class:`MissionRecord` keeps, for one mission (a goal or a scan round),
when it ran and who asked, the plan (its rooms and hyperedges), the rooms the robot's own estimate
entered and left with their times, the doors and passages it crossed, the events on the way and
how it ended. The file sits beside the site file (``x.site.json`` → ``x.missions.jsonl``), so a
model's missions travel with its site status.

Appending is all or nothing: the line is written whole by one ``os.write`` on an ``O_APPEND``
descriptor under an exclusive ``flock`` (two robots on one model append in turn), then fsynced;
a write that fails part way is cut back to where it began. A file left without a final newline
(a crash of another writer, a hand edit) gets one first, so the damage stays on its own line.
The reader skips a line that is cut off, too long (:data:`MAX_LINE_BYTES`), not UTF-8, not JSON
or not a record, and says which and why, so one bad line never hides the others.

Times inside a mission are seconds on the robot's mission clock since the mission began (the
clock the executor and the events use, which a simulation may run faster than the wall); the
start and end are wall-clock UTC.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import itertools
import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Any, NotRequired, TypedDict

from birs_core.atomic import _fsync_directory  # the one helper that makes a new directory entry durable
from birs_core.bim.site_file import beside_site_file
from birs_core.robot.errors import RobotError

if TYPE_CHECKING:  # types only: ``birs missions`` reads records without loading the planner
    from birs_core.navigation.mission import RoomVisit
    from birs_core.protocol.messages import CommandId, Event
    from birs_core.topology.hypergraph import Hypergraph
    from birs_core.topology.planner import SemanticPath

__all__ = [
    "MAX_LINE_BYTES",
    "RECORD_VERSION",
    "BagRef",
    "BagRoom",
    "DoorPass",
    "EdgeRef",
    "MissionEvent",
    "MissionKind",
    "MissionLog",
    "MissionRecord",
    "MissionRecordError",
    "Outcome",
    "RoomRef",
    "RoomStay",
    "append_mission",
    "decode_record",
    "doors_passed",
    "encode_record",
    "mission_events",
    "missions_path",
    "read_missions",
    "record_mission",
    "room_stays",
]

RECORD_VERSION = 1
"""The ``v`` this module writes and the only one it reads."""

MAX_LINE_BYTES = 1 << 20
"""The longest line written or read [bytes]; a longer record drops entries from its middle."""


class MissionRecordError(RobotError):
    """A mission record cannot be written or read (the file, not one bad line: those are skipped)."""


class MissionKind(StrEnum):
    """What the supervisor asked for."""

    GOAL = "goal"  # go to one room
    TOUR = "tour"  # a scan round through several rooms


class Outcome(StrEnum):
    """How a mission ended."""

    ARRIVED = "arrived"  # at the last waypoint
    FAILED = "failed"  # the executor gave up; the message says why
    STOPPED = "stopped"  # stopped by the supervisor
    REPLACED = "replaced"  # a new mission took over before this one ended
    INTERRUPTED = "interrupted"  # the robot process shut down mid-mission


@dataclass(frozen=True, slots=True)
class RoomRef:
    """A space by GlobalId, with the display name it had then."""

    global_id: str
    name: str


@dataclass(frozen=True, slots=True)
class EdgeRef:
    """A door, passage or vertical of the map; ``global_id`` None for a passage."""

    kind: str  # door | passage | vertical
    global_id: str | None
    name: str


@dataclass(frozen=True, slots=True)
class RoomStay:
    """One stay in a room, as the robot's estimate saw it."""

    room: RoomRef
    entered: float  # [s] since the mission began
    left: float | None  # [s]; None when the mission ended there


@dataclass(frozen=True, slots=True)
class DoorPass:
    """A crossing from one room into the next; ``edge`` None when no hyperedge of the map joins them."""

    edge: EdgeRef | None
    from_room: str  # GlobalId
    to_room: str  # GlobalId
    t: float  # [s] since the mission began: when the next room was entered


@dataclass(frozen=True, slots=True)
class MissionEvent:
    """An event the robot published during the mission (``protocol.messages.Event``)."""

    t: float  # [s] since the mission began
    kind: str
    message: str
    room: str | None  # display name


@dataclass(frozen=True, slots=True)
class BagRoom:
    """A stay in a room as the bag has it: ``/birs/room`` names it at ``entered``."""

    room: str  # GlobalId
    name: str  # display name
    storey: str  # GlobalId
    entered: float  # [s] since the mission began; on the bag's clock: BagRef.ns(entered)
    left: float | None  # [s]; None: the bag ended first


@dataclass(frozen=True, slots=True)
class BagRef:
    """The ROS 2 bag (MCAP) of a mission: what the robot sensed (``robot/mission_bag.py``).

    The bag's clock is the mission's start plus the mission clock; its origin is kept in whole
    microseconds since the epoch (a JSON integer stays exact below 2**53; nanoseconds would not).
    """

    path: str  # the bag's folder, relative to the missions file's folder (POSIX)
    start_us: int  # the mission's start on the bag's clock [us since the epoch]
    end: float  # the mission's end [s since it began]
    messages: int
    dropped: int  # samples the writer could not keep up with
    bytes: int  # messages written [bytes]
    closed: str  # complete | size cap | disk full | error | not written | still being written
    rooms: tuple[BagRoom, ...]

    def ns(self, t: float) -> int:
        """The bag's time [ns since the epoch] of ``t`` [s] since the mission began.

        >>> BagRef("b", 1_000_000, 0.0, 0, 0, 0, "complete", ()).ns(2.5)
        3500000000
        """
        return self.start_us * 1000 + round(t * 1e9)


@dataclass(frozen=True, slots=True)
class MissionRecord:
    """One mission, as driven."""

    robot_id: str
    kind: MissionKind
    requested_by: str  # who asked: "dashboard", "birs goal", a user name; "" when not known
    command_id: CommandId | None  # the id of the command that started it
    plan_id: str | None  # the plan the robot drove, when the supervisor chose one
    started: dt.datetime  # wall clock, UTC
    ended: dt.datetime  # wall clock, UTC
    targets: tuple[RoomRef, ...]  # goal: the destination; tour: the rooms in visiting order
    planned_rooms: tuple[RoomRef, ...]  # the plan's rooms, start to end (every leg of a tour)
    planned_edges: tuple[EdgeRef, ...]  # the plan's doors, passages and verticals, in order
    planned_weight: float  # the plan's total weight W
    stays: tuple[RoomStay, ...]
    doors: tuple[DoorPass, ...]
    events: tuple[MissionEvent, ...]
    outcome: Outcome
    message: str  # the executor's last word ("arrived", why it failed)
    truncated: bool = False  # entries were dropped from the middle to keep the line under the cap
    mission_id: str = ""  # "" in records written before issue 23
    bag: BagRef | None = None  # None: not recorded in a bag


@dataclass(frozen=True, slots=True)
class MissionLog:
    """What :func:`read_missions` found: the records in file order and the lines it skipped, why."""

    records: tuple[MissionRecord, ...]
    skipped: tuple[str, ...]  # one message per skipped line: "<file>:<line>: <why>, skipped"


# -- where -----------------------------------------------------------------------------------------


def missions_path(site_path: Path) -> Path:
    """The missions file beside a site file: ``x.site.json`` → ``x.missions.jsonl``.

    >>> missions_path(Path("/site/tour-b.site.json")).as_posix()
    '/site/tour-b.missions.jsonl'
    >>> missions_path(Path("/site/status.json")).as_posix()
    '/site/status.missions.jsonl'
    """
    return beside_site_file(site_path, ".missions.jsonl")


# -- building a record from what the robot knows ------------------------------------------------------


def room_stays(visits: Sequence[RoomVisit], clock_start: float) -> tuple[RoomStay, ...]:
    """The executor's visits (mission clock [s]) as stays timed from ``clock_start``.

    >>> from birs_core.navigation.mission import RoomVisit
    >>> room_stays([RoomVisit("A", "SALLE A", 10.0, 12.5), RoomVisit("B", "SALLE B", 12.5, None)], 10.0)[1]
    RoomStay(room=RoomRef(global_id='B', name='SALLE B'), entered=2.5, left=None)
    """
    return tuple(
        RoomStay(
            RoomRef(v.space_id, v.name),
            round(v.entered - clock_start, 3),
            None if v.left is None else round(v.left - clock_start, 3),
        )
        for v in visits
    )


def doors_passed(
    graph: Hypergraph, stays: Sequence[RoomStay], planned: Sequence[SemanticPath] = ()
) -> tuple[DoorPass, ...]:
    """The hyperedge crossed between each pair of successive stays.

    Of the hyperarcs from one room into the next, the one a planned path takes wins; otherwise the
    first in the map's order (the robot's pose does not say which of two doors it used). A pair
    no hyperarc joins (the estimate jumped) is recorded with ``edge`` None.
    """
    planned_arcs = {
        (path.rooms[i].global_id, path.rooms[i + 1].global_id): edge
        for path in planned
        for i, edge in enumerate(path.hyperedges)
    }
    first: dict[tuple[str, str], int] = {}
    for e, edge in enumerate(graph.edges):
        for t in edge.tails:
            for h in edge.heads:
                first.setdefault((graph.nodes[t].global_id, graph.nodes[h].global_id), e)
    passes = []
    for a, b in itertools.pairwise(stays):
        pair = (a.room.global_id, b.room.global_id)
        if pair[0] == pair[1]:
            continue
        hyperedge = planned_arcs.get(pair)
        if hyperedge is None and pair in first:
            hyperedge = graph.edges[first[pair]]
        ref = None if hyperedge is None else EdgeRef(str(hyperedge.kind), hyperedge.global_id, hyperedge.name)
        passes.append(DoorPass(ref, pair[0], pair[1], b.entered))
    return tuple(passes)


def mission_events(events: Iterable[Event], clock_start: float) -> tuple[MissionEvent, ...]:
    """The robot's published events, timed from ``clock_start`` (mission clock [s])."""
    return tuple(
        MissionEvent(round(float(e["t"]) - clock_start, 3), e["kind"], e["message"], e["room"])
        for e in events
    )


def record_mission(
    *,
    graph: Hypergraph,
    paths: Sequence[SemanticPath],
    kind: MissionKind,
    targets: Sequence[RoomRef],
    robot_id: str,
    requested_by: str,
    command_id: CommandId | None,
    plan_id: str | None,
    planned_weight: float,
    started: dt.datetime,
    ended: dt.datetime,
    clock_start: float,
    visits: Sequence[RoomVisit],
    events: Iterable[Event],
    outcome: Outcome,
    message: str,
    mission_id: str = "",
    bag: BagRef | None = None,
) -> MissionRecord:
    """A mission's record from the plan it drove (``paths``: one per leg, in order) and what happened.

    ``planned_weight`` is the plan's W: ``plan.best.total_weight`` for a goal, ``Tour.total_weight``
    for a round (its legs' weights with each room where two legs meet counted once).
    ``visits`` are the executor's (``MissionExecutor.visits``), ``events`` the ones published since
    the mission began, both on the mission clock, which read ``clock_start`` when it began.
    """
    rooms: list[RoomRef] = []
    for path in paths:
        for i, room in enumerate(path.rooms):
            if i == 0 and rooms and rooms[-1].global_id == room.global_id:
                continue  # a leg starts where the last one ended
            rooms.append(RoomRef(room.global_id, room.display_name))
    edges = tuple(EdgeRef(str(e.kind), e.global_id, e.name) for path in paths for e in path.hyperedges)
    stays = room_stays(visits, clock_start)
    return MissionRecord(
        robot_id=robot_id,
        kind=kind,
        requested_by=requested_by,
        command_id=command_id,
        plan_id=plan_id,
        started=started.astimezone(dt.UTC),
        ended=ended.astimezone(dt.UTC),
        targets=tuple(targets),
        planned_rooms=tuple(rooms),
        planned_edges=edges,
        planned_weight=float(planned_weight),
        stays=stays,
        doors=doors_passed(graph, stays, paths),
        events=mission_events(events, clock_start),
        outcome=outcome,
        message=message,
        mission_id=mission_id,
        bag=bag,
    )


# -- the line on disk ----------------------------------------------------------------------------------


class RoomJson(TypedDict):
    """A room: GlobalId and display name."""

    id: str
    name: str


class EdgeJson(TypedDict):
    """A door, passage or vertical."""

    kind: str
    id: str | None
    name: str


class StayJson(TypedDict):
    """A stay in a room [s since the mission began]."""

    room: RoomJson
    entered: float
    left: float | None


class DoorPassJson(TypedDict):
    """A crossing into the next room."""

    edge: EdgeJson | None
    from_room: str
    to_room: str
    t: float


class EventJson(TypedDict):
    """An event of the mission."""

    t: float
    kind: str
    message: str
    room: str | None


class BagRoomJson(TypedDict):
    """A stay in a room as the bag has it [s since the mission began]."""

    room: str
    name: str
    storey: str
    entered: float
    left: float | None


class BagJson(TypedDict):
    """The mission's bag."""

    path: str
    start_us: int
    end: float
    messages: int
    dropped: int
    bytes: int
    closed: str
    rooms: list[BagRoomJson]


class MissionRecordJson(TypedDict):
    """One line of ``<model>.missions.jsonl`` (``mission_id`` and ``bag`` are missing from older lines)."""

    v: int
    robot_id: str
    kind: str  # goal | tour
    requested_by: str
    command_id: CommandId | None
    plan_id: str | None
    started: str  # ISO 8601, UTC
    ended: str
    targets: list[RoomJson]
    planned_rooms: list[RoomJson]
    planned_edges: list[EdgeJson]
    planned_weight: float
    stays: list[StayJson]
    doors: list[DoorPassJson]
    events: list[EventJson]
    outcome: str
    message: str
    truncated: bool
    mission_id: NotRequired[str]
    bag: NotRequired[BagJson | None]


def _bag_json(bag: BagRef) -> BagJson:
    return {
        "path": bag.path, "start_us": bag.start_us, "end": bag.end, "messages": bag.messages,
        "dropped": bag.dropped, "bytes": bag.bytes, "closed": bag.closed,
        "rooms": [
            {"room": r.room, "name": r.name, "storey": r.storey, "entered": r.entered, "left": r.left}
            for r in bag.rooms
        ],
    }  # fmt: skip


def _room_json(room: RoomRef) -> RoomJson:
    return {"id": room.global_id, "name": room.name}


def _edge_json(edge: EdgeRef) -> EdgeJson:
    return {"kind": edge.kind, "id": edge.global_id, "name": edge.name}


def encode_record(record: MissionRecord) -> MissionRecordJson:
    """The JSON document of one record."""
    return {
        "v": RECORD_VERSION,
        "robot_id": record.robot_id,
        "kind": record.kind.value,
        "requested_by": record.requested_by,
        "command_id": record.command_id,
        "plan_id": record.plan_id,
        "started": record.started.isoformat(),
        "ended": record.ended.isoformat(),
        "targets": [_room_json(r) for r in record.targets],
        "planned_rooms": [_room_json(r) for r in record.planned_rooms],
        "planned_edges": [_edge_json(e) for e in record.planned_edges],
        "planned_weight": record.planned_weight,
        "stays": [{"room": _room_json(s.room), "entered": s.entered, "left": s.left} for s in record.stays],
        "doors": [
            {
                "edge": None if d.edge is None else _edge_json(d.edge),
                "from_room": d.from_room,
                "to_room": d.to_room,
                "t": d.t,
            }
            for d in record.doors
        ],
        "events": [{"t": e.t, "kind": e.kind, "message": e.message, "room": e.room} for e in record.events],
        "outcome": record.outcome.value,
        "message": record.message,
        "truncated": record.truncated,
        "mission_id": record.mission_id,
        "bag": None if record.bag is None else _bag_json(record.bag),
    }


class _Bad(Exception):
    """A field of a line is wrong; the message names it."""


def _field(document: Mapping[str, Any], name: str, kinds: type | tuple[type, ...], where: str) -> Any:
    """``document[name]`` if it has one of ``kinds`` (an int passes for a float; a bool for nothing else)."""
    if name not in document:
        raise _Bad(f"{where}{name}: missing")
    value = document[name]
    allowed = kinds if isinstance(kinds, tuple) else (kinds,)
    if float in allowed and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if (isinstance(value, bool) and bool not in allowed) or not isinstance(value, allowed):
        expected = " or ".join("null" if k is type(None) else k.__name__ for k in allowed)
        raise _Bad(f"{where}{name}: expected {expected}, found {type(value).__name__}")
    if isinstance(value, float) and not math.isfinite(value):
        raise _Bad(f"{where}{name}: {value} is not a finite number")
    return value


def _object(value: Any, where: str, fields: Iterable[str]) -> Mapping[str, Any]:
    if not isinstance(value, dict):
        raise _Bad(f"{where}: expected an object, found {type(value).__name__}")
    extra = sorted(set(value) - set(fields))
    if extra:
        raise _Bad(f"{where}: unknown field(s) {', '.join(map(repr, extra))}")
    return value


def _list(document: Mapping[str, Any], name: str) -> list[Any]:
    value: list[Any] = _field(document, name, list, "")
    return value


def _room(value: Any, where: str) -> RoomRef:
    room = _object(value, where, RoomJson.__annotations__)
    return RoomRef(_field(room, "id", str, f"{where}."), _field(room, "name", str, f"{where}."))


def _edge(value: Any, where: str) -> EdgeRef:
    edge = _object(value, where, EdgeJson.__annotations__)
    return EdgeRef(
        _field(edge, "kind", str, f"{where}."),
        _field(edge, "id", (str, type(None)), f"{where}."),
        _field(edge, "name", str, f"{where}."),
    )


def _time(document: Mapping[str, Any], name: str) -> dt.datetime:
    text = _field(document, name, str, "")
    try:
        when = dt.datetime.fromisoformat(text)
    except ValueError:
        raise _Bad(f"{name}: {text[:40]!r} is not an ISO 8601 time") from None
    if when.tzinfo is None:
        raise _Bad(f"{name}: {text[:40]!r} has no time zone")
    return when.astimezone(dt.UTC)


def decode_record(document: object) -> MissionRecord:
    """Check one parsed line field by field; :class:`MissionRecordError` names the first bad field.

    >>> import datetime as dt
    >>> t = dt.datetime(2026, 12, 13, 9, 0, tzinfo=dt.UTC)
    >>> r = MissionRecord("jackal", MissionKind.GOAL, "dashboard", 7, None, t, t, (), (), (), 0.0,
    ...                   (), (), (), Outcome.ARRIVED, "arrived")
    >>> decode_record(json.loads(json.dumps(encode_record(r)))) == r
    True
    """
    try:
        return _decode(document)
    except _Bad as exc:
        raise MissionRecordError(str(exc)) from None


def _decode(document: object) -> MissionRecord:
    top = _object(document, "record", MissionRecordJson.__annotations__)
    version = _field(top, "v", int, "")
    if version != RECORD_VERSION:
        raise _Bad(f"v: expected {RECORD_VERSION}, found {version!r}")
    try:
        kind = MissionKind(_field(top, "kind", str, ""))
        outcome = Outcome(_field(top, "outcome", str, ""))
    except ValueError as exc:
        raise _Bad(str(exc)) from None
    stays = []
    for i, value in enumerate(_list(top, "stays")):
        stay = _object(value, f"stays[{i}]", StayJson.__annotations__)
        stays.append(
            RoomStay(
                _room(_field(stay, "room", dict, f"stays[{i}]."), f"stays[{i}].room"),
                _field(stay, "entered", float, f"stays[{i}]."),
                _field(stay, "left", (float, type(None)), f"stays[{i}]."),
            )
        )
    doors = []
    for i, value in enumerate(_list(top, "doors")):
        door = _object(value, f"doors[{i}]", DoorPassJson.__annotations__)
        edge = _field(door, "edge", (dict, type(None)), f"doors[{i}].")
        doors.append(
            DoorPass(
                None if edge is None else _edge(edge, f"doors[{i}].edge"),
                _field(door, "from_room", str, f"doors[{i}]."),
                _field(door, "to_room", str, f"doors[{i}]."),
                _field(door, "t", float, f"doors[{i}]."),
            )
        )
    events = []
    for i, value in enumerate(_list(top, "events")):
        event = _object(value, f"events[{i}]", EventJson.__annotations__)
        events.append(
            MissionEvent(
                _field(event, "t", float, f"events[{i}]."),
                _field(event, "kind", str, f"events[{i}]."),
                _field(event, "message", str, f"events[{i}]."),
                _field(event, "room", (str, type(None)), f"events[{i}]."),
            )
        )
    return MissionRecord(
        robot_id=_field(top, "robot_id", str, ""),
        kind=kind,
        requested_by=_field(top, "requested_by", str, ""),
        command_id=_field(top, "command_id", (str, int, type(None)), ""),
        plan_id=_field(top, "plan_id", (str, type(None)), ""),
        started=_time(top, "started"),
        ended=_time(top, "ended"),
        targets=tuple(_room(r, f"targets[{i}]") for i, r in enumerate(_list(top, "targets"))),
        planned_rooms=tuple(
            _room(r, f"planned_rooms[{i}]") for i, r in enumerate(_list(top, "planned_rooms"))
        ),
        planned_edges=tuple(
            _edge(e, f"planned_edges[{i}]") for i, e in enumerate(_list(top, "planned_edges"))
        ),
        planned_weight=_field(top, "planned_weight", float, ""),
        stays=tuple(stays),
        doors=tuple(doors),
        events=tuple(events),
        outcome=outcome,
        message=_field(top, "message", str, ""),
        truncated=_field(top, "truncated", bool, ""),
        mission_id=_field(top, "mission_id", str, "") if "mission_id" in top else "",
        bag=_bag(top["bag"]) if top.get("bag") is not None else None,
    )


def _bag(value: Any) -> BagRef:
    bag = _object(value, "bag", BagJson.__annotations__)
    rooms = []
    for i, item in enumerate(_field(bag, "rooms", list, "bag.")):
        where = f"bag.rooms[{i}]."
        room = _object(item, where[:-1], BagRoomJson.__annotations__)
        rooms.append(
            BagRoom(
                _field(room, "room", str, where), _field(room, "name", str, where),
                _field(room, "storey", str, where), _field(room, "entered", float, where),
                _field(room, "left", (float, type(None)), where),
            )
        )  # fmt: skip
    return BagRef(
        path=_field(bag, "path", str, "bag."), start_us=_field(bag, "start_us", int, "bag."),
        end=_field(bag, "end", float, "bag."), messages=_field(bag, "messages", int, "bag."),
        dropped=_field(bag, "dropped", int, "bag."), bytes=_field(bag, "bytes", int, "bag."),
        closed=_field(bag, "closed", str, "bag."), rooms=tuple(rooms),
    )  # fmt: skip


def _line(record: MissionRecord) -> bytes:
    try:
        text = json.dumps(encode_record(record), ensure_ascii=False, separators=(",", ":"), allow_nan=False)
    except ValueError as exc:  # a NaN or infinite time or weight: the reader would refuse the line
        raise MissionRecordError(f"a mission record cannot hold {exc}") from None
    return text.encode("utf-8") + b"\n"


def _fit(record: MissionRecord, limit: int) -> bytes:
    """The record's line, dropping entries from the middle of its longest list until it fits."""
    line = _line(record)
    while len(line) > limit:
        lists = {"events": record.events, "stays": record.stays, "doors": record.doors}
        name, longest = max(lists.items(), key=lambda item: len(item[1]))
        if not longest:
            raise MissionRecordError(f"a mission record of {len(line)} bytes cannot be cut below {limit}")
        keep = len(longest) // 4  # a quarter from each end: half goes per round
        shorter = (*longest[:keep], *longest[len(longest) - keep :]) if keep else ()
        record = _replace(record, name, shorter)
        line = _line(record)
    return line


def _replace(record: MissionRecord, name: str, value: tuple[Any, ...]) -> MissionRecord:
    if name == "events":
        return dataclasses.replace(record, events=value, truncated=True)
    if name == "stays":
        return dataclasses.replace(record, stays=value, truncated=True)
    return dataclasses.replace(record, doors=value, truncated=True)


try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: appends still go through O_APPEND
    fcntl = None  # type: ignore[assignment]


def append_mission(path: Path, record: MissionRecord, *, max_line_bytes: int = MAX_LINE_BYTES) -> None:
    """Append ``record`` to the missions file at ``path`` as one line, durably, all or nothing."""
    data = _fit(record, max_line_bytes)
    created = not path.exists()
    try:
        fd = os.open(path, os.O_RDWR | os.O_APPEND | os.O_CREAT, 0o666)
    except OSError as exc:
        raise MissionRecordError(f"{path}: cannot open the missions file: {exc.strerror or exc}") from exc
    try:
        if fcntl is not None:
            fcntl.flock(fd, fcntl.LOCK_EX)
        end = os.lseek(fd, 0, os.SEEK_END)
        if end > 0 and os.pread(fd, 1, end - 1) != b"\n":
            data = b"\n" + data  # a torn last line stays a line of its own
        try:
            written = os.write(fd, data)
            if written != len(data):
                raise OSError(f"only {written} of {len(data)} bytes written")
            os.fsync(fd)
        except OSError:
            os.ftruncate(fd, end)  # no half line: back to where the append began
            raise
    except OSError as exc:
        raise MissionRecordError(f"{path}: cannot append the mission record: {exc.strerror or exc}") from exc
    finally:
        os.close(fd)  # closing releases the lock
    if created:
        _fsync_directory(path.parent)


def read_missions(path: Path, *, max_line_bytes: int = MAX_LINE_BYTES) -> MissionLog:
    """Every record in the missions file at ``path``; no file is no missions.

    A line longer than ``max_line_bytes``, cut off, not UTF-8, not JSON or not a record is skipped,
    with a message in :attr:`MissionLog.skipped`.
    """
    records: list[MissionRecord] = []
    skipped: list[str] = []
    try:
        stream = path.open("rb")
    except FileNotFoundError:
        return MissionLog((), ())
    except OSError as exc:
        raise MissionRecordError(f"{path}: cannot read the missions file: {exc.strerror or exc}") from exc
    with stream:
        number = 0
        while True:
            raw = stream.readline(max_line_bytes + 1)
            if not raw:
                break
            number += 1
            where = f"{path}:{number}"
            if len(raw) > max_line_bytes:
                while raw and not raw.endswith(b"\n"):
                    raw = stream.readline(1 << 16)
                skipped.append(f"{where}: longer than {max_line_bytes} bytes, skipped")
                continue
            if not raw.strip():
                continue
            try:
                document = json.loads(raw.decode("utf-8"))
            except UnicodeDecodeError as exc:
                skipped.append(f"{where}: not UTF-8 text (byte {exc.start}), skipped")
                continue
            except (json.JSONDecodeError, RecursionError) as exc:
                cut = "" if raw.endswith(b"\n") else "cut off: "
                why = exc.msg if isinstance(exc, json.JSONDecodeError) else "nested too deeply"
                skipped.append(f"{where}: {cut}not a JSON record ({why}), skipped")
                continue
            try:
                records.append(decode_record(document))
            except MissionRecordError as exc:
                skipped.append(f"{where}: {exc}, skipped")
    return MissionLog(tuple(records), tuple(skipped))
