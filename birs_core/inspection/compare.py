"""As-built against as-planned: a mission's scans compared with the model's walls, room by room.

Each kept scan's returns are placed in the map frame with the pose estimate and set against the
storey's occupancy grid rasterised from the model (walls in the robot's height band,
:mod:`birs_core.mapping.rasterize`):

* **unexpected**: a return on the model's free floor farther than the tolerance from any planned
  obstacle (the Euclidean distance transform of the free floor gives each hit's distance to the
  nearest one). Cells hit at least ``min_hits`` times are clustered (8-connected,
  :func:`scipy.ndimage.label`); a cluster's centre and area are those of the minimum rotated
  rectangle of its cells (a box seen on two sides spans its whole footprint);
* **missing**: a beam that runs on past the model's first opaque wall on its way (the model's
  range, traced with the simulated lidar's own caster, :func:`birs_core.navigation.lidar.cast`,
  is shorter than the measured one by more than the tolerance, measured across the wall: a
  position error ``e`` moves an oblique beam's end by ``e / cos`` along it). The wall cell it went through
  names the IfcWall; its passes are binned along the wall and a stretch is missing where the
  passes outnumber the returns that confirmed the wall, over a run of stretches at least
  ``min_missing_length`` long (a beam slipping past a jamb opens one stretch);
* **coverage**: the share of a room's outline backed by an opaque wall next to which a
  confirming return or a pass fell, on the room's side of the wall.

Glass is neither: its cells are obstacles for the distance transform (a return on a mullion is
expected) and no wall for the caster (a beam through a curtain wall passes nothing). The pose's
uncertainty widens the tolerance of each return by ``std_factor`` times its position std plus
range times heading std, and scans whose position std exceeds ``max_position_std`` are left out. Everything is
vectorised over scans and beams (chunks of ``chunk_scans`` scans); only the caster loops over
scans, one compiled call each, and traces every ``trace_every``-th beam (the caster is most of
the time; half the beams still put a pass every 4 cm at 5 m, against 10 cm stretches).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import shapely
from scipy import ndimage

from birs_core.bim.model import Building, Space, Wall
from birs_core.inspection.errors import InspectionError, ModelMismatch
from birs_core.inspection.scans import ScanLog, model_fingerprint
from birs_core.mapping.grid import FREE, OCCUPIED, OccupancyGrid
from birs_core.mapping.rasterize import GridConfig, band_walls, geometry_mask, rasterize_storey, storey_doors
from birs_core.navigation.lidar import cast

__all__ = [
    "CompareConfig",
    "Comparison",
    "Missing",
    "RoomResult",
    "StoreyModel",
    "Unexpected",
    "compare_scans",
    "storey_model",
]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class CompareConfig:
    """How scans are set against the model; every distance in metres."""

    tolerance: float = 0.1  # a return this close to a planned wall (plus the pose's std) fits it [m]
    std_factor: float = 2.0  # the tolerance is widened by this many of the pose's std (2: ~95 %) [-]
    max_position_std: float = 0.3  # scans whose position std is larger are left out [m]
    max_range: float = 8.0  # returns and passes farther from the robot are not compared [m]
    min_hits: int = 2  # returns a cell needs to count as seen occupied [-]
    min_cluster_cells: int = 4  # cells an unexpected cluster needs [-]
    min_cluster_size: float = 0.15  # longest side an unexpected cluster needs [m]
    # a thin cluster (short side at most leaf_depth) no longer than a door, all within its width
    # of the door's centre, is the open leaf, which the model does not draw: not reported
    ignore_door_leaves: bool = True
    leaf_depth: float = 0.2  # [m]
    bin_length: float = 0.1  # passes and returns are counted per stretch of wall this long [m]
    min_passes: int = 2  # beams through a stretch needed to call it missing [-]
    min_missing_length: float = 0.3  # shorter missing stretches are not reported [m]
    min_incidence: float = 0.25  # |cos| of a pass's angle to the wall's normal; grazing beams lie [-]
    trace_every: int = 2  # every n-th beam is traced through the model (0.5° apart: 4 cm at 5 m) [-]
    chunk_scans: int = 256  # scans placed at once [-]
    chunk_beams: int = 262_144  # ... and at most this many beams at once (~10 MB of arrays each) [-]
    grid: GridConfig = field(default_factory=GridConfig)  # how the model is rasterised

    def __post_init__(self) -> None:
        lengths = ("tolerance", "std_factor", "max_position_std", "max_range", "min_cluster_size", "leaf_depth",
                   "bin_length", "min_missing_length")  # fmt: skip
        for name in lengths:
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0.0):
                raise InspectionError(f"{name} must be a non-negative number of metres, got {value!r}")
        if not self.bin_length > 0.0 or not self.max_range > 0.0:
            raise InspectionError("bin_length and max_range must be > 0 [m]")
        for name in (
            "min_hits",
            "min_cluster_cells",
            "min_passes",
            "trace_every",
            "chunk_scans",
            "chunk_beams",
        ):
            if getattr(self, name) < 1:
                raise InspectionError(f"{name} must be >= 1")
        if not 0.0 <= self.min_incidence <= 1.0:
            raise InspectionError("min_incidence must be in [0, 1]")


@dataclass(frozen=True, slots=True)
class Unexpected:
    """Something the robot saw on the model's free floor: a wall not planned, a pallet, material."""

    storey: str  # GlobalId
    room: str | None  # GlobalId of the space holding the centre (else the nearest one)
    center: tuple[float, float]  # [m]
    area_m2: float  # of the minimum rotated rectangle of its cell centres [m²]
    size: tuple[float, float]  # that rectangle's sides, longest first [m]
    hits: int  # returns that fell in it


@dataclass(frozen=True, slots=True)
class Missing:
    """A planned opaque wall the beams went through over ``length_m``."""

    storey: str  # GlobalId
    room: str | None  # GlobalId of the room the robot faced it from
    wall: str  # the IfcWall's GlobalId
    wall_name: str
    length_m: float  # total length of the stretches passed through [m]
    center: tuple[float, float]  # middle of the passes [m]
    extent: tuple[float, float, float, float]  # bounds of the passes (min x, min y, max x, max y) [m]
    passes: int  # beams through it


@dataclass(frozen=True, slots=True)
class RoomResult:
    """One scanned room: how much of its walls was seen and what differs."""

    storey: str  # GlobalId
    global_id: str  # the IfcSpace
    name: str  # display name
    coverage: float | None  # share of its opaque wall length observed; None: it has none [-]
    unexpected: tuple[Unexpected, ...]
    missing: tuple[Missing, ...]


@dataclass(frozen=True, slots=True)
class Comparison:
    """The deviations of one mission, room by room."""

    mission: str
    rooms: tuple[RoomResult, ...]
    scans_used: int
    scans_skipped: int  # pose too uncertain
    tolerance: float  # [m]


@dataclass(frozen=True, slots=True, eq=False)
class StoreyModel:
    """What the comparison needs of one storey, computed once per storey."""

    grid: OccupancyGrid
    walls: tuple[Wall, ...]  # opaque band walls, indexed by wall_id
    wall_id: npt.NDArray[np.int32]  # (H, W): index into walls of each opaque wall cell, -1 elsewhere
    planned: npt.NDArray[np.bool_]  # (H, W): what the lidar should see (opaque walls and fill)
    clearance: FloatArray  # (H, W): distance from each free cell centre to the nearest obstacle [m]
    axis: FloatArray  # (N, 2): each wall's long direction (unit)
    spaces: tuple[Space, ...]
    doors: FloatArray  # (D, 3): each door's centre [m] and width [m], where an open leaf stands


def storey_model(building: Building, storey: str, config: GridConfig | None = None) -> StoreyModel:
    """Rasterise the storey and label each opaque wall's cells (a few dozen walls: one mask each)."""
    cfg = config or GridConfig()
    grid = rasterize_storey(building, storey, cfg)
    walls = tuple(w for w in band_walls(building, building.storey(storey), cfg) if not w.is_glass)
    wall_id = np.full(grid.shape, -1, dtype=np.int32)
    for k, wall in enumerate(walls):
        mask = geometry_mask([wall.footprint], grid.origin, grid.resolution, grid.shape, outline=True)
        wall_id[mask & (wall_id < 0)] = k
    planned = (grid.cells == OCCUPIED) & ~grid.glass
    wall_id[~planned] = -1
    clearance = ndimage.distance_transform_edt(grid.cells == FREE) * grid.resolution
    axis = np.tile([1.0, 0.0], (len(walls), 1))
    for k, wall in enumerate(walls):
        envelope = shapely.oriented_envelope(wall.footprint)  # a sliver's is a line, a dot's a point
        ring = envelope.exterior if envelope.geom_type == "Polygon" else envelope
        corners = np.asarray(shapely.get_coordinates(ring), dtype=np.float64)[:3]
        sides = np.diff(corners, axis=0).reshape(-1, 2)
        if sides.shape[0] == 0:
            continue  # no direction to speak of: along x
        longest = sides[int(np.argmax(np.hypot(sides[:, 0], sides[:, 1])))]
        norm = float(np.hypot(*longest))
        axis[k] = longest / norm if norm > 0.0 else (1.0, 0.0)
    return StoreyModel(
        grid=grid,
        walls=walls,
        wall_id=wall_id,
        planned=planned,
        clearance=np.asarray(clearance, dtype=np.float64),
        axis=axis,
        spaces=building.spaces_on(storey),
        doors=np.array(
            [(*d.center, d.width) for d in storey_doors(building, building.storey(storey))]
        ).reshape(-1, 3),
    )


@dataclass(slots=True)
class _Evidence:
    """Counts gathered over the scans of one storey, chunk by chunk.

    Each wall is cut into stretches of ``bin_length`` along its axis, numbered one wall after
    the other (wall ``k``'s first stretch is ``offset[k]``), so that returns confirming a wall
    are counted per stretch without being kept.
    """

    hits: npt.NDArray[np.int64]  # (H*W,) unexpected returns per cell
    seen: npt.NDArray[np.bool_]  # (H*W,) cells before a wall face a return confirmed or a beam passed
    centre: FloatArray  # (N, 2) each wall's centroid [m]
    start: FloatArray  # (N,) where each wall's first stretch begins along its axis [m]
    offset: npt.NDArray[np.int64]  # (N + 1,) first stretch number of each wall, then the total
    fits: npt.NDArray[np.int64]  # (offset[-1],) confirming returns per stretch
    pass_bin: list[npt.NDArray[np.int64]] = field(default_factory=list)
    pass_wall: list[npt.NDArray[np.int64]] = field(default_factory=list)
    pass_xy: list[FloatArray] = field(default_factory=list)
    pass_room: list[npt.NDArray[np.int32]] = field(default_factory=list)

    @classmethod
    def empty(cls, model: StoreyModel, bin_length: float) -> _Evidence:
        n = len(model.walls)
        centre = np.array([w.footprint.centroid.coords[0] for w in model.walls]).reshape(n, 2)
        start = np.zeros(n)
        count = np.ones(n, dtype=np.int64)
        for k, wall in enumerate(model.walls):  # a few dozen walls
            corners = np.asarray(shapely.get_coordinates(wall.footprint), dtype=np.float64)
            along = (corners - centre[k]) @ model.axis[k]
            start[k] = along.min()
            count[k] = math.floor((along.max() - along.min()) / bin_length) + 1
        offset = np.concatenate(([0], np.cumsum(count)))
        cells = model.grid.shape[0] * model.grid.shape[1]
        return cls(
            hits=np.zeros(cells, np.int64),
            seen=np.zeros(cells, np.bool_),
            centre=centre,
            start=start,
            offset=offset,
            fits=np.zeros(int(offset[-1]), np.int64),
        )

    def stretch(
        self, model: StoreyModel, wall: npt.NDArray[np.int64], xy: FloatArray, bin_length: float
    ) -> npt.NDArray[np.int64]:
        """The stretch number of points ``xy (M, 2)`` on walls ``wall (M,)``."""
        along = ((xy - self.centre[wall]) * model.axis[wall]).sum(axis=1) - self.start[wall]
        last = self.offset[wall + 1] - self.offset[wall] - 1
        index: npt.NDArray[np.int64] = self.offset[wall] + np.clip(
            np.floor(along / bin_length).astype(np.int64), 0, last
        )
        return index


def _cells(grid: OccupancyGrid, xy: FloatArray) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.bool_]]:
    """Flat cell index of points ``(N, 2)`` and whether each is inside the grid."""
    h, w = grid.shape
    ix = np.floor((xy[:, 0] - grid.origin[0]) / grid.resolution).astype(np.int64)
    iy = np.floor((xy[:, 1] - grid.origin[1]) / grid.resolution).astype(np.int64)
    inside = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
    return np.where(inside, iy * w + ix, 0), inside


def _gather(
    model: StoreyModel, log: ScanLog, scans: npt.NDArray[np.int64], cfg: CompareConfig, ev: _Evidence
) -> None:
    """Place one chunk of scans and add their evidence."""
    grid = model.grid
    res = grid.resolution
    pose = log.pose[scans]
    ranges = log.ranges[scans].astype(np.float64)
    reach = min(log.range_max, cfg.max_range)  # the caster stops there: farther walls are not compared
    traced = log.angles[:: cfg.trace_every]
    model_r = np.stack([cast(model.planned, res, grid.origin, p, traced, reach) for p in pose])
    bearing = pose[:, 2:3] + log.angles[None, :]
    direction = np.stack((np.cos(bearing), np.sin(bearing)), axis=-1)  # (S, B, 2)
    spread = cfg.std_factor * (log.position_std()[scans][:, None] + ranges * log.yaw_std()[scans][:, None])
    tol = cfg.tolerance + spread
    tol = np.where(np.isfinite(tol), tol, cfg.tolerance)
    hit = np.isfinite(ranges) & (ranges > 0.0) & (ranges < log.range_max)
    measured = np.where(hit, ranges, np.inf)
    near = measured <= cfg.max_range

    # unexpected: returns on free floor, away from every planned obstacle
    xy = pose[:, None, :2] + np.where(hit, ranges, 0.0)[..., None] * direction
    flat, inside = _cells(grid, xy.reshape(-1, 2))
    cell = grid.cells.reshape(-1)[flat]
    gap = model.clearance.reshape(-1)[flat] - res / 2.0
    odd = (hit & near).reshape(-1) & inside & (cell == FREE) & (gap > tol.reshape(-1))
    ev.hits += np.bincount(flat[odd], minlength=ev.hits.shape[0])

    # the wall each traced beam meets in the model, half a cell into it
    k = slice(None, None, cfg.trace_every)
    direction, measured, tol, hit = direction[:, k], measured[:, k], tol[:, k], hit[:, k]
    modelled = model_r < reach
    wall_xy = pose[:, None, :2] + (model_r + res / 2.0)[..., None] * direction
    wflat, winside = _cells(grid, wall_xy.reshape(-1, 2))
    wid = np.where(winside, model.wall_id.reshape(-1)[wflat], -1).reshape(model_r.shape)
    on_wall = modelled & (wid >= 0)
    normal = np.stack((-model.axis[:, 1], model.axis[:, 0]), axis=-1)[np.maximum(wid, 0)]
    incidence = np.abs((direction * normal).sum(axis=-1))
    # how far the return lies beyond (or before) the wall's face, across the wall: a position
    # error e moves an oblique beam's end by e / incidence along the beam, but only e across
    beyond = np.where(hit, (np.where(hit, measured, model_r) - model_r) * incidence, np.inf)
    fits = on_wall & hit & (np.abs(beyond) <= tol)
    passes = on_wall & (beyond > tol) & (incidence >= cfg.min_incidence)
    # the wall is seen from the robot's side: mark the cell just before its face, not the wall
    # (a partition seen from the corridor is not the office's wall seen)
    face_xy = pose[:, None, :2] + np.maximum(model_r - res / 2.0, 0.0)[..., None] * direction
    fflat, finside = _cells(grid, face_xy.reshape(-1, 2))
    ev.seen[fflat[(fits | passes).reshape(-1) & finside]] = True
    rooms = np.broadcast_to(log.room_index[scans][:, None], model_r.shape)
    passed = wid[passes].astype(np.int64)
    ev.pass_wall.append(passed)
    ev.pass_xy.append(wall_xy[passes])
    ev.pass_bin.append(ev.stretch(model, passed, wall_xy[passes], cfg.bin_length))
    ev.pass_room.append(rooms[passes])
    fitted = ev.stretch(model, wid[fits].astype(np.int64), wall_xy[fits], cfg.bin_length)
    ev.fits += np.bincount(fitted, minlength=ev.fits.shape[0])


def _space_of(spaces: Sequence[Space], xy: FloatArray) -> list[str | None]:
    """The space holding each point ``(N, 2)``, else the nearest within 1 m, else None."""
    if not spaces or xy.shape[0] == 0:
        return [None] * xy.shape[0]
    shapes = np.array([s.footprint for s in spaces], dtype=object)
    points = shapely.points(xy)
    dist = shapely.distance(shapes[:, None], points[None, :])  # (spaces, points)
    best = np.argmin(dist, axis=0)
    return [spaces[int(b)].global_id if dist[b, i] <= 1.0 else None for i, b in enumerate(best)]


def _door_leaf(
    doors: FloatArray, cells: FloatArray, long_side: float, short_side: float, cfg: CompareConfig
) -> bool:
    """Whether a cluster of cell centres ``(M, 2)`` is an open door leaf: thin, no longer than the
    door (plus its depth), and wholly within that length of the door's centre."""
    if doors.shape[0] == 0 or short_side > cfg.leaf_depth:
        return False
    reach = doors[:, 2] + cfg.leaf_depth  # (D,)
    far = np.hypot(cells[:, None, 0] - doors[None, :, 0], cells[:, None, 1] - doors[None, :, 1]).max(axis=0)
    return bool(((far <= reach) & (long_side <= reach)).any())


def _unexpected(model: StoreyModel, storey: str, ev: _Evidence, cfg: CompareConfig) -> list[Unexpected]:
    grid = model.grid
    counts = ev.hits.reshape(grid.shape)
    occupied = counts >= cfg.min_hits
    joined = ndimage.binary_dilation(occupied, structure=np.ones((3, 3), bool))  # bridge one-cell gaps
    labels, n = ndimage.label(joined, structure=np.ones((3, 3), bool))
    labels = np.where(occupied, labels, 0)
    iy, ix = np.nonzero(labels)
    if n == 0 or iy.size == 0:
        return []
    lab = labels[iy, ix]
    centres = grid.cell_to_world(np.column_stack((ix, iy)))
    order = np.argsort(lab, kind="stable")
    bounds = np.searchsorted(lab[order], np.arange(1, n + 2))
    found: list[tuple[tuple[float, float], float, tuple[float, float], int]] = []
    for k in range(n):  # a few clusters: one rectangle each
        members = order[bounds[k] : bounds[k + 1]]
        if members.size < cfg.min_cluster_cells:
            continue
        rect = shapely.oriented_envelope(shapely.multipoints(centres[members]))
        if rect.geom_type == "Polygon":
            corners = np.asarray(rect.exterior.coords)[:3]
            sides = np.maximum(np.hypot(*np.diff(corners, axis=0).T), grid.resolution)
        else:  # a line of cells
            sides = np.array([max(float(rect.length), grid.resolution), grid.resolution])
        long_side, short_side = float(sides.max()), float(sides.min())
        if long_side < cfg.min_cluster_size:
            continue
        if cfg.ignore_door_leaves and _door_leaf(model.doors, centres[members], long_side, short_side, cfg):
            continue
        c = rect.centroid
        hits = int(counts[iy[members], ix[members]].sum())
        found.append(((float(c.x), float(c.y)), long_side * short_side, (long_side, short_side), hits))
    rooms = _space_of(model.spaces, np.asarray([f[0] for f in found], dtype=np.float64).reshape(-1, 2))
    return [
        Unexpected(
            storey, room, (round(c[0], 3), round(c[1], 3)), round(a, 3), (round(s[0], 3), round(s[1], 3)), h
        )
        for (c, a, s, h), room in zip(found, rooms, strict=True)
    ]


def _faced(
    model: StoreyModel, wall: Wall, rooms: npt.NDArray[np.int32], log_rooms: Sequence[str]
) -> str | None:
    """The room the robot faced ``wall`` from: the most frequent room of the passing scans that the
    wall bounds (within 0.3 m), else the bounding room the passes' scans were most often in, else
    the most frequent room at all."""
    bounding = [s.global_id for s in model.spaces if s.footprint.distance(wall.footprint) < 0.3]
    named = [log_rooms[i] for i in rooms if i >= 0]
    if not named:
        return bounding[0] if bounding else None
    ids, counts = np.unique(np.asarray(named), return_counts=True)
    ranked = [str(ids[i]) for i in np.argsort(-counts, kind="stable")]
    for room in ranked:
        if room in bounding:
            return room
    return bounding[0] if bounding else ranked[0]


def _missing(
    model: StoreyModel, storey: str, ev: _Evidence, cfg: CompareConfig, log_rooms: Sequence[str]
) -> list[Missing]:
    walls = np.concatenate(ev.pass_wall) if ev.pass_wall else np.zeros(0, np.int64)
    if walls.size == 0:
        return []
    xy = np.concatenate(ev.pass_xy)
    room = np.concatenate(ev.pass_room)
    stretch = np.concatenate(ev.pass_bin)
    passes = np.bincount(stretch, minlength=ev.fits.shape[0])
    open_stretch = (passes >= cfg.min_passes) & (passes > ev.fits)
    # only runs of open stretches at least min_missing_length long count: a beam slipping past
    # a door's jamb opens one stretch, a wall not built opens a run
    first = np.zeros(open_stretch.shape[0], dtype=np.bool_)
    first[ev.offset[:-1][ev.offset[:-1] < first.shape[0]]] = True
    starts = open_stretch & (first | ~np.concatenate(([False], open_stretch[:-1])))
    run = np.where(open_stretch, np.cumsum(starts), 0)
    run_length = np.bincount(run, minlength=1) * cfg.bin_length
    run_length[0] = 0.0
    open_stretch &= run_length[run] >= cfg.min_missing_length - 1e-9
    chosen = open_stretch[stretch]
    owner = np.repeat(np.arange(len(model.walls)), np.diff(ev.offset))
    length = np.bincount(owner[open_stretch], minlength=len(model.walls)) * cfg.bin_length
    found: list[Missing] = []
    for k in np.flatnonzero(length >= cfg.min_missing_length - 1e-9):  # the walls reported: a few
        mine = chosen & (walls == k)
        points = xy[mine]
        wall = model.walls[int(k)]
        centre = points.mean(axis=0)
        found.append(
            Missing(
                storey=storey,
                room=_faced(model, wall, room[mine], log_rooms),
                wall=wall.global_id,
                wall_name=wall.name or wall.global_id,
                length_m=round(float(length[k]), 3),
                center=(round(float(centre[0]), 3), round(float(centre[1]), 3)),
                extent=tuple(round(float(v), 3) for v in (*points.min(axis=0), *points.max(axis=0))),  # type: ignore[arg-type]
                passes=int(mine.sum()),
            )
        )
    return found


def _coverage(model: StoreyModel, ev: _Evidence, cfg: CompareConfig) -> dict[str, float | None]:
    """Each space's share of opaque-backed outline next to a face seen from that side (one cell)."""
    grid = model.grid
    res = grid.resolution
    seen = ndimage.binary_dilation(ev.seen.reshape(grid.shape), structure=np.ones((3, 3), bool))
    backed = ndimage.binary_dilation(model.planned, iterations=2)
    result: dict[str, float | None] = {}
    for space in model.spaces:  # tens of rooms, each vectorised over its outline
        outline = shapely.segmentize(space.footprint.exterior, res / 2.0)
        points = np.asarray(outline.coords, dtype=np.float64)[:-1]
        flat, inside = _cells(grid, points)
        wall_backed = inside & backed.reshape(-1)[flat]
        total = int(wall_backed.sum())
        observed = int((wall_backed & seen.reshape(-1)[flat]).sum())
        result[space.global_id] = round(observed / total, 4) if total else None
    return result


def compare_scans(
    building: Building,
    log: ScanLog,
    config: CompareConfig | None = None,
    models: dict[str, StoreyModel] | None = None,
) -> Comparison:
    """The deviations of ``log``'s mission from ``building``, per room scanned.

    ``models`` caches :func:`storey_model` per storey GlobalId across calls (filled when given).
    Raises :class:`~birs_core.inspection.errors.ModelMismatch` for scans of another model.
    """
    cfg = config or CompareConfig()
    if log.model != model_fingerprint(building):
        raise ModelMismatch(
            f"the scans of mission {log.mission!r} were taken in another model than {building.name!r}"
        )
    known = {s.global_id for s in building.storeys}
    unknown = [s for s in log.storeys if s not in known]
    if unknown:
        raise ModelMismatch(f"the scans name storeys {unknown} that {building.name!r} does not have")
    models = {} if models is None else models
    std = log.position_std()
    usable = std <= cfg.max_position_std
    rooms: list[RoomResult] = []
    names = {s.global_id: s.display_name for s in building.spaces}
    for s_index, storey in enumerate(log.storeys):
        on_storey = np.flatnonzero(log.storey_index == s_index)
        scans = on_storey[usable[on_storey]]
        if scans.size == 0:
            continue
        if storey not in models:
            models[storey] = storey_model(building, storey, cfg.grid)
        model = models[storey]
        ev = _Evidence.empty(model, cfg.bin_length)
        # a chunk holds at most chunk_beams beams whatever the scans' width (memory: ~40 B a beam)
        step = max(1, min(cfg.chunk_scans, cfg.chunk_beams // log.angles.shape[0]))
        for start in range(0, scans.size, step):
            _gather(model, log, scans[start : start + step], cfg, ev)
        unexpected = _unexpected(model, storey, ev, cfg)
        missing = _missing(model, storey, ev, cfg, log.rooms)
        coverage = _coverage(model, ev, cfg)
        driven = {log.rooms[i] for i in log.room_index[scans] if i >= 0}
        listed = {g for g, c in coverage.items() if c} | driven
        listed |= {u.room for u in unexpected if u.room is not None}
        listed |= {m.room for m in missing if m.room is not None}
        for space in model.spaces:
            if space.global_id not in listed:
                continue
            rooms.append(
                RoomResult(
                    storey=storey,
                    global_id=space.global_id,
                    name=names[space.global_id],
                    coverage=coverage.get(space.global_id),
                    unexpected=tuple(u for u in unexpected if u.room == space.global_id),
                    missing=tuple(m for m in missing if m.room == space.global_id),
                )
            )
    return Comparison(
        mission=log.mission,
        rooms=tuple(rooms),
        scans_used=int(usable.sum()),
        scans_skipped=int((~usable).sum()),
        tolerance=cfg.tolerance,
    )
