"""Openings no door fills: archways and pass-throughs, as passages through their wall.

Walls are meshed without their openings (``bim.shapes``) and the map clears only doors, so an
archway would stay solid. An IfcOpeningElement voiding a wall (IfcRelVoidsElement) that nothing
fills (no IfcRelFillsElement) is a :class:`~birs_core.bim.model.Passage` of kind ``opening`` when

* it goes through its host: its part inside the host's footprint is as deep as the host is
  thick across it (a niche is not; nor is a PredefinedType or ObjectType RECESS);
* the robot fits: that part is at least ``min_width`` long along the wall;
* it clears the robot's height band: its bottom at most ``band[0]`` above the floor of the
  spaces on its sides and its top at least ``band[1]`` above it (a window's sill, a hatch are not);
* nothing stands in it: no other wall, curtain wall or column has half its plan in it (Revit
  sets curtain walls in openings they do not fill), and no door stands in it (a door its
  exporter forgot to relate to the opening);
* probing both sides across the wall, as for doors, finds a space of its floor on each, two
  different ones. Openings to the outside join nothing the map has. A shaft open at the
  opening's height whose floor is elsewhere (Office_A's lift: a space from the pit to the roof,
  unfilled openings at each landing, no doors) is no side either, with a warning: joining it
  would be a lift, which ``bim.vertical.find_shafts`` finds from doors only.

Its centre is on the host's mid-plane, its axis along the long side of the cut's minimum
rotated rectangle, its depth the host's thickness there: the rectangle the map frees.

A hole built into a wall's body (an archway in a brick wall's elevation, no IfcOpeningElement:
:func:`body_holes`) is such an opening too: where the body's plan has no solid in the robot's
height band (its footprint there, ``Mesh.section``), each piece of that gap goes through the same
checks, cut through the body's whole plan (``OpeningInput.host_plan``), its name "opening in" the
wall's.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely
from shapely import STRtree
from shapely.geometry import MultiPolygon, Polygon

from birs_core.bim.doors import WALL_REACH, SpaceIndex, blocks_at, on_floor, probe_side
from birs_core.bim.geometry import as_areal, chord_through
from birs_core.bim.model import Door, Passage, PassageKind, Space, Wall

__all__ = ["OpeningInput", "body_holes", "open_passages"]

THROUGH = 0.9  # the cut must be this share of the host's thickness deep (less: a niche)
STANDS_IN = 0.5  # an element with this share of its plan inside the opening stands in it
DOOR_REACH = 0.2  # a door whose centre is this close to the cut stands in it [m]
HOLE_SLIVER = 0.02  # a gap between a body's plan and its band section narrower than this is none [m]


@dataclass(frozen=True, slots=True)
class OpeningInput:
    """What the IFC says of one unfilled opening, in metres and the world frame."""

    global_id: str
    name: str
    storey: str | None  # the storey of its host
    host: str  # GlobalId of the wall it voids
    footprint: Polygon | MultiPolygon  # plan of its body [m]
    z_range: tuple[float, float]  # lowest and highest point of its body [m]
    recess: bool  # PredefinedType or ObjectType RECESS: it does not go through
    host_plan: Polygon | MultiPolygon | None = None  # a hole in the body: the host's whole plan [m]

    @property
    def label(self) -> str:
        """``opening GID (name)`` for warnings."""
        return f"opening {self.global_id}" + ("" if self.name == self.global_id else f" ({self.name})")


@dataclass(frozen=True, slots=True)
class _Cut:
    """Where an opening goes through its host: the rectangle the map frees."""

    center: npt.NDArray[np.float64]  # on the host's mid-plane [m]
    axis: npt.NDArray[np.float64]  # unit vector along the wall
    normal: npt.NDArray[np.float64]  # unit vector across it
    width: float  # [m]
    depth: float  # the host's thickness [m]
    plan: Polygon | MultiPolygon  # the opening's part inside the host [m]


def open_passages(
    openings: Sequence[OpeningInput],
    spaces: SpaceIndex,
    walls: STRtree,
    wall_records: Sequence[Wall],
    doors: Sequence[Door],
    band: tuple[float, float],
    min_width: float,
    probe_distances: Sequence[float],
) -> tuple[list[Passage], list[str]]:
    """The passages of the openings that are ways through their wall (module notes), and warnings.

    ``walls`` indexes the footprints of ``wall_records`` in order. A warning names each opening
    open at floor level with one space on both sides; one to the outside is left out unsaid.
    """
    hosts = {w.global_id: w for w in wall_records}
    door_xy = np.array([d.center for d in doors], dtype=np.float64).reshape(-1, 2)
    found: list[Passage] = []
    warnings: list[str] = []
    for opening in openings:
        host = hosts.get(opening.host)
        if opening.recess or host is None:
            continue
        if opening.host_plan is not None:  # the host's footprint is its band section, without the hole
            host = dataclasses.replace(host, footprint=opening.host_plan)
        cut = through_cut(opening, host, min_width)
        if cut is None or _occupied(cut, opening, host, walls, wall_records, door_xy):
            continue
        sides = _sides(opening, cut, spaces, band, probe_distances, warnings)
        passage = _passage(opening, cut, sides, band)
        if passage is not None:
            found.append(passage)
    return sorted(found, key=lambda p: (p.spaces, p.global_id or "")), warnings


def body_holes(
    wall: Wall, plan: Polygon | MultiPolygon, bands: Sequence[tuple[float, float]]
) -> list[OpeningInput]:
    """The holes of ``wall``'s body in the robot's height ``bands`` (``(low, high)`` [m]), as openings.

    ``wall.footprint`` is the body's section in the bands, ``plan`` its whole plan: each piece of
    ``plan`` the section lacks (slivers under :data:`HOLE_SLIVER` left out) is free at every
    height of the bands the body crosses, so its ``z_range`` is from the lower of the body's bottom
    and the lowest band's low to the highest band's high. Pieces that are not ways through the
    wall (a notch, a hole to the outside) are left out by :func:`open_passages` as openings are.
    """
    crossed = [(a, b) for a, b in bands if a < wall.z_max and b > wall.z_min]
    if not crossed or plan.area - wall.footprint.area <= HOLE_SLIVER * HOLE_SLIVER:
        return []
    try:
        gap = as_areal(shapely.difference(plan, wall.footprint))
        gap = as_areal(
            gap.buffer(-HOLE_SLIVER / 2, join_style="mitre").buffer(HOLE_SLIVER / 2, join_style="mitre")
        )
    except shapely.errors.GEOSException:
        return []  # an invalid footprint GEOS cannot cut: no hole to say
    z_range = (min(wall.z_min, *(a for a, _ in crossed)), max(b for _, b in crossed))
    name = wall.name or wall.global_id
    pieces = [g for g in getattr(gap, "geoms", [gap]) if not g.is_empty]
    pieces.sort(key=lambda g: (round(g.centroid.x, 3), round(g.centroid.y, 3)))  # stable numbering
    return [
        OpeningInput(
            global_id=f"{wall.global_id}-hole{k}",
            name=f"opening in {name}",
            storey=wall.storey,
            host=wall.global_id,
            footprint=piece,
            z_range=z_range,
            recess=False,
            host_plan=plan,
        )
        for k, piece in enumerate(pieces, 1)
    ]


def _sides(
    opening: OpeningInput,
    cut: _Cut,
    spaces: SpaceIndex,
    band: tuple[float, float],
    probe_distances: Sequence[float],
    warnings: list[str],
) -> list[Space | None]:
    """The spaces of the opening's floor on its two sides (None: none there), warning in ``warnings``
    of a shaft open there whose floor is elsewhere and of one space on both sides."""
    floor, storey = opening.z_range[0], opening.storey
    probed = [
        probe_side(spaces, cut.center, sign * cut.normal, cut.depth, storey, floor, probe_distances)[0]
        for sign in (1.0, -1.0)
    ]
    sides = [s if s is None or on_floor(s, floor) else None for s in probed]
    if not _clears(opening, probed, band):
        return sides  # a window, a hatch: nothing to say
    shafts = [s for s, kept in zip(probed, sides, strict=True) if s is not None and kept is None]
    if shafts:
        warnings.append(
            f"{opening.label}: opens into {shafts[0].display_name!r}, whose floor is "
            f"{shafts[0].floor_z - floor:+.2f} m from its bottom (a shaft's landing?); no passage"
        )
    plus, minus = sides
    if plus is not None and minus is not None and plus.global_id == minus.global_id:
        warnings.append(f"{opening.label}: the same space {plus.display_name!r} on both sides")
    return sides


def through_cut(opening: OpeningInput, host: Wall, min_width: float) -> _Cut | None:
    """The opening's rectangle through ``host``; None when it misses it, is too narrow or stops inside."""
    try:
        plan = as_areal(shapely.intersection(opening.footprint, host.footprint))
    except shapely.errors.GEOSException:
        return None  # an invalid footprint GEOS cannot cut: no rectangle to free
    if plan.is_empty or plan.area <= 0:
        return None
    ring = shapely.get_coordinates(shapely.minimum_rotated_rectangle(plan))
    if len(ring) < 5:
        return None  # degenerate: a line or a point
    sides = ring[1:3] - ring[0:2]  # two adjacent sides
    lengths = np.hypot(sides[:, 0], sides[:, 1])
    k = int(np.argmax(lengths))
    width = float(lengths[k])
    if width < min_width or width <= 0:
        return None
    axis = sides[k] / width
    normal = np.array([-axis[1], axis[0]])
    center = ring[:4].mean(axis=0)
    span = chord_through(
        host.footprint, (float(center[0]), float(center[1])), (float(normal[0]), float(normal[1])), WALL_REACH
    )
    if span is None:
        return None
    thickness = span[1] - span[0]
    if float(lengths[1 - k]) < THROUGH * thickness:
        return None  # a niche: the wall goes on behind it
    return _Cut(center + normal * (span[0] + span[1]) / 2, axis, normal, width, thickness, plan)


def _occupied(
    cut: _Cut,
    opening: OpeningInput,
    host: Wall,
    walls: STRtree,
    wall_records: Sequence[Wall],
    door_xy: npt.NDArray[np.float64],
) -> bool:
    """Whether a door, a wall, a curtain wall or a column stands in the opening."""
    near = cut.plan.buffer(DOOR_REACH)
    if len(door_xy) and np.any(shapely.contains_xy(near, door_xy[:, 0], door_xy[:, 1])):
        return True
    for i in walls.query(opening.footprint):
        wall = wall_records[int(i)]
        if wall.global_id == host.global_id or not blocks_at(wall, opening.z_range[0]):
            continue
        inside = wall.footprint.intersection(opening.footprint).area
        if inside > 0 and inside >= STANDS_IN * min(wall.footprint.area, cut.plan.area):
            return True
    return False


def _clears(opening: OpeningInput, sides: Sequence[Space | None], band: tuple[float, float]) -> bool:
    """Whether the opening leaves the robot's height band free above the floor of its sides."""
    floors = [s.floor_z for s in sides if s is not None]
    if not floors:
        return False
    floor = max(floors)
    bottom, top = opening.z_range
    return bottom <= floor + band[0] and top >= floor + band[1]


def _passage(
    opening: OpeningInput, cut: _Cut, sides: Sequence[Space | None], band: tuple[float, float]
) -> Passage | None:
    """The passage through ``cut`` between two different spaces, when the opening clears the band."""
    plus, minus = sides
    if plus is None or minus is None or plus.global_id == minus.global_id:
        return None
    if not _clears(opening, sides, band):
        return None
    first, second = sorted((plus.global_id, minus.global_id))
    return Passage(
        spaces=(first, second),
        storey=opening.storey or plus.storey,
        center=(float(cut.center[0]), float(cut.center[1])),
        width=cut.width,
        kind=PassageKind.OPENING,
        global_id=opening.global_id,
        name=opening.name,
        axis=(float(cut.axis[0]), float(cut.axis[1])),
        depth=cut.depth,
    )
