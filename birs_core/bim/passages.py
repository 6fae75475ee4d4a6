"""Passages: spaces joined without a door.

Corridor segments, open areas and virtual boundaries leave two space footprints sharing an
edge with no wall along it. A pair counts when the open part of that shared edge is at least
``min_width`` long, and only when the two floors are at one height (within
``doors.FLOOR_TOLERANCE``): tools file spaces of several floors under one storey, and two
footprints stacked 3 m apart share edges in plan without any way between them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely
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


def open_edge(a: Space, b: Space, walls: BaseGeometry, tolerance: float) -> LineString | None:
    """The longest piece of ``a``'s edge that lies along ``b`` with no wall on it, if any."""
    shared = a.footprint.boundary.intersection(b.footprint.buffer(tolerance))
    if shared.is_empty:
        return None
    if not walls.is_empty:
        shared = shared.difference(walls.buffer(tolerance))
    pieces = _lines(shared)
    return max(pieces, key=lambda line: line.length) if pieces else None


def find_passages(
    spaces: Sequence[Space],
    walls_by_storey: dict[str | None, BaseGeometry],
    min_width: float,
    tolerance: float,
) -> list[Passage]:
    """Every pair of spaces of one storey and one floor height joined by an open edge of at least
    ``min_width`` [m]."""
    tree = STRtree([s.footprint for s in spaces])
    left, right = tree.query([s.footprint.buffer(tolerance) for s in spaces], predicate="intersects")
    floors = np.fromiter((s.floor_z for s in spaces), dtype=np.float64, count=len(spaces))
    level = (left < right) & (np.abs(floors[left] - floors[right]) <= FLOOR_TOLERANCE)
    passages: list[Passage] = []
    for i, j in zip(left[level].tolist(), right[level].tolist(), strict=True):
        a, b = spaces[i], spaces[j]
        if a.storey != b.storey:
            continue
        walls = walls_by_storey.get(a.storey, shapely.Polygon())
        edge = open_edge(a, b, walls, tolerance)
        if edge is None or edge.length < min_width:
            continue
        mid = edge.interpolate(0.5, normalized=True)
        first, second = sorted((a.global_id, b.global_id))
        passages.append(Passage((first, second), a.storey, (float(mid.x), float(mid.y)), float(edge.length)))
    return sorted(passages, key=lambda p: p.spaces)
