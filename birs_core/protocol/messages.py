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
import json
import typing
from collections.abc import Mapping
from importlib import resources
from typing import Any, Literal, NotRequired, TypedDict, TypeVar

import jsonschema
import referencing
from referencing.jsonschema import DRAFT202012

from birs_core.protocol.documents import NodeJson, PlanJson, WarningJson
from birs_core.protocol.errors import MessageError
from birs_core.protocol.weights import WeightsJson, weights_config, weights_json

__all__ = [
    "EVENT_KINDS",
    "MESSAGES",
    "SCHEMA_BASE",
    "STATES",
    "VERSION",
    "BuildingReply",
    "DoorJson",
    "ErrorReply",
    "Event",
    "EventKind",
    "GoalCommand",
    "InitialPoseCommand",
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
    "StoreyJson",
    "TourCommand",
    "TourQuery",
    "TourReply",
    "VerticalJson",
    "WeightsCommand",
    "WeightsJson",
    "WeightsReply",
    "decode",
    "encode",
    "message_name",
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

STATES = ("idle", "planning", "moving", "blocked", "arrived", "failed", "stopped")
"""The robot's ``status.state`` values (the mission executor's states)."""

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
    "recorded",
]
EVENT_KINDS: tuple[str, ...] = typing.get_args(EventKind)
"""``ack`` a command carried out (a goal: the mission begun), ``error`` a command refused, then what
happened on the way (``arrived``, ``failed``, ``stopped``, ``blocked``, ``replanned``,
``emergency_stop``, ``hazard_warning``), and ``scanned`` when a mission's end has dated the rooms it
collected data in (already saved to the site-status file), and ``recorded`` once a mission's record
is written (``birs/<id>/missions`` then lists it)."""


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
    """Two rooms joined by an open edge."""

    spaces: list[str]  # GlobalIds
    storey: str | None
    center: list[float]  # [x, y] [m]
    width: float  # [m]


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
    plan_id: NotRequired[str | None]  # the plan_id driven (a supervisor's choice), null when the robot planned
    tour_order: NotRequired[list[str]]  # a scan round: its rooms in visiting order (display names)
    tour_room: NotRequired[int]  # a scan round: the room this leg leads to, 1-based


class TourQuery(TypedDict):
    """Payload of a ``birs/<id>/tour`` query: a scan round ordered, not driven (one of the two fields)."""

    v: int
    rooms: NotRequired[list[str]]  # room names
    stale_days: NotRequired[float]


class TourReply(TypedDict):
    """Reply to ``birs/<id>/tour``: ``birs tour --json``'s document plus ``v``."""

    v: int
    start: str  # display name of the room the round starts from (where the robot stands)
    order: list[str]  # display names, in visiting order
    order_ids: list[str]  # GlobalIds
    legs: list[PlanJson]  # one plan per leg (no alternatives)
    total_weight: float
    warning: WarningJson
    unreachable: list[str]  # display names of the rooms left out
    method: str  # exact | heuristic


class MissionsQuery(TypedDict):
    """Payload of a ``birs/<id>/missions`` query (optional)."""

    v: int
    last: NotRequired[int]  # the newest N records (default 20, at most 200)


class MissionsReply(TypedDict):
    """Reply to ``birs/<id>/missions``: the newest records, oldest first (``docs/missions.md``)."""

    v: int
    missions: list[dict[str, Any]]  # robot.mission_record.MissionRecordJson documents
    skipped: list[str]  # why lines of the file were skipped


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
    "cmd_stop": StopCommand,
    "cmd_weights": WeightsCommand,
    "cmd_site": SiteCommand,
    "cmd_initialpose": InitialPoseCommand,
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


def _title(name: str) -> str:
    """``cmd_goal`` → ``goal command``, ``plan_query`` → ``plan query``."""
    if name.startswith("cmd_"):
        return f"{name[4:]} command"
    return name.replace("_", " ")


def check(document: object, kind: type[T]) -> T:
    """``document`` as a ``kind`` message if it satisfies the schema, else :class:`MessageError`."""
    name = message_name(kind)
    errors = list(_validator(name).iter_errors(document))
    if errors:
        error = jsonschema.exceptions.best_match(errors)
        assert error is not None
        field = _field(error)
        where = f"{field}: " if field else ""
        raise MessageError(f"{_title(name)}: {where}{error.message}", field)
    return document  # type: ignore[return-value]


def decode(payload: bytes | bytearray | memoryview | str, kind: type[T]) -> T:
    """A payload read as UTF-8 JSON and checked against ``kind``'s schema.

    Raises :class:`MessageError` naming the field for a payload that is not UTF-8, not JSON or
    out of the schema.
    """
    name = message_name(kind)
    try:
        text = payload if isinstance(payload, str) else bytes(payload).decode("utf-8")
        document = json.loads(text)
    except UnicodeDecodeError as exc:
        raise MessageError(f"{_title(name)}: not UTF-8 text ({exc.reason} at byte {exc.start})") from exc
    except json.JSONDecodeError as exc:
        raise MessageError(
            f"{_title(name)}: not JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from exc
    return check(document, kind)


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
