"""Doors: where they are, which spaces they join, and which way their leaf swings.

Space boundaries from exporters are often missing or wrong, so connectivity is decided by
probing both sides of the door along the wall normal against the space footprints; the
boundaries only fill in a side the probes leave empty. The leaf opens towards the door
placement's +Y axis (IFC's convention for swinging doors), so for a single-swing door the
space on the +Y side is the one it swings into.

A door joins only spaces on its own floor: a space whose floor lies within FLOOR_TOLERANCE of
the threshold, or a shaft open from below to headroom above it. A side whose probes meet only
the spaces of other floors (the car park under an exterior door) is OUTSIDE, or UNKNOWN when
``Pset_DoorCommon.IsExternal`` says the door is internal, with a warning. IsExternal True also
keeps an empty side OUTSIDE where the space boundaries would fill it with some other space.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely
from shapely import STRtree
from shapely.geometry import Point

from birs_core.bim.geometry import chord_through
from birs_core.bim.model import OUTSIDE, UNKNOWN, DirectionSource, Door, Space, Wall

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
HEADROOM = 2.0  # a space spanning storeys opens at a door with at least this much of it above [m]
DUPLICATE_DISTANCE = 0.3  # two doors whose centres are this close, on one floor, are one door [m]
OPENING_SLACK = 1.5  # an opening wider than this times the door (+0.3 m) holds more than the door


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
    is_external: bool | None = None  # Pset_DoorCommon.IsExternal, when the file says
    part_of: str | None = None  # GlobalId of the element it is aggregated into (a curtain wall)
    mesh_faces: npt.NDArray[np.int64] | None = None  # (F, 3) into mesh_verts; None or empty: a sweep
    host: str | None = None  # GlobalId of the wall its opening voids (IfcRelVoidsElement)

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
    by_id: Mapping[str, Space]

    @classmethod
    def build(cls, spaces: Sequence[Space]) -> SpaceIndex:
        """Index ``spaces`` by footprint and GlobalId."""
        return cls(spaces, STRtree([s.footprint for s in spaces]), {s.global_id: s for s in spaces})

    def at(self, xy: npt.NDArray[np.float64], storey: str | None, floor_z: float) -> Space | None:
        """The space whose footprint contains ``xy`` on the floor at ``floor_z`` [m], if any.

        Spaces whose floor is at ``floor_z`` come first, then shafts open at that height; among
        them those of the door's ``storey``, and the smallest footprint (a room inside a hall).
        Spaces of other floors never count.
        """
        candidates = self._containing(xy)
        level = [s for s in candidates if on_floor(s, floor_z)]
        level = level or [s for s in candidates if opens_at(s, floor_z)]
        same = [s for s in level if storey is not None and s.storey == storey]
        level = same or level
        return min(level, key=lambda s: s.footprint.area) if level else None

    def elsewhere(self, xy: npt.NDArray[np.float64], floor_z: float) -> Space | None:
        """A space containing ``xy`` on another floor than ``floor_z`` (what a warning names)."""
        candidates = [s for s in self._containing(xy) if not on_floor(s, floor_z)]
        return min(candidates, key=lambda s: abs(s.floor_z - floor_z)) if candidates else None

    def _containing(self, xy: npt.NDArray[np.float64]) -> list[Space]:
        hits = self.tree.query(Point(float(xy[0]), float(xy[1])), predicate="within")
        return [self.spaces[i] for i in hits]


def on_floor(space: Space, floor_z: float) -> bool:
    """Whether ``space`` has its floor at ``floor_z`` [m], within FLOOR_TOLERANCE."""
    return abs(space.floor_z - floor_z) <= FLOOR_TOLERANCE


def opens_at(space: Space, floor_z: float) -> bool:
    """Whether ``space`` is open at a floor ``floor_z`` [m]: on it, or spanning it with headroom.

    A lift shaft filed under the ground floor opens at its doors on every storey it spans; an
    ordinary room does not reach the floor above by HEADROOM.
    """
    if on_floor(space, floor_z):
        return True
    top = space.top_z
    return top is not None and space.floor_z - FLOOR_TOLERANCE <= floor_z <= top - HEADROOM


def _unit(v: npt.NDArray[np.float64], fallback: tuple[float, float]) -> npt.NDArray[np.float64]:
    n = float(np.hypot(v[0], v[1]))
    return v / n if n > 1e-9 else np.asarray(fallback, dtype=np.float64)


def locate_door(
    door: DoorInput, walls: STRtree, wall_records: Sequence[Wall]
) -> tuple[
    npt.NDArray[np.float64], float, float, npt.NDArray[np.float64], npt.NDArray[np.float64], list[str]
]:
    """Centre on the wall mid-plane, width, wall depth, axis and normal of a door, and any warnings.

    The door stands where the opening it fills is, else where the part of its body inside the
    robot's height band is: a whole body can reach far past its wall (an overhead sectional
    door's open panel, 3.5 m deep), so its box says nothing of where the wall is cut. Its depth
    is the thickness of its host wall (the one its opening voids) across that centre, else of
    the walls found there.
    """
    warnings: list[str] = []
    origin = door.matrix[:2, 3]
    axis = _unit(door.matrix[:2, 0], (1.0, 0.0))
    normal = _unit(door.matrix[:2, 1], (-axis[1], axis[0]))
    floor = door_floor_z(door)
    verts, source = _locating_points(door, floor, axis)
    if verts is not None:
        rel = verts[:, :2] - origin
        u, w = rel @ axis, rel @ normal
        center = origin + axis * (u.min() + u.max()) / 2 + normal * (w.min() + w.max()) / 2
        extent = float(u.max() - u.min())
        depth = float(w.max() - w.min())
    else:
        extent = door.overall_width or 0.9
        center = origin + axis * extent / 2
        depth = DEFAULT_DEPTH
    if source in {"opening", "placement"} and (door.mesh_verts is None or not len(door.mesh_verts)):
        what = "the opening it fills" if source == "opening" else "its placement and OverallWidth"
        warnings.append(f"{door.label}: no body geometry; located from {what}")
    width = door.overall_width if door.overall_width else extent
    if door.overall_width and extent > 0:
        width = min(door.overall_width, extent)
    span = _wall_span(door, center, normal, floor, walls, wall_records)
    if span is not None:
        center = center + normal * (span[0] + span[1]) / 2
        depth = span[1] - span[0]
    return center, float(width), max(depth, 0.01), axis, normal, warnings


def _locating_points(
    door: DoorInput, floor_z: float, axis: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64] | None, str]:
    """The points that place the door, and what they are: ``opening``, ``band``, ``body`` or ``placement``.

    The opening it fills first, unless that opening is far wider than the door (one opening
    holding a curtain wall and the door set in it); then the body's section within the height
    band; then the whole body.
    """
    body = door.mesh_verts if door.mesh_verts is not None and len(door.mesh_verts) else None
    band = None
    if body is not None:
        low, high = BLOCKING_BAND
        band = band_section(body, door.mesh_faces, floor_z + low, floor_z + high)
        band = band if len(band) else None
    opening = door.opening_verts if door.opening_verts is not None and len(door.opening_verts) else None
    if opening is not None:
        reference = door.overall_width or (None if band is None else float(np.ptp(band[:, :2] @ axis)))
        wide = float(np.ptp(opening[:, :2] @ axis))
        if reference is None or wide <= OPENING_SLACK * reference + 0.3:
            return opening, "opening"
    if band is not None:
        return band, "band"
    return (body, "body") if body is not None else (None, "placement")


def band_section(
    verts: npt.NDArray[np.float64], faces: npt.NDArray[np.int64] | None, z0: float, z1: float
) -> npt.NDArray[np.float64]:
    """``(P, 3)`` points [m] whose plan hull is the plan of the body's section between ``z0`` and ``z1``.

    Each triangle's part inside the slab is a convex polygon whose corners are the triangle's
    vertices inside it and its edges' crossings of the two planes: all of them at once.
    Without faces (a body read as a sweep: vertical prisms), the vertices below ``z1``.
    """
    if faces is None or not len(faces):
        return verts[verts[:, 2] < z1]
    tri = verts[faces]  # (F, 3, 3)
    inside = tri[(tri[:, :, 2] >= z0) & (tri[:, :, 2] <= z1)]
    p, q = tri.reshape(-1, 3), np.roll(tri, -1, axis=1).reshape(-1, 3)
    dz = q[:, 2] - p[:, 2]
    found = [inside]
    for plane in (z0, z1):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (plane - p[:, 2]) / dz
        cross = (dz != 0) & (t >= 0) & (t <= 1)
        found.append(p[cross] + t[cross, None] * (q[cross] - p[cross]))
    return np.concatenate(found)


def _wall_span(
    door: DoorInput,
    center: npt.NDArray[np.float64],
    normal: npt.NDArray[np.float64],
    floor: float,
    walls: STRtree,
    wall_records: Sequence[Wall],
) -> tuple[float, float] | None:
    """Where the line across the door at ``center`` crosses its host wall, else the walls there [m]."""
    cx, cy = float(center[0]), float(center[1])
    # the tree tests envelopes: the circle of radius WALL_REACH's is this box, bit for bit
    reach = shapely.box(cx - WALL_REACH, cy - WALL_REACH, cx + WALL_REACH, cy + WALL_REACH)
    near = [
        wall_records[i]
        for i in walls.query(reach)
        if blocks_at(wall_records[i], floor)  # not the walls of the storey above or below
    ]
    host = [w.footprint for w in near if door.host is not None and w.global_id == door.host]
    for found in (host, [w.footprint for w in near]):
        if not found:
            continue
        span = chord_through(
            shapely.union_all(found), (cx, cy), (float(normal[0]), float(normal[1])), WALL_REACH
        )
        if span is not None and span[1] - span[0] > 0.01:
            return span
    return None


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
    elsewhere: list[Space | None] = []
    for sign in (1.0, -1.0):
        found, other = probe_side(spaces, center, sign * normal, depth, door.storey, floor_z, probe_distances)
        sides.append(found)
        elsewhere.append(other)
    plus, minus = sides
    if plus is not None and minus is not None and plus.global_id == minus.global_id:
        warnings.append(f"{door.label}: the same space {plus.display_name!r} on both sides")
    ids = [None if s is None else s.global_id for s in sides]
    if door.is_external is not True or all(i is None for i in ids):
        _fill_from_boundaries(door, ids, spaces, center, normal, depth, floor_z)
    if ids[0] is None and ids[1] is None:
        warnings.append(f"{door.label}: no space found on either side")
        connects: tuple[str, ...] = ()
    else:
        far = UNKNOWN if door.is_external is False else OUTSIDE
        side = ids.index(None) if None in ids else None
        other = None if side is None else elsewhere[side]
        if other is not None:
            warnings.append(
                f"{door.label}: on one side only {other.display_name!r}, whose floor is "
                f"{other.floor_z - floor_z:+.2f} m from the door's; that side is {far}"
            )
        elif side is not None and far == UNKNOWN:
            warnings.append(
                f"{door.label}: IsExternal is false, yet one side has no space; that side is UNKNOWN"
            )
        plus_id, minus_id = (i if i is not None else far for i in ids)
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
        floor_z=floor_z,
    )
    return record, warnings


def probe_side(
    spaces: SpaceIndex,
    center: npt.NDArray[np.float64],
    towards: npt.NDArray[np.float64],
    depth: float,
    storey: str | None,
    floor_z: float,
    probe_distances: Sequence[float],
) -> tuple[Space | None, Space | None]:
    """The space of the floor at ``floor_z`` [m] beyond a wall ``depth`` thick, probing ``towards``.

    Probes at each of ``probe_distances`` [m] beyond the wall face, nearest first; when none
    finds a space of that floor, the second value is a space of another floor one of them met
    (what a warning names), else None.
    """
    other = None
    for d in probe_distances:
        probe = center + towards * (depth / 2 + d)
        found = spaces.at(probe, storey, floor_z)
        if found is not None:
            return found, None
        other = other or spaces.elsewhere(probe, floor_z)
    return None, other


def _fill_from_boundaries(
    door: DoorInput,
    ids: list[str | None],
    spaces: SpaceIndex,
    center: npt.NDArray[np.float64],
    normal: npt.NDArray[np.float64],
    depth: float,
    floor_z: float,
) -> None:
    """Fill the sides the probes left empty (``ids`` in place) with the boundaries' spaces on this floor."""
    for hint in sorted(door.boundary_spaces):
        free = [i for i, s in enumerate(ids) if s is None]
        hint_space = spaces.by_id.get(hint)
        if not free:
            break
        if hint in ids or hint_space is None or not opens_at(hint_space, floor_z):
            continue  # a space of another floor is no side of this door
        side = min(
            free,
            key=lambda i: hint_space.footprint.distance(
                Point(*(center + (1.0 if i == 0 else -1.0) * normal * depth))
            ),
        )
        ids[side] = hint


def merge_duplicates(doors: Sequence[Door], inputs: Sequence[DoorInput]) -> tuple[list[Door], list[str]]:
    """The doors with each group standing at one place merged into one, and a warning per merge.

    Some exports hold two IfcDoor in one opening (one of them aggregated into a curtain wall).
    Doors whose centres lie within DUPLICATE_DISTANCE on one floor, with parallel axes, are one;
    the one standing on its own is kept (then the one whose spaces and swing are known, then the
    lowest GlobalId), and it takes the other's spaces when it found none itself.
    ``inputs[i]`` is what ``doors[i]`` was built from.
    """
    if len(doors) < 2:
        return list(doors), []
    xyz = np.array([(*d.center, 0.0 if d.floor_z is None else d.floor_z) for d in doors])
    xyz[:, 2] *= DUPLICATE_DISTANCE / FLOOR_TOLERANCE  # a floor apart counts as far apart
    pairs = close_pairs(xyz, DUPLICATE_DISTANCE)
    axes = np.array([d.axis for d in doors])
    if len(pairs):
        parallel = np.abs(np.einsum("ij,ij->i", axes[pairs[:, 0]], axes[pairs[:, 1]])) > 0.9
        pairs = pairs[parallel]
    parent = np.arange(len(doors))

    def root(i: int) -> int:
        while parent[i] != i:
            i = int(parent[i])
        return i

    for a, b in pairs.tolist():
        ra, rb = root(a), root(b)
        parent[max(ra, rb)] = min(ra, rb)
    groups: dict[int, list[int]] = {}
    for i in range(len(doors)):
        groups.setdefault(root(i), []).append(i)
    kept: list[Door] = []
    warnings: list[str] = []
    for members in groups.values():
        if len(members) == 1:
            kept.append(doors[members[0]])
            continue
        members.sort(
            key=lambda i: (
                inputs[i].part_of is not None,
                not doors[i].connects,
                doors[i].swings_into is None,
                doors[i].global_id,
            )
        )
        best = doors[members[0]]
        if not best.connects:
            donor = next((doors[i] for i in members if doors[i].connects), None)
            if donor is not None:
                best = dataclasses.replace(best, connects=donor.connects)
        others = ", ".join(inputs[i].label for i in members[1:])
        warnings.append(f"{inputs[members[0]].label}: {others} stands at the same place; merged into it")
        kept.append(best)
    order = {d.global_id: i for i, d in enumerate(doors)}
    return sorted(kept, key=lambda d: order[d.global_id]), warnings


def close_pairs(points: npt.NDArray[np.float64], radius: float) -> npt.NDArray[np.int64]:
    """``(m, 2)`` indices ``i < j`` of the points at most ``radius`` apart (Euclidean), in no set order.

    What ``scipy.spatial.KDTree.query_pairs`` finds, without importing ``scipy.spatial`` (0.27 s,
    more than the whole read of most models) for a few hundred doors. The points are sorted by x;
    step ``k`` compares each point with the ``k``-th next one and stops at the first step where no
    two are within ``radius`` in x, since none further on can be. Memory stays O(n); time is
    O(n) a step, and there are as many steps as points share an x slab ``radius`` wide (a few).
    """
    order = np.argsort(points[:, 0], kind="stable")
    ranked = points[order]
    found = [np.zeros((0, 2), dtype=np.int64)]
    for k in range(1, len(ranked)):
        near = np.flatnonzero(ranked[k:, 0] - ranked[:-k, 0] <= radius)
        if not len(near):
            break
        apart = ranked[near + k] - ranked[near]
        hits = near[np.einsum("ij,ij->i", apart, apart) <= radius * radius]
        firsts, seconds = order[hits], order[hits + k]
        found.append(np.column_stack([np.minimum(firsts, seconds), np.maximum(firsts, seconds)]))
    return np.concatenate(found)
