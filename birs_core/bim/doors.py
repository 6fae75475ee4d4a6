"""Doors: where they are, which spaces they join, and which way their leaf swings.

Space boundaries from exporters are often missing or wrong, so connectivity is decided by
probing both sides of the door along the wall normal against the space footprints; the
boundaries only fill in a side the probes leave empty. The leaf opens towards the door
placement's +Y axis (IFC's convention for swinging doors), so for a single-swing door the
space on the +Y side is the one it swings into.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely
from shapely import STRtree
from shapely.geometry import Point

from birs_core.bim.geometry import chord_through
from birs_core.bim.model import OUTSIDE, DirectionSource, Door, Space, Wall

SINGLE_SWING = frozenset(
    {
        "SINGLE_SWING_LEFT",
        "SINGLE_SWING_RIGHT",
        "DOUBLE_DOOR_SINGLE_SWING",
        "SWING_FIXED_LEFT",
        "SWING_FIXED_RIGHT",
    }
)
"""Operation types whose leaves all open to the same side: a push side and a pull side."""

DEFAULT_DEPTH = 0.2  # wall thickness assumed when no wall crosses the door [m]
WALL_REACH = 1.0  # how far across the door to look for its wall [m]
BLOCKING_BAND = (0.1, 1.8)  # heights above the floor where a wall blocks a wheeled robot [m]
FLOOR_TOLERANCE = 1.0  # a space counts on the door's floor when their floors are this close [m]


@dataclass(frozen=True, slots=True)
class DoorInput:
    """What the IFC says of one door, already in metres and the world frame."""

    global_id: str
    name: str
    storey: str | None
    matrix: npt.NDArray[np.float64]  # 4×4 world placement, translation [m]
    mesh_verts: npt.NDArray[np.float64] | None  # (V, 3) [m] of the door body, or None when it failed
    opening_verts: npt.NDArray[np.float64] | None  # (V, 3) [m] of the opening it fills, if any
    overall_width: float | None  # OverallWidth [m]
    operation_type: str
    operation_source: str  # "element", "type" or "none" (see elements.operation_type)
    boundary_spaces: frozenset[str]  # spaces IfcRelSpaceBoundary ties to the door (a hint)

    @property
    def label(self) -> str:
        """``door GID (name)`` for warnings; the name only when it is not the GlobalId itself."""
        return (
            f"door {self.global_id}"
            if self.name == self.global_id
            else f"door {self.global_id} ({self.name})"
        )


@dataclass(frozen=True, slots=True)
class SpaceIndex:
    """Space footprints in an STRtree for point probes."""

    spaces: Sequence[Space]
    tree: STRtree

    @classmethod
    def build(cls, spaces: Sequence[Space]) -> SpaceIndex:
        """Index ``spaces`` by footprint."""
        return cls(spaces, STRtree([s.footprint for s in spaces]))

    def at(self, xy: npt.NDArray[np.float64], storey: str | None, floor_z: float | None) -> Space | None:
        """The space whose footprint contains ``xy`` on the door's floor, if any."""
        hits = self.tree.query(Point(float(xy[0]), float(xy[1])), predicate="within")
        candidates = [self.spaces[i] for i in hits]
        if storey is not None:
            same = [s for s in candidates if s.storey == storey]
            candidates = same or candidates
        if floor_z is not None:
            candidates = [s for s in candidates if abs(s.floor_z - floor_z) <= FLOOR_TOLERANCE] or candidates
        return min(candidates, key=lambda s: s.footprint.area) if candidates else None


def _unit(v: npt.NDArray[np.float64], fallback: tuple[float, float]) -> npt.NDArray[np.float64]:
    n = float(np.hypot(v[0], v[1]))
    return v / n if n > 1e-9 else np.asarray(fallback, dtype=np.float64)


def locate_door(
    door: DoorInput, walls: STRtree, wall_records: Sequence[Wall]
) -> tuple[
    npt.NDArray[np.float64], float, float, npt.NDArray[np.float64], npt.NDArray[np.float64], list[str]
]:
    """Centre on the wall mid-plane, width, wall depth, axis and normal of a door, and any warnings."""
    warnings: list[str] = []
    origin = door.matrix[:2, 3]
    axis = _unit(door.matrix[:2, 0], (1.0, 0.0))
    normal = _unit(door.matrix[:2, 1], (-axis[1], axis[0]))
    verts = door.mesh_verts if door.mesh_verts is not None and len(door.mesh_verts) else None
    source = "body"
    if verts is None and door.opening_verts is not None and len(door.opening_verts):
        verts, source = door.opening_verts, "opening"
    if verts is not None:
        rel = verts[:, :2] - origin
        u, w = rel @ axis, rel @ normal
        center = origin + axis * (u.min() + u.max()) / 2 + normal * (w.min() + w.max()) / 2
        extent = float(u.max() - u.min())
        depth = float(w.max() - w.min())
    else:
        source = "placement"
        extent = door.overall_width or 0.9
        center = origin + axis * extent / 2
        depth = DEFAULT_DEPTH
    if source != "body":
        what = "the opening it fills" if source == "opening" else "its placement and OverallWidth"
        warnings.append(f"{door.label}: no body geometry; located from {what}")
    width = door.overall_width if door.overall_width else extent
    if door.overall_width and extent > 0:
        width = min(door.overall_width, extent)
    floor = door_floor_z(door)
    near = [
        wall_records[i].footprint
        for i in walls.query(Point(*center).buffer(WALL_REACH))
        if blocks_at(wall_records[i], floor)  # not the walls of the storey above or below
    ]
    if near:
        span = chord_through(
            shapely.union_all(near),
            (float(center[0]), float(center[1])),
            (float(normal[0]), float(normal[1])),
            WALL_REACH,
        )
        if span is not None and span[1] - span[0] > 0.01:
            center = center + normal * (span[0] + span[1]) / 2
            depth = span[1] - span[0]
    return center, float(width), max(depth, 0.01), axis, normal, warnings


def blocks_at(wall: Wall, floor_z: float) -> bool:
    """Whether ``wall`` stands in the robot's way on a floor at ``floor_z`` [m].

    True when its height range overlaps BLOCKING_BAND above that floor: not a wall of another
    storey, a bulkhead overhead or a plinth underfoot.
    """
    low, high = BLOCKING_BAND
    return wall.z_min < floor_z + high and wall.z_max > floor_z + low


def door_floor_z(door: DoorInput) -> float:
    """The height of the door's threshold [m]."""
    for verts in (door.mesh_verts, door.opening_verts):
        if verts is not None and len(verts):
            return float(verts[:, 2].min())
    return float(door.matrix[2, 3])


def build_door(
    door: DoorInput,
    spaces: SpaceIndex,
    walls: STRtree,
    wall_records: Sequence[Wall],
    probe_distances: Sequence[float],
) -> tuple[Door, list[str]]:
    """A :class:`Door` record with its connectivity and swing, and the warnings it raised.

    ``walls`` indexes the footprints of ``wall_records``, in the same order.
    """
    center, width, depth, axis, normal, warnings = locate_door(door, walls, wall_records)
    floor_z = door_floor_z(door)
    sides: list[Space | None] = []
    for sign in (1.0, -1.0):
        found = None
        for d in probe_distances:
            found = spaces.at(center + sign * normal * (depth / 2 + d), door.storey, floor_z)
            if found is not None:
                break
        sides.append(found)
    plus, minus = sides
    if plus is not None and minus is not None and plus.global_id == minus.global_id:
        warnings.append(f"{door.label}: the same space {plus.display_name!r} on both sides")
    ids = [None if s is None else s.global_id for s in sides]
    hints = [h for h in sorted(door.boundary_spaces) if h not in ids]
    for hint in hints:
        free = [i for i, s in enumerate(ids) if s is None]
        if not free:
            break
        hint_space = next((s for s in spaces.spaces if s.global_id == hint), None)
        if hint_space is None:
            continue
        side = min(
            free,
            key=lambda i: hint_space.footprint.distance(
                Point(*(center + (1.0 if i == 0 else -1.0) * normal * depth))
            ),
        )
        ids[side] = hint
    if ids[0] is None and ids[1] is None:
        warnings.append(f"{door.label}: no space found on either side")
        connects: tuple[str, ...] = ()
    else:
        plus_id, minus_id = (i if i is not None else OUTSIDE for i in ids)
        connects = (plus_id,) if plus_id == minus_id else (plus_id, minus_id)
    if door.operation_type in SINGLE_SWING and connects:
        swings_into: str | None = connects[0]
        source = (
            DirectionSource.OPERATION_TYPE if door.operation_source == "element" else DirectionSource.TYPE
        )
    else:
        swings_into, source = None, DirectionSource.UNKNOWN
    record = Door(
        global_id=door.global_id,
        name=door.name,
        storey=door.storey,
        center=(float(center[0]), float(center[1])),
        width=width,
        depth=depth,
        axis=(float(axis[0]), float(axis[1])),
        normal=(float(normal[0]), float(normal[1])),
        connects=connects,
        swings_into=swings_into,
        operation_type=door.operation_type,
        direction_source=source,
    )
    return record, warnings
