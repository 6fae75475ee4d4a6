"""Every Zenoh key expression BIRS uses, built in one place.

A robot serves everything under ``birs/<robot_id>/``. Robot ids are plain key chunks (letters,
digits, ``-``, ``_``). Storey GlobalIds may contain ``$``, which Zenoh reserves, so maps are
keyed by :func:`storey_key`, a reversible spelling without it.

>>> pose("jackal")
'birs/jackal/pose'
>>> storey_key("0$kA_9")
'0-kA_9'
>>> storey_id(storey_key("0$kA_9"))
'0$kA_9'
>>> robot_id_of("birs/jackal-2/alive")
'jackal-2'
"""

from __future__ import annotations

import re

from birs_core.protocol.errors import InvalidKeyError

__all__ = [
    "ALIVE_ANY",
    "COMMANDS",
    "ROOT",
    "InvalidKeyError",
    "alive",
    "building",
    "check_robot_id",
    "cmd",
    "cmd_any",
    "command_of",
    "deviations",
    "events",
    "map_",
    "map_any",
    "missions",
    "path",
    "plan",
    "pose",
    "robot_id_of",
    "scan",
    "status",
    "storey_id",
    "storey_key",
    "tour",
    "weights",
]

ROOT = "birs"
DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
"""Where a robot listens, and a dashboard connects, when nobody says otherwise (loopback only)."""
ALIVE_ANY = f"{ROOT}/*/alive"
"""Liveliness tokens of every robot: a dashboard watches this to see robots come and go."""

_ROBOT_ID = re.compile(r"[A-Za-z0-9_-]+")


def check_robot_id(robot_id: str) -> str:
    """``robot_id`` if it is a valid single key chunk, else :class:`InvalidKeyError`."""
    if not _ROBOT_ID.fullmatch(robot_id):
        raise InvalidKeyError(f"robot id {robot_id!r} must be letters, digits, '-' or '_' only")
    return robot_id


def _key(robot_id: str, *chunks: str) -> str:
    return "/".join((ROOT, check_robot_id(robot_id), *chunks))


def storey_key(global_id: str) -> str:
    """A storey GlobalId spelled as a key chunk (``$`` → ``-``; IFC GUIDs never contain ``-``)."""
    return global_id.replace("$", "-")


def storey_id(key: str) -> str:
    """The storey GlobalId back from :func:`storey_key`."""
    return key.replace("-", "$")


def robot_id_of(key: str) -> str:
    """The robot id of any key under ``birs/<id>/``."""
    parts = key.split("/")
    if len(parts) < 3 or parts[0] != ROOT:
        raise InvalidKeyError(f"{key!r} is not a BIRS key")
    return parts[1]


# queryables
def building(robot_id: str) -> str:
    """Rooms with all node attributes, doors, passages, storeys."""
    return _key(robot_id, "building")


def map_(robot_id: str, storey_global_id: str) -> str:
    """One storey's occupancy grid (PNG bytes plus resolution and origin)."""
    return _key(robot_id, "map", storey_key(storey_global_id))


def map_any(robot_id: str) -> str:
    """Every storey map of one robot (for a queryable declaration)."""
    return _key(robot_id, "map", "*")


def weights(robot_id: str) -> str:
    """The weights in force."""
    return _key(robot_id, "weights")


def plan(robot_id: str) -> str:
    """Plan a path: ``{from, to, weights?, alternatives?}`` → the ``birs plan --json`` reply."""
    return _key(robot_id, "plan")


def tour(robot_id: str) -> str:
    """Order a scan round without driving it: ``{v, rooms? | stale_days?}`` → ``birs tour --json``'s document."""
    return _key(robot_id, "tour")


def missions(robot_id: str) -> str:
    """The mission records: ``{v, last?}`` (optional) → the newest records (``docs/missions.md``)."""
    return _key(robot_id, "missions")


def deviations(robot_id: str) -> str:
    """A mission's comparison with the model: ``{v, mission?, bcf?}`` (optional) → the report (``docs/as-built.md``)."""
    return _key(robot_id, "deviations")


# commands
def cmd(robot_id: str, name: str) -> str:
    """A command key: ``goal``, ``stop``, ``weights``, ``site``, ``initialpose`` or ``tour``."""
    if name not in COMMANDS:
        raise InvalidKeyError(f"unknown command {name!r} (commands: {', '.join(COMMANDS)})")
    return _key(robot_id, "cmd", name)


def cmd_any(robot_id: str) -> str:
    """Every key under one robot's ``cmd`` (for a subscriber declaration).

    ``**``, not ``*``: a put on a key naming no command (``cmd/goal/extra``, ``cmd`` itself) must
    reach the robot too, so that it answers with an error event rather than nothing.
    """
    return _key(robot_id, "cmd", "**")


def command_of(key: str) -> str:
    """What a key under ``birs/<id>/cmd`` names: a command of :data:`COMMANDS` or anything else.

    >>> command_of("birs/r1/cmd/goal"), command_of("birs/r1/cmd/goal/extra"), command_of("birs/r1/cmd")
    ('goal', 'goal/extra', '')
    """
    parts = key.split("/", 3)
    return parts[3] if len(parts) == 4 and parts[0] == ROOT and parts[2] == "cmd" else ""


COMMANDS = ("goal", "stop", "weights", "site", "initialpose", "lift_done", "tour")


# publications
def pose(robot_id: str) -> str:
    """Pose estimate and ground truth, 20 Hz or more."""
    return _key(robot_id, "pose")


def status(robot_id: str) -> str:
    """Mission state, on every change and at 1 Hz."""
    return _key(robot_id, "status")


def path(robot_id: str) -> str:
    """The chosen path: the plan reply plus the A* legs."""
    return _key(robot_id, "path")


def scan(robot_id: str) -> str:
    """Subsampled lidar hits in the world frame, 5 Hz or more."""
    return _key(robot_id, "scan")


def events(robot_id: str) -> str:
    """Arrived, blocked, replanned, emergency stop, hazard warning, acknowledgements, errors."""
    return _key(robot_id, "events")


def alive(robot_id: str) -> str:
    """The robot's liveliness token."""
    return _key(robot_id, "alive")
