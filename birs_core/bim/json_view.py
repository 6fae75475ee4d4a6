"""The building model as plain JSON-ready data, for ``birs extract --json`` and the robot's queries.

``door_json`` and ``vertical_json`` are the shapes the robot protocol's building reply fixes;
``building_json`` (the extract) adds what the protocol does not carry yet: a space's ``top_z``,
a door's ``floor_z``, a vertical connection's ``kind``, ``shaft``, ``doors`` and ``cabins``.
"""

from __future__ import annotations

from typing import Any

from shapely.geometry import MultiPolygon, Polygon

from birs_core.bim.model import Building, Door, Passage, PassageKind, Space, VerticalConnection, Wall


def rings(geometry: Polygon | MultiPolygon) -> list[list[list[list[float]]]]:
    """GeoJSON-style coordinates of a (multi)polygon: polygons → rings → ``[x, y]`` [m]."""
    polygons = [geometry] if isinstance(geometry, Polygon) else list(geometry.geoms)
    return [
        [[[round(x, 4), round(y, 4)] for x, y in ring.coords] for ring in (p.exterior, *p.interiors)]
        for p in polygons
        if not p.is_empty
    ]


def _xy(point: tuple[float, float], digits: int = 4) -> list[float]:
    """A point ``(x, y)`` as ``[x, y]``, rounded to ``digits`` decimals ([m]: 0.1 mm by default)."""
    return [round(point[0], digits), round(point[1], digits)]


def _rounded(value: float | None, digits: int) -> float | None:
    """``value`` rounded to ``digits`` decimals; None stays None."""
    return None if value is None else round(value, digits)


def wall_json(wall: Wall) -> dict[str, Any]:
    """A bounding wall as the extract JSON lists it."""
    return {
        "global_id": wall.global_id,
        "ifc_class": wall.ifc_class,
        "name": wall.name,
        "materials": list(wall.materials),
        "is_glass": wall.is_glass,
    }


def space_json(space: Space, walls: dict[str, Wall]) -> dict[str, Any]:
    """A space with its bounding walls resolved."""
    bounding = [walls[w] for w in space.walls if w in walls]
    return {
        "global_id": space.global_id,
        "name": space.name,
        "long_name": space.long_name,
        "display_name": space.display_name,
        "storey": space.storey,
        "area_m2": round(space.area_m2, 3),
        "stored_area_m2": _rounded(space.stored_area_m2, 3),
        "center": _xy(space.center),
        "floor_z": round(space.floor_z, 4),
        "top_z": _rounded(space.top_z, 4),
        "footprint": rings(space.footprint)[0],
        "walls": [wall_json(w) for w in bounding],
        "has_glass_wall": any(w.is_glass for w in bounding),
        "bounds_method": space.bounds_method.value,
    }


def door_json(door: Door) -> dict[str, Any]:
    """A door with its connectivity and swing."""
    return {
        "global_id": door.global_id,
        "name": door.name,
        "center": _xy(door.center),
        "width": round(door.width, 4),
        "depth": round(door.depth, 4),
        "normal": _xy(door.normal, 6),
        "storey": door.storey,
        "connects": list(door.connects),
        "swings_into": door.swings_into,
        "operation_type": door.operation_type,
        "direction_source": door.direction_source.value,
    }


def passage_json(passage: Passage) -> dict[str, Any]:
    """An open passage between two spaces: a shared edge, or an opening no door fills (``kind``)."""
    found: dict[str, Any] = {
        "spaces": list(passage.spaces),
        "storey": passage.storey,
        "center": _xy(passage.center),
        "width": round(passage.width, 4),
        "kind": passage.kind.value,
    }
    if passage.kind is PassageKind.OPENING:
        found |= {
            "global_id": passage.global_id,
            "name": passage.name,
            "depth": round(passage.depth, 4),
            "axis": None if passage.axis is None else _xy(passage.axis),
        }
    return found


def vertical_json(vertical: VerticalConnection) -> dict[str, Any]:
    """A stair, ramp or elevator."""
    return {
        "global_id": vertical.global_id,
        "ifc_class": vertical.ifc_class,
        "name": vertical.name,
        "storeys": list(vertical.storeys),
        "spaces": list(vertical.spaces),
        "center": _xy(vertical.center),
        "passable": vertical.passable,
    }


def building_json(building: Building) -> dict[str, Any]:
    """The whole model: storeys, spaces, doors, passages, vertical connections, warnings."""
    walls = {w.global_id: w for w in building.walls}
    return {
        "name": building.name,
        "schema": building.schema,
        "source": building.source,
        "storeys": [
            {"global_id": s.global_id, "name": s.name, "elevation": s.elevation} for s in building.storeys
        ],
        "spaces": [space_json(s, walls) for s in building.spaces],
        "doors": [
            {**door_json(d), "floor_z": _rounded(d.floor_z, 4)}
            for d in building.doors
        ],
        "passages": [passage_json(p) for p in building.passages],
        "vertical_connections": [
            {**vertical_json(v), "kind": v.kind, "shaft": v.shaft, "doors": list(v.doors), "cabins": list(v.cabins)}
            for v in building.verticals
        ],
        "warnings": list(building.warnings),
    }
