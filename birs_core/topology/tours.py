"""Scan rounds: the order in which to visit a set of rooms that weighs least, over the site weights.

A round starts in one room and visits every room asked for once, ending in the last one (an open
tour) or back at the start. It is an asymmetric travelling-salesman path over the leg costs

    c(a, b) = W(a → b) − W_V(a),

the optimal path weight of ``topology.planner`` from a to b (Karimi et al.'s W, the SBT of Gallo
et al. 1993) less the start room's own weight, so the round weighs as one long path would:
W = W_V(start) + Σ c over its legs, every space counted each time it is entered. Doors weigh
differently pushed and pulled, so c(a, b) ≠ c(b, a); c obeys the triangle inequality (a detour
through b is itself a walk from a), so a room the robot crosses on the way need not be visited
again. The k + 1 rows of c come from one single-source SBT per room (the start and each room).

The order is

- exact up to ``TourConfig.exact_max_rooms`` rooms: Held and Karp (1962), *A dynamic programming
  approach to sequencing problems*, J. SIAM 10(1), O(2^k · k²) time and O(2^k · k) memory,
  compiled with numba;
- beyond, a heuristic: the nearest-neighbour order improved by 2-opt (Croes 1958; a reversed
  segment is re-weighed in its new direction) and Or-opt (Or 1976, segments of 1 to 3 rooms
  moved) until neither improves it. It is never heavier than the nearest-neighbour order and no
  single 2-opt or Or-opt move improves it; no constant worst-case factor is known for these moves
  on asymmetric weights, so its gap to the optimum is measured (``bench/tour.py``,
  ``docs/planner.md``).

Each leg is then planned with ``topology.planner.plan``, so it reads, weighs and warns exactly as
``birs plan`` between the same two rooms does. Rooms the start does not reach (or, for a round
that returns, that cannot reach the start) are left out of the round and named. A start that is
itself one of the rooms asked for is the round's first room (``Tour.here``), its leg a path of that
one room: the robot drives to its centre and scans it before going on, rather than taking it as
scanned because it was guessed to stand there (stopped in a doorway, that guess is a neighbour).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numba
import numpy as np
import numpy.typing as npt

from birs_core.protocol.documents import TourJson
from birs_core.topology.errors import TopologyError, UnknownNodeError
from birs_core.topology.export import plan_to_json
from birs_core.topology.hypergraph import Hypergraph, SpaceNode
from birs_core.topology.planner import PathWarning, Plan, PlannerConfig, plan
from birs_core.topology.sbt import shortest_sum_b_tree
from birs_core.topology.weights import Weights

__all__ = [
    "EXACT_LIMIT",
    "Tour",
    "TourConfig",
    "TourError",
    "TourJson",
    "held_karp",
    "heuristic_order",
    "iterated_local_search",
    "leg_costs",
    "local_search",
    "nearest_neighbour",
    "order_text",
    "order_weight",
    "plan_tour",
    "tour_to_json",
    "with_end",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

EXACT_LIMIT = 20
"""The most rooms :func:`held_karp` accepts: 2^20 · 20 labels take 168 MB."""


class TourError(TopologyError):
    """A scan round cannot be made: no rooms to visit, none reachable, or no order visits them all."""


@dataclass(frozen=True, slots=True)
class TourConfig:
    """How a scan round is ordered."""

    exact_max_rooms: int = 12  # Held–Karp up to this many rooms (2^k · k² steps), the heuristic beyond
    kicks: int = 200  # the heuristic's segment swaps, each followed by a local search
    max_rooms: int = 200  # the most rooms a round takes: the heuristic needs ~2 s for 200 (O(k³))
    return_to_start: bool = False  # end the round back in the start room
    # how each leg is planned and warns: the optimal path only
    leg_planner: PlannerConfig = field(default_factory=lambda: PlannerConfig(alternatives=1))

    def __post_init__(self) -> None:
        for name, low, top in (
            ("exact_max_rooms", 0, EXACT_LIMIT),
            ("kicks", 0, 100_000),
            ("max_rooms", 1, 10_000),
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= top:
                raise TopologyError(f"TourConfig.{name} must be an integer in {low}..{top}, got {value!r}")


@dataclass(frozen=True, slots=True)
class Tour:
    """A scan round: the rooms in visiting order and the plan of each leg."""

    start: SpaceNode
    order: tuple[SpaceNode, ...]  # the rooms to visit, in order (the start first when ``here``)
    legs: tuple[Plan, ...]  # leg i leads to order[i]; with return_to_start one more, back to start
    total_weight: float  # W_V(start) + Σ (leg weight − W_V(leg start)): the round as one path
    warning: PathWarning  # the legs' warnings, each named by its leg, and the rooms left out
    unreachable: tuple[SpaceNode, ...]  # rooms asked for that the round cannot include
    method: str  # "exact" (Held–Karp) or "heuristic" (nearest neighbour + 2-opt + Or-opt)
    here: bool = False  # the start was asked for: it is order[0], scanned first where the robot stands


# -- leg costs ---------------------------------------------------------------------------------


def leg_costs(graph: Hypergraph, weights: Weights, nodes: Sequence[int]) -> FloatArray:
    """(k, k) ``c[i, j]`` = W(nodes[i] → nodes[j]) − W_V(nodes[i]); inf where j is not reached.

    One single-source SBT per row, each run to the end (no goal), so the row holds every room.

    >>> from birs_core.topology.hypergraph import HyperEdge, HyperEdgeKind, SpaceNode, make_hypergraph
    >>> from birs_core.topology.weights import WeightsConfig, compute_weights
    >>> import datetime as dt
    >>> node = lambda g: SpaceNode(g, g, None, g, None, (0.0, 0.0), 10.0, (), False, None, False)
    >>> door = lambda t, h, push: HyperEdge(HyperEdgeKind.DOOR, None, "", (t,), (h,), (0.0, 0.0), push)
    >>> g = make_hypergraph([node("A"), node("B")], [door(0, 1, True), door(1, 0, False)])
    >>> w = compute_weights(g, WeightsConfig(), dt.date(2026, 12, 13))  # W_V = 4 + 2 + 0 each
    >>> leg_costs(g, w, [0, 1]).tolist()  # push A → B: 2 + 6; pull B → A: 6 + 6
    [[0.0, 8.0], [12.0, 0.0]]
    """
    index = np.asarray(nodes, dtype=np.int64)
    cost = np.empty((index.size, index.size), dtype=np.float64)
    for i, root in enumerate(index.tolist()):
        label = shortest_sum_b_tree(graph, weights.node, weights.edge, root).label
        cost[i] = label[index] - label[root]
    return cost


def with_end(cost: FloatArray, return_to_start: bool) -> FloatArray:
    """(k + 2, k + 2) from (k + 1, k + 1) leg costs: 0 the start, 1..k the rooms, k + 1 the end.

    The end is the start again for a round that returns, else a free end (0 from every room);
    nothing leaves it. :func:`held_karp` and :func:`heuristic_order` order rooms 1..k on it.

    >>> with_end(np.array([[0.0, 3.0], [5.0, 0.0]]), True).tolist()
    [[0.0, 3.0, 0.0], [5.0, 0.0, 5.0], [inf, inf, inf]]
    """
    k1 = cost.shape[0]
    full = np.full((k1 + 1, k1 + 1), np.inf)
    full[:k1, :k1] = cost
    full[:k1, k1] = cost[:, 0] if return_to_start else 0.0
    return full


def order_weight(cost: FloatArray, order: Sequence[int]) -> float:
    """Σ cost along ``order`` (indices into ``cost``), summed left to right.

    >>> order_weight(np.array([[0.0, 1.0], [2.0, 0.0]]), [0, 1, 0])
    3.0
    """
    path = np.asarray(order, dtype=np.int64)
    total = 0.0
    for step in cost[path[:-1], path[1:]].tolist():
        total += step
    return total


# -- exact: Held–Karp ----------------------------------------------------------------------------


@numba.njit(cache=True, nogil=True)
def _held_karp_kernel(cost: FloatArray) -> tuple[IntArray, float]:  # pragma: no cover - compiled
    """dp[S, j]: the least cost from 0 through the rooms of bitset S, ending at room j + 1."""
    k = cost.shape[0] - 2
    end = k + 1
    full = 1 << k
    dp = np.full((full, k), np.inf)
    parent = np.full((full, k), -1, dtype=np.int8)
    for j in range(k):
        dp[1 << j, j] = cost[0, j + 1]
    for s in range(1, full):
        for j in range(k):
            if (s >> j) & 1 == 0:
                continue
            d = dp[s, j]
            if d == np.inf:
                continue
            for n in range(k):
                if (s >> n) & 1:
                    continue
                c = d + cost[j + 1, n + 1]
                t = s | (1 << n)
                if c < dp[t, n]:
                    dp[t, n] = c
                    parent[t, n] = j
    best = np.inf
    last = -1
    for j in range(k):
        c = dp[full - 1, j] + cost[j + 1, end]
        if c < best:
            best = c
            last = j
    order = np.full(k, -1, dtype=np.int64)
    if last < 0:
        return order, best
    s = full - 1
    j = last
    for position in range(k - 1, -1, -1):
        order[position] = j + 1
        previous = parent[s, j]
        s ^= 1 << j
        j = previous
    return order, best


def held_karp(cost: FloatArray) -> tuple[IntArray, float]:
    """The optimal order of rooms 1..k between the fixed start 0 and the fixed end k + 1.

    ``cost`` (k + 2, k + 2), >= 0, inf for no way; returns the rooms in visiting order (k,) and
    the order's cost (inf, and -1s, when no order is finite). At most :data:`EXACT_LIMIT` rooms.

    >>> cost = np.array([[0, 1, 9, 0], [9, 0, 1, 0], [1, 9, 0, 0], [0, 0, 0, 0]], dtype=float)
    >>> order, best = held_karp(cost)
    >>> order.tolist(), best
    ([1, 2], 2.0)
    """
    k = cost.shape[0] - 2
    if not 0 <= k <= EXACT_LIMIT:
        raise ValueError(f"held_karp orders 0..{EXACT_LIMIT} rooms, got {k}")
    if k == 0:
        return np.zeros(0, dtype=np.int64), float(cost[0, 1])
    order, best = _held_karp_kernel(np.ascontiguousarray(cost, dtype=np.float64))
    return order, float(best)


# -- heuristic: nearest neighbour, 2-opt, Or-opt ------------------------------------------------------


@numba.njit(cache=True, nogil=True)
def _nearest_kernel(cost: FloatArray) -> IntArray:  # pragma: no cover - compiled
    k = cost.shape[0] - 2
    path = np.empty(k + 2, dtype=np.int64)
    path[0] = 0
    path[k + 1] = k + 1
    free = np.ones(k + 2, dtype=np.bool_)
    free[0] = False
    free[k + 1] = False
    here = 0
    for position in range(1, k + 1):
        pick = -1
        best = np.inf
        for v in range(1, k + 1):
            if free[v] and (pick < 0 or cost[here, v] < best):
                pick = v
                best = cost[here, v]
        path[position] = pick
        free[pick] = False
        here = pick
    return path


def nearest_neighbour(cost: FloatArray) -> IntArray:
    """(k + 2,) the path 0, …, k + 1 that always goes on to the cheapest room not yet visited.

    >>> cost = np.array([[0, 1, 9, 0], [9, 0, 1, 0], [1, 9, 0, 0], [0, 0, 0, 0]], dtype=float)
    >>> nearest_neighbour(cost).tolist()
    [0, 1, 2, 3]
    """
    result: IntArray = _nearest_kernel(np.ascontiguousarray(cost, dtype=np.float64))
    return result


@numba.njit(cache=True, nogil=True)
def _prefix(
    cost: FloatArray, path: IntArray, forward: FloatArray, backward: FloatArray
) -> None:  # pragma: no cover
    """forward[t] = Σ_{u<t} cost[p_u, p_u+1], backward[t] = Σ_{u<t} cost[p_u+1, p_u]."""
    forward[0] = 0.0
    backward[0] = 0.0
    for u in range(path.shape[0] - 1):
        forward[u + 1] = forward[u] + cost[path[u], path[u + 1]]
        backward[u + 1] = backward[u] + cost[path[u + 1], path[u]]


@numba.njit(cache=True, nogil=True)
def _local_search_kernel(cost: FloatArray, path: IntArray, tolerance: float) -> IntArray:  # pragma: no cover
    """Best-improvement 2-opt and Or-opt on ``path`` (ends fixed) until no move gains > tolerance."""
    p = path.copy()
    last = p.shape[0] - 1  # the fixed end's position; rooms sit at 1..last - 1
    forward = np.empty(last + 1)
    backward = np.empty(last + 1)
    work = np.empty_like(p)
    while True:
        _prefix(cost, p, forward, backward)
        gain = tolerance
        move = 0  # 1: reverse p[i..j]; 2: move p[i..i+length-1] after p[j]
        bi = bj = blen = 0
        for i in range(1, last):
            for j in range(i + 1, last):
                inside_forward = forward[j] - forward[i]
                inside_backward = backward[j] - backward[i]
                before = cost[p[i - 1], p[i]] + inside_forward + cost[p[j], p[j + 1]]
                after = cost[p[i - 1], p[j]] + inside_backward + cost[p[i], p[j + 1]]
                if before - after > gain:
                    gain = before - after
                    move, bi, bj = 1, i, j
        for length in range(1, 4):
            for i in range(1, last - length + 1):
                e = i + length - 1  # the segment's last position
                removed = cost[p[i - 1], p[i]] + cost[p[e], p[e + 1]] - cost[p[i - 1], p[e + 1]]
                for j in range(0, last):
                    if i - 1 <= j <= e:
                        continue
                    added = cost[p[j], p[i]] + cost[p[e], p[j + 1]] - cost[p[j], p[j + 1]]
                    if removed - added > gain:
                        gain = removed - added
                        move, bi, bj, blen = 2, i, j, length
        if move == 0:
            return p
        if move == 1:
            p[bi : bj + 1] = p[bi : bj + 1][::-1].copy()
        else:
            e = bi + blen - 1
            n = 0
            for t in range(last + 1):
                if bi <= t <= e:
                    continue
                work[n] = p[t]
                n += 1
                if t == bj:
                    for u in range(bi, e + 1):
                        work[n] = p[u]
                        n += 1
            p[:] = work


def local_search(cost: FloatArray, path: IntArray) -> IntArray:
    """``path`` (0, rooms…, k + 1) improved by 2-opt and Or-opt moves until none gains.

    ``cost`` must be finite (see :func:`plan_tour` for how unreachable legs are priced).

    >>> cost = np.array([[0, 1, 9, 0], [9, 0, 1, 0], [1, 9, 0, 0], [0, 0, 0, 0]], dtype=float)
    >>> local_search(cost, np.array([0, 2, 1, 3])).tolist()
    [0, 1, 2, 3]
    """
    c = np.ascontiguousarray(cost, dtype=np.float64)
    result: IntArray = _local_search_kernel(c, np.asarray(path, dtype=np.int64), _tolerance(c))
    return result


def _tolerance(cost: FloatArray) -> float:
    """The least gain a move must bring: rounding noise of the largest finite cost."""
    return 1e-9 * max(float(np.max(cost, where=np.isfinite(cost), initial=0.0)), 1.0)


@numba.njit(cache=True, nogil=True)
def _path_cost(cost: FloatArray, path: IntArray) -> float:  # pragma: no cover - compiled
    total = 0.0
    for u in range(path.shape[0] - 1):
        total += cost[path[u], path[u + 1]]
    return total


@numba.njit(cache=True, nogil=True)
def _iterated_kernel(
    cost: FloatArray, path: IntArray, cuts: IntArray, tolerance: float
) -> IntArray:  # pragma: no cover
    """Iterated local search: a segment swap (double bridge) per row of ``cuts``, kept if lighter."""
    best = _local_search_kernel(cost, path, tolerance)
    best_cost = _path_cost(cost, best)
    for r in range(cuts.shape[0]):
        a, b, c = cuts[r, 0], cuts[r, 1], cuts[r, 2]
        candidate = np.concatenate((best[:a], best[b:c], best[a:b], best[c:]))
        candidate = _local_search_kernel(cost, candidate, tolerance)
        weight = _path_cost(cost, candidate)
        if weight <= best_cost + tolerance:  # equal weight too: walk the plateau
            best, best_cost = candidate, weight
    return best


def iterated_local_search(cost: FloatArray, path: IntArray, kicks: int, rng: np.random.Generator) -> IntArray:
    """:func:`local_search`, then ``kicks`` times: swap two segments of the best path, search again.

    The kick is the double bridge of Martin, Otto and Felten (1991) on an open path, A B C D →
    A C B D: no segment is reversed, which suits asymmetric costs (Lourenço, Martin and Stützle
    2003, *Iterated local search*). The result is never heavier than ``path``.

    >>> cost = np.array([[0, 1, 9, 0], [9, 0, 1, 0], [1, 9, 0, 0], [0, 0, 0, 0]], dtype=float)
    >>> iterated_local_search(cost, np.array([0, 2, 1, 3]), 5, np.random.default_rng(0)).tolist()
    [0, 1, 2, 3]
    """
    c = np.ascontiguousarray(cost, dtype=np.float64)
    p = np.asarray(path, dtype=np.int64)
    k = p.size - 2
    if k < 2 or kicks < 1:
        return local_search(c, p)
    # three distinct cut positions in 1..k + 1, ascending: segments p[a:b] and p[b:c] swap
    cuts = np.sort(rng.random((kicks, k + 1)).argsort(axis=1)[:, :3] + 1, axis=1).astype(np.int64)
    result: IntArray = _iterated_kernel(c, p, cuts, _tolerance(c))
    return result


def heuristic_order(cost: FloatArray, kicks: int, rng: np.random.Generator) -> tuple[IntArray, float]:
    """Like :func:`held_karp`, by nearest neighbour then :func:`iterated_local_search`.

    inf legs are priced above any finite order, so the search leaves them whenever it can; the
    cost returned is the order's true one (inf if it still needs such a leg).
    """
    finite = np.isfinite(cost)
    penalty = (float(cost[finite].max(initial=0.0)) + 1.0) * cost.shape[0] * 2.0
    priced = np.where(finite, cost, penalty)
    path = iterated_local_search(priced, nearest_neighbour(priced), kicks, rng)
    rooms = path[1:-1]
    return rooms, order_weight(cost, path.tolist())


# -- the round ------------------------------------------------------------------------------------


def _node(graph: Hypergraph, global_id: str) -> int:
    try:
        return graph.index[global_id]
    except KeyError:
        raise UnknownNodeError(f"the room {global_id!r} is no space of the map") from None


def _summary(
    legs: Sequence[Plan], unreachable: Sequence[SpaceNode], start: SpaceNode, back: bool
) -> PathWarning:
    messages: list[str] = []
    rooms: dict[str, None] = {}
    for number, leg in enumerate(legs, start=1):
        warning = leg.best.warning
        if warning.active:
            path = leg.best.rooms
            messages.append(
                f"leg {number} ({path[0].display_name} → {path[-1].display_name}): {warning.message}"
            )
            rooms.update(dict.fromkeys(warning.rooms))
    if unreachable:
        names = [r.display_name for r in unreachable]
        how = "cannot be reached from, or cannot lead back to," if back else "cannot be reached from"
        messages.append(
            f"{len(names)} room{'' if len(names) == 1 else 's'} {how} {start.display_name} and "
            f"{'are' if len(names) > 1 else 'is'} left out: {', '.join(names)}"
        )
        rooms.update(dict.fromkeys(names))
    return PathWarning(active=bool(messages), message="; ".join(messages), rooms=tuple(rooms))


def plan_tour(
    graph: Hypergraph,
    weights: Weights,
    start: str,
    rooms: Sequence[str],
    config: TourConfig | None = None,
    rng: np.random.Generator | None = None,
) -> Tour:
    """The scan round from space ``start`` through ``rooms`` (GlobalIds) that weighs least.

    Repeated rooms are visited once. The start, when asked for, is the round's first room: its leg
    is the path of that one room, from where the robot stands to its centre (``Tour.here``).
    ``rng`` draws the heuristic's kicks (default: seeded, so a round is reproducible).
    Raises :class:`UnknownNodeError` for a GlobalId the map lacks and :class:`TourError` when no
    room is left to visit, more than ``config.max_rooms`` are asked for, none can be reached, or
    no order visits all the reachable ones.
    """
    config = config or TourConfig()
    s = _node(graph, start)
    asked = list(dict.fromkeys(_node(graph, r) for r in rooms))
    here = s in asked
    targets = [i for i in asked if i != s]
    if not asked:
        raise TourError(f"no rooms to visit from {graph.nodes[s].display_name}: name at least one room")
    if len(asked) > config.max_rooms:
        raise TourError(
            f"a scan round visits at most {config.max_rooms} rooms, {len(asked)} were asked for: "
            "split it (by storey, or fewer stale days)"
        )
    if not targets:  # the start alone: scanned where the robot stands
        return _round_of_the_start(graph, weights, s, config)
    nodes = [s, *targets]
    cost = leg_costs(graph, weights, nodes)
    ok = np.isfinite(cost[0])
    if config.return_to_start:
        ok &= np.isfinite(cost[:, 0])
    unreachable = tuple(graph.nodes[nodes[i]] for i in np.flatnonzero(~ok))
    kept = np.flatnonzero(ok)  # 0 (the start) is always kept
    if kept.size == 1:
        names = ", ".join(r.display_name for r in unreachable)
        raise TourError(f"none of the rooms can be reached from {graph.nodes[s].display_name}: {names}")
    cost = cost[np.ix_(kept, kept)]
    nodes = [nodes[i] for i in kept.tolist()]
    full = with_end(cost, config.return_to_start)
    k = len(nodes) - 1
    if k <= config.exact_max_rooms:
        order, best, method = *held_karp(full), "exact"
    else:
        generator = np.random.default_rng(0) if rng is None else rng
        order, best, method = *heuristic_order(full, config.kicks, generator), "heuristic"
    if not np.isfinite(best):
        raise TourError(
            f"no order visits every room reachable from {graph.nodes[s].display_name}: "
            "some rooms can be entered but not left towards the others"
        )
    visit = [*([s] if here else []), *(nodes[int(i)] for i in order)]
    stops = [s, *visit, *([s] if config.return_to_start else [])]
    legs = tuple(_leg(graph, weights, a, b, config) for a, b in itertools.pairwise(stops))
    start_node = graph.nodes[s]
    return Tour(
        start=start_node,
        order=tuple(graph.nodes[i] for i in visit),
        legs=legs,
        total_weight=float(weights.node[s]) + best,  # c(s, s) = 0: scanning the start adds nothing
        warning=_summary(legs, unreachable, start_node, config.return_to_start),
        unreachable=unreachable,
        method=method,
        here=here,
    )


def _leg(graph: Hypergraph, weights: Weights, a: int, b: int, config: TourConfig) -> Plan:
    """The plan of one leg, a to b (a one-room path when a is b: the start scanned where it is)."""
    return plan(graph, weights, graph.nodes[a].global_id, graph.nodes[b].global_id, config.leg_planner)


def _round_of_the_start(graph: Hypergraph, weights: Weights, s: int, config: TourConfig) -> Tour:
    """A round of the start alone: its one leg, to the start's own centre (and nothing to return from)."""
    legs = (_leg(graph, weights, s, s, config),)
    start_node = graph.nodes[s]
    return Tour(
        start=start_node,
        order=(start_node,),
        legs=legs,
        total_weight=float(weights.node[s]),
        warning=_summary(legs, (), start_node, config.return_to_start),
        unreachable=(),
        method="exact",
        here=True,
    )


def order_text(tour: Tour) -> str:
    """The round's rooms in visiting order as the supervisor reads them: "A (here) → B" when the
    robot starts in A, one of the rooms asked for."""
    return " → ".join(
        f"{room.display_name} (here)" if tour.here and i == 0 else room.display_name
        for i, room in enumerate(tour.order)
    )


# -- JSON ------------------------------------------------------------------------------------------


def tour_to_json(tour: Tour) -> TourJson:
    """The JSON document of a round."""
    return {
        "start": tour.start.display_name,
        "order": [r.display_name for r in tour.order],
        "order_ids": [r.global_id for r in tour.order],
        "legs": [plan_to_json(leg) for leg in tour.legs],
        "total_weight": tour.total_weight,
        "warning": {
            "active": tour.warning.active,
            "message": tour.warning.message,
            "rooms": list(tour.warning.rooms),
        },
        "unreachable": [r.display_name for r in tour.unreachable],
        "method": tour.method,
        "here": tour.here,
    }
