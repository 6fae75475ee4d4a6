"""Vertical connections: stairs, ramps and elevators, and the storeys they join.

The storeys reached are read from the element's height range against the storey elevations,
and the space it opens into on each storey from the footprints. Only ramps and elevators are
passable for a wheeled robot; stairs are kept (a supervisor wants to see them) but impassable.
"""

from __future__ import annotations

from collections.abc import Sequence

from shapely.geometry import MultiPolygon, Polygon

from birs_core.bim.geometry import interior_point, largest_polygon
from birs_core.bim.model import Space, Storey, VerticalConnection

STOREY_TOLERANCE = 0.3  # an element reaching within this of a storey's elevation reaches it [m]
SPACE_SEARCH = 2.0  # how far from the element a landing space may lie [m]
IMPASSABLE_TRANSPORT = frozenset({"ESCALATOR", "MOVINGWALKWAY", "CRANEWAY", "LIFTINGGEAR"})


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
