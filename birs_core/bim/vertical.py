"""Vertical connections: stairs, ramps and elevators, and the storeys they join.

The storeys reached are read from the element's height range against the storey elevations,
and the space it opens into on each storey from the footprints. Only ramps and elevators are
passable for a wheeled robot; stairs are kept (a supervisor wants to see them) but impassable.

Revit models a lift as one IfcSpace spanning its storeys with a door on each (``find_shafts``):
that space is the lift's shaft, no room, so no route changes storey through it unannounced.
Other exports model it as one space per storey, named like a lift and stacked at the same plan
position, each with its landing door, and no IfcTransportElement (``find_stacked_lifts``): the
stack is one lift whose cabins are no rooms either, so the robot waits at the landing doors.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Sequence

import shapely.errors
from shapely.geometry import MultiPolygon, Point, Polygon
from shapely.validation import make_valid

from birs_core.bim.doors import FLOOR_TOLERANCE
from birs_core.bim.geometry import interior_point, largest_polygon
from birs_core.bim.model import OUTSIDE, UNKNOWN, Door, Space, Storey, VerticalConnection

STOREY_TOLERANCE = 0.3  # an element reaching within this of a storey's elevation reaches it [m]
SPACE_SEARCH = 2.0  # how far from the element a landing space may lie [m]
IMPASSABLE_TRANSPORT = frozenset({"ESCALATOR", "MOVINGWALKWAY", "CRANEWAY", "LIFTINGGEAR"})
SHAFT_MAX_AREA = 20.0  # a shaft this small is a lift shaft; larger ones must say so by name [m²]
STACK_OVERLAP = 0.5  # lift spaces on two storeys are one lift when they share this much of the smaller [-]
LIFT_NAMES = re.compile(
    r"lift|elevator|aufzug|fahrstuhl|ascenseur|ascensore|ascensor|elevador|winda|hiss|лифт", re.IGNORECASE
)
"""Words for a lift in the languages BIRS meets, matched in a shaft's name."""


def lift_shafts(verticals: Sequence[VerticalConnection]) -> dict[str, tuple[str, ...]]:
    """The lift shafts among ``verticals``: shaft space GlobalId → the storeys it serves.

    A shaft is no room on any storey it serves: the map occupies it there and the drivability
    check judges no door into it (``mapping/rasterize.py``, ``mapping/drivable.py``).
    """
    lifts = [v for v in verticals if v.kind == "lift"]
    shafts = {v.shaft: v.storeys for v in lifts if v.shaft is not None}
    return shafts | {cabin: v.storeys for v in lifts for cabin in v.cabins}


def storeys_reached(z_min: float, z_max: float, storeys: Sequence[Storey]) -> tuple[Storey, ...]:
    """The storeys (sorted by elevation) whose floor lies within the element's height range."""
    ordered = sorted(storeys, key=lambda s: s.elevation)
    below = [s for s in ordered if s.elevation <= z_min + STOREY_TOLERANCE]
    bottom = below[-1] if below else ordered[0]
    reached = [s for s in ordered if bottom.elevation <= s.elevation <= z_max + STOREY_TOLERANCE]
    return tuple(reached) or (bottom,)


def landing_space(footprint: Polygon | MultiPolygon, storey: Storey, spaces: Sequence[Space]) -> Space | None:
    """The space of ``storey`` the element overlaps most, else the nearest within SPACE_SEARCH."""
    on_storey = [s for s in spaces if s.storey == storey.global_id]
    overlapping = [(s.footprint.intersection(footprint).area, s) for s in on_storey]
    best = max(overlapping, key=lambda pair: pair[0], default=(0.0, None))
    if best[1] is not None and best[0] > 0:
        return best[1]
    near = [(s.footprint.distance(footprint), s) for s in on_storey]
    closest = min(near, key=lambda pair: pair[0], default=(SPACE_SEARCH + 1, None))
    return closest[1] if closest[0] <= SPACE_SEARCH else None


def is_passable(ifc_class: str, predefined_type: str | None) -> bool:
    """Whether a wheeled robot can use this kind of vertical connection."""
    if ifc_class.startswith("IfcRamp"):
        return True
    if ifc_class == "IfcTransportElement":
        return (predefined_type or "NOTDEFINED") not in IMPASSABLE_TRANSPORT
    return False


def vertical_connection(
    global_id: str,
    ifc_class: str,
    name: str,
    predefined_type: str | None,
    footprint: Polygon | MultiPolygon,
    z_range: tuple[float, float],
    storeys: Sequence[Storey],
    spaces: Sequence[Space],
) -> VerticalConnection:
    """One :class:`VerticalConnection` from an element's plan footprint and height range [m]."""
    reached = storeys_reached(z_range[0], z_range[1], storeys)
    landings = [landing_space(footprint, s, spaces) for s in reached]
    center = interior_point(largest_polygon(footprint)) if not footprint.is_empty else (0.0, 0.0)
    return VerticalConnection(
        global_id=global_id,
        ifc_class=ifc_class,
        name=name,
        storeys=tuple(s.global_id for s in reached),
        spaces=tuple(s.global_id for s in landings if s is not None),
        center=center,
        passable=is_passable(ifc_class, predefined_type),
    )


def door_levels(floors: Sequence[float], tolerance: float) -> list[list[int]]:
    """Indices of ``floors`` [m] grouped into levels: sorted, a new level past a gap of ``tolerance``.

    >>> door_levels([3.1, 0.0, 3.0, 0.2], 1.0)
    [[1, 3], [2, 0]]
    """
    order = sorted(range(len(floors)), key=lambda i: floors[i])
    levels: list[list[int]] = []
    for i in order:
        if levels and floors[i] - floors[levels[-1][-1]] <= tolerance:
            levels[-1].append(i)
        else:
            levels.append([i])
    return levels


def nearest_storey(z: float, storeys: Sequence[Storey]) -> Storey:
    """The storey whose elevation is closest to ``z`` [m]."""
    return min(storeys, key=lambda s: abs(s.elevation - z))


def _held(space: Space, verticals: Sequence[VerticalConnection], prefix: str) -> VerticalConnection | None:
    """The first of ``verticals`` of a class starting with ``prefix`` whose centre lies in ``space``."""
    for vertical in verticals:
        if vertical.ifc_class.startswith(prefix) and space.footprint.covers(Point(vertical.center)):
            return vertical
    return None


def find_shafts(
    spaces: Sequence[Space],
    doors: Sequence[Door],
    storeys: Sequence[Storey],
    verticals: Sequence[VerticalConnection],
    lift_pattern: re.Pattern[str] = LIFT_NAMES,
) -> tuple[tuple[VerticalConnection, ...], list[str]]:
    """The vertical connections with every shaft added, and the warnings the shafts raised.

    A shaft is a space with doors on several floors (Revit's lift shaft, a stairwell, an atrium).
    It becomes the vertical connection of the IfcTransportElement or IfcStair it holds (which
    then reaches the shaft's storeys and landings), else a lift of its own when its name says
    so or its footprint is at most SHAFT_MAX_AREA, else an impassable ``void`` with a warning.
    Its landings are the spaces on the far side of its doors, lowest floor first. A lift or ramp
    that joins fewer than two spaces is warned about: no route can use it.
    """
    if not storeys:
        return tuple(verticals), []
    by_space: dict[str, list[Door]] = {}
    for door in doors:
        if door.floor_z is None:
            continue
        for gid in dict.fromkeys(door.connects):
            by_space.setdefault(gid, []).append(door)
    found = list(verticals)
    warnings: list[str] = []
    for space in spaces:
        entries = by_space.get(space.global_id, [])
        levels = door_levels([d.floor_z or 0.0 for d in entries], FLOOR_TOLERANCE)
        if len(levels) < 2:
            continue
        ordered = [entries[i] for level in levels for i in level]
        landings = [g for d in ordered for g in d.connects if g not in (space.global_id, OUTSIDE, UNKNOWN)]
        reached = tuple(
            dict.fromkeys(nearest_storey(entries[lv[0]].floor_z or 0.0, storeys).global_id for lv in levels)
        )
        held = _held(space, found, "IfcTransportElement") or _held(space, found, "IfcStair")
        if held is not None:
            found.remove(held)
            shaft = dataclasses.replace(held, storeys=reached, spaces=tuple(dict.fromkeys(landings)))
        else:
            lift = space.area_m2 <= SHAFT_MAX_AREA or bool(lift_pattern.search(space.display_name))
            if not lift:
                warnings.append(
                    f"space {space.global_id} ({space.display_name}): open over {len(levels)} floors "
                    "with doors on each, but neither a lift nor stairs; no way between its floors"
                )
            shaft = VerticalConnection(
                global_id=space.global_id,
                ifc_class="IfcSpace",
                name=space.display_name,
                storeys=reached,
                spaces=tuple(dict.fromkeys(landings)),
                center=space.center,
                passable=lift,
            )
        found.append(
            dataclasses.replace(shaft, shaft=space.global_id, doors=tuple(d.global_id for d in ordered))
        )
    found = list(find_stacked_lifts(spaces, doors, found, lift_pattern))
    warnings.extend(
        f"{v.kind} {v.global_id} ({v.name}): reaches {len(set(v.spaces))} space(s) on "
        f"{len(v.storeys)} storey(s), so it joins no storeys"
        for v in found
        if v.passable and len(set(v.spaces)) < 2
    )
    return tuple(found), warnings


def find_stacked_lifts(
    spaces: Sequence[Space],
    doors: Sequence[Door],
    verticals: Sequence[VerticalConnection],
    lift_pattern: re.Pattern[str] = LIFT_NAMES,
) -> tuple[VerticalConnection, ...]:
    """``verticals`` with a lift added for each stack of lift spaces on several storeys.

    A cabin is a space named like a lift (``lift_pattern``), no shaft already, with a door on its
    floor into another space: its landing. Cabins on different storeys whose footprints share
    STACK_OVERLAP of the smaller one are one lift, joining their storeys; its landings are the
    spaces beyond the cabins' doors, lowest first, and the robot waits at those doors. An
    IfcTransportElement in a cabin names the lift (its vertical takes the stack's storeys and
    landings); a stack on one storey only is left as it is.
    """
    taken = {v.shaft for v in verticals if v.shaft is not None} | {c for v in verticals for c in v.cabins}
    cabins = [
        (space, landing_doors)
        for space in sorted(spaces, key=lambda s: s.floor_z)
        if space.global_id not in taken
        and lift_pattern.search(space.display_name)
        and (landing_doors := _landing_doors(space, doors))
    ]
    found = list(verticals)
    for stack in _stacks([space for space, _ in cabins]):
        if len({space.storey for space in stack}) < 2:
            continue
        entries = [d for space, ds in cabins if space in stack for d in ds]
        lowest = stack[0]
        held = next((h for c in stack if (h := _held(c, found, "IfcTransportElement")) is not None), None)
        if held is not None:
            found.remove(held)
        base = held or VerticalConnection(
            global_id=lowest.global_id,
            ifc_class="IfcSpace",
            name=lowest.display_name,
            storeys=(),
            spaces=(),
            center=lowest.center,
            passable=True,
        )
        cabin_ids = {c.global_id for c in stack}
        found.append(
            dataclasses.replace(
                base,
                storeys=tuple(dict.fromkeys(c.storey for c in stack if c.storey is not None)),
                spaces=tuple(dict.fromkeys(g for d in entries for g in d.connects if g not in cabin_ids)),
                shaft=lowest.global_id,
                doors=tuple(d.global_id for d in entries),
                cabins=tuple(c.global_id for c in stack),
            )
        )
    return tuple(found)


def _landing_doors(cabin: Space, doors: Sequence[Door]) -> list[Door]:
    """The doors on ``cabin``'s floor joining it to another space: where the robot waits for it."""
    return [
        d
        for d in doors
        if cabin.global_id in d.connects
        and d.floor_z is not None
        and abs(d.floor_z - cabin.floor_z) <= FLOOR_TOLERANCE
        and any(g not in (cabin.global_id, OUTSIDE, UNKNOWN) for g in d.connects)
    ]


def _stacks(cabins: Sequence[Space]) -> list[list[Space]]:
    """``cabins`` (lowest floor first) grouped into stacks: one per storey, each overlapping the one below.

    A cabin joins the first stack whose top cabin lies on another storey and shares STACK_OVERLAP
    of the smaller footprint with it, else starts a stack of its own.
    """
    stacks: list[list[Space]] = []
    for cabin in cabins:
        for stack in stacks:
            top = stack[-1]
            shared = _shared_area(top, cabin)
            if top.storey != cabin.storey and shared >= STACK_OVERLAP * min(top.area_m2, cabin.area_m2) > 0:
                stack.append(cabin)
                break
        else:
            stacks.append([cabin])
    return stacks


def _shared_area(a: Space, b: Space) -> float:
    """The area [m²] the footprints of ``a`` and ``b`` share (0 when GEOS cannot intersect them)."""
    fa, fb = (f if f.is_valid else make_valid(f) for f in (a.footprint, b.footprint))
    try:
        return float(fa.intersection(fb).area)
    except shapely.errors.GEOSException:
        return 0.0
