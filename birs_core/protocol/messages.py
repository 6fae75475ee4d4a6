"""Every message a BIRS robot and its dashboards exchange, as ``TypedDict`` schemas plus encode/decode.

Payloads are UTF-8 JSON objects carrying ``"v": 1`` (the protocol version). Each message type
has a JSON Schema (draft 2020-12) in ``schemas/<name>.json`` beside this module; :func:`decode`
checks a payload against it and raises :class:`~birs_core.protocol.errors.MessageError` naming
the offending field, so the robot can answer a bad command with an error that says what was
wrong. The ``TypedDict`` classes below give the same fields to the type checker; a test keeps
the two in step (this module does without ``from __future__ import annotations``, under which
Python 3.11 cannot see ``NotRequired`` in a class body). ``docs/protocol.md`` tells which key carries which message.

Coordinates are the building's world frame (x east, y north) [m], angles [rad], times [s] on the
robot's mission clock. The map PNG travels base64-encoded inside its JSON reply
(:func:`png_from_map`), so that every payload is JSON.

>>> encode({"v": 1, "id": "a1"})
b'{"v":1,"id":"a1"}'
>>> decode(b'{"v": 1, "to": "BUREAU 101"}', GoalCommand)
{'v': 1, 'to': 'BUREAU 101'}
>>> decode(b'{"v": 1, "to": 101}', GoalCommand)
Traceback (most recent call last):
...
birs_core.protocol.errors.MessageError: goal command: to: 101 is not of type 'string'
"""

import base64
import functools
import itertools
import json
import math
import re
import sys
import typing
from collections.abc import Mapping
from importlib import resources
from typing import Any, Literal, NotRequired, TypedDict, TypeVar

# jsonschema imports rfc3987_syntax when it is installed (Jupyter's extras bring it), and that
# compiles 38 lark grammars at import: 0.9 s at the start of every birs command and of the
# dashboard's kernel, for jsonschema's "iri" format checks, which BIRS never enables (its
# validators take no format checker). Marked absent before jsonschema's first import, jsonschema
# goes without them, as it does when the package is not installed; a process that imported
# jsonschema already keeps what it has.
if "jsonschema" not in sys.modules:
    sys.modules.setdefault("rfc3987_syntax", None)  # type: ignore[arg-type]  # None: "not importable"
import jsonschema
import referencing
from referencing.jsonschema import DRAFT202012

from birs_core.excerpt import excerpt, shorten
from birs_core.protocol.documents import NodeJson, PlanJson, StoreyChangeJson, TourJson
from birs_core.protocol.errors import MessageError
from birs_core.protocol.weights import WeightsJson, weights_config, weights_json

__all__ = [
    "EVENT_KINDS",
    "INBOUND",
    "LIMITS",
    "MESSAGES",
    "SCHEMA_BASE",
    "STATES",
    "VERSION",
    "BuildingReply",
    "DeviationsQuery",
    "DeviationsReply",
    "DoorJson",
    "ErrorReply",
    "Event",
    "EventKind",
    "GoalCommand",
    "InitialPoseCommand",
    "LiftDoneCommand",
    "Limits",
    "MapReply",
    "MissionsQuery",
    "MissionsReply",
    "PassageJson",
    "PathMessage",
    "PlanQuery",
    "PlanReply",
    "Pose",
    "Pose2",
    "PoseEstimate",
    "RoomJson",
    "Scan",
    "SiteCommand",
    "Status",
    "StopCommand",
    "StoreyChangeJson",
    "StoreyJson",
    "TourCommand",
    "TourQuery",
    "TourReply",
    "VerticalJson",
    "WeightsCommand",
    "WeightsJson",
    "WeightsReply",
    "command_id",
    "decode",
    "encode",
    "message_name",
    "nested_too_deep",
    "png_from_map",
    "schema",
    "weights_config",
    "weights_json",
]

VERSION = 1
"""The protocol version every message carries as ``"v"``."""

SCHEMA_BASE = "https://birs.invalid/protocol/v1/"
"""Base URI of the schemas' ``$id`` (never fetched: schemas refer to each other by file name)."""

CommandId = str | int
"""The optional ``id`` of a command, echoed in the events that acknowledge it."""

STATES = ("idle", "planning", "moving", "blocked", "arrived", "failed", "stopped", "waiting_lift")
"""The robot's ``status.state`` values (the mission executor's states, and ``waiting_lift``: at a lift
or ramp between two legs of a mission across storeys, until ``cmd/lift_done``)."""

EventKind = Literal[
    "ack",
    "error",
    "arrived",
    "failed",
    "stopped",
    "blocked",
    "replanned",
    "emergency_stop",
    "hazard_warning",
    "scanned",
    "waiting_lift",
    "storey_changed",
    "recorded",
    "warning",
    "compared",
]
EVENT_KINDS: tuple[str, ...] = typing.get_args(EventKind)
"""``ack`` a command carried out (a goal: the mission begun), ``error`` a command refused, then what
happened on the way (``arrived``, ``failed``, ``stopped``, ``blocked``, ``replanned``,
``emergency_stop``, ``hazard_warning``), and ``scanned`` when a mission's end has dated the rooms it
collected data in (already saved to the site-status file); on a mission across storeys
``waiting_lift`` when the robot waits at a lift or ramp for the supervisor and ``storey_changed``
when it is on the next storey (``cmd/lift_done``, or the simulation's own delay); ``recorded``
once a mission's record is written (``birs/<id>/missions`` then lists it); ``warning`` for what the
robot reports without refusing a command (another node publishing on the ROS 2 robot's
``/cmd_vel``, a ROS pose in an empty frame taken as ``map``); ``compared`` once a mission's scans
are compared with the model (``birs/<id>/deviations`` then answers its report)."""


# -- queries and their replies -----------------------------------------------------------------

PlanQuery = TypedDict(
    "PlanQuery",
    {
        "v": int,
        "from": NotRequired[str],  # room name (display name, Name, LongName or GlobalId, any case);
        # default: where the robot stands (its room, else the nearest room it can reach)
        "to": str,  # room name
        "weights": NotRequired[WeightsJson],  # default: the robot's weights in force
        "alternatives": NotRequired[int],  # k >= 1 paths, the optimal first (default 3)
    },
)
"""Payload of a ``birs/<id>/plan`` query."""


class PlanReply(PlanJson):
    """Reply to ``birs/<id>/plan``: ``birs plan --json``'s document plus ``v``."""

    v: int


class StoreyJson(TypedDict):
    """A storey; ``map_key`` is the last chunk of its ``birs/<id>/map/<map_key>`` key."""

    global_id: str
    name: str
    elevation: float  # [m]
    map_key: str


class RoomJson(NodeJson):
    """A room with every attribute of its node in the topological map, its footprint and weight."""

    footprint: list[list[float]]  # outer ring [[x, y], ...] [m]
    floor_z: float  # [m]
    weight: float  # W_V with the weights in force
    weight_terms: dict[str, float]  # w_m, w_a, w_s, w_h


class DoorJson(TypedDict):
    """A door: where it is, which rooms it joins and which way its leaf swings."""

    global_id: str
    name: str
    storey: str | None
    center: list[float]  # [x, y] [m]
    width: float  # [m]
    depth: float  # [m]
    normal: list[float]  # unit vector towards the swing side
    connects: list[str]  # room GlobalIds, "OUTSIDE" for the exterior
    swings_into: str | None
    operation_type: str
    direction_source: str


class PassageJson(TypedDict):
    """Two rooms joined without a door: an open edge, or an opening no door fills (an archway)."""

    spaces: list[str]  # GlobalIds
    storey: str | None
    center: list[float]  # [x, y] [m]
    width: float  # [m]
    kind: NotRequired[Literal["edge", "opening"]]  # absent from robots before issue 22: an edge
    global_id: NotRequired[str | None]  # openings: the IfcOpeningElement's
    name: NotRequired[str]  # openings: its name
    depth: NotRequired[float]  # openings: the thickness of its wall [m]
    axis: NotRequired[list[float] | None]  # openings: unit vector along its width


class VerticalJson(TypedDict):
    """A stair, ramp or lift."""

    global_id: str
    ifc_class: str
    name: str
    storeys: list[str]
    spaces: list[str]
    center: list[float]  # [x, y] [m]
    passable: bool


class BuildingReply(TypedDict):
    """Reply to ``birs/<id>/building``."""

    v: int
    robot_id: str
    name: str
    schema: str  # IFC2X3, IFC4, ...
    storeys: list[StoreyJson]
    rooms: list[RoomJson]
    doors: list[DoorJson]
    passages: list[PassageJson]
    vertical_connections: list[VerticalJson]
    warnings: list[str]


class MapReply(TypedDict):
    """Reply to ``birs/<id>/map/<map_key>``: one storey's occupancy grid as a grey PNG, north up.

    Pixel ``(row, col)`` is cell ``(iy = height - 1 - row, ix = col)``, whose lower-left corner is
    at ``origin + (ix, iy) * resolution``. Greys: free 254, occupied 0, unknown 205, glass 128.
    """

    v: int
    storey: str  # GlobalId
    storey_name: str
    resolution: float  # [m] per cell
    origin: list[float]  # [x, y] world position of the grid's lower-left corner [m]
    width: int  # cells
    height: int  # cells
    png: str  # base64 of the PNG bytes


class WeightsReply(TypedDict):
    """Reply to ``birs/<id>/weights``: every weight in force."""

    v: int
    weights: WeightsJson


class ErrorReply(TypedDict):
    """The payload of every ``query.reply_err``: what was wrong with the query."""

    v: int
    error: str  # one line for a person
    field: str  # dotted path of the offending field, "" for the query as a whole


# -- commands ----------------------------------------------------------------------------------

GoalCommand = TypedDict(
    "GoalCommand",
    {
        "v": int,
        "id": NotRequired[CommandId],
        "to": str,  # room name
        "from": NotRequired[str],  # default: the room the robot is in
        "weights": NotRequired[WeightsJson],  # for this mission only
        "plan_id": NotRequired[str],  # drive exactly this path of a plan reply, if still valid
        "requested_by": NotRequired[str],  # who asked (the mission record)
    },
)
"""``birs/<id>/cmd/goal``: plan from the robot's room and go; replaces a mission under way."""


class TourCommand(TypedDict):
    """``birs/<id>/cmd/tour``: a scan round through ``rooms``, or the rooms ``stale_days`` old (one of them)."""

    v: int
    id: NotRequired[CommandId]
    rooms: NotRequired[list[str]]  # room names
    stale_days: NotRequired[float]  # every room of the robot's storey not scanned for this many days, or never
    requested_by: NotRequired[str]


class StopCommand(TypedDict):
    """``birs/<id>/cmd/stop``: stop now (within one control cycle)."""

    v: int
    id: NotRequired[CommandId]


class LiftDoneCommand(TypedDict):
    """``birs/<id>/cmd/lift_done``: the supervisor has taken the robot to the storey it waits for."""

    v: int
    id: NotRequired[CommandId]


class WeightsCommand(TypedDict):
    """``birs/<id>/cmd/weights``: replace the weights in force (missing keys: the defaults)."""

    v: int
    id: NotRequired[CommandId]
    weights: WeightsJson


class SiteCommand(TypedDict):
    """``birs/<id>/cmd/site``: set a room's hazard and/or last scan date (at least one of them)."""

    v: int
    id: NotRequired[CommandId]
    room: str  # room name
    hazard: NotRequired[bool]
    hazard_description: NotRequired[str]
    last_scan_date: NotRequired[str | None]  # YYYY-MM-DD, null to forget it


class InitialPoseCommand(TypedDict):
    """``birs/<id>/cmd/initialpose``: the supervisor's "2D pose estimate"; AMCL restarts around it."""

    v: int
    id: NotRequired[CommandId]
    x: float  # [m]
    y: float  # [m]
    yaw: float  # [rad]
    std: NotRequired[list[float]]  # [sx [m], sy [m], syaw [rad]]


# -- publications ------------------------------------------------------------------------------


class Pose2(TypedDict):
    """A planar pose."""

    x: float  # [m]
    y: float  # [m]
    yaw: float  # [rad]


class PoseEstimate(Pose2):
    """AMCL's estimate and its covariance."""

    cov: list[list[float]]  # (3, 3) over x [m], y [m], yaw [rad]


class Pose(TypedDict):
    """``birs/<id>/pose``, 20 Hz or more."""

    v: int
    t: float  # robot clock [s]
    estimate: PoseEstimate
    truth: Pose2  # the simulator's ground truth
    room: str | None  # display name of the room the estimate is in
    storey: NotRequired[str | None]  # GlobalId of the storey the robot is on


class Status(TypedDict):
    """``birs/<id>/status``, on every change and at 1 Hz."""

    v: int
    t: float  # [s]
    state: str  # one of STATES
    leg: int  # current leg, 1-based; 0 without a mission
    legs: int
    current_room: str | None  # display name
    goal: str | None  # display name of the destination
    goal_id: CommandId | None  # the id of the goal command
    warning: str  # the planner's warning on the path, "" for none
    message: str
    storey: NotRequired[str | None]  # GlobalId of the storey the robot is on: the map to show
    storey_name: NotRequired[str]
    lift: NotRequired[StoreyChangeJson | None]  # waiting_lift: the storey change awaited
    tour_room: NotRequired[int]  # a scan round: heading for room tour_room of tour_rooms (1-based)
    tour_rooms: NotRequired[int]


class PathMessage(TypedDict):
    """``birs/<id>/path``, when a path is chosen and when a leg is replanned."""

    v: int
    t: float  # [s]
    goal_id: CommandId | None
    plan: PlanJson
    legs: list[list[list[float]]]  # A* path of each leg, [[x, y], ...] [m]; [] until planned
    leg: int  # the leg being driven, 1-based
    waypoints: NotRequired[list[list[float]]]  # the storey's waypoints [[x, y], ...] [m]: legs[k] joins k to k + 1
    plan_id: NotRequired[str | None]  # the plan_id driven (a supervisor's choice), null when the robot planned
    tour_order: NotRequired[list[str]]  # a scan round: its rooms in visiting order (display names)
    tour_room: NotRequired[int]  # a scan round: the room this leg leads to, 1-based
    tour_here: NotRequired[bool]  # a scan round begun in one of its rooms: tour_order[0], where the robot stood


class TourQuery(TypedDict):
    """Payload of a ``birs/<id>/tour`` query: a scan round ordered, not driven (one of the two fields)."""

    v: int
    rooms: NotRequired[list[str]]  # room names
    stale_days: NotRequired[float]


class TourReply(TourJson):
    """Reply to ``birs/<id>/tour``: ``birs tour --json``'s document (:class:`TourJson`) plus ``v``."""

    v: int


class MissionsQuery(TypedDict):
    """Payload of a ``birs/<id>/missions`` query (optional)."""

    v: int
    last: NotRequired[int]  # the newest N records (default 20, at most 200)


class MissionsReply(TypedDict):
    """Reply to ``birs/<id>/missions``: the newest records, oldest first (``docs/missions.md``)."""

    v: int
    missions: list[dict[str, Any]]  # robot.mission_record.MissionRecordJson documents
    skipped: list[str]  # why lines of the file were skipped


class DeviationsQuery(TypedDict):
    """Payload of a ``birs/<id>/deviations`` query (optional): which mission's comparison, and its BCF file."""

    v: int
    mission: NotRequired[str]  # a mission id (default: the last mission compared)
    bcf: NotRequired[bool]  # add the BCF file, base64 (default false)


class UnexpectedJson(TypedDict):
    """Something the robot saw where the model has free floor."""

    center: list[float]  # [x, y] [m]
    area_m2: float
    size_m: list[float]  # [width, depth] of its bounding box [m]


class MissingJson(TypedDict):
    """A stretch of an opaque wall the beams went through."""

    wall: str  # the IfcWall's GlobalId
    wall_name: str
    length_m: float
    center: list[float]  # [x, y] [m]


class DeviationsRoom(TypedDict):
    """One room scanned, and what differs there from the model."""

    room: str
    global_id: str  # the IfcSpace's
    storey: str  # the storey's name
    coverage: float | None  # share of the room's opaque wall length seen (None: no opaque wall)
    unexpected: list[UnexpectedJson]
    missing: list[MissingJson]


class DeviationsReply(TypedDict):
    """Reply to ``birs/<id>/deviations``: a mission's comparison with the model (``docs/as-built.md``)."""

    v: int
    mission: str
    tolerance_m: float
    rooms: list[DeviationsRoom]
    bcf: NotRequired[str]  # deviations.bcf, base64 (asked with "bcf": true)
    bcf_omitted: NotRequired[str]  # why the BCF file was asked for and is not here


class Scan(TypedDict):
    """``birs/<id>/scan``, 5 Hz or more: lidar hits placed with the pose estimate (map frame)."""

    v: int
    t: float  # [s]
    points: list[list[float]]  # [[x, y], ...] [m], subsampled


class Event(TypedDict):
    """``birs/<id>/events``: acknowledgements, errors and what happens on a mission."""

    v: int
    t: float  # [s]
    kind: str  # one of EVENT_KINDS
    message: str
    id: CommandId | None  # the command's id, when the event answers a command
    command: str | None  # goal, stop, weights, site, initialpose, tour; null when no command caused it
    field: str  # errors: the offending field ("" for the whole message); "" otherwise
    room: str | None  # the room concerned, if any


MESSAGES: dict[str, type[Any]] = {
    "plan_query": PlanQuery,
    "plan_reply": PlanReply,
    "building_reply": BuildingReply,
    "map_reply": MapReply,
    "weights_reply": WeightsReply,
    "error_reply": ErrorReply,
    "cmd_goal": GoalCommand,
    "cmd_tour": TourCommand,
    "missions_query": MissionsQuery,
    "tour_query": TourQuery,
    "tour_reply": TourReply,
    "missions_reply": MissionsReply,
    "deviations_query": DeviationsQuery,
    "deviations_reply": DeviationsReply,
    "cmd_stop": StopCommand,
    "cmd_weights": WeightsCommand,
    "cmd_site": SiteCommand,
    "cmd_initialpose": InitialPoseCommand,
    "cmd_lift_done": LiftDoneCommand,
    "pose": Pose,
    "status": Status,
    "path": PathMessage,
    "scan": Scan,
    "event": Event,
}
"""Schema file stem (``schemas/<stem>.json``) → its ``TypedDict``."""

_NAMES = {cls: name for name, cls in MESSAGES.items()}

T = TypeVar("T")


def message_name(kind: type[Any]) -> str:
    """The schema stem of a message ``TypedDict`` (``GoalCommand`` → ``cmd_goal``)."""
    try:
        return _NAMES[kind]
    except KeyError:
        raise MessageError(f"{kind!r} is not a BIRS message type") from None


@functools.cache
def _registry() -> referencing.Registry[Any]:
    folder = resources.files("birs_core.protocol").joinpath("schemas")
    resources_ = []
    for entry in folder.iterdir():
        if entry.name.endswith(".json"):
            document = json.loads(entry.read_text(encoding="utf-8"))
            resources_.append((SCHEMA_BASE + entry.name, DRAFT202012.create_resource(document)))
    return referencing.Registry().with_resources(resources_)


def schema(name: str) -> dict[str, Any]:
    """The JSON Schema of message ``name`` (a :data:`MESSAGES` stem, or ``weights`` for the shared part)."""
    try:
        contents: dict[str, Any] = _registry().contents(SCHEMA_BASE + name + ".json")
    except referencing.exceptions.NoSuchResource:
        raise MessageError(f"no schema named {name!r}") from None
    return contents


@functools.cache
def _validator(name: str) -> jsonschema.Draft202012Validator:
    return jsonschema.Draft202012Validator(schema(name), registry=_registry())


class Limits(typing.NamedTuple):
    """The size caps of one message type, checked before its schema (``docs/protocol.md``)."""

    payload_bytes: int  # the whole payload, UTF-8 [bytes]
    string_chars: int  # any string value [characters]
    unbounded: frozenset[str] = frozenset()  # top-level fields only the payload cap bounds


KEY_CHARS = 64
"""The longest field name in any message [characters]; every name a schema knows is shorter. A name
is printable, never empty and holds no dot, which separates the steps of the path in
``MessageError.field``."""

MAX_DEPTH = 16
"""The deepest nesting of arrays and objects in any message; the deepest real one is 6."""

MAX_INTEGER = 2**53 - 1
"""The largest integer magnitude in any message: what a JavaScript dashboard holds exactly."""

INBOUND = frozenset({*(name for name in MESSAGES if name.startswith("cmd_")), "plan_query"})
"""What a robot receives from the network: commands and plan queries, capped tightly."""

_COUNTED = INBOUND | {"tour_query", "missions_query", "deviations_query"}
"""What a robot receives (at most 64 KiB, ``robot/node.py``): its nesting is counted before ``json``
reads it (:func:`nested_too_deep`, a millisecond). What a robot sends, a building reply of
megabytes, is not counted (it would cost half as much again as ``json``): ``json``'s
``RecursionError`` gives the same error."""

_UNBOUNDED = {"map_reply": frozenset({"png"}), "deviations_reply": frozenset({"bcf"})}

LIMITS: dict[str, Limits] = {
    name: Limits(64 * 1024, 1024)
    if name in INBOUND
    else Limits(64 * 1024 * 1024, 1024 * 1024, _UNBOUNDED.get(name, frozenset()))
    for name in MESSAGES
}
"""Caps per message type: 64 KiB and 1024-character strings for what a robot receives; 64 MiB and
1 MiB strings for what it sends (a building reply; a map's PNG and a BCF file, which only the payload
cap bounds)."""


_STRING_TEXT = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"', re.DOTALL)
_STRING_BYTES = re.compile(rb'"[^"\\]*(?:\\.[^"\\]*)*"', re.DOTALL)
_NOT_BRACKET_TEXT = re.compile(r"[^\[\]{}]+")
_NOT_BRACKET_BYTES = re.compile(rb"[^\[\]{}]+")
_STEP = {ord("["): 1, ord("{"): 1, ord("]"): -1, ord("}"): -1}


def nested_too_deep(text: str | bytes | bytearray | memoryview) -> bool:
    """Whether a JSON text opens arrays and objects deeper than any message may, read without parsing it.

    Python's ``json`` recurses once per level, so a payload of 20 000 brackets ends in a
    ``RecursionError`` wherever it is read; this counts the brackets outside strings in one pass
    (regular expressions and ``itertools``, no recursion), so that every reader can refuse such a
    text before ``json.loads``. A document's outermost array or object holds values at level 1,
    so a text within :data:`MAX_DEPTH` levels has at most ``MAX_DEPTH + 1`` open at once; the
    boundary itself, and the field at fault, are :func:`_check_values`' to name.

    >>> nested_too_deep('{"v": 1, "to": "[[[[[[[[[[[[[[[[[[[[[[[["}'), nested_too_deep(b"[" * 18 + b"]" * 18)
    (False, True)
    """
    data = text if isinstance(text, str | bytes) else bytes(text)
    opened = data.count("[") + data.count("{") if isinstance(data, str) else data.count(b"[") + data.count(b"{")
    if opened <= MAX_DEPTH + 1:
        return False  # the common case: too few brackets to nest too deep, counted in C
    if isinstance(data, str):
        brackets = _NOT_BRACKET_TEXT.sub("", _STRING_TEXT.sub("", data)).encode("ascii")
    else:
        brackets = _NOT_BRACKET_BYTES.sub(b"", _STRING_BYTES.sub(b"", data))
    return max(itertools.accumulate(map(_STEP.__getitem__, brackets)), default=0) > MAX_DEPTH + 1


def _check_values(document: object, name: str) -> None:
    """Refuse depth, names, strings and numbers beyond the caps, naming the field, before the schema runs.

    Python's ``json`` reads ``NaN``, ``Infinity`` and ``1e400`` (as inf), which JSON has no
    spelling for and which would poison every sum they enter.
    """
    limits = LIMITS[name]
    if _within_caps(document, limits):
        return  # the common case, checked without building a single path
    title = _title(name)
    stack: list[tuple[object, tuple[str, ...]]] = [(document, ())]
    while stack:
        value, path = stack.pop()
        field = ".".join(path)
        where = f"{title}: {shorten(field)}: " if field else f"{title}: "
        if len(path) > MAX_DEPTH:
            raise MessageError(f"{where}nested deeper than {MAX_DEPTH} levels", field)
        if isinstance(value, dict):
            for key, item in value.items():
                if len(key) > KEY_CHARS:
                    raise MessageError(
                        f"{where}a field name of {len(key)} characters ({excerpt(key)}), at most {KEY_CHARS}",
                        field,
                    )
                if not key or "." in key or not key.isprintable():  # a dot separates a path's steps
                    raise MessageError(
                        f"{where}a field name must be printable, not empty and without a dot: {excerpt(key)}",
                        field,
                    )
                stack.append((item, (*path, key)))
        elif isinstance(value, list):
            stack.extend((item, (*path, str(i))) for i, item in enumerate(value))
        elif isinstance(value, str):
            if len(value) > limits.string_chars and not (len(path) == 1 and path[0] in limits.unbounded):
                raise MessageError(
                    f"{where}a string of {len(value)} characters ({excerpt(value)}), "
                    f"at most {limits.string_chars}",
                    field,
                )
        elif isinstance(value, float):
            if not math.isfinite(value):
                raise MessageError(f"{where}{value} is not a finite number", field)
        elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > MAX_INTEGER:
            raise MessageError(f"{where}{excerpt(value)} is out of range (at most ±{MAX_INTEGER})", field)


def _within_caps(document: object, limits: Limits) -> bool:
    """Whether ``document`` is within every cap: one pass over its values, scalars checked in place.

    ``x - x != 0`` is true for NaN and the infinities only; keys and strings are checked for
    length, keys also for the characters :func:`_check_values` refuses.
    """
    if not isinstance(document, dict | list):
        return False  # a bare value: the slow walk says what is wrong with it
    strings, unbounded = limits.string_chars, limits.unbounded
    stack: list[tuple[dict[str, Any] | list[Any], int]] = [(document, 0)]
    while stack:
        container, depth = stack.pop()
        if depth >= MAX_DEPTH:
            return False
        items: Any = container  # a list, or the values of an object
        if isinstance(container, dict):
            for key in container:
                if len(key) > KEY_CHARS or not key or "." in key or not key.isprintable():
                    return False
            items = container.values()
            if depth == 0 and unbounded:
                items = [v for k, v in container.items() if k not in unbounded]
        for item in items:
            kind = type(item)
            if kind is float:
                if item - item != 0:
                    return False
            elif kind is int:
                if not -MAX_INTEGER <= item <= MAX_INTEGER:
                    return False
            elif kind is str:
                if len(item) > strings:
                    return False
            elif kind is dict or kind is list:
                stack.append((item, depth + 1))
    return True


def _field(error: jsonschema.ValidationError) -> str:
    path = [str(p) for p in error.absolute_path]
    instance = error.instance
    if error.validator == "required" and isinstance(instance, dict):
        missing = [p for p in error.validator_value if p not in instance]
        path += missing[:1]
    elif error.validator == "additionalProperties" and isinstance(instance, dict):
        known = error.schema.get("properties", {})
        extra = sorted(p for p in instance if p not in known)
        path += extra[:1]
    return ".".join(path)


_BOUNDS = {
    "minimum": "is less than the minimum of",
    "maximum": "is greater than the maximum of",
    "exclusiveMinimum": "is less than or equal to the minimum of",
    "exclusiveMaximum": "is greater than or equal to the maximum of",
}


def _describe(error: jsonschema.ValidationError) -> str:
    """jsonschema's message for ``error``, with the offending value cut to an excerpt.

    jsonschema quotes the whole instance (a 10 MB name, a whole command), which would go back to
    the sender and into every log; this never quotes more than :func:`~birs_core.excerpt.excerpt`.
    """
    kind, expected, instance = error.validator, error.validator_value, error.instance
    value = excerpt(instance)
    if kind == "type":
        types = [expected] if isinstance(expected, str) else list(expected)
        return f"{value} is not of type {', '.join(repr(t) for t in types)}"
    if kind == "required" and isinstance(instance, dict):
        missing = [p for p in expected if p not in instance]
        return f"{excerpt(missing[0] if missing else expected)} is a required property"
    if kind == "additionalProperties" and isinstance(instance, dict):
        known = error.schema.get("properties", {})
        extra = sorted(p for p in instance if p not in known)
        names = ", ".join(excerpt(p) for p in extra[:3]) + (
            f" and {len(extra) - 3} more" if len(extra) > 3 else ""
        )
        return f"Additional properties are not allowed ({names} {'was' if len(extra) == 1 else 'were'} unexpected)"
    if kind == "const":
        return f"{excerpt(expected)} was expected, found {value}"
    if kind == "enum":
        return f"{value} is not one of {excerpt(expected, 200)}"
    if kind in _BOUNDS:
        return f"{value} {_BOUNDS[kind]} {expected}"
    if kind in {"minLength", "maxLength"} and isinstance(instance, str):
        return f"{value} has {len(instance)} characters, {'at least' if kind == 'minLength' else 'at most'} {expected}"
    if kind in {"minItems", "maxItems"} and isinstance(instance, list):
        return (
            f"{value} has {len(instance)} items, {'at least' if kind == 'minItems' else 'at most'} {expected}"
        )
    if kind == "pattern":
        return f"{value} does not match {expected!r}"
    if kind in {"anyOf", "oneOf"}:
        return f"{value} is not valid under any of the given schemas"
    return shorten(error.message)


def _title(name: str) -> str:
    """``cmd_goal`` → ``goal command``, ``plan_query`` → ``plan query``."""
    if name.startswith("cmd_"):
        return f"{name[4:].replace('_', ' ')} command"  # cmd_lift_done → lift done command
    return name.replace("_", " ")


def check(document: object, kind: type[T]) -> T:
    """``document`` as a ``kind`` message if it is within the caps and the schema, else :class:`MessageError`."""
    name = message_name(kind)
    _check_values(document, name)
    errors = list(_validator(name).iter_errors(document))
    if errors:
        error = jsonschema.exceptions.best_match(errors)
        assert error is not None
        field = _field(error)
        where = f"{shorten(field)}: " if field else ""
        raise MessageError(f"{_title(name)}: {where}{_describe(error)}", field)
    return document  # type: ignore[return-value]


def decode(payload: bytes | bytearray | memoryview | str, kind: type[T]) -> T:
    """A payload read as UTF-8 JSON, checked against the caps of :data:`LIMITS` and ``kind``'s schema.

    Raises :class:`MessageError` naming the field for a payload that is too large, not UTF-8, not
    JSON, holds a non-finite number or breaks the schema; its message quotes an excerpt at most.
    """
    name = message_name(kind)
    title = _title(name)
    cap = LIMITS[name].payload_bytes
    size = len(payload) if not isinstance(payload, memoryview) else payload.nbytes
    if size > cap or (isinstance(payload, str) and len(payload.encode("utf-8", "surrogatepass")) > cap):
        raise MessageError(f"{title}: a payload of {size} bytes, at most {cap}")
    try:
        text = payload if isinstance(payload, str) else bytes(payload).decode("utf-8")
    except UnicodeDecodeError as exc:
        raise MessageError(f"{title}: not UTF-8 text ({exc.reason} at byte {exc.start})") from exc
    if name in _COUNTED and nested_too_deep(text):  # before json, which recurses once per level
        raise _too_deep(title)
    try:
        document = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MessageError(f"{title}: not JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from exc
    except RecursionError:  # what the count lets through cannot recurse this deep; kept as a guard
        raise _too_deep(title) from None
    except ValueError as exc:  # an integer of more than 4300 digits, beyond Python's conversion limit
        raise MessageError(f"{title}: not JSON a robot can read: {shorten(str(exc))}") from exc
    return check(document, kind)


def _too_deep(title: str) -> MessageError:
    """The documented refusal of a payload nested too deep.

    Built where it is raised, never held in a local: an exception in a local of the frame it is
    raised from is a reference cycle that keeps the caller's frames, and a Zenoh query in one of
    them stays unanswered until the garbage collector runs.
    """
    return MessageError(f"{title}: nested deeper than {MAX_DEPTH} levels")


def command_id(payload: bytes | bytearray | memoryview | str) -> CommandId | None:
    """The ``id`` of a command payload when it has a valid one, for the error event refusing it.

    Checked as :func:`decode` checks an id (an integer within ±:data:`MAX_INTEGER`, or a string of
    at most 128 characters); anything else, or a payload that is too large or not JSON, gives
    None, so a refused command never makes the robot echo a huge or malformed id.

    >>> command_id(b'{"v": 1, "id": "g1", "to": 7}')
    'g1'
    >>> command_id(b'{"id": "' + b"x" * 200 + b'"}') is None
    True
    """
    size = len(payload) if not isinstance(payload, memoryview) else payload.nbytes
    if size > max(LIMITS[n].payload_bytes for n in INBOUND):
        return None
    text = payload if isinstance(payload, str) else bytes(payload)
    if nested_too_deep(text):
        return None
    try:
        document = json.loads(text)
    except (ValueError, RecursionError):
        return None
    found = document.get("id") if isinstance(document, dict) else None
    if isinstance(found, bool) or not isinstance(found, str | int):
        return None
    try:
        _validator("cmd_stop").validate({"v": VERSION, "id": found})
    except jsonschema.ValidationError:
        return None
    return found


def encode(message: Mapping[str, Any]) -> bytes:
    """A message as compact UTF-8 JSON (not re-checked: the sender builds it from typed values).

    NaN and infinities have no JSON spelling and are refused rather than sent as ``NaN``.
    """
    try:
        text = json.dumps(message, ensure_ascii=False, separators=(",", ":"), allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise MessageError(f"cannot encode the message: {exc}") from exc
    return text.encode("utf-8")


def png_from_map(reply: MapReply) -> bytes:
    """The PNG bytes of a map reply.

    >>> png_from_map({"v": 1, "png": "iVBORw=="})
    b'\\x89PNG'
    """
    try:
        return base64.b64decode(reply["png"], validate=True)
    except (KeyError, ValueError) as exc:
        raise MessageError("map reply: png: not base64", "png") from exc
