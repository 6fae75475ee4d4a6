"""A* on a Nav2 costmap as ``birs_core/navigation/astar.py`` had it before issue 24 (commit
1f4d8c4): floating-point costs, a two-level bucket queue with an exact 4-ary heap per bucket. Kept
unchanged as the reference whose path costs the faster search must match
(``tests/navigation/test_astar.py``); BIRS does not use it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from birs_core.navigation.astar import (  # unchanged by issue 24: the same smoothing, costs and padding
    _as_costmap,
    _pad,
    _smooth,
)
from birs_core.navigation.errors import GoalOccupied, NoPathFound, StartOccupied

__all__ = ["AStarConfig", "astar_cells", "path_cost", "plan_world", "smooth_cells"]

_UNKNOWN = 255  # Nav2 NO_INFORMATION
_MAX_NON_LETHAL = 252.0  # Nav2 MAX_NON_OBSTACLE: the cost normaliser of Smac 2D
_SENTINEL = np.int64(0x7FFFFFFFFFFFFFFF)  # an empty slot of the search's heap: never the smallest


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
    """Drop the stale entries of a full queue in place; returns the new size (a sorted array is a heap).

    Keeps one entry, the smallest, per open cell (``state & 3 == 1``): at most one per cell, so it
    always fits.
    """
    live = np.sort(heap[:size])
    m = 0
    for e in live:
        c = e & cell_mask
        if (state[c] & 3) == 1:
            heap[m] = e
            m += 1
            state[c] |= 2  # kept: later (larger) duplicates of this cell are dropped
    for i in range(m):
        state[heap[i] & cell_mask] ^= 2  # unmark
    return m


@numba.njit(cache=True, nogil=True, inline="always")
def _heap_push(heap: np.ndarray, size: int, entry: int) -> int:  # pragma: no cover - compiled
    """Sift ``entry`` up into the 4-ary heap ``heap[:size]``; returns the new size.

    Keeps the invariant that ``heap[size : size + 4]`` are sentinels (missing children never win).
    """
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
    heap[size + 3] = _SENTINEL
    return size


@numba.njit(cache=True, nogil=True)
def _rebuild(
    hot: np.ndarray,
    size: int,
    pool: np.ndarray,
    head: np.ndarray,
    state: np.ndarray,
    cell_mask: int,
    cell_bits: int,
    width_shift: int,
    bucket: int,
) -> tuple[int, int]:  # pragma: no cover - compiled
    """Compact a full queue: gather every entry, keep the smallest per open cell, and requeue them.

    Returns the new ``(size, listed)``; the pool's free list is empty and its first ``listed``
    nodes are in use afterwards.
    """
    total = size
    for slot in range(head.size):
        node = head[slot]
        while node >= 0:
            hot[total] = pool[2 * node]
            total += 1
            node = pool[2 * node + 1]
        head[slot] = -1
    m = _compact(hot, total, state, cell_mask)
    if m + 5 >= hot.size - 4:  # only with a capacity below the number of cells (a test's)
        raise MemoryError("the A* queue holds more open cells than its capacity")
    entries = hot[:m].copy()
    hot[: m + 4] = _SENTINEL
    size = 0
    listed = 0
    slot_mask = head.size - 1
    for entry in entries:
        kb = (entry >> cell_bits) >> width_shift
        if kb <= bucket:
            size = _heap_push(hot, size, entry)
        else:
            slot = kb & slot_mask
            pool[2 * listed] = entry
            pool[2 * listed + 1] = head[slot]
            head[slot] = listed
            listed += 1
    return size, listed


@numba.njit(cache=True, nogil=True)
def _search(
    cost: np.ndarray,
    shift: int,
    start: int,
    goal: int,
    factor: np.ndarray,
    diagonal: bool,
    state: np.ndarray,
    g: np.ndarray,
    capacity: int = 0,
) -> int:  # pragma: no cover - compiled
    """A* over the padded flat costmap; marks each reached cell's step in ``state``; returns the
    number of expansions, -1 if the goal is unreachable.

    ``cost`` is the costmap padded with a blocked border: cell ``(ix, iy)`` sits at
    ``(iy + 1) << shift | ix`` and ``1 << shift > W`` (so the row and column indices are bit fields
    and the border needs no bounds checks). ``state`` must come in zeroed: bit 0 reached, bit 1
    closed, bits 2-4 the direction of the step that reached the cell (the parent pointer, in the
    same byte). ``g`` is only read where ``state > 0``, so it may come in uninitialised.

    The priority is ``g + h (1 + 1e-6)`` (at equal ``f`` the cell nearer the goal comes first),
    quantised in the high bits of an ``int64`` entry whose low bits hold the cell. The heuristic is
    consistent up to the nudge, so the popped priorities never decrease by more than a quantum, and
    every open priority lies less than ``span`` quanta (the costliest diagonal step plus the most h
    can change over it) above the last popped one. The open list is therefore a two-level bucket
    queue (Dial 1969; Denardo & Fox 1979): a ring of ``nbuckets`` linked lists of ``2 **
    width_shift`` quanta each, covering twice that window, and a 4-ary heap of the current bucket,
    so entries are ordered exactly but only a few at a time are sifted. A new entry below the
    last popped priority (by the quantum or the nudge) joins the current bucket at that priority.
    Stale entries are dropped when their bucket moves into the heap or when popped (lazy deletion),
    and a closed cell reached more cheaply is reopened, so the path is optimal up to a relative
    1e-6. ``capacity`` (default: one more entry than cells) bounds the live entries before the
    queue is compacted; only tests lower it.
    """
    n = cost.size
    wp = 1 << shift
    xmask = wp - 1
    sqrt2 = math.sqrt(2.0)
    tie = 1.0 + 1e-6
    cell_bits = 1
    while (1 << cell_bits) < n:
        cell_bits += 1
    cell_mask = (1 << cell_bits) - 1
    max_factor = 1.0
    for v in range(256):
        max_factor = max(max_factor, factor[v])
    f_bound = 2.0 * n * sqrt2 * max_factor + 4.0 * n
    scale = float((1 << (62 - cell_bits)) - 1) / f_bound  # priority quanta per unit of cost
    # step cost per cost value: straight (column 0) and diagonal (column 1); negative = blocked
    step = np.empty((256, 2), np.float64)
    for v in range(256):
        step[v, 0] = factor[v]
        step[v, 1] = sqrt2 * factor[v] if factor[v] >= 0.0 else -1.0
    # neighbour offsets: 4 orthogonal, then 4 diagonal
    ox = (1, -1, 0, 0, 1, -1, 1, -1)
    oy = (0, 0, 1, -1, 1, 1, -1, -1)
    offsets = (1, -1, wp, -wp, wp + 1, wp - 1, -wp + 1, -wp - 1)
    needs = (1, 2, 4, 8, 1 | 4, 2 | 4, 1 | 8, 2 | 8)
    n_nb = 8 if diagonal else 4
    gx = goal & xmask
    gy = goal >> shift

    # the bucket ring: twice the window in buckets of a power of two quanta
    nbuckets = 16384
    span = math.ceil(sqrt2 * (max_factor + tie) * scale) + 2
    width_shift = 0
    while ((nbuckets - 2) << width_shift) < 2 * span:
        width_shift += 1
    slot_mask = nbuckets - 1
    head = np.full(nbuckets, -1, np.int64)  # first pool node of each bucket, -1 if empty
    # one allocation each for the whole search (reassigning an array in the loop would cost a
    # reference count update per access); pages are committed only as the queue grows into them
    cap = capacity if capacity > 0 else n + 16  # live entries before a compaction (tests set it)
    pool = np.empty(2 * cap, np.int64)  # list nodes: (entry, next node)
    hot = np.empty(cap + 4, np.int64)  # the current bucket's heap, four sentinels after it
    hot[:5] = _SENTINEL
    free = -1  # free list of pool nodes
    top = 0  # pool nodes [top, cap) never used yet
    listed = 0  # entries in the ring
    dx = abs((start & xmask) - gx)
    dy = abs((start >> shift) - gy)
    h = max(dx, dy) + (sqrt2 - 1.0) * min(dx, dy) if diagonal else float(dx + dy)
    last = int(h * tie * scale)  # the last popped priority
    bucket = last >> width_shift  # the current bucket (absolute; its slot is bucket & slot_mask)
    g[start] = 0.0
    state[start] = 1
    size = _heap_push(hot, 0, (last << cell_bits) | start)
    expansions = 0
    while True:
        while size == 0:
            # the current bucket is done: move the next non-empty one into the heap
            if listed == 0:
                return -1
            bucket += 1
            node = head[bucket & slot_mask]
            while node < 0:
                bucket += 1
                node = head[bucket & slot_mask]
            head[bucket & slot_mask] = -1
            while node >= 0:
                entry = pool[2 * node]
                if not state[entry & cell_mask] & 2:  # drop entries of cells closed meanwhile
                    size = _heap_push(hot, size, entry)
                nxt = pool[2 * node + 1]
                pool[2 * node + 1] = free
                free = node
                listed -= 1
                node = nxt
        # pop the root (Floyd; written out here, a helper returning the entry was 20 % slower): walk
        # the hole down to a leaf along the smallest children without comparing against the moved
        # last entry, then sift that entry up from there
        entry = hot[0]
        size -= 1
        lst = hot[size]
        hot[size] = _SENTINEL
        i = 0
        child = 1
        while child < size:
            # smallest of the four children by selects, not branches (the order is random)
            a = hot[child]
            b = hot[child + 1]
            c = hot[child + 2]
            d = hot[child + 3]
            i_ab = child + 1 if b < a else child
            v_ab = min(a, b)
            i_cd = child + 3 if d < c else child + 2
            v_cd = min(c, d)
            best = i_cd if v_cd < v_ab else i_ab
            hot[i] = min(v_ab, v_cd)
            i = best
            child = 4 * i + 1
        while i > 0:
            up = (i - 1) >> 2
            if lst < hot[up]:
                hot[i] = hot[up]
                i = up
            else:
                break
        hot[i] = lst
        if i == size:
            hot[size] = _SENTINEL
        cur = entry & cell_mask
        sc = state[cur]
        if sc & 2:
            continue  # a stale duplicate (lazy deletion)
        last = max(last, entry >> cell_bits)
        state[cur] = sc | 2
        expansions += 1
        if cur == goal:
            return expansions
        cur_g = g[cur]
        dx0 = (cur & xmask) - gx
        dy0 = (cur >> shift) - gy
        # which orthogonal neighbours are open (not blocked; the border is), as 4 bits
        m = 0
        if factor[cost[cur + 1]] >= 0.0:
            m |= 1
        if factor[cost[cur - 1]] >= 0.0:
            m |= 2
        if factor[cost[cur + wp]] >= 0.0:
            m |= 4
        if factor[cost[cur - wp]] >= 0.0:
            m |= 8
        for k in range(n_nb):
            # a diagonal needs both orthogonal cells it passes between open (no corner cutting)
            need = needs[k]
            if (m & need) != need:
                continue
            nb = cur + offsets[k]
            un = np.uint64(nb)  # an unsigned index skips numba's negative-index wrap (7 % faster)
            f = step[cost[un], k >> 2]
            if f < 0.0:
                continue
            ng = cur_g + f
            old = g[un] if state[un] != 0 else np.inf
            if ng >= old - 1e-12 * ng:
                continue
            dx = abs(dx0 + ox[k])
            dy = abs(dy0 + oy[k])
            h = max(dx, dy) + (sqrt2 - 1.0) * min(dx, dy) if diagonal else float(dx + dy)
            g[un] = ng
            state[un] = 1 | (k << 2)
            key = max(int((ng + h * tie) * scale), last)
            entry = (key << cell_bits) | nb
            if size + listed + 5 >= cap:  # full of stale entries: compact (never on a real map)
                size, listed = _rebuild(
                    hot, size, pool, head, state, cell_mask, cell_bits, width_shift, bucket
                )
                free = -1
                top = listed
            kb = key >> width_shift
            if kb <= bucket:
                size = _heap_push(hot, size, entry)
                continue
            if free >= 0:
                node = free
                free = pool[2 * node + 1]
            else:
                node = top
                top += 1
            slot = kb & slot_mask
            pool[2 * node] = entry
            pool[2 * node + 1] = head[slot]
            head[slot] = node
            listed += 1


@numba.njit(cache=True, nogil=True)
def _trace(state: np.ndarray, shift: int, start: int, goal: int) -> np.ndarray:  # pragma: no cover
    """The ``(N, 2)`` cells ``(ix, iy)`` from start to goal, stepping back along the directions in
    ``state`` (bits 2-4, the step that reached each cell) from the goal."""
    wp = 1 << shift
    offsets = (1, -1, wp, -wp, wp + 1, wp - 1, -wp + 1, -wp - 1)
    n = 1
    c = goal
    while c != start:
        c -= offsets[state[c] >> 2]
        n += 1
    out = np.empty((n, 2), np.int64)
    c = goal
    for i in range(n - 1, -1, -1):
        out[i, 0] = c & (wp - 1)
        out[i, 1] = (c >> shift) - 1
        if i > 0:
            c -= offsets[state[c] >> 2]
    return out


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
    padded, shift = _pad(cost)
    state = np.zeros(padded.size, np.uint8)  # calloc: pages the search never touches are never paid for
    g = np.empty(padded.size, np.float64)
    s = ((start[1] + 1) << shift) | start[0]
    t = ((goal[1] + 1) << shift) | goal[0]
    if _search(padded, shift, s, t, factor, config.allow_diagonal, state, g) < 0:
        raise NoPathFound(f"no traversable path from {describe(start)} to {describe(goal)}")
    path: npt.NDArray[np.int64] = _trace(state, shift, s, t)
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
