"""Rasterise a storey of the building model into an occupancy grid.

What a wheeled robot's lidar meets is what blocks it: the walls, curtain-wall parts and columns
whose body overlaps a height band above the storey's floor (default 0.1-1.8 m), so that slabs,
ceilings and anything overhead do not fill the rooms. Then, in this order:

* a cell whose centre lies in a wall footprint, or that a footprint's outline passes through,
  is OCCUPIED (the outline keeps a 2 cm glass plate a continuous, 4-connected wall);
* a cell whose centre lies in a space footprint, and is not a wall, is FREE;
* each door's opening is FREE whatever the wall says (exporters often leave walls uncut, and a
  plan projection of the whole body keeps the lintel): the rectangle ``center ± width/2`` along
  the door's axis and ``± (depth/2 + door_margin)`` along its normal;
* each door's **doorway** (the opening widened to ``door_approach`` beyond each wall face) is
  marked on the grid's ``doorway`` layer: there the costmap keeps the robot no farther from glass
  than from a wall it sees, so the glass margin does not close a door set in a glass partition;
* each opening no door fills (an archway: a passage of kind ``opening``) is FREE as a door's is,
  the rectangle ``center ± width/2`` along its axis by its host's thickness plus ``door_margin``;
* each passage's shared edge is FREE where no wall stands, so a sliver gap between two space
  footprints does not cut a corridor in two;
* every other cell is OCCUPIED when enclosed (shafts, gaps behind walls) and UNKNOWN when a
  4-connected flood fill from the grid border reaches it through such cells (outside the building);
* a lift's shaft (``VerticalConnection.shaft``; not a stairwell's) is OCCUPIED on every storey it serves, outside the
  doorways and the storey's other spaces: Revit files the shaft under one storey, where it would
  be free floor, and a robot is put down after a ride at the nearest free floor to the landing
  door (``navigation/free_floor.py``), which must lie on the landing's side, not in the shaft.

Polygons are filled by an even-odd scanline (Foley et al., *Computer Graphics*, §3.6) that is
vectorised over every edge and row of every polygon at once: each row's crossings are sorted,
paired into spans and summed into a difference image, so overlapping walls simply add up. Cells
follow :mod:`birs_core.mapping.grid` (row 0 at the south edge).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry.base import BaseGeometry

from birs_core.bim.model import Building, Door, Passage, PassageKind, Space, Storey, Wall
from birs_core.bim.vertical import lift_shafts
from birs_core.mapping.errors import EmptyStoreyError, GridTooLargeError, MapConfigError, StoreyNotFoundError
from birs_core.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

__all__ = [
    "GridConfig",
    "band_walls",
    "find_storey",
    "geometry_mask",
    "rasterize_building",
    "rasterize_storey",
    "storey_doors",
]

_POLYGON_TYPE_ID = 3  # shapely.get_type_id of a Polygon
_OUTLINE_STEP = 0.5  # outline sample spacing [cells]; below 1 so samples never skip a cell


@dataclass(frozen=True, slots=True)
class GridConfig:
    """How a storey becomes an occupancy grid."""

    resolution: float = 0.05  # cell size [m]
    band_min: float = 0.1  # bottom of the lidar's height band, above the storey's floor [m]
    band_max: float = 1.8  # top of the height band, above the storey's floor [m]
    margin: float = 1.0  # extra border around the storey's spaces and walls [m]
    door_margin: float = 0.1  # a door opening reaches this far beyond each wall face [m]
    # the doorway layer reaches this far beyond each wall face [m]: at least the Jackal's inscribed
    # radius plus the costmap's glass margin (0.516 m), so that the robot's way into a door in glass
    # starts where the glass band ends
    door_approach: float = 0.7
    passage_tolerance: float = 0.1  # gap between two spaces' footprints still bridged at a passage [m]
    furniture: bool = False  # let furniture records (see furniture_classes) block the robot too
    furniture_classes: tuple[str, ...] = (  # Wall.ifc_class values that are furniture
        "IfcFurnishingElement",
        "IfcFurniture",
        "IfcSystemFurnitureElement",
    )
    max_cells: int = 64_000_000  # refuse grids larger than this (64 M cells is 64 MB per layer)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.resolution) and self.resolution > 0):
            raise MapConfigError(f"resolution must be a positive number of metres, got {self.resolution}")
        if not self.band_min < self.band_max:
            raise MapConfigError(
                f"height band must have band_min < band_max, got {self.band_min}, {self.band_max}"
            )
        for name in ("margin", "door_margin", "door_approach", "passage_tolerance"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise MapConfigError(f"{name} must be a non-negative number of metres, got {value}")
        if self.max_cells <= 0:
            raise MapConfigError(f"max_cells must be positive, got {self.max_cells}")


def find_storey(building: Building, key: str) -> Storey:
    """The storey whose GlobalId or name is ``key`` (GlobalId first, then an exact, unique name)."""
    for storey in building.storeys:
        if storey.global_id == key:
            return storey
    named = [s for s in building.storeys if s.name == key]
    if len(named) == 1:
        return named[0]
    names = ", ".join(repr(s.name) for s in building.storeys) or "none"
    if named:
        raise StoreyNotFoundError(f"{len(named)} storeys are named {key!r}: give a GlobalId instead")
    raise StoreyNotFoundError(f"no storey {key!r} in {building.name!r} (storeys: {names})")


def band_walls(building: Building, storey: Storey, config: GridConfig) -> tuple[Wall, ...]:
    """The walls whose body ``[z_min, z_max]`` overlaps the storey's height band, whichever storey holds them.

    A wall spanning two storeys blocks both; a bulkhead above ``band_max`` or a slab below
    ``band_min`` does not.
    """
    low = storey.elevation + config.band_min
    high = storey.elevation + config.band_max
    return tuple(
        w
        for w in building.walls
        if w.z_min < high
        and w.z_max > low
        and not w.footprint.is_empty
        and (config.furniture or w.ifc_class not in config.furniture_classes)
    )


def storey_doors(building: Building, storey: Storey) -> tuple[Door, ...]:
    """The doors of a storey: contained in it, uncontained and opening into one of its spaces, or
    joining only spaces of it whatever storey contains them (xbim House files a ground-floor door
    under the floor above)."""
    here = {s.global_id for s in building.spaces_on(storey.global_id)}
    known = {s.global_id for s in building.spaces}

    def belongs(door: Door) -> bool:
        sides = {c for c in door.connects if c in known}
        if door.storey == storey.global_id:
            return True
        if door.storey is None:
            return bool(here & sides)
        return bool(sides) and sides <= here

    return tuple(d for d in building.doors if belongs(d))


def rasterize_storey(building: Building, storey_id: str, config: GridConfig | None = None) -> OccupancyGrid:
    """The occupancy grid of one storey (by GlobalId), covering its spaces and band walls plus a margin."""
    config = config or GridConfig()
    try:
        storey = building.storey(storey_id)
    except KeyError:
        raise StoreyNotFoundError(f"no storey with GlobalId {storey_id!r} in {building.name!r}") from None
    spaces = building.spaces_on(storey.global_id)
    walls = band_walls(building, storey, config)
    if not spaces and not walls:
        raise EmptyStoreyError(f"storey {storey.name!r} has no spaces and no walls in the height band")
    origin, shape = _frame(spaces, walls, config, storey)
    return _rasterize(building, storey, spaces, walls, origin, shape, config)


def rasterize_building(building: Building, config: GridConfig | None = None) -> dict[str, OccupancyGrid]:
    """Every storey's grid, keyed by storey GlobalId; storeys with nothing to map are left out."""
    config = config or GridConfig()
    grids: dict[str, OccupancyGrid] = {}
    for storey in building.storeys:
        try:
            grids[storey.global_id] = rasterize_storey(building, storey.global_id, config)
        except EmptyStoreyError:
            continue
    return grids


def geometry_mask(
    geometries: Iterable[BaseGeometry],
    origin: tuple[float, float],
    resolution: float,
    shape: tuple[int, int],
    *,
    outline: bool = False,
) -> npt.NDArray[np.bool_]:
    """``(H, W) bool``: cells whose centre lies in any of the polygons, plus, with ``outline``,
    every cell a polygon's boundary passes through.

    Non-polygonal parts (lines, points) are ignored. Origin [m], resolution [m/cell].

    >>> from shapely.geometry import box
    >>> geometry_mask([box(0.0, 0.0, 0.2, 0.1)], (0.0, 0.0), 0.1, (2, 3)).astype(int)
    array([[1, 1, 0],
           [0, 0, 0]])
    """
    part, p0, p1 = _polygon_edges(geometries)
    o = np.asarray(origin, dtype=np.float64)
    a = (p0 - o) / resolution
    b = (p1 - o) / resolution
    mask = _scanline_fill(part, a, b, shape)
    if outline:
        _draw_outline(mask, a, b)
    return mask


def _frame(
    spaces: Sequence[Space], walls: Sequence[Wall], config: GridConfig, storey: Storey
) -> tuple[tuple[float, float], tuple[int, int]]:
    """Grid origin [m] and ``(H, W)``: the extent plus margin, snapped to whole cells of the world frame."""
    geoms = np.array([s.footprint for s in spaces] + [w.footprint for w in walls], dtype=object)
    min_x, min_y, max_x, max_y = (float(v) for v in shapely.total_bounds(geoms))
    if not all(math.isfinite(v) for v in (min_x, min_y, max_x, max_y)):  # every footprint empty
        raise EmptyStoreyError(f"storey {storey.name!r} has no footprint to map")
    res = config.resolution
    # Whole cells of the world frame, rounded so that the origin reads back exactly from a YAML.
    ox = round(math.floor((min_x - config.margin) / res) * res, 9)
    oy = round(math.floor((min_y - config.margin) / res) * res, 9)
    width = math.ceil((max_x + config.margin - ox) / res)
    height = math.ceil((max_y + config.margin - oy) / res)
    if width * height > config.max_cells:
        raise GridTooLargeError(
            f"storey {storey.name!r} would need {width} x {height} cells at {res} m "
            f"(limit {config.max_cells}): use a coarser resolution"
        )
    return (ox, oy), (height, width)


def _rasterize(
    building: Building,
    storey: Storey,
    spaces: Sequence[Space],
    walls: Sequence[Wall],
    origin: tuple[float, float],
    shape: tuple[int, int],
    config: GridConfig,
) -> OccupancyGrid:
    res = config.resolution
    glass_walls = [w.footprint for w in walls if w.is_glass]
    opaque_walls = [w.footprint for w in walls if not w.is_glass]
    opaque = geometry_mask(opaque_walls, origin, res, shape, outline=True)
    glass = geometry_mask(glass_walls, origin, res, shape, outline=True)
    wall = opaque | glass
    space = geometry_mask([s.footprint for s in spaces], origin, res, shape)
    doors = storey_doors(building, storey)
    door = _door_mask(doors, origin, shape, res, config.door_margin)
    door |= _opening_mask(building, spaces, origin, shape, res, config.door_margin)
    doorway = _door_mask(doors, origin, shape, res, config.door_approach)
    doorway |= _opening_mask(building, spaces, origin, shape, res, config.door_approach)
    passage = _passage_mask(building, storey, spaces, origin, shape, config) & ~wall

    from scipy import ndimage  # 0.2 s to import: not on the path of a cached `birs plan`

    shaft = _shaft_mask(building, storey, spaces, origin, shape, res)
    free = (space & ~wall & ~shaft) | door | passage
    rest = ~free & ~wall
    labels, _ = ndimage.label(rest)  # 4-connected components
    border = np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])
    outside = np.isin(labels, np.unique(border[border > 0]))

    cells = np.full(shape, OCCUPIED, dtype=np.int8)
    cells[free] = FREE
    cells[outside] = UNKNOWN
    cells[shaft & ~free] = OCCUPIED
    return OccupancyGrid(
        storey=storey.global_id,
        storey_name=storey.name,
        resolution=res,
        origin=origin,
        cells=cells,
        glass=glass & ~opaque & (cells == OCCUPIED),
        doorway=doorway,
    )


def _shaft_mask(
    building: Building,
    storey: Storey,
    spaces: Sequence[Space],
    origin: tuple[float, float],
    shape: tuple[int, int],
    resolution: float,
) -> npt.NDArray[np.bool_]:
    """``(H, W) bool``: the shafts of the lifts serving ``storey``, less its other spaces' footprints."""
    ids = {gid for gid, served in lift_shafts(building.verticals).items() if storey.global_id in served}
    shafts = [s.footprint for s in building.spaces if s.global_id in ids]
    if not shafts:
        return np.zeros(shape, dtype=np.bool_)
    others = [s.footprint for s in spaces if s.global_id not in ids]
    rooms = geometry_mask(others, origin, resolution, shape)
    return geometry_mask(shafts, origin, resolution, shape) & ~rooms


def _door_mask(
    doors: Sequence[Door], origin: tuple[float, float], shape: tuple[int, int], res: float, reach: float
) -> npt.NDArray[np.bool_]:
    """``(H, W) bool``: the door openings, each a rectangle through its wall ``reach`` [m] beyond
    each face, plus its centre cell."""
    cuts = [(d.center, d.axis, d.normal, d.width, d.depth) for d in doors]
    return _cut_mask(cuts, origin, shape, res, reach)


def _opening_mask(
    building: Building,
    spaces: Sequence[Space],
    origin: tuple[float, float],
    shape: tuple[int, int],
    res: float,
    reach: float,
) -> npt.NDArray[np.bool_]:
    """``(H, W) bool``: the openings no door fills between two spaces of the storey, cut as doors are."""
    here = {s.global_id for s in spaces}
    cuts = [
        (p.center, p.axis, (-p.axis[1], p.axis[0]), p.width, p.depth)
        for p in building.passages
        if p.kind is PassageKind.OPENING and p.axis is not None and set(p.spaces) <= here
    ]
    return _cut_mask(cuts, origin, shape, res, reach)


Cut = tuple[tuple[float, float], tuple[float, float], tuple[float, float], float, float]
"""An opening through a wall: centre [m], unit axis and normal, width and depth [m]."""


def _cut_mask(
    cuts: Sequence[Cut], origin: tuple[float, float], shape: tuple[int, int], res: float, reach: float
) -> npt.NDArray[np.bool_]:
    """``(H, W) bool``: each cut, ``width`` along its axis by ``depth`` plus ``reach`` [m] beyond each
    face across it, plus its centre cell."""
    if not cuts:
        return np.zeros(shape, dtype=np.bool_)
    c = np.array([k[0] for k in cuts], dtype=np.float64)  # (D, 2) [m]
    along = np.array([k[1] for k in cuts], dtype=np.float64) * np.array([[k[3] / 2] for k in cuts])
    across = np.array([k[2] for k in cuts], dtype=np.float64) * np.array(
        [[max(k[4], 0.0) / 2 + reach] for k in cuts]
    )
    corners = np.stack(
        [c - along - across, c + along - across, c + along + across, c - along + across], axis=1
    )
    o = np.asarray(origin, dtype=np.float64)
    a = (corners - o) / res  # (D, 4, 2) [cells]
    b = np.roll(a, -1, axis=1)
    part = np.repeat(np.arange(len(cuts)), 4)
    mask = _scanline_fill(part, a.reshape(-1, 2), b.reshape(-1, 2), shape)
    _set_cells(mask, np.floor((c - o) / res).astype(np.int64))
    return mask


def _passage_mask(
    building: Building,
    storey: Storey,
    spaces: Sequence[Space],
    origin: tuple[float, float],
    shape: tuple[int, int],
    config: GridConfig,
) -> npt.NDArray[np.bool_]:
    """``(H, W) bool``: where each passage's two footprints, grown by the tolerance, overlap."""
    by_id = {s.global_id: s.footprint for s in spaces}
    passages: list[Passage] = [
        p
        for p in building.passages
        if p.kind is PassageKind.EDGE and p.spaces[0] in by_id and p.spaces[1] in by_id
    ]
    if not passages:
        return np.zeros(shape, dtype=np.bool_)
    grow = config.passage_tolerance + config.resolution  # at least a cell, so the seam is bridged
    first = shapely.buffer(np.array([by_id[p.spaces[0]] for p in passages], dtype=object), grow)
    second = shapely.buffer(np.array([by_id[p.spaces[1]] for p in passages], dtype=object), grow)
    return geometry_mask(list(shapely.intersection(first, second)), origin, config.resolution, shape)


def _polygon_edges(
    geometries: Iterable[BaseGeometry],
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Every ring edge of every polygon: part index ``(E,)``, start and end points ``(E, 2)`` [m]."""
    geoms = np.array(list(geometries), dtype=object)
    parts = shapely.get_parts(geoms) if len(geoms) else geoms
    parts = parts[(shapely.get_type_id(parts) == _POLYGON_TYPE_ID) & ~shapely.is_empty(parts)]
    if len(parts) == 0:
        empty = np.zeros((0, 2), dtype=np.float64)
        return np.zeros(0, dtype=np.int64), empty, empty
    rings, ring_part = shapely.get_rings(parts, return_index=True)
    coords, ring = shapely.get_coordinates(rings, return_index=True)
    same = ring[1:] == ring[:-1]
    return ring_part[ring[:-1][same]].astype(np.int64), coords[:-1][same], coords[1:][same]


def _scanline_fill(
    part: npt.NDArray[np.int64],
    a: npt.NDArray[np.float64],
    b: npt.NDArray[np.float64],
    shape: tuple[int, int],
) -> npt.NDArray[np.bool_]:
    """``(H, W) bool``: cells whose centre is inside (even-odd) any part, from edges ``a → b`` ``(E, 2)`` [cells].

    An edge crosses row ``r`` when the row's centre line ``r + 0.5`` lies in ``[min(v), max(v))``,
    so every closed ring crosses each row an even number of times.
    """
    h, w = shape
    if len(part) == 0:
        return np.zeros(shape, dtype=np.bool_)
    v0, v1 = a[:, 1], b[:, 1]
    first = np.clip(np.ceil(np.minimum(v0, v1) - 0.5), 0, h).astype(np.int64)
    stop = np.clip(np.ceil(np.maximum(v0, v1) - 0.5), 0, h).astype(np.int64)
    count = np.maximum(stop - first, 0)
    edge = np.repeat(np.arange(len(part)), count)
    if len(edge) == 0:
        return np.zeros(shape, dtype=np.bool_)
    row = first[edge] + np.arange(len(edge)) - np.repeat(np.cumsum(count) - count, count)
    t = (row + 0.5 - v0[edge]) / (v1[edge] - v0[edge])
    u = a[edge, 0] + t * (b[edge, 0] - a[edge, 0])
    order = np.lexsort((u, row, part[edge]))
    u, row = u[order], row[order]
    start = np.clip(np.floor(u[0::2] + 0.5), 0, w).astype(np.int64)  # first cell centre right of the crossing
    end = np.clip(np.floor(u[1::2] + 0.5), 0, w).astype(np.int64)
    row = row[0::2]
    size = h * (w + 1)
    cover = np.bincount(row * (w + 1) + start, minlength=size) - np.bincount(
        row * (w + 1) + end, minlength=size
    )
    inside: npt.NDArray[np.bool_] = np.cumsum(cover.reshape(h, w + 1), axis=1)[:, :w] > 0
    return inside


def _draw_outline(
    mask: npt.NDArray[np.bool_], a: npt.NDArray[np.float64], b: npt.NDArray[np.float64]
) -> None:
    """Mark every cell the segments ``a → b`` ``(E, 2)`` [cells] pass through, as 4-connected chains."""
    if len(a) == 0:
        return
    count = np.ceil(np.hypot(*(b - a).T) / _OUTLINE_STEP).astype(np.int64) + 1
    edge = np.repeat(np.arange(len(a)), count)
    k = np.arange(len(edge)) - np.repeat(np.cumsum(count) - count, count)
    t = k / np.maximum(count[edge] - 1, 1)
    p = a[edge] + t[:, None] * (b - a)[edge]  # samples (S, 2) [cells]
    cell = np.floor(p).astype(np.int64)
    # Where consecutive samples step diagonally, add the corner cell the segment crosses first.
    same = edge[1:] == edge[:-1]
    c0, c1, q0, q1 = cell[:-1][same], cell[1:][same], p[:-1][same], p[1:][same]
    diag = (c0[:, 0] != c1[:, 0]) & (c0[:, 1] != c1[:, 1])
    c0, c1, q0, q1 = c0[diag], c1[diag], q0[diag], q1[diag]
    tx = (np.maximum(c0[:, 0], c1[:, 0]) - q0[:, 0]) / (q1[:, 0] - q0[:, 0])
    ty = (np.maximum(c0[:, 1], c1[:, 1]) - q0[:, 1]) / (q1[:, 1] - q0[:, 1])
    corner = np.where(
        (tx < ty)[:, None], np.stack([c1[:, 0], c0[:, 1]], axis=1), np.stack([c0[:, 0], c1[:, 1]], axis=1)
    )
    _set_cells(mask, np.concatenate([cell, corner]))


def _set_cells(mask: npt.NDArray[np.bool_], ixy: npt.NDArray[np.int64]) -> None:
    """Set ``mask[iy, ix]`` for the cells ``(N, 2)`` as ``(ix, iy)`` that fall inside it."""
    h, w = mask.shape
    keep = (ixy[:, 0] >= 0) & (ixy[:, 0] < w) & (ixy[:, 1] >= 0) & (ixy[:, 1] < h)
    mask[ixy[keep, 1], ixy[keep, 0]] = True
