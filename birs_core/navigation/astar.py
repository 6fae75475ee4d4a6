"""A* on a Nav2 costmap: 8-connected, octile heuristic, cost-aware traversal, then smoothing.

Hart, Nilsson & Raphael (1968), "A Formal Basis for the Heuristic Determination of Minimum Cost
Paths"; the traversal cost is Nav2 Smac Planner 2D's (``Node2D::getTraversalCost``): a step of
length ``l`` (1 or sqrt 2 cells) into a cell of cost ``c`` costs ``l * (1 + cost_weight * c / 252)``,
so a path keeps away from walls in proportion to the inflation cost. Every step costs at least its
length, hence the octile distance is admissible and consistent. A diagonal step is refused when
either cell it cuts past is blocked, so a path never squeezes between two obstacles that touch at a
corner.

The search runs in one compiled kernel (numba ``@njit(cache=True)``; the first call of a fresh
install compiles for a few seconds, later processes load the cache) over a 4-ary heap of packed
``int64`` entries held in one preallocated array, never cell by cell in Python. The path is optimal
up to a relative 1e-6 (the tie-breaking nudge towards the goal). The smoother is greedy
line-of-sight shortcutting (string pulling) along an exact supercover line, which only accepts a
shortcut whose cells are no costlier than the costliest cell of the stretch it replaces.

Costmap values are Nav2's (``uint8``): 0 free .. 252, 253 inscribed, 254 lethal, 255 unknown.
Cells are indexed ``cost[iy, ix]`` with row 0 at the south edge (:mod:`birs_core.mapping.grid`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from birs_core.navigation.errors import GoalOccupied, NoPathFound, StartOccupied

__all__ = ["AStarConfig", "astar_cells", "path_cost", "plan_world", "smooth_cells"]

_UNKNOWN = 255  # Nav2 NO_INFORMATION
_MAX_NON_LETHAL = 252.0  # Nav2 MAX_NON_OBSTACLE: the cost normaliser of Smac 2D


@dataclass(frozen=True, slots=True)
class AStarConfig:
    """Parameters of :func:`astar_cells` and :func:`plan_world` (Nav2 Smac 2D's names where they exist)."""

    allow_diagonal: bool = True  # 8-connected (True) or 4-connected (False)
    cost_weight: float = 2.0  # Smac 2D cost_travel_multiplier: 0 = shortest, larger = farther from walls
    lethal_threshold: int = 253  # cells with cost >= this are blocked; 255 (unknown) always is
    smooth: bool = True  # shortcut the cell path by line of sight in plan_world

    def __post_init__(self) -> None:
        if not (math.isfinite(self.cost_weight) and self.cost_weight >= 0.0):
            raise ValueError(f"cost_weight must be finite and >= 0, got {self.cost_weight}")
        if not 1 <= self.lethal_threshold <= 255:
            raise ValueError(f"lethal_threshold must be in 1..255, got {self.lethal_threshold}")


def _step_factors(config: AStarConfig) -> npt.NDArray[np.float64]:
    """``(256,)`` multiplier of a step's length per cost value; negative where the cell is blocked."""
    c = np.arange(256, dtype=np.float64)
    factor = 1.0 + config.cost_weight * c / _MAX_NON_LETHAL
    factor[config.lethal_threshold :] = -1.0
    factor[_UNKNOWN] = -1.0
    return factor


@numba.njit(cache=True, nogil=True)
def _compact(heap: np.ndarray, size: int, state: np.ndarray, cell_mask: int) -> int:  # pragma: no cover
    """Drop the stale entries of a full heap in place; returns the new size (a sorted array is a heap).

    Keeps one entry, the smallest, per open cell: at most one per cell, so it always fits.
    """
    live = np.sort(heap[:size])
    m = 0
    for e in live:
        c = e & cell_mask
        if state[c] == 1:
            heap[m] = e
            m += 1
            state[c] = 3  # kept: later (larger) duplicates of this cell are dropped
    for i in range(m):
        state[heap[i] & cell_mask] = 1
    return m


@numba.njit(cache=True, nogil=True)
def _search(
    cost: np.ndarray,
    width: int,
    height: int,
    start: int,
    goal: int,
    factor: np.ndarray,
    diagonal: bool,
    state: np.ndarray,
    g: np.ndarray,
    parent: np.ndarray,
) -> int:  # pragma: no cover - compiled
    """A* over the flat costmap; fills ``parent``; returns the number of expansions, -1 if unreachable.

    ``state`` must come in zeroed (0 unseen, 1 open, 2 closed); ``g`` and ``parent`` are only read
    where ``state > 0``, so they may come in uninitialised (untouched pages cost nothing).

    The open list is a 4-ary min-heap of single ``int64`` entries, the priority quantised in the
    high bits and the cell in the low bits, so that one integer comparison orders two entries and
    four children share a cache line. The priority is ``g + h (1 + 1e-6)``: at equal ``f`` the cell
    nearer the goal comes first. A closed cell reached more cheaply (the quantisation can pop a
    cell a hair early) is reopened, so the path is optimal up to the quantum and the nudge
    (a relative 1e-6).
    """
    n = width * height
    sqrt2 = math.sqrt(2.0)
    tie = 1.0 + 1e-6
    cell_bits = 1
    while (1 << cell_bits) < n:
        cell_bits += 1
    cell_mask = (1 << cell_bits) - 1
    max_factor = 1.0
    for v in range(256):
        max_factor = max(max_factor, factor[v])
    f_bound = 2.0 * n * sqrt2 * max_factor + 4.0 * (width + height)
    scale = float((1 << (62 - cell_bits)) - 1) / f_bound  # priority quanta per unit of cost
    sentinel = np.int64(0x7FFFFFFFFFFFFFFF)
    # neighbour offsets: 4 orthogonal, then 4 diagonal
    ox = (1, -1, 0, 0, 1, -1, 1, -1)
    oy = (0, 0, 1, -1, 1, 1, -1, -1)
    offsets = (1, -1, width, -width, width + 1, width - 1, -width + 1, -width - 1)
    needs = (1, 2, 4, 8, 1 | 4, 2 | 4, 1 | 8, 2 | 8)
    n_nb = 8 if diagonal else 4
    gx = goal % width
    gy = goal // width

    # one allocation for the whole search (reassigning an array in the loop would cost a reference
    # count update per access); pages are committed only as the heap grows into them
    cap = n + 16
    heap = np.empty(cap, np.int64)
    heap[:5] = sentinel  # invariant: heap[size : size + 4] are sentinels
    g[start] = 0.0
    parent[start] = start
    state[start] = 1
    heap[0] = start
    size = 1
    expansions = 0
    while size > 0:
        cur = heap[0] & cell_mask
        # pop the root (Floyd): walk the hole down to a leaf along the smallest children without
        # comparing against the moved entry, then sift the last entry up from there
        size -= 1
        last = heap[size]
        heap[size] = sentinel  # missing children never win
        i = 0
        child = 1
        while child < size:
            # smallest of the four children by selects, not branches (the order is random)
            a = heap[child]
            b = heap[child + 1]
            c = heap[child + 2]
            d = heap[child + 3]
            i_ab = child + 1 if b < a else child
            v_ab = min(a, b)
            i_cd = child + 3 if d < c else child + 2
            v_cd = min(c, d)
            best = i_cd if v_cd < v_ab else i_ab
            heap[i] = min(v_ab, v_cd)
            i = best
            child = 4 * i + 1
        while i > 0:
            up = (i - 1) >> 2
            if last < heap[up]:
                heap[i] = heap[up]
                i = up
            else:
                break
        heap[i] = last
        if i == size:
            heap[size] = sentinel
        if state[cur] == 2:
            continue  # a stale duplicate (lazy deletion)
        state[cur] = 2
        expansions += 1
        if cur == goal:
            return expansions
        cur_g = g[cur]
        cx = cur % width
        cy = cur // width
        # which orthogonal neighbours are open (in the map and not blocked), as 4 bits
        m = 0
        if cx + 1 < width and factor[cost[cur + 1]] >= 0.0:
            m |= 1
        if cx > 0 and factor[cost[cur - 1]] >= 0.0:
            m |= 2
        if cy + 1 < height and factor[cost[cur + width]] >= 0.0:
            m |= 4
        if cy > 0 and factor[cost[cur - width]] >= 0.0:
            m |= 8
        for k in range(n_nb):
            # a diagonal needs both orthogonal cells it passes between open (no corner cutting),
            # which also keeps it inside the map
            need = needs[k]
            if (m & need) != need:
                continue
            nb = cur + offsets[k]
            f = factor[cost[nb]]
            if f < 0.0:
                continue
            ng = cur_g + (sqrt2 * f if k >= 4 else f)
            nx = cx + ox[k]
            ny = cy + oy[k]
            st = state[nb]
            if st != 0 and ng >= g[nb] - 1e-12 * ng:
                continue
            dx = abs(nx - gx)
            dy = abs(ny - gy)
            h = dx + dy + (sqrt2 - 2.0) * min(dx, dy) if diagonal else float(dx + dy)
            g[nb] = ng
            parent[nb] = cur
            state[nb] = 1
            if size + 5 >= cap:
                size = _compact(heap, size, state, cell_mask)
                heap[size : size + 4] = sentinel
            # push: sift the new entry up
            entry = (np.int64((ng + h * tie) * scale) << cell_bits) | nb
            i = size
            size += 1
            while i > 0:
                up = (i - 1) >> 2
                if entry < heap[up]:
                    heap[i] = heap[up]
                    i = up
                else:
                    break
            heap[i] = entry
            heap[size + 3] = sentinel  # keep four sentinels after the last entry
    return -1


@numba.njit(cache=True, nogil=True)
def _trace(parent: np.ndarray, width: int, start: int, goal: int) -> np.ndarray:  # pragma: no cover
    """The ``(N, 2)`` cells ``(ix, iy)`` from start to goal, following ``parent`` back from the goal."""
    n = 1
    c = goal
    while c != start:
        c = parent[c]
        n += 1
    out = np.empty((n, 2), np.int64)
    c = goal
    for i in range(n - 1, -1, -1):
        out[i, 0] = c % width
        out[i, 1] = c // width
        c = parent[c]
    return out


@numba.njit(cache=True, nogil=True)
def _segment_max_cost(cost2d: np.ndarray, ax: int, ay: int, bx: int, by: int, limit: int) -> bool:
    """Whether every cell the segment between two cell centres touches has cost <= ``limit``.

    Supercover traversal (Amanatides & Woo in exact integer arithmetic): where the segment passes
    through a cell corner both cells beside the corner count as touched.
    """
    dx = bx - ax
    dy = by - ay
    sx = 1 if dx > 0 else -1
    sy = 1 if dy > 0 else -1
    adx = abs(dx)
    ady = abs(dy)
    x = ax
    y = ay
    kx = 0
    ky = 0
    if cost2d[y, x] > limit:
        return False
    while kx < adx or ky < ady:
        # next x boundary at t = (2kx+1)/(2adx), next y boundary at t = (2ky+1)/(2ady)
        if ady == 0 or (adx > 0 and (2 * kx + 1) * ady < (2 * ky + 1) * adx):
            x += sx
            kx += 1
        elif adx == 0 or (2 * kx + 1) * ady > (2 * ky + 1) * adx:
            y += sy
            ky += 1
        else:
            if cost2d[y, x + sx] > limit or cost2d[y + sy, x] > limit:
                return False
            x += sx
            y += sy
            kx += 1
            ky += 1
        if cost2d[y, x] > limit:
            return False
    return True


@numba.njit(cache=True, nogil=True)
def _shortcut_ok(cells: np.ndarray, cost2d: np.ndarray, a: int, b: int) -> bool:  # pragma: no cover
    """Whether the segment from path cell ``a`` to ``b`` is no costlier than the stretch ``a..b``."""
    limit = 0
    for k in range(a, b + 1):
        limit = max(limit, cost2d[cells[k, 1], cells[k, 0]])
    return _segment_max_cost(cost2d, cells[a, 0], cells[a, 1], cells[b, 0], cells[b, 1], limit)


@numba.njit(cache=True, nogil=True)
def _smooth(cells: np.ndarray, cost2d: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """Indices into ``cells`` kept by greedy line-of-sight shortcutting.

    From each corner, gallop (doubling the reach) while the shortcut holds, then bisect between the
    last good and the first bad reach: O(N log N) segment checks rather than O(N^2) cells.
    """
    n = cells.shape[0]
    keep = np.empty(n, np.int64)
    keep[0] = 0
    m = 1
    anchor = 0
    while anchor < n - 1:
        good = anchor + 1
        bad = n
        step = 1
        while good < n - 1:
            j = min(anchor + 1 + step, n - 1)
            if _shortcut_ok(cells, cost2d, anchor, j):
                good = j
                step *= 2
            else:
                bad = j
                break
        while bad - good > 1:
            mid = (good + bad) // 2
            if _shortcut_ok(cells, cost2d, anchor, mid):
                good = mid
            else:
                bad = mid
        keep[m] = good
        m += 1
        anchor = good
    return keep[:m]


def _as_costmap(cost: npt.ArrayLike) -> npt.NDArray[np.uint8]:
    arr = np.ascontiguousarray(cost)
    if arr.ndim != 2 or arr.dtype != np.uint8:
        raise ValueError(f"cost must be an (H, W) uint8 costmap, got {arr.dtype} {arr.shape}")
    return arr


def _search_or_raise(
    cost: npt.NDArray[np.uint8],
    start: tuple[int, int],
    goal: tuple[int, int],
    config: AStarConfig,
    describe: Callable[[tuple[int, int]], str],
) -> npt.NDArray[np.int64]:
    height, width = cost.shape
    factor = _step_factors(config)
    for cell, error, what in ((start, StartOccupied, "start"), (goal, GoalOccupied, "goal")):
        ix, iy = cell
        if not (0 <= ix < width and 0 <= iy < height):
            raise error(f"the {what} {describe(cell)} lies outside the {width} x {height} costmap")
        value = int(cost[iy, ix])
        if factor[value] < 0.0:
            kind = "unknown" if value == _UNKNOWN else "lethal"
            raise error(f"the {what} {describe(cell)} is in a {kind} cell (cost {value})")
    n = height * width
    state = np.zeros(n, np.uint8)  # calloc: pages the search never touches are never paid for
    g = np.empty(n, np.float64)
    parent = np.empty(n, np.int32)
    s = start[1] * width + start[0]
    t = goal[1] * width + goal[0]
    if _search(cost.ravel(), width, height, s, t, factor, config.allow_diagonal, state, g, parent) < 0:
        raise NoPathFound(f"no traversable path from {describe(start)} to {describe(goal)}")
    path: npt.NDArray[np.int64] = _trace(parent, width, s, t)
    return path


def astar_cells(
    cost: npt.ArrayLike,
    start: tuple[int, int],
    goal: tuple[int, int],
    config: AStarConfig | None = None,
) -> npt.NDArray[np.int64]:
    """The least-cost cell path from ``start`` to ``goal``, both ``(ix, iy)``, ends included.

    ``cost`` is ``(H, W) uint8`` (Nav2 values). Returns ``(N, 2) int64`` rows ``(ix, iy)``, each an
    8-neighbour (or 4-neighbour) of the previous one; never smoothed.

    Raises :class:`StartOccupied` / :class:`GoalOccupied` when an end is blocked or off the map and
    :class:`NoPathFound` when none joins them.

    A wall along row 1 leaves a gap at ``ix = 2``; the diagonal past its end is refused:

    >>> cost = np.zeros((3, 3), np.uint8)
    >>> cost[1, 0:2] = 254
    >>> astar_cells(cost, (0, 0), (0, 2)).tolist()
    [[0, 0], [1, 0], [2, 0], [2, 1], [2, 2], [1, 2], [0, 2]]
    """
    config = config or AStarConfig()
    costmap = _as_costmap(cost)
    a = (int(start[0]), int(start[1]))
    b = (int(goal[0]), int(goal[1]))
    return _search_or_raise(costmap, a, b, config, lambda c: f"cell {c}")


def smooth_cells(cost: npt.ArrayLike, cells: npt.ArrayLike) -> npt.NDArray[np.int64]:
    """The corners ``(M, 2) int64`` kept from a cell path ``(N, 2)`` by line-of-sight shortcutting.

    A shortcut is taken only when every cell its segment touches is no costlier than the costliest
    cell of the stretch of path it replaces, so the smoothed path never enters a lethal cell nor a
    more expensive band of the inflation than the A* path did. Ends are kept.

    >>> smooth_cells(np.zeros((3, 3), np.uint8), [[0, 0], [1, 0], [2, 1], [2, 2]]).tolist()
    [[0, 0], [2, 2]]
    """
    costmap = _as_costmap(cost)
    path = np.ascontiguousarray(cells, dtype=np.int64).reshape(-1, 2)
    if len(path) <= 2:
        return path.copy()
    kept: npt.NDArray[np.int64] = path[_smooth(path, costmap)]
    return kept


def path_cost(cost: npt.ArrayLike, cells: npt.ArrayLike, config: AStarConfig | None = None) -> float:
    """The traversal cost [cells] of a cell path ``(N, 2)`` under the model A* minimises.

    >>> round(path_cost(np.zeros((2, 2), np.uint8), [[0, 0], [1, 1]]), 6)
    1.414214
    """
    config = config or AStarConfig()
    costmap = _as_costmap(cost)
    path = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    steps = np.hypot(*np.diff(path, axis=0).T)
    factor = _step_factors(config)[costmap[path[1:, 1], path[1:, 0]]]
    return float(np.sum(steps * factor))


def plan_world(
    cost: npt.ArrayLike,
    resolution: float,
    origin: tuple[float, float],
    start_xy: npt.ArrayLike,
    goal_xy: npt.ArrayLike,
    config: AStarConfig | None = None,
) -> npt.NDArray[np.float64]:
    """A path ``(N, 2) float64`` of world points [m] from ``start_xy`` to ``goal_xy`` (both [m]).

    The points are the centres of the cells of the A* path (smoothed when ``config.smooth``),
    from the start's cell to the goal's cell; ``origin`` is the costmap's lower-left corner [m]
    and ``resolution`` its cell size [m]. Errors name both metres and cells.

    >>> cost = np.zeros((20, 20), np.uint8)
    >>> plan_world(cost, 0.5, (0.0, 0.0), (0.3, 0.3), (9.7, 9.7)).tolist()
    [[0.25, 0.25], [9.75, 9.75]]
    """
    config = config or AStarConfig()
    if not (math.isfinite(resolution) and resolution > 0.0):
        raise ValueError(f"resolution must be > 0 [m], got {resolution}")
    costmap = _as_costmap(cost)
    o = np.asarray(origin, dtype=np.float64)
    ends = np.floor((np.array([start_xy, goal_xy], dtype=np.float64) - o) / resolution).astype(np.int64)

    a = (int(ends[0, 0]), int(ends[0, 1]))
    b = (int(ends[1, 0]), int(ends[1, 1]))
    asked = {a: np.asarray(start_xy, dtype=np.float64), b: np.asarray(goal_xy, dtype=np.float64)}

    def describe(cell: tuple[int, int]) -> str:
        x, y = asked[cell]
        return f"({x:.2f}, {y:.2f}) m [cell {cell}]"

    cells = _search_or_raise(costmap, a, b, config, describe)
    if config.smooth:
        cells = smooth_cells(costmap, cells)
    points: npt.NDArray[np.float64] = o + (cells.astype(np.float64) + 0.5) * resolution
    return points
