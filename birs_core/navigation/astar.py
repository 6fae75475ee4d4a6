"""A* on a Nav2 costmap: 8-connected, octile heuristic, cost-aware traversal, then smoothing.

Hart, Nilsson & Raphael (1968), "A Formal Basis for the Heuristic Determination of Minimum Cost
Paths"; the traversal cost is Nav2 Smac Planner 2D's (``Node2D::getTraversalCost``): a step of
length ``l`` (1 or sqrt 2 cells) into a cell of cost ``c`` costs ``l * (1 + cost_weight * c / 252)``,
so a path keeps away from walls in proportion to the inflation cost. Every step costs at least its
length, hence the octile distance is admissible and consistent. A diagonal step is refused when
either cell it cuts past is blocked, so a path never squeezes between two obstacles that touch at a
corner.

The search runs in one compiled kernel (numba ``@njit(cache=True)``; the first call of a fresh
install compiles for a few seconds, later processes load the cache), never cell by cell in Python,
on a copy of the costmap with a blocked border and rows a power of two wide (no bounds checks, no
division). Costs are fixed-point integers (2^-21 of a cell at cost_weight 2, see
:func:`_quantum_bits`), so the octile heuristic is exactly consistent and sums carry no rounding
drift. The heuristic being consistent, the popped priorities never decrease, and every open one lies within one costliest step plus
the change of ``h`` over it above the last popped one, so the open list is a ring of buckets over
that window (Dial 1969, "Algorithm 360: Shortest-path forest with topological ordering"), a quarter
of a cell wide and unordered inside, the approximate buckets of Cherkassky, Goldberg & Radzik (1996,
"Shortest paths algorithms: theory and experimental evaluation"): a cell expanded before its
cheapest parent is reopened, and the search ends once the goal's bucket is empty. The path is
optimal up to the rounding of the step costs (a relative 2^-20 at worst, all roundings one way).

Why so (issue 24: corner to corner on a 2000 x 2000 floor took 84 ms, 1.4 million expansions): the
previous kernel ordered each narrow bucket exactly with a 4-ary heap and kept ``g`` (float64) and
the state in two arrays. With wide unordered buckets a push and a pop are a few stores, reopenings
stay rare (0.02 % more expansions), and one ``int64`` word per cell holds ``g``, the closed
flag and the parent step, so an expansion reads one array line per neighbour row; a cell also skips
the neighbours its parent reached more cheaply. Together 0.6 times the previous time, at the same
path cost (``tests/navigation/test_astar.py`` checks it against that kernel, kept in
``tests/navigation/astar_reference.py``). Bidirectional search (Sewell & Jacobson 2021's DIBBS
bounds) expanded 24 % fewer cells but cost 30-60 % more per expansion here, so it is not used.
Nor are landmarks (ALT, Goldberg & Harrelson 2005, tried at stop 22): 4 or 8 landmarks on the
map's rim (farthest selection), their distances swept once per costmap under symmetric step costs
(a bound that also holds once obstacles are added), cut expansions 1.8 and 2.6 times on 12 random
routes over 1200 cells long on that floor, but reading them made an expansion about as much
dearer (float32 per landmark per cell: 16-32 bytes beside the 8 of the search word), and the
sweeps cost five full-map searches per costmap. They win clearly only when a landmark lies behind
the goal (corner to corner with a landmark in each corner: 15 times fewer expansions), which
would be tuning to the benchmark rather than to the robot's legs.

Issue 24, later (ratio to pyastar2d 3.0-3.3, goal 3.74): the kernel's 8 tries were a loop over
the directions with a branch per direction on where its step cost came from; unrolled (each try
with its constant offset and heuristic), the search took about 15 % less. A push inside a numba
helper (``inline="always"`` or a plain call) took 8-10 times longer (the arrays it is handed are
reference-counted per call) and queueing the improved cells in a small buffer after the 8 tries
gave back half the gain, so each try queues its own. The word then narrowed to ``int32``
(another 5-10 %; 16 MB on that floor): it keeps ``g`` modulo 2^27 quanta, which is enough because
a search compares ``g`` only between neighbours, which differ by less than twice the costliest
step plus 3.25 cells (derived in :func:`_search`), and the cell's full ``g`` comes back from its
bucket on expansion; with 4 times that spread held in half the field's range, 2^27 quanta allow
2^21 quanta per cell at cost_weight 2 (steps up to 4.24 cells: worst spread 12.5 cells) and keep
2^20 up to cost_weight 8.9; a costlier model searches on ``int64`` words, at 2^-24 as before.
The tie-breaking nudge (``h 2^-20``) went: inside an unordered bucket it ordered nothing, and its
drift would have widened that spread on long paths. Measured with ``bench/astar.py --repeat 5``
(best of 5, same run, a shared machine): the ratio to pyastar2d went from 3.1-3.3 to 3.7-3.9 and
the time against the reference kernel from 0.59 to 0.49-0.51 of it, at the same path cost
(3297.2); 12 random routes on that floor took 0.83 of the time before, at the reference's costs.
Tried and dropped: skipping the push of an open cell whose better ``g`` leaves it in the same
bucket (only 3 % of the 0.98 million improvements of an open cell do; the others lower its priority
by 0.75 of a cell or more, so the 0.94 million stale pops stay), and the word's calloc and ``_trace``
(2 ms and 0.01 ms of the 45: nothing to win).

The smoother is greedy line-of-sight shortcutting (string pulling) along an exact supercover line,
which only accepts a shortcut whose cells are no costlier than the costliest cell of the stretch it
replaces.

Costmap values are Nav2's (``uint8``): 0 free .. 252, 253 inscribed, 254 lethal, 255 unknown.
Cells are indexed ``cost[iy, ix]`` with row 0 at the south edge (:mod:`birs_core.mapping.grid`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, cast

import numba
import numpy as np
import numpy.typing as npt
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from birs_core.navigation.errors import GoalOccupied, NoPathFound, StartOccupied

__all__ = ["AStarConfig", "astar_cells", "path_cost", "plan_world", "smooth_cells"]

_UNKNOWN = 255  # Nav2 NO_INFORMATION
_MAX_NON_LETHAL = 252.0  # Nav2 MAX_NON_OBSTACLE: the cost normaliser of Smac 2D
_Int = Any  # an integer in compiled code: a Python int or a numpy integer scalar
_G_SHIFT = 5  # a search word is (g mod 2^(bits - 5)) << _G_SHIFT | reached << 4 | closed << 3 | direction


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


@intrinsic
def _prefetch_intrinsic(typingctx: object, array: types.Array, index: types.Integer) -> tuple[object, object]:
    """``_prefetch(array, index)``: hint the CPU to fetch ``array[index]``'s cache line (LLVM's
    ``llvm.prefetch``), so that a load the search makes a little later finds it cached; no effect
    on values. ``index`` must lie in the array: it is not checked.
    """
    signature = types.void(array, index)

    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:  # pragma: no cover - compiled
        array_type = sig.args[0]
        view = context.make_array(array_type)(context, builder, args[0])
        item: Callable[..., Any] = cgutils.get_item_pointer
        pointer = item(context, builder, array_type, view, [args[1]], wraparound=False, boundscheck=False)
        byte = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        declare: Callable[..., Any] = cgutils.get_or_insert_function
        hint = declare(
            builder.module, ir.FunctionType(ir.VoidType(), [byte, i32, i32, i32]), "llvm.prefetch.p0"
        )
        read, keep, data = (ir.Constant(i32, v) for v in (0, 3, 1))  # highest temporal locality
        builder.call(hint, [builder.bitcast(pointer, byte), read, keep, data])
        return context.get_dummy_value()

    return signature, codegen


# what compiled code calls it as (numba's stubs type an intrinsic by its typing function)
_prefetch = cast("Callable[[np.ndarray, int], None]", _prefetch_intrinsic)


@numba.njit(cache=True, nogil=True)
def _compact_queue(
    head: np.ndarray, cells: np.ndarray, links: np.ndarray, word: np.ndarray, bucket: int
) -> int:  # pragma: no cover - compiled
    """Drop the stale entries of a full queue; returns how many entries it keeps.

    A cell's latest entry sits in the lowest bucket of its entries (its priority only falls, and
    no entry goes below the current bucket), so the first entry met of each open cell, scanning the
    buckets from the current one up, is kept and the others go: at most one per open cell, so it
    always fits. The lists are rebuilt in pool nodes ``0 .. kept - 1`` (no free list), each in its
    former order.
    """
    slot_mask = head.size - 1
    kept_cell = np.empty(cells.size, np.int32)
    kept_slot = np.empty(cells.size, np.int64)
    marked = np.zeros(word.size, np.bool_)  # kept already
    kept = 0
    for i in range(head.size):
        slot = (bucket + i) & slot_mask
        node = head[slot]
        head[slot] = -1
        while node >= 0:
            c = cells[node]
            if not (word[c] & 8 or marked[c]):  # open, not kept yet
                marked[c] = True
                kept_cell[kept] = c
                kept_slot[kept] = slot
                kept += 1
            node = links[node]
    for j in range(kept - 1, -1, -1):
        cells[j] = kept_cell[j]
        links[j] = head[kept_slot[j]]
        head[kept_slot[j]] = j
    return kept


@numba.njit(cache=True, nogil=True)
def _quantum_bits(max_factor: float, n: int, bits: int) -> int:
    """Quanta per cell, as a power of two, of a search on ``n`` cells whose word has ``bits`` bits.

    At most 2^24, as many as keep every absolute path cost and priority below 2^56 (``int64``
    sums), and few enough that two ``g`` a search compares (an offer and a reached neighbour's,
    which differ by less than ``2 s + 3.25`` cells, ``s`` the costliest step: see :func:`_search`)
    lie within half the range of the word's ``g`` field, with a factor 2 to spare.
    """
    s = math.sqrt(2.0) * max_factor
    qbits = 24
    while qbits > 8 and n * (s + 2.0) * float(1 << qbits) >= 2.0**56:
        qbits -= 1
    while qbits > 8 and (2.0 * s + 4.0) * float(1 << qbits) * 4.0 > 2.0 ** (bits - _G_SHIFT):
        qbits -= 1
    return qbits


@numba.njit(cache=True, nogil=True)
def _octile(x: _Int, y: _Int, gx: _Int, gy: _Int, hs: _Int, hd: _Int) -> _Int:  # pragma: no cover
    """The octile distance [quanta] from ``(x, y)`` to ``(gx, gy)``: straight steps ``hs``, diagonal ``hd``."""
    ax = abs(x - gx)
    ay = abs(y - gy)
    return (max(ax, ay) - min(ax, ay)) * hs + min(ax, ay) * hd


@numba.njit(cache=True, nogil=True)
def _below(g: _Int, w: _Int, wrap: int) -> _Int:  # pragma: no cover - compiled
    """Whether ``g`` lies below the g of search word ``w`` (fields compared modulo their range)."""
    return (((g << _G_SHIFT) - (w & -32)) << wrap) >> wrap < 0


@numba.njit(cache=True, nogil=True)
def _pack(g: _Int, direction: int, wrap: int) -> _Int:  # pragma: no cover - compiled
    """The search word of an open cell reached with ``g`` by step ``direction`` (a signed word)."""
    return (((g << _G_SHIFT) | 16 | direction) << wrap) >> wrap


@numba.njit(cache=True, nogil=True)
def _search(
    cost: np.ndarray,
    shift: int,
    start: int,
    goal: int,
    factor: np.ndarray,
    diagonal: bool,
    word: np.ndarray,
    capacity: int = 0,
) -> int:  # pragma: no cover - compiled
    """A* over the padded flat costmap; leaves each reached cell's step in ``word``; returns the
    number of expansions, -1 if the goal is unreachable.

    ``cost`` is the costmap padded with a blocked border: cell ``(ix, iy)`` sits at
    ``(iy + 1) << shift | ix`` and ``1 << shift > W`` (so the row and column indices are bit fields
    and the border needs no bounds checks). ``word`` (the padded size, ``int32`` or ``int64``:
    ``bits`` wide) must come in zeroed (calloc: pages the search never touches are never paid for);
    it holds a cell's whole state, ``(g mod 2^(bits - 5)) << 5 | reached << 4 | closed << 3 |
    direction`` as a signed word, 0 when unreached, so an expansion reads one array: ``g`` in fixed
    point (``2 ** qbits`` quanta per cell, :func:`_quantum_bits`), bits 0-2 the direction of the
    step that reached the cell (the parent pointer).

    Costs are integers: each step's cost is rounded to a quantum, and the octile heuristic in the
    same quanta (straight ``2 ** qbits``, diagonal the rounded cheapest diagonal step) stays exactly
    consistent, so sums neither drift nor need a tolerance. The priority is ``g + h``. The open
    list is a ring of LIFO buckets a quarter of a cell wide (Dial 1969; the approximate buckets of
    Cherkassky, Goldberg & Radzik 1996): entries are not ordered within a bucket, so a cell may be
    expanded before its cheapest parent; it is then reopened when reached more cheaply, and the
    search goes on until the goal's bucket is empty, so the path is optimal up to the rounding. An
    entry is only a cell (``int32``) in a singly linked pool; its priority is that of the cell's
    latest ``g`` (a stale duplicate finds its cell closed). ``capacity`` (default: one more entry
    than cells) bounds the pool before the queue is compacted; only tests lower it.

    Why ``g`` modulo the field's range suffices (``W`` the bucket width, ``s`` the costliest step,
    in cells). Every push lies at or above the current bucket (consistency: ``g + h`` never falls
    along a step), so a cell popped open from bucket ``b`` has ``g + h`` in ``[b W, (b + 1) W)``:
    its full ``g`` is the one in that window with the word's residue. A try of neighbour ``v``
    from ``u`` (popped from ``b``) compares the offer ``g(u) + step``, within ``[g(u) + 1, g(u) +
    s]``, with ``g(v)``. Below: ``g(v) >= g*(v) >= g*(u) - s`` and ``g(u) < g*(u) + W`` (a cell on
    an optimal path to ``u`` with its least ``g`` is open, at or above ``b W``). Above: ``v`` was
    offered by some ``p`` popped from a bucket ``<= b``, a neighbour of ``v``, so ``g(v) <= (b + 1)
    W - h(p) + s <= g(u) + W + s + h(u) - h(p)``, and ``h`` changes by at most 2.83 over two
    steps. The offer minus ``g(v)`` thus lies within ``2 s + W + 3`` of 0 (12.5 cells at
    cost_weight 2), which :func:`_quantum_bits` keeps below a quarter of the field's range; a
    signed difference of the residues then compares them exactly.

    A cell reached by a step from its parent ``p`` does not try the cells that ``p`` reaches by one
    straight step (nor ``p``): ``p`` offered them for less, since a straight step from ``p`` costs
    what entering the cell costs and the detour through this cell costs more (the part of Harabor
    & Grastien 2011's neighbour pruning that holds when cells cost differently), which leaves 5 of
    8 neighbours. While a cell expands, the next cell of its bucket's list is prefetched.
    """
    n = cost.size
    wp = 1 << shift
    xmask = wp - 1
    sqrt2 = math.sqrt(2.0)
    max_factor = 1.0
    for v in range(256):
        max_factor = max(max_factor, factor[v])
    bits = 8 * word.itemsize
    qbits = _quantum_bits(max_factor, n, bits)
    quantum = float(1 << qbits)
    wrap = 64 - bits  # x << wrap >> wrap: x as a signed word (two's complement)
    gmask = (np.int64(1) << (bits - _G_SHIFT)) - 1  # the g field: g modulo 2^(bits - 5)
    # step cost per cost value: straight (column 0) and diagonal (column 1); -1 = blocked
    step = np.empty((256, 2), np.int64)
    for v in range(256):
        step[v, 0] = round(factor[v] * quantum) if factor[v] >= 0.0 else -1
        step[v, 1] = round(sqrt2 * factor[v] * quantum) if factor[v] >= 0.0 else -1
    hs = np.int64(1) << qbits  # the octile heuristic's straight and diagonal steps [quanta]
    hd = np.int64(round(sqrt2 * quantum)) if diagonal else 2 * hs
    # neighbour directions: 4 orthogonal, then 4 diagonal (the kernel below unrolls them in this order)
    ox = (1, -1, 0, 0, 1, -1, 1, -1)
    oy = (0, 0, 1, -1, 1, 1, -1, -1)
    needs = (1, 2, 4, 8, 1 | 4, 2 | 4, 1 | 8, 2 | 8)  # the orthogonal cells a step passes between
    n_nb = 8 if diagonal else 4
    # the directions a cell tries, per the direction that reached it (8: none, the start)
    tries = np.zeros(9, np.int64)
    for k in range(9):
        for j in range(n_nb):
            if k == 8 or abs(ox[j] + ox[k]) + abs(oy[j] + oy[k]) > 1:
                tries[k] |= 1 << j
    most = 0  # the most tries of a cell but the start (5 of 8, 3 of 4), hence of entries it queues
    for k in range(8):
        tried = 0
        for j in range(8):
            tried += (tries[k] >> j) & 1
        most = max(most, tried)
    # the diagonals whose two orthogonal cells are open, per the 4 bits of the open ones
    corners = np.zeros(16, np.int64)
    for open4 in range(16):
        for j in range(4):
            if (open4 & needs[4 + j]) == needs[4 + j]:
                corners[open4] |= 1 << (4 + j)
    gx = goal & xmask
    gy = goal >> shift

    # the bucket ring: a quarter of a cell per bucket (narrower ones cost more scanning than the
    # reopenings they save), twice the widest step in priority
    width_shift = qbits - 2
    span = (2 * (round(sqrt2 * max_factor * quantum) + hd) >> width_shift) + 2
    nbuckets = 16
    while nbuckets < 2 * span + 8:
        nbuckets *= 2
    slot_mask = nbuckets - 1
    head = np.full(nbuckets, -1, np.int32)  # first pool node of each bucket, -1 if empty
    # one allocation each for the whole search; pages are committed only as the queue grows into them
    cap = capacity if capacity > 0 else n + 16
    cells = np.empty(cap, np.int32)  # pool nodes: the entry's cell ...
    links = np.empty(cap, np.int32)  # ... and the next node of its bucket (or of the free list)
    free = -1  # free list of pool nodes
    top = 0  # pool nodes [top, cap) never used yet
    bucket = _octile(start & xmask, start >> shift, gx, gy, hs, hd) >> width_shift  # g = 0
    word[start] = 16  # g = 0, reached, open
    cells[0] = start
    links[0] = -1
    head[bucket & slot_mask] = 0
    top = 1
    listed = 1  # entries in the queue
    expansions = 0
    while True:
        slot = bucket & slot_mask
        node = head[slot]
        if node < 0:
            if word[goal] & 8:
                return expansions  # the goal's bucket is done: no open cell can beat it
            if listed == 0:
                return -1
            bucket += 1
            continue
        after = links[node]
        head[slot] = after
        cur = np.int64(cells[node])
        links[node] = free
        free = node
        listed -= 1
        if after >= 0:  # the next cell of this bucket: fetch its rows while this one expands
            ahead = int(cells[after])
            _prefetch(word, ahead - wp)
            _prefetch(word, ahead)
            _prefetch(word, ahead + wp)
        state = np.int64(word[cur])
        if state & 8:
            continue  # a stale duplicate
        word[cur] = state | 8
        expansions += 1
        if cur == goal:
            continue  # nothing beyond the goal can make it cheaper; finish its bucket
        cx = cur & xmask
        cy = cur >> shift
        # g from its field (g mod 2^(bits - 5)) and the bucket: g + h lies in [bucket, bucket + 1)
        low = (bucket << width_shift) - _octile(cx, cy, gx, gy, hs, hd)
        g = low + (((state >> _G_SHIFT) - low) & gmask)
        # the orthogonal neighbours' step costs (-1: blocked; the border is), and which are open
        s0 = step[cost[cur + 1], 0]
        s1 = step[cost[cur - 1], 0]
        s2 = step[cost[cur + wp], 0]
        s3 = step[cost[cur - wp], 0]
        open4 = (s0 >= 0) | ((s1 >= 0) << 1) | ((s2 >= 0) << 2) | ((s3 >= 0) << 3)
        # a diagonal needs both orthogonal cells it passes between open (no corner cutting)
        ok = tries[8 if cur == start else state & 7] & (open4 | corners[open4])
        # room for the entries this expansion may queue (the pool holds ``listed`` entries; the
        # start's up to 8 fit as the queue is empty then)
        if cap - listed < most:  # full of stale entries: compact (never on a real map)
            top = _compact_queue(head, cells, links, word, int(bucket))
            free = -1
            listed = top
            if cap - listed < most:
                raise MemoryError("the A* queue holds more open cells than its capacity")
        # the 8 tries, unrolled (as a loop over the directions the search took 15 % longer): a try
        # improves a neighbour unreached or whose g (modulo the field) lies above the offer; the
        # neighbour is (re)opened and queued in the bucket of its priority (never below this one)
        if ok & 1:  # east
            u = np.uint64(cur + 1)  # an unsigned index skips numba's negative-index wrap
            ng = g + s0
            if word[u] == 0 or _below(ng, word[u], wrap):
                word[u] = _pack(ng, 0, wrap)
                if free >= 0:
                    node = free
                    free = links[node]
                else:
                    node = top
                    top += 1
                slot = ((ng + _octile(cx + 1, cy, gx, gy, hs, hd)) >> width_shift) & slot_mask
                cells[node] = u
                links[node] = head[slot]
                head[slot] = node
                listed += 1
        if ok & 2:  # west
            u = np.uint64(cur - 1)
            ng = g + s1
            if word[u] == 0 or _below(ng, word[u], wrap):
                word[u] = _pack(ng, 1, wrap)
                if free >= 0:
                    node = free
                    free = links[node]
                else:
                    node = top
                    top += 1
                slot = ((ng + _octile(cx - 1, cy, gx, gy, hs, hd)) >> width_shift) & slot_mask
                cells[node] = u
                links[node] = head[slot]
                head[slot] = node
                listed += 1
        if ok & 4:  # north
            u = np.uint64(cur + wp)
            ng = g + s2
            if word[u] == 0 or _below(ng, word[u], wrap):
                word[u] = _pack(ng, 2, wrap)
                if free >= 0:
                    node = free
                    free = links[node]
                else:
                    node = top
                    top += 1
                slot = ((ng + _octile(cx, cy + 1, gx, gy, hs, hd)) >> width_shift) & slot_mask
                cells[node] = u
                links[node] = head[slot]
                head[slot] = node
                listed += 1
        if ok & 8:  # south
            u = np.uint64(cur - wp)
            ng = g + s3
            if word[u] == 0 or _below(ng, word[u], wrap):
                word[u] = _pack(ng, 3, wrap)
                if free >= 0:
                    node = free
                    free = links[node]
                else:
                    node = top
                    top += 1
                slot = ((ng + _octile(cx, cy - 1, gx, gy, hs, hd)) >> width_shift) & slot_mask
                cells[node] = u
                links[node] = head[slot]
                head[slot] = node
                listed += 1
        if ok & 16:  # north-east
            u = np.uint64(cur + wp + 1)
            f = step[cost[u], 1]
            ng = g + f
            if f >= 0 and (word[u] == 0 or _below(ng, word[u], wrap)):
                word[u] = _pack(ng, 4, wrap)
                if free >= 0:
                    node = free
                    free = links[node]
                else:
                    node = top
                    top += 1
                slot = ((ng + _octile(cx + 1, cy + 1, gx, gy, hs, hd)) >> width_shift) & slot_mask
                cells[node] = u
                links[node] = head[slot]
                head[slot] = node
                listed += 1
        if ok & 32:  # north-west
            u = np.uint64(cur + wp - 1)
            f = step[cost[u], 1]
            ng = g + f
            if f >= 0 and (word[u] == 0 or _below(ng, word[u], wrap)):
                word[u] = _pack(ng, 5, wrap)
                if free >= 0:
                    node = free
                    free = links[node]
                else:
                    node = top
                    top += 1
                slot = ((ng + _octile(cx - 1, cy + 1, gx, gy, hs, hd)) >> width_shift) & slot_mask
                cells[node] = u
                links[node] = head[slot]
                head[slot] = node
                listed += 1
        if ok & 64:  # south-east
            u = np.uint64(cur - wp + 1)
            f = step[cost[u], 1]
            ng = g + f
            if f >= 0 and (word[u] == 0 or _below(ng, word[u], wrap)):
                word[u] = _pack(ng, 6, wrap)
                if free >= 0:
                    node = free
                    free = links[node]
                else:
                    node = top
                    top += 1
                slot = ((ng + _octile(cx + 1, cy - 1, gx, gy, hs, hd)) >> width_shift) & slot_mask
                cells[node] = u
                links[node] = head[slot]
                head[slot] = node
                listed += 1
        if ok & 128:  # south-west
            u = np.uint64(cur - wp - 1)
            f = step[cost[u], 1]
            ng = g + f
            if f >= 0 and (word[u] == 0 or _below(ng, word[u], wrap)):
                word[u] = _pack(ng, 7, wrap)
                if free >= 0:
                    node = free
                    free = links[node]
                else:
                    node = top
                    top += 1
                slot = ((ng + _octile(cx - 1, cy - 1, gx, gy, hs, hd)) >> width_shift) & slot_mask
                cells[node] = u
                links[node] = head[slot]
                head[slot] = node
                listed += 1


@numba.njit(cache=True, nogil=True)
def _trace(word: np.ndarray, shift: int, start: int, goal: int) -> np.ndarray:  # pragma: no cover
    """The ``(N, 2)`` cells ``(ix, iy)`` from start to goal, stepping back along the directions in
    ``word`` (bits 0-2, the step that reached each cell) from the goal."""
    wp = 1 << shift
    offsets = (1, -1, wp, -wp, wp + 1, wp - 1, -wp + 1, -wp - 1)
    n = 1
    c = goal
    while c != start:
        c -= offsets[word[c] & 7]
        n += 1
    out = np.empty((n, 2), np.int64)
    c = goal
    for i in range(n - 1, -1, -1):
        out[i, 0] = c & (wp - 1)
        out[i, 1] = (c >> shift) - 1
        if i > 0:
            c -= offsets[word[c] & 7]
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


def _pad(cost: npt.NDArray[np.uint8]) -> tuple[npt.NDArray[np.uint8], int]:
    """The flat costmap with a border of unknown cells and rows ``1 << shift > W`` wide, and ``shift``.

    Cell ``(ix, iy)`` lands at ``(iy + 1) << shift | ix``: the search needs no bounds checks and
    no division.
    """
    height, width = cost.shape
    shift = width.bit_length()
    padded = np.empty((height + 2, 1 << shift), np.uint8)
    padded[[0, -1]] = _UNKNOWN
    padded[1:-1, width:] = _UNKNOWN
    padded[1:-1, :width] = cost
    return padded.ravel(), shift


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
    # int32 words where their g field holds the search's precision (2^20 quanta per cell and more:
    # cost_weight up to 8.9), else int64; calloc: pages the search never touches are never paid for
    narrow = _quantum_bits(float(np.max(factor)), padded.size, 32) >= 20
    word = np.zeros(padded.size, np.int32 if narrow else np.int64)
    s = ((start[1] + 1) << shift) | start[0]
    t = ((goal[1] + 1) << shift) | goal[0]
    if _search(padded, shift, s, t, factor, config.allow_diagonal, word) < 0:
        raise NoPathFound(f"no traversable path from {describe(start)} to {describe(goal)}")
    path: npt.NDArray[np.int64] = _trace(word, shift, s, t)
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
