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
2. each space's **node** sits in one connected piece of drivable floor: the piece at its
   (snapped) centre when that piece is the one most of its locally drivable openings reach,
   otherwise that piece, and the centre moves to the cell of the space in it farthest from any
   obstacle (a space cut in several pieces keeps the piece its doors reach);
3. an opening is **drivable** when it passes 1 and both its spaces' nodes are in the piece at
   its centre. Every other opening between two spaces of the storey leaves the topological map
   with a warning naming it: a passage is dropped, a door keeps only the spaces it really joins
   (it stays in the building, so the grid still has its opening).

Doors to the outside and openings between storeys are not judged here. The result feeds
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

from birs_core.bim.model import OUTSIDE, Building, Door, Space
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
    dropped: set[tuple[str, str, str | None]] = set()
    for grid in grids.values():
        result = _check_storey(building, grid, config)
        notes.extend(result.notes)
        centres.update(result.centres)
        for gid, sides in result.claimed.items():
            judged_doors.setdefault(gid, set()).update(sides)
            door_sides.setdefault(gid, set()).update(result.joined.get(gid, set()))
        dropped.update(result.dropped)
    spaces = tuple(
        dataclasses.replace(s, center=centres[s.global_id]) if s.global_id in centres else s
        for s in building.spaces
    )
    doors = tuple(
        _cut_door(d, judged_doors.get(d.global_id), door_sides.get(d.global_id)) for d in building.doors
    )
    passages = tuple(p for p in building.passages if (*p.spaces, p.global_id) not in dropped)
    checked = dataclasses.replace(
        building, spaces=spaces, doors=doors, passages=passages, warnings=(*building.warnings, *notes)
    )
    return Drivability(checked, tuple(notes))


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


def _check_storey(building: Building, grid: OccupancyGrid, config: DrivabilityConfig) -> _StoreyResult:
    result = _StoreyResult()
    spaces = {s.global_id: s for s in building.spaces_on(grid.storey)}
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

    through: dict[int, int] = {}  # opening index → piece label at its centre, when locally drivable
    for i, o in enumerate(openings):
        piece = _label_at(labels, grid, o.center, snap)
        if piece and _joins_locally(labels, grid, o, spaces, piece, config):
            through[i] = piece

    node: dict[str, int] = {}
    for gid, space in spaces.items():
        mine = [i for i, o in enumerate(openings) if gid in (o.a, o.b)]
        node[gid], moved = _place_node(
            labels, cost, grid, space, [through[i] for i in mine if i in through], snap
        )
        if moved is not None:
            result.centres[gid] = moved
            result.notes.append(
                f"space {space.display_name} [{gid}]: its centre is not on the drivable floor its "
                f"doors reach; moved to ({moved[0]:.2f}, {moved[1]:.2f})"
            )

    for i, o in enumerate(openings):
        reached = through.get(i)
        if reached is not None and node[o.a] == reached == node[o.b]:
            if o.is_door and o.global_id is not None:
                result.joined[o.global_id].update((o.a, o.b))
            continue
        why = (
            "the opening does not join them on the map"
            if reached is None
            else "a room's centre is on floor the opening does not reach"
        )
        a, b = spaces[o.a].display_name, spaces[o.b].display_name
        result.notes.append(
            f"{o.label} between {a} and {b}: the robot cannot drive through it "
            f"({why}); removed from the topological map"
        )
        if not o.is_door:
            result.dropped.add((o.a, o.b, o.global_id))
    return result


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
) -> bool:
    """Whether, near the opening, the floor through it reaches both spaces (each outside the other)."""
    reach = opening.width / 2 + config.local_radius
    cx, cy = opening.center
    rows, cols, origin, shape = _window(grid, (cx - reach, cy - reach, cx + reach, cy + reach))
    if 0 in shape:
        return False
    from scipy import ndimage

    window = labels[rows, cols]
    local, _ = ndimage.label(window > 0)
    # the local component(s) of the global piece that hold the snapped centre: pick the one nearest it
    at_centre = _local_piece(local, window == piece, grid, origin, opening.center)
    if not at_centre:
        return False
    mine = local == at_centre
    a = geometry_mask([spaces[opening.a].footprint], origin, grid.resolution, shape)
    b = geometry_mask([spaces[opening.b].footprint], origin, grid.resolution, shape)
    need = config.min_side_cells
    return int(np.count_nonzero(mine & a & ~b)) >= need and int(np.count_nonzero(mine & b & ~a)) >= need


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


def _place_node(
    labels: npt.NDArray[np.int32],
    cost: npt.NDArray[np.uint8],
    grid: OccupancyGrid,
    space: Space,
    reached: list[int],
    snap: int,
) -> tuple[int, tuple[float, float] | None]:
    """The piece the space's node sits in, and its new centre [m] when it has to move (else None)."""
    here = _label_at(labels, grid, space.center, snap)
    rows, cols, origin, shape = _window(grid, space.footprint.bounds)
    if 0 in shape:
        return here, None
    inside = geometry_mask([space.footprint], origin, grid.resolution, shape)
    window = labels[rows, cols]
    counts = np.bincount(window[inside], minlength=int(labels.max()) + 1)
    counts[0] = 0
    votes = np.bincount(np.asarray(reached, dtype=np.int64), minlength=len(counts))[: len(counts)]
    if here and votes[here] == votes.max():
        return here, None
    if votes.max() == 0 and (here or counts.max() == 0):
        return here, None  # no opening reaches it either way: leave the centre where it is
    # the piece most openings reach, then the one with most of the space's floor
    best = int(np.lexsort((counts, votes))[-1])
    cells = inside & (window == best)
    if not cells.any():
        return here, None  # the piece only touches the space through snapping: nowhere to move to
    from scipy import ndimage

    clearance = ndimage.distance_transform_edt(np.pad(cells, 1))[1:-1, 1:-1]
    clearance = clearance - cost[rows, cols] / 1000.0  # ties: the cheaper cell
    iy, ix = np.unravel_index(int(np.argmax(np.where(cells, clearance, -np.inf))), shape)
    x = origin[0] + (ix + 0.5) * grid.resolution
    y = origin[1] + (iy + 0.5) * grid.resolution
    return best, (round(float(x), 6), round(float(y), 6))
