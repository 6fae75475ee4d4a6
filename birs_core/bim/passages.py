"""Passages: spaces joined without a door.

Corridor segments, open areas and virtual boundaries leave two space footprints sharing an
edge with no wall along it. A pair counts when the open part of that shared edge is at least
``min_width`` long, and only when the two floors are at one height (within
``doors.FLOOR_TOLERANCE``): tools file spaces of several floors under one storey, and two
footprints stacked 3 m apart share edges in plan without any way between them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from shapely import STRtree
from shapely.geometry import LineString, MultiLineString
from shapely.geometry.base import BaseGeometry
from shapely.ops import linemerge

from birs_core.bim.doors import FLOOR_TOLERANCE
from birs_core.bim.model import Passage, Space


def _lines(geometry: BaseGeometry) -> list[LineString]:
    if isinstance(geometry, LineString):
        return [geometry] if not geometry.is_empty else []
    if isinstance(geometry, MultiLineString):
        merged = linemerge(geometry)
        return _lines(merged) if not isinstance(merged, MultiLineString) else list(merged.geoms)
    return [line for g in getattr(geometry, "geoms", ()) for line in _lines(g)]


def open_edge(a: Space, b_grown: BaseGeometry, walls_grown: BaseGeometry | None) -> LineString | None:
    """The longest piece of ``a``'s edge that lies along ``b`` with no wall on it, if any.

    ``b_grown`` is ``b``'s footprint and ``walls_grown`` the walls of their storey (None: no
    walls), each grown by the adjacency tolerance.
    """
    shared = a.footprint.boundary.intersection(b_grown)
    if shared.is_empty:
        return None
    if walls_grown is not None:
        shared = shared.difference(walls_grown)
    pieces = _lines(shared)
    return max(pieces, key=lambda line: line.length) if pieces else None


def find_passages(
    spaces: Sequence[Space],
    walls_of: Callable[[str | None], BaseGeometry],
    min_width: float,
    tolerance: float,
) -> list[Passage]:
    """Every pair of spaces of one storey and one floor height joined by an open edge of at least
    ``min_width`` [m].

    ``walls_of(storey)`` is the union of the walls blocking that storey's floor, asked only for
    storeys with a candidate pair; it and each space's footprint are grown by ``tolerance`` once.
    """
    tree = STRtree([s.footprint for s in spaces])
    grown = [s.footprint.buffer(tolerance) for s in spaces]
    left, right = tree.query(grown, predicate="intersects")
    floors = np.fromiter((s.floor_z for s in spaces), dtype=np.float64, count=len(spaces))
    level = (left < right) & (np.abs(floors[left] - floors[right]) <= FLOOR_TOLERANCE)
    walls_grown: dict[str | None, BaseGeometry | None] = {}
    passages: list[Passage] = []
    for i, j in zip(left[level].tolist(), right[level].tolist(), strict=True):
        a, b = spaces[i], spaces[j]
        if a.storey != b.storey:
            continue
        if a.storey not in walls_grown:
            walls = walls_of(a.storey)
            walls_grown[a.storey] = None if walls.is_empty else walls.buffer(tolerance)
        edge = open_edge(a, grown[j], walls_grown[a.storey])
        if edge is None or edge.length < min_width:
            continue
        mid = edge.interpolate(0.5, normalized=True)
        first, second = sorted((a.global_id, b.global_id))
        passages.append(Passage((first, second), a.storey, (float(mid.x), float(mid.y)), float(edge.length)))
    return sorted(passages, key=lambda p: p.spaces)
