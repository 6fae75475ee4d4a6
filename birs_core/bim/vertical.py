"""Vertical connections: stairs, ramps and elevators, and the storeys they join.

The storeys reached are read from the element's height range against the storey elevations,
and the space it opens into on each storey from the footprints. Only ramps and elevators are
passable for a wheeled robot; stairs are kept (a supervisor wants to see them) but impassable.

Revit models a lift as one IfcSpace spanning its storeys with a door on each (``find_shafts``):
that space is the lift's shaft, no room, so no route changes storey through it unannounced.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Sequence

from shapely.geometry import MultiPolygon, Point, Polygon

from birs_core.bim.doors import FLOOR_TOLERANCE
from birs_core.bim.geometry import interior_point, largest_polygon
from birs_core.bim.model import OUTSIDE, UNKNOWN, Door, Space, Storey, VerticalConnection

STOREY_TOLERANCE = 0.3  # an element reaching within this of a storey's elevation reaches it [m]
SPACE_SEARCH = 2.0  # how far from the element a landing space may lie [m]
IMPASSABLE_TRANSPORT = frozenset({"ESCALATOR", "MOVINGWALKWAY", "CRANEWAY", "LIFTINGGEAR"})
SHAFT_MAX_AREA = 20.0  # a shaft this small is a lift shaft; larger ones must say so by name [m²]
LIFT_NAMES = re.compile(
    r"lift|elevator|aufzug|fahrstuhl|ascenseur|ascensore|ascensor|elevador|winda|hiss|лифт", re.IGNORECASE
)
"""Words for a lift in the languages BIRS meets, matched in a shaft's name."""


def lift_shafts(verticals: Sequence[VerticalConnection]) -> dict[str, tuple[str, ...]]:
    """The lift shafts among ``verticals``: shaft space GlobalId → the storeys it serves.

    A shaft is no room on any storey it serves: the map occupies it there and the drivability
    check judges no door into it (``mapping/rasterize.py``, ``mapping/drivable.py``).
    """
    return {v.shaft: v.storeys for v in verticals if v.shaft is not None and v.kind == "lift"}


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
    warnings.extend(
        f"{v.kind} {v.global_id} ({v.name}): reaches {len(set(v.spaces))} space(s) on "
        f"{len(v.storeys)} storey(s), so it joins no storeys"
        for v in found
        if v.passable and len(set(v.spaces)) < 2
    )
    return tuple(found), warnings
