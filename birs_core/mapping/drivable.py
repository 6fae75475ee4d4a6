"""Keep only the doors and passages the robot can drive, checked on the metric map.

The topological map comes from footprints, the route from the occupancy grid; where they
disagree the planner returns a route the mission then fails on ("no traversable path"). Real
exports disagree in two ways: a space's footprint that pokes a few decimetres into its
neighbour across a wall yields a "passage" along a wall, and a space drawn across partitions
falls into several free pieces on the grid, with its centre in one its doors do not reach.

So, per storey, on the cells A* may enter (cost below ``lethal_threshold`` on the Nav2 costmap
the mission uses, 4-connected: A* cuts no corners) and with the mission's own waypoint snapping:

1. **locally**, each door or passage must join its two spaces *through the opening*: within
   ``local_radius`` of the opening, the piece of drivable floor at its (snapped) centre holds
   cells of both spaces (each outside the other's footprint, so a footprint poking through the
   wall does not count);
2. each space's footprint is cut into its pieces of drivable floor (4-connected, inside the
   footprint: a partition or a counter splits a room even where the corridor joins the pieces
   again), and each piece a locally drivable opening leads into is a **node**. The largest keeps
   the space's GlobalId, name and centre (moved to its cell farthest from any obstacle when the
   centre does not snap onto it); every other one is a space of its own, ``"<GlobalId>#<k>"``
   named ``"NAME (k of n)"`` with ``Space.piece_of`` set, its centre on its cell farthest from
   obstacles, listed right after the room, with a warning naming the split. (Voting for the piece
   most doors reach, as before, put a dining room's node in a vestibule with 5 % of its floor and
   cut the passages into its hall.) Pieces no opening leads into are no node: the robot cannot
   get there; a space no opening reaches keeps its centre unless it snaps to no floor at all;
3. an opening is **drivable** when it passes 1; its door or passage then joins the pieces its
   floor enters on either side. Every other opening between two spaces of the storey leaves the
   topological map with a warning naming it: a passage is dropped, a door keeps only the spaces it
   really joins (it stays in the building, so the grid still has its opening).

A piece keeps the room's whole footprint (what labels a cell with a room, ``navigation.mission.
label_rooms``, takes the first space listed, the room) and its share of the room's area.
A goal of the room reaches its largest piece the start reaches (``topology.site_plan.plan_goal``).

Doors to the outside, openings between storeys and the doors into a lift's shaft (occupied on
the map: no room, the robot waits at its door) are not judged here. The result feeds
``birs plan``, ``birs simulate`` and ``birs map``; :func:`cached_drivable_building` keeps it in
the per-user model cache, as the check rasterises and inflates every storey.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from birs_core.bim.model import OUTSIDE, Building, Door, Passage, Space
from birs_core.bim.vertical import lift_shafts
from birs_core.mapping.costmap import INSCRIBED_INFLATED_OBSTACLE, NO_INFORMATION, CostmapConfig, inflate
from birs_core.mapping.errors import MapConfigError
from birs_core.mapping.grid import OccupancyGrid
from birs_core.mapping.rasterize import GridConfig, geometry_mask, rasterize_building

__all__ = [
    "Drivability",
    "DrivabilityConfig",
    "cached_drivable_building",
    "check_drivable",
    "drivable_building",
]


@dataclass(frozen=True, slots=True)
class DrivabilityConfig:
    """How the check reads the grid: the mission's costmap, A*'s threshold and its snapping."""

    costmap: CostmapConfig = field(default_factory=CostmapConfig)  # as the mission inflates
    lethal_threshold: int = INSCRIBED_INFLATED_OBSTACLE  # A*: cells with cost >= this are blocked
    snap_radius: float = 1.0  # the mission moves a waypoint in a blocked cell this far at most [m]
    local_radius: float = 1.0  # how far beyond the opening's half width both spaces must be reached [m]
    min_side_cells: int = 4  # drivable cells of a space that count as "reached" through an opening

    def __post_init__(self) -> None:
        if not 1 <= self.lethal_threshold <= NO_INFORMATION:
            raise MapConfigError(f"lethal_threshold must be in 1..255, got {self.lethal_threshold}")
        for name in ("snap_radius", "local_radius"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise MapConfigError(f"{name} must be a positive number of metres, got {value}")
        if self.min_side_cells < 1:
            raise MapConfigError(f"min_side_cells must be at least 1, got {self.min_side_cells}")


@dataclass(frozen=True, slots=True)
class Drivability:
    """The building without the openings the robot cannot drive, and why each one left."""

    building: Building  # doors cut to the spaces they join, passages dropped, centres moved
    warnings: tuple[str, ...]  # one per removed opening or moved centre; also appended to building.warnings


def drivable_building(
    building: Building, grid_config: GridConfig | None = None, config: DrivabilityConfig | None = None
) -> Drivability:
    """Rasterise every storey with ``grid_config`` and :func:`check_drivable` the building on it."""
    return check_drivable(building, rasterize_building(building, grid_config), config)


def cached_drivable_building(
    path: Path,
    building: Building,
    grid_config: GridConfig | None = None,
    config: DrivabilityConfig | None = None,
) -> Drivability:
    """:func:`drivable_building` of the model read from ``path``, through the per-user model cache.

    The entry is keyed by the file's content, BIRS's version, both configurations and a
    fingerprint of ``building`` itself (the same file read with other extraction options is
    another building).
    """
    from birs_core.bim.cache import cached_building

    variant = "\n".join(
        (
            "drivable",
            repr(grid_config or GridConfig()),
            repr(config or DrivabilityConfig()),
            _fingerprint(building),
        )
    )
    checked = cached_building(
        path, variant, lambda: drivable_building(building, grid_config, config).building
    )
    return Drivability(checked, checked.warnings[len(building.warnings) :])


def _fingerprint(building: Building) -> str:
    """SHA-256 of what the check reads: spaces, walls, doors and passages, compactly."""
    parts = (
        [(s.global_id, s.storey, s.center, round(s.footprint.area, 6)) for s in building.spaces],
        [
            (w.global_id, w.is_glass, w.z_min, w.z_max, w.footprint.bounds, round(w.footprint.area, 6))
            for w in building.walls
        ],
        [(d.global_id, d.storey, d.center, d.width, d.depth, d.axis, d.connects) for d in building.doors],
        [(p.spaces, p.center, p.width, p.kind, p.global_id, p.axis, p.depth) for p in building.passages],
        building.warnings,
    )
    return hashlib.sha256(repr(parts).encode()).hexdigest()


def check_drivable(
    building: Building, grids: Mapping[str, OccupancyGrid], config: DrivabilityConfig | None = None
) -> Drivability:
    """Judge every door and passage between two spaces of a mapped storey (see the module notes).

    ``grids`` maps storey GlobalIds to their occupancy grids; storeys without one are left as they are.
    """
    config = config or DrivabilityConfig()
    notes: list[str] = []
    centres: dict[str, tuple[float, float]] = {}
    door_sides: dict[str, set[str]] = {}  # door id → spaces of its storey it really joins
    judged_doors: dict[str, set[str]] = {}  # door id → spaces of its storey it claims to join
    dropped: set[tuple[str, str, str | None]] = set()  # passages: their spaces and GlobalId
    pieces: dict[str, list[Space]] = {}
    into: dict[tuple[str, str], str] = {}  # (door, space) → the piece of the space it opens into
    passage_sides: dict[tuple[str, str, str | None], tuple[str, str]] = {}
    for grid in grids.values():
        result = _check_storey(building, grid, config)
        notes.extend(result.notes)
        centres.update(result.centres)
        for gid, sides in result.claimed.items():
            judged_doors.setdefault(gid, set()).update(sides)
            door_sides.setdefault(gid, set()).update(result.joined.get(gid, set()))
        dropped.update(result.dropped)
        pieces.update(result.pieces)
        into.update(result.door_sides)
        passage_sides.update(result.passage_sides)
    spaces: list[Space] = []
    for s in building.spaces:
        spaces.append(dataclasses.replace(s, center=centres[s.global_id]) if s.global_id in centres else s)
        spaces.extend(pieces.get(s.global_id, ()))  # after the room: its footprint labels the room first
    doors = tuple(
        _door_into_pieces(_cut_door(d, judged_doors.get(d.global_id), door_sides.get(d.global_id)), into)
        for d in building.doors
    )
    passages = tuple(
        _passage_into_pieces(p, passage_sides)
        for p in building.passages
        if (*p.spaces, p.global_id) not in dropped
    )
    checked = dataclasses.replace(
        building,
        spaces=tuple(spaces),
        doors=doors,
        passages=passages,
        warnings=(*building.warnings, *notes),
    )
    return Drivability(checked, tuple(notes))


def _door_into_pieces(door: Door, into: Mapping[tuple[str, str], str]) -> Door:
    """The door joining the pieces of split spaces it opens into (unchanged when it opens into none)."""
    connects = tuple(into.get((door.global_id, s), s) for s in door.connects)
    if connects == door.connects:
        return door
    swing = door.swings_into
    swings_into = None if swing is None else into.get((door.global_id, swing), swing)
    return dataclasses.replace(door, connects=connects, swings_into=swings_into)


def _passage_into_pieces(
    passage: Passage, sides: Mapping[tuple[str, str, str | None], tuple[str, str]]
) -> Passage:
    """The passage between the pieces of split spaces it opens into (unchanged when none)."""
    found = sides.get((*passage.spaces, passage.global_id))
    if found is None or found == passage.spaces:
        return passage
    a, b = sorted(found)
    return dataclasses.replace(passage, spaces=(a, b))


def _cut_door(door: Door, claimed: set[str] | None, joined: set[str] | None) -> Door:
    """The door joining only the judged spaces it really joins (others, OUTSIDE included, kept)."""
    if not claimed or joined is None or joined >= claimed:
        return door
    return dataclasses.replace(
        door, connects=tuple(s for s in door.connects if s not in claimed or s in joined)
    )


@dataclass(slots=True)
class _StoreyResult:
    notes: list[str] = field(default_factory=list)
    centres: dict[str, tuple[float, float]] = field(default_factory=dict)
    claimed: dict[str, set[str]] = field(default_factory=dict)
    joined: dict[str, set[str]] = field(default_factory=lambda: defaultdict(set))
    dropped: set[tuple[str, str, str | None]] = field(default_factory=set)  # passages: spaces, GlobalId
    pieces: dict[str, list[Space]] = field(default_factory=dict)  # space id → its other pieces' nodes
    door_sides: dict[tuple[str, str], str] = field(default_factory=dict)  # (door, space) → piece id
    # (passage's spaces, its GlobalId) → the pieces it joins
    passage_sides: dict[tuple[str, str, str | None], tuple[str, str]] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class _Opening:
    """A door or passage between two spaces of the storey, as the planner sees it."""

    global_id: str | None  # the door's or the opening's; None for a passage along a shared edge
    label: str  # how a warning names it: "door NAME [GlobalId]", "opening NAME [GlobalId]" or "passage"
    a: str
    b: str
    center: tuple[float, float]  # the planner's waypoint [m]
    width: float  # [m]
    is_door: bool = True  # False: a passage, dropped by (a, b, global_id) rather than cut


@dataclass(frozen=True, slots=True)
class _Pieces:
    """A space's footprint cut into its 4-connected pieces of drivable floor."""

    rows: slice
    cols: slice
    origin: tuple[float, float]  # of the window [m]
    labels: npt.NDArray[np.int32]  # (h, w): 1..n on each piece, 0 elsewhere
    counts: npt.NDArray[np.int64]  # (n + 1,): cells per piece, 0 for label 0


def _check_storey(building: Building, grid: OccupancyGrid, config: DrivabilityConfig) -> _StoreyResult:
    result = _StoreyResult()
    shafts = lift_shafts(building.verticals)  # occupied on the map, no room: nothing to judge
    spaces = {s.global_id: s for s in building.spaces_on(grid.storey) if s.global_id not in shafts}
    openings = _openings(building, grid, spaces)
    for o in openings:
        if o.is_door and o.global_id is not None:
            result.claimed.setdefault(o.global_id, set()).update((o.a, o.b))
    if not openings and not spaces:
        return result
    from scipy import ndimage  # 0.2 s to import: not on the path of a cached check

    cost = inflate(grid, config.costmap).cost
    drivable = (cost < config.lethal_threshold) & (cost != NO_INFORMATION)
    labels, _ = ndimage.label(drivable)  # 4-connected pieces of drivable floor
    snap = max(int(config.snap_radius / grid.resolution), 1)
    pieces = {gid: _space_pieces(drivable, grid, space) for gid, space in spaces.items()}

    # opening index → (piece of o.a, piece of o.b) its floor enters, when locally drivable
    through: dict[int, tuple[int, int]] = {}
    for i, o in enumerate(openings):
        piece = _label_at(labels, grid, o.center, snap)
        cells = _joins_locally(labels, grid, o, spaces, piece, config) if piece else None
        if cells is not None:
            through[i] = (_piece_of(pieces[o.a], cells[0]), _piece_of(pieces[o.b], cells[1]))

    opened: dict[str, list[int]] = defaultdict(list)  # space → the pieces its openings lead into
    for i, (pa, pb) in through.items():
        opened[openings[i].a].append(pa)
        opened[openings[i].b].append(pb)
    node_ids: dict[tuple[str, int], str] = {}  # (space, piece) → the node's id
    for gid, space in spaces.items():
        node_ids.update(_place_nodes(labels, cost, grid, space, pieces[gid], opened[gid], snap, result))

    for i, o in enumerate(openings):
        sides = through.get(i)
        if sides is not None:
            na, nb = node_ids.get((o.a, sides[0]), o.a), node_ids.get((o.b, sides[1]), o.b)
            if not o.is_door:
                result.passage_sides[(o.a, o.b, o.global_id)] = (na, nb)
            elif o.global_id is not None:
                result.joined[o.global_id].update((o.a, o.b))
                result.door_sides.setdefault((o.global_id, o.a), na)
                result.door_sides.setdefault((o.global_id, o.b), nb)
            continue
        a, b = spaces[o.a].display_name, spaces[o.b].display_name
        result.notes.append(
            f"{o.label} between {a} and {b}: the robot cannot drive through it "
            "(the opening does not join them on the map); removed from the topological map"
        )
        if not o.is_door:
            result.dropped.add((o.a, o.b, o.global_id))
    return result


def _space_pieces(drivable: npt.NDArray[np.bool_], grid: OccupancyGrid, space: Space) -> _Pieces:
    """The pieces of drivable floor inside ``space``'s footprint, labelled on its bounding window."""
    from scipy import ndimage

    empty = space.footprint.is_empty  # no bounds (NaN): an empty window at the grid's corner
    rows, cols, origin, shape = _window(grid, (*grid.origin, *grid.origin) if empty else space.footprint.bounds)
    inside = geometry_mask([space.footprint], origin, grid.resolution, shape)
    labels, n = ndimage.label(drivable[rows, cols] & inside)
    counts = np.bincount(labels.ravel(), minlength=n + 1).astype(np.int64)
    counts[0] = 0
    return _Pieces(rows, cols, origin, labels.astype(np.int32), counts)


def _piece_of(pieces: _Pieces, cells: npt.NDArray[np.int64]) -> int:
    """The piece holding most of ``cells`` (``(N, 2)`` grid ``(iy, ix)``); 0 when none does."""
    iy = cells[:, 0] - (pieces.rows.start or 0)
    ix = cells[:, 1] - (pieces.cols.start or 0)
    h, w = pieces.labels.shape
    ok = (iy >= 0) & (iy < h) & (ix >= 0) & (ix < w)
    hit = pieces.labels[iy[ok], ix[ok]]
    hit = hit[hit > 0]
    return int(np.bincount(hit).argmax()) if len(hit) else 0

def _openings(building: Building, grid: OccupancyGrid, spaces: Mapping[str, Space]) -> list[_Opening]:
    """Every door and passage between two spaces of the storey, one per pair of spaces.

    Every door counts, whichever storey contains it: the planner joins its spaces all the same.
    """
    found: list[_Opening] = []
    for door in building.doors:
        sides = [s for s in dict.fromkeys(door.connects) if s in spaces and s != OUTSIDE]
        label = f"door {door.name}" + ("" if door.name == door.global_id else f" [{door.global_id}]")
        found.extend(
            _Opening(door.global_id, label, a, b, door.center, door.width)
            for k, a in enumerate(sides)
            for b in sides[k + 1 :]
        )
    for passage in building.passages:
        a, b = passage.spaces
        if a in spaces and b in spaces and a != b:
            gid = passage.global_id
            label = "passage" if gid is None else f"opening {passage.name}"
            label += "" if gid is None or passage.name == gid else f" [{gid}]"
            found.append(_Opening(gid, label, a, b, passage.center, passage.width, is_door=False))
    return found


def _label_at(labels: npt.NDArray[np.int32], grid: OccupancyGrid, xy: Sequence[float], snap: int) -> int:
    """The piece of drivable floor at ``xy`` [m], or at the nearest drivable cell within ``snap`` cells; 0 for none.

    The same snapping as the mission's waypoints: the nearest cell by Euclidean distance.
    """
    h, w = labels.shape
    ix, iy = (int(v) for v in grid.world_to_cell(np.asarray(xy, dtype=np.float64)))
    if 0 <= ix < w and 0 <= iy < h and labels[iy, ix]:
        return int(labels[iy, ix])
    x0, x1, y0, y1 = max(ix - snap, 0), min(ix + snap + 1, w), max(iy - snap, 0), min(iy + snap + 1, h)
    if x0 >= x1 or y0 >= y1:
        return 0
    window = labels[y0:y1, x0:x1]
    wy, wx = np.nonzero(window)
    if len(wy) == 0:
        return 0
    d2 = (wx + x0 - ix) ** 2 + (wy + y0 - iy) ** 2
    k = int(np.argmin(d2))
    return int(window[wy[k], wx[k]]) if d2[k] <= snap * snap else 0


def _window(
    grid: OccupancyGrid, bounds: tuple[float, float, float, float]
) -> tuple[slice, slice, tuple[float, float], tuple[int, int]]:
    """Rows, columns, origin [m] and shape of the grid cells covering ``bounds`` (min x, min y, max x, max y)."""
    h, w = grid.shape
    res = grid.resolution
    (x0, y0), (x1, y1) = grid.world_to_cell([bounds[:2], bounds[2:]])
    x0, y0 = max(int(x0), 0), max(int(y0), 0)
    x1, y1 = min(int(x1) + 1, w), min(int(y1) + 1, h)
    x1, y1 = max(x1, x0), max(y1, y0)
    origin = (grid.origin[0] + x0 * res, grid.origin[1] + y0 * res)
    return slice(y0, y1), slice(x0, x1), origin, (y1 - y0, x1 - x0)


def _joins_locally(
    labels: npt.NDArray[np.int32],
    grid: OccupancyGrid,
    opening: _Opening,
    spaces: Mapping[str, Space],
    piece: int,
    config: DrivabilityConfig,
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]] | None:
    """Whether, near the opening, the floor through it reaches both spaces (each outside the other).

    Returns the cells it reaches on either side, ``(N, 2)`` grid ``(iy, ix)`` each (a's, then
    b's), which tell the piece of a split space the opening leads into; None when it does not.
    """
    reach = opening.width / 2 + config.local_radius
    cx, cy = opening.center
    rows, cols, origin, shape = _window(grid, (cx - reach, cy - reach, cx + reach, cy + reach))
    if 0 in shape:
        return None
    from scipy import ndimage

    window = labels[rows, cols]
    local, _ = ndimage.label(window > 0)
    # the local component(s) of the global piece that hold the snapped centre: pick the one nearest it
    at_centre = _local_piece(local, window == piece, grid, origin, opening.center)
    if not at_centre:
        return None
    mine = local == at_centre
    a = geometry_mask([spaces[opening.a].footprint], origin, grid.resolution, shape)
    b = geometry_mask([spaces[opening.b].footprint], origin, grid.resolution, shape)
    need = config.min_side_cells
    offset = np.array([rows.start or 0, cols.start or 0], dtype=np.int64)
    side_a = np.argwhere(mine & a & ~b).astype(np.int64) + offset
    side_b = np.argwhere(mine & b & ~a).astype(np.int64) + offset
    if len(side_a) < need or len(side_b) < need:
        return None
    return side_a, side_b


def _local_piece(
    local: npt.NDArray[np.int32],
    in_piece: npt.NDArray[np.bool_],
    grid: OccupancyGrid,
    origin: tuple[float, float],
    xy: tuple[float, float],
) -> int:
    """The local component of ``in_piece`` cells nearest to ``xy`` [m]; 0 when there is none."""
    wy, wx = np.nonzero(in_piece)
    if len(wy) == 0:
        return 0
    px = (np.asarray(xy) - np.asarray(origin)) / grid.resolution - 0.5
    k = int(np.argmin((wx - px[0]) ** 2 + (wy - px[1]) ** 2))
    return int(local[wy[k], wx[k]])


def _place_nodes(
    labels: npt.NDArray[np.int32],
    cost: npt.NDArray[np.uint8],
    grid: OccupancyGrid,
    space: Space,
    pieces: _Pieces,
    opened: list[int],
    snap: int,
    result: _StoreyResult,
) -> dict[tuple[str, int], str]:
    """Give each piece of the space that an opening leads into a node; returns (space, piece) → node id.

    The largest such piece keeps the space's GlobalId and name (a goal of the room's name reaches
    it); every other one becomes a space of its own, ``"<GlobalId>#<k>"`` named ``"NAME (k of n)"``
    with ``piece_of`` set, so that no door or passage leads to a node on floor it does not reach.
    A centre off its piece moves to the piece's cell farthest from obstacles.
    """
    gid = space.global_id
    reached = sorted({p for p in opened if p}, key=lambda p: (-int(pieces.counts[p]), p))
    if not reached:
        moved = _unreached_centre(labels, cost, grid, space, pieces, snap)
        if moved is not None:
            _note_moved(result, space, moved)
        return {}
    main = reached[0]
    if not _centre_on(labels, grid, space, pieces, main, single=len(reached) == 1, snap=snap):
        _note_moved(result, space, _farthest_cell(cost, grid, pieces, main))
    ids = {(gid, main): gid}
    if len(reached) == 1:
        return ids
    n = len(reached)
    extra: list[Space] = []
    for k, piece in enumerate(reached[1:], start=2):
        suffix = f" ({k} of {n})"
        share = float(pieces.counts[piece]) / max(float(pieces.counts.sum()), 1.0)
        extra.append(
            dataclasses.replace(
                space,
                global_id=f"{gid}#{k}",
                name=space.name + suffix,
                long_name=None if space.long_name is None else space.long_name + suffix,
                display_name=space.display_name + suffix,
                center=_farthest_cell(cost, grid, pieces, piece),
                area_m2=round(space.area_m2 * share, 6),
                piece_of=gid,
            )
        )
        ids[(gid, piece)] = f"{gid}#{k}"
    result.pieces[gid] = extra
    cell = grid.resolution**2
    sizes = ", ".join(f"{float(pieces.counts[p]) * cell:.1f}" for p in reached)
    others = int(np.count_nonzero(pieces.counts)) - n
    rest = f"; {others} more without any" if others > 0 else ""
    result.notes.append(
        f"space {space.display_name} [{gid}]: its footprint holds {n} separate pieces of drivable floor "
        f"with a door or passage ({sizes} m²{rest}); the largest keeps the room's node, the others are "
        "nodes of their own: " + ", ".join(f"{s.display_name} [{s.global_id}]" for s in extra)
    )
    return ids


def _note_moved(result: _StoreyResult, space: Space, moved: tuple[float, float]) -> None:
    result.centres[space.global_id] = moved
    result.notes.append(
        f"space {space.display_name} [{space.global_id}]: its centre is not on the drivable floor its "
        f"doors reach; moved to ({moved[0]:.2f}, {moved[1]:.2f})"
    )


def _centre_on(
    labels: npt.NDArray[np.int32],
    grid: OccupancyGrid,
    space: Space,
    pieces: _Pieces,
    piece: int,
    *,
    single: bool,
    snap: int,
) -> bool:
    """Whether the mission, snapping the space's centre, lands on ``piece``.

    A space of one piece keeps the older, looser rule: its centre snaps to the same floor of the
    storey as the piece (it may reach it through a neighbour), so an unsplit room never moves.
    """
    cell = _snapped_cell(labels, grid, space.center, snap)
    if cell is None:
        return False
    iy, ix = cell[0] - (pieces.rows.start or 0), cell[1] - (pieces.cols.start or 0)
    h, w = pieces.labels.shape
    if 0 <= iy < h and 0 <= ix < w and pieces.labels[iy, ix] == piece:
        return True
    if not single:
        return False
    cy, cx = np.argwhere(pieces.labels == piece)[0] + np.array([pieces.rows.start or 0, pieces.cols.start or 0])
    return bool(labels[cell] == labels[cy, cx])


def _snapped_cell(
    labels: npt.NDArray[np.int32], grid: OccupancyGrid, xy: Sequence[float], snap: int
) -> tuple[int, int] | None:
    """The grid cell ``(iy, ix)`` the mission snaps ``xy`` [m] to (see :func:`_label_at`); None for none."""
    h, w = labels.shape
    ix, iy = (int(v) for v in grid.world_to_cell(np.asarray(xy, dtype=np.float64)))
    if 0 <= ix < w and 0 <= iy < h and labels[iy, ix]:
        return iy, ix
    x0, x1, y0, y1 = max(ix - snap, 0), min(ix + snap + 1, w), max(iy - snap, 0), min(iy + snap + 1, h)
    if x0 >= x1 or y0 >= y1:
        return None
    wy, wx = np.nonzero(labels[y0:y1, x0:x1])
    if len(wy) == 0:
        return None
    d2 = (wx + x0 - ix) ** 2 + (wy + y0 - iy) ** 2
    k = int(np.argmin(d2))
    return (int(wy[k]) + y0, int(wx[k]) + x0) if d2[k] <= snap * snap else None


def _unreached_centre(
    labels: npt.NDArray[np.int32],
    cost: npt.NDArray[np.uint8],
    grid: OccupancyGrid,
    space: Space,
    pieces: _Pieces,
    snap: int,
) -> tuple[float, float] | None:
    """A space no opening reaches: its centre moves only when it snaps to no floor at all."""
    if _label_at(labels, grid, space.center, snap) or not pieces.counts.any():
        return None
    return _farthest_cell(cost, grid, pieces, int(np.argmax(pieces.counts)))


def _farthest_cell(
    cost: npt.NDArray[np.uint8], grid: OccupancyGrid, pieces: _Pieces, piece: int
) -> tuple[float, float]:
    """The centre [m] of the piece's cell farthest from any obstacle (ties: the cheaper cell)."""
    from scipy import ndimage

    cells = pieces.labels == piece
    clearance = ndimage.distance_transform_edt(np.pad(cells, 1))[1:-1, 1:-1]
    clearance = clearance - cost[pieces.rows, pieces.cols] / 1000.0
    iy, ix = np.unravel_index(int(np.argmax(np.where(cells, clearance, -np.inf))), cells.shape)
    x = pieces.origin[0] + (ix + 0.5) * grid.resolution
    y = pieces.origin[1] + (iy + 0.5) * grid.resolution
    return round(float(x), 6), round(float(y), 6)
