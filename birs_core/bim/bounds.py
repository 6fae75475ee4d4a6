"""Bounding walls of a space.

IfcRelSpaceBoundary says which elements bound a space, when the exporter wrote it and wrote
it well; otherwise the walls standing within a small distance of the footprint's edge, for at
least a short run along it, are taken as its bounds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from shapely import STRtree

from birs_core.bim.model import BoundsMethod, Space, Wall


def walls_near(
    space: Space, walls: Sequence[Wall], tree: STRtree, distance: float, min_overlap: float
) -> list[str]:
    """Walls on the space's floor within ``distance`` of its edge for at least ``min_overlap`` [m]."""
    edge = space.footprint.boundary
    found: list[str] = []
    for i in sorted(tree.query(edge, predicate="dwithin", distance=distance).tolist()):
        wall = walls[i]
        if wall.z_max < space.floor_z + 0.1 or wall.z_min > space.floor_z + 2.0:
            continue  # a wall of another floor, or one hanging overhead
        if edge.intersection(wall.footprint.buffer(distance)).length >= min_overlap:
            found.append(wall.global_id)
    return found


def bounding_walls(
    space: Space,
    walls: Sequence[Wall],
    tree: STRtree,
    boundary_elements: Mapping[str, frozenset[str]],
    distance: float,
    min_overlap: float,
) -> tuple[tuple[str, ...], BoundsMethod]:
    """The space's bounding walls and the method that found them.

    Boundaries are trusted when at least one of the walls they name really stands near the
    footprint; the ones that do not are dropped.
    """
    named = boundary_elements.get(space.global_id, frozenset())
    if named:
        near = set(walls_near(space, walls, tree, 3 * distance, min_overlap / 3))
        trusted = sorted(w for w in named if w in near)
        if trusted:
            return tuple(trusted), BoundsMethod.BOUNDARIES
    return tuple(walls_near(space, walls, tree, distance, min_overlap)), BoundsMethod.GEOMETRY
