"""The building as built, not as planned: the simulated world changed where the site differs from the model.

A building under construction is not its model: a wall is not built yet, a partition stands where
none is planned, material is stored in a corridor, a door is shut. To test what the robot makes
of that (issue 23: the as-built data compared with the as-planned model), the simulation can
drive a world that differs from the model while the robot keeps the model's map, as it would
on site. The as-built document (JSON, world metres)::

    {"remove_walls": ["2O2Fr$t4X7Zf8NOew3FLOH"],
     "add_walls": [{"from": [10.0, 4.0], "to": [10.0, 6.0], "thickness": 0.2}],
     "add_boxes": [{"center": [12.0, 11.5], "size": [1.2, 0.8], "yaw": 0.3}],
     "doors": {"1hOSvn6df7F8_7GcBWlRGQ": "closed"}}

Every key is optional. ``thickness`` defaults to 0.2 m and ``yaw`` to 0; an added wall or box
may name its ``storey`` (GlobalId or name), else it stands on every storey. A removed wall
frees its footprint (a cell around it too, where the model's rasterisation left a sliver) but
never the outside of the building; a closed door fills its opening through the wall, an open
one frees it. Additions win over removals. What the lidar sees and what the robot meets change
together (:class:`~birs_core.navigation.world.World`); glass stays as the model has it.

:func:`parse_as_built` checks the document field by field (a wrong type, a NaN, a number beyond
:data:`MAX_COORDINATE`, an unknown key: :class:`NavigationError` naming it), and
:func:`check_as_built` checks it against the building (unknown GlobalIds and storeys, all named).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from birs_core.bim.model import Building, Door
from birs_core.mapping.grid import UNKNOWN, OccupancyGrid
from birs_core.mapping.rasterize import GridConfig, band_walls, find_storey, geometry_mask, storey_doors
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.world import Obstacle, World, make_world, rasterize_obstacles

__all__ = [
    "MAX_COORDINATE",
    "MAX_ITEMS",
    "AddedBox",
    "AddedWall",
    "AsBuilt",
    "WorldMaker",
    "as_built_world",
    "check_as_built",
    "parse_as_built",
    "world_maker",
]

MAX_ITEMS = 10_000
"""The most entries one list (or the doors) of a document may hold."""

MAX_COORDINATE = 1e6
"""The largest coordinate, size or thickness accepted [m]: beyond, a typo, not a building."""

WorldMaker = Callable[[OccupancyGrid, Sequence[Obstacle]], World]
"""Builds a storey's ground truth from its map and the clutter: :func:`~birs_core.navigation.world.make_world` or an as-built one."""

_KEYS = ("remove_walls", "add_walls", "add_boxes", "doors")


@dataclass(frozen=True, slots=True)
class AddedWall:
    """A wall segment the model lacks, centred on the line ``start`` → ``end`` [m]."""

    start: tuple[float, float]
    end: tuple[float, float]
    thickness: float = 0.2  # [m]
    storey: str | None = None  # GlobalId or name; None: every storey


@dataclass(frozen=True, slots=True)
class AddedBox:
    """A rectangle of stored material the model lacks."""

    center: tuple[float, float]  # [m]
    size: tuple[float, float]  # (width along yaw, depth) [m]
    yaw: float = 0.0  # [rad]
    storey: str | None = None  # GlobalId or name; None: every storey


@dataclass(frozen=True, slots=True)
class AsBuilt:
    """How the building as built differs from its model (see the module docstring)."""

    remove_walls: tuple[str, ...] = ()  # GlobalIds
    add_walls: tuple[AddedWall, ...] = ()
    add_boxes: tuple[AddedBox, ...] = ()
    doors: tuple[tuple[str, bool], ...] = ()  # (GlobalId, open)


# -- the document ------------------------------------------------------------------------------


def _number(value: object, where: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise NavigationError(f"{where}: must be a number, got {type(value).__name__}")
    x = float(value)
    if not math.isfinite(x) or abs(x) > MAX_COORDINATE:
        raise NavigationError(f"{where}: must be a finite number of at most {MAX_COORDINATE:g}, got {value!r}")
    if positive and not x > 0.0:
        raise NavigationError(f"{where}: must be > 0, got {value!r}")
    return x


def _pair(value: object, where: str, *, positive: bool = False) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise NavigationError(f"{where}: must be a list of two numbers [m]")
    return _number(value[0], f"{where}[0]", positive=positive), _number(value[1], f"{where}[1]", positive=positive)


def _entries(document: Mapping[str, object], key: str) -> list[object]:
    value = document.get(key, [])
    if not isinstance(value, list):
        raise NavigationError(f"{key}: must be a list, got {type(value).__name__}")
    if len(value) > MAX_ITEMS:
        raise NavigationError(f"{key}: {len(value)} entries, at most {MAX_ITEMS}")
    return value


def _object(
    value: object, where: str, keys: Sequence[str], required: Sequence[str] = ()
) -> Mapping[str, object]:
    if not isinstance(value, dict):
        raise NavigationError(f"{where}: must be an object, got {type(value).__name__}")
    extra = sorted(set(value) - set(keys))
    if extra:
        raise NavigationError(f"{where}: unknown field {extra[0]!r} (fields: {', '.join(keys)})")
    for key in required:
        if key not in value:
            raise NavigationError(f"{where}.{key}: missing")
    return value


def _storey(item: Mapping[str, object], where: str) -> str | None:
    value = item.get("storey")
    if value is not None and not (isinstance(value, str) and value):
        raise NavigationError(f"{where}.storey: must be a storey's GlobalId or name")
    return value


def _global_id(value: object, where: str) -> str:
    if not isinstance(value, str) or not value or len(value) > 64:
        raise NavigationError(f"{where}: must be a GlobalId (a string of 1 to 64 characters)")
    return value


def parse_as_built(document: object) -> AsBuilt:
    """The as-built document checked field by field; :class:`NavigationError` names the first bad one.

    >>> parse_as_built({"add_walls": [{"from": [0, 0], "to": [2, 0]}]}).add_walls[0].thickness
    0.2
    >>> parse_as_built({"add_boxes": [{"center": [1, float("nan")], "size": [1, 1]}]})
    Traceback (most recent call last):
    ...
    birs_core.navigation.errors.NavigationError: add_boxes[0].center[1]: must be a finite number of at most 1e+06, got nan
    """
    top = _object(document, "the as-built document", _KEYS)
    removed = tuple(_global_id(v, f"remove_walls[{i}]") for i, v in enumerate(_entries(top, "remove_walls")))
    walls = []
    for i, value in enumerate(_entries(top, "add_walls")):
        where = f"add_walls[{i}]"
        item = _object(value, where, ("from", "to", "thickness", "storey"), required=("from", "to"))
        start, end = _pair(item["from"], f"{where}.from"), _pair(item["to"], f"{where}.to")
        if start == end:
            raise NavigationError(f"{where}: from and to are the same point")
        thickness = _number(item.get("thickness", 0.2), f"{where}.thickness", positive=True)
        walls.append(AddedWall(start, end, thickness, _storey(item, where)))
    boxes = []
    for i, value in enumerate(_entries(top, "add_boxes")):
        where = f"add_boxes[{i}]"
        item = _object(value, where, ("center", "size", "yaw", "storey"), required=("center", "size"))
        boxes.append(
            AddedBox(
                _pair(item["center"], f"{where}.center"),
                _pair(item["size"], f"{where}.size", positive=True),
                _number(item.get("yaw", 0.0), f"{where}.yaw"),
                _storey(item, where),
            )
        )
    doors_value = top.get("doors", {})
    if not isinstance(doors_value, dict):
        raise NavigationError(f"doors: must be an object of GlobalId: \"open\" or \"closed\", got {type(doors_value).__name__}")
    if len(doors_value) > MAX_ITEMS:
        raise NavigationError(f"doors: {len(doors_value)} entries, at most {MAX_ITEMS}")
    doors = []
    for gid, state in doors_value.items():
        _global_id(gid, "doors")
        if state not in ("open", "closed"):
            raise NavigationError(f"doors[{gid!r}]: must be \"open\" or \"closed\", got {state!r}")
        doors.append((gid, state == "open"))
    return AsBuilt(removed, tuple(walls), tuple(boxes), tuple(doors))


def check_as_built(as_built: AsBuilt, building: Building) -> AsBuilt:
    """``as_built`` with its storeys as GlobalIds, once every GlobalId and storey it names is in ``building``.

    Every unknown one is named in one :class:`NavigationError` line (at most five, then how many more).
    """
    walls = {w.global_id for w in building.walls}
    doors = {d.global_id for d in building.doors}
    unknown = [f"wall {g!r}" for g in as_built.remove_walls if g not in walls]
    unknown += [f"door {g!r}" for g, _ in as_built.doors if g not in doors]
    storeys: dict[str | None, str | None] = {}
    named = {w.storey for w in as_built.add_walls} | {b.storey for b in as_built.add_boxes}
    for name in sorted(n for n in named if n is not None):
        try:
            storeys[name] = find_storey(building, name).global_id
        except Exception:  # StoreyNotFoundError: named with the others
            unknown.append(f"storey {name!r}")
    if unknown:
        more = f" and {len(unknown) - 5} more" if len(unknown) > 5 else ""
        raise NavigationError(f"not in the model: {', '.join(unknown[:5])}{more}")
    return replace(
        as_built,
        add_walls=tuple(replace(w, storey=storeys.get(w.storey, w.storey)) for w in as_built.add_walls),
        add_boxes=tuple(replace(b, storey=storeys.get(b.storey, b.storey)) for b in as_built.add_boxes),
    )


# -- the world -----------------------------------------------------------------------------------


def _opening(door: Door, across: float) -> Polygon:
    """The door's opening: ``width`` along its axis, ``across`` [m] either side of its wall's mid-plane."""
    c = np.asarray(door.center, dtype=np.float64)
    a = np.asarray(door.axis, dtype=np.float64) * door.width / 2.0
    n = np.asarray(door.normal, dtype=np.float64) * across
    return Polygon([c - a - n, c + a - n, c + a + n, c - a + n])


def as_built_world(
    building: Building,
    as_built: AsBuilt,
    grid: OccupancyGrid,
    obstacles: Sequence[Obstacle] = (),
    grid_config: GridConfig | None = None,
) -> World:
    """The ground truth of ``grid``'s storey as built: the model's world with ``as_built`` applied.

    ``as_built`` comes from :func:`check_as_built` (storeys as GlobalIds); ``grid_config`` is the
    rasterisation the map was made with (default: its resolution with the defaults).
    """
    world = make_world(grid, obstacles)
    occupied, visible = world.occupied.copy(), world.visible.copy()
    res, origin, shape = grid.resolution, grid.origin, grid.shape
    cfg = grid_config or GridConfig(resolution=res)
    storey = building.storey(grid.storey)
    gone = set(as_built.remove_walls)
    band = band_walls(building, storey, cfg)
    removed = [w.footprint for w in band if w.global_id in gone]
    if removed:
        kept = geometry_mask([w.footprint for w in band if w.global_id not in gone], origin, res, shape, outline=True)
        grown = shapely.buffer(np.array(removed, dtype=object), res)
        cleared = geometry_mask(list(grown), origin, res, shape, outline=True) & ~kept & (grid.cells != UNKNOWN)
        occupied &= ~cleared
        visible &= ~cleared
    states = dict(as_built.doors)
    for door in storey_doors(building, storey):
        state = states.get(door.global_id)
        if state is None:
            continue
        if state:  # open: the opening is free through the wall and a margin either side
            free = geometry_mask([_opening(door, max(door.depth, 0.0) / 2 + cfg.door_margin)], origin, res, shape)
            occupied &= ~free
            visible &= ~free
        else:  # closed: a leaf fills the opening through the wall
            leaf = geometry_mask([_opening(door, max(door.depth, res) / 2)], origin, res, shape, outline=True)
            occupied |= leaf
            visible |= leaf

    def here(on: str | None) -> bool:
        return on is None or on == grid.storey

    segments = [
        LineString([w.start, w.end]).buffer(w.thickness / 2.0, cap_style="flat")
        for w in as_built.add_walls
        if here(w.storey)
    ]
    if segments:
        added = geometry_mask(segments, origin, res, shape, outline=True)
        occupied |= added
        visible |= added
    boxes = tuple(Obstacle("box", b.center, b.size, b.yaw) for b in as_built.add_boxes if here(b.storey))
    if boxes:
        clutter = rasterize_obstacles(shape, res, origin, boxes)
        occupied |= clutter
        visible |= clutter
    return World(res, origin, occupied, visible, (*world.obstacles, *boxes))


def world_maker(building: Building, as_built: AsBuilt, grid_config: GridConfig | None = None) -> WorldMaker:
    """The world of any storey's map as built, for the simulated drive (checked first: :func:`check_as_built`)."""
    checked = check_as_built(as_built, building)

    def make(grid: OccupancyGrid, obstacles: Sequence[Obstacle]) -> World:
        return as_built_world(building, checked, grid, obstacles, grid_config)

    return make
