"""The k best hyperpaths with distinct room sequences: Yen (1971), *Finding the K shortest loopless
paths in a network*, Management Science 17(11), with the SBT (``topology.sbt``) as the spur solver.

Path i + 1 deviates from one of the first i at some spur node: the root (the prefix up to the
spur node) is kept, the hyperarcs that earlier paths with the same root leave the spur node by
are switched off, the root's other nodes too (paths stay loopless), and the SBT finds the best
spur from there to the goal. The supervisor compares room sequences, so parallel doors between
the same two rooms are first reduced to the cheapest one: two paths then differ in their rooms,
and any path still repeating an earlier room sequence is skipped. With hyperarcs of several
tails the root's nodes cannot feed the spur's hyperarcs, so some deviations are not explored
there; buildings have none. On maps whose hyperarcs all have one tail, each spur search settles
nodes by label + the exact remaining weight to the goal on the unmasked map (A*, Hart, Nilsson
and Raphael 1968): masking only lengthens paths, so that bound stays consistent, and the search
keeps to the neighbourhood of the goal instead of sweeping the building. There the spur searches
along one path also run in one compiled call (``topology.kpaths_kernel``) on buffers blanked
between searches, rather than one SBT call per spur node: on a 10 000-room floor the best path
has about 200 rooms, and 400 calls spent far more on allocating, filling and unfolding than on
searching (233 ms for k = 3 where the best path alone took 2 ms, issue 24).
"""

from __future__ import annotations

import heapq
import itertools

import numpy as np
import numpy.typing as npt

from birs_core.kernel_tier import TieredKernel
from birs_core.topology.hypergraph import Hypergraph
from birs_core.topology.kpaths_kernel import spur_searches
from birs_core.topology.sbt import (
    HyperPath,
    additive_weight,
    hyperpath,
    remaining_weight,
    shortest_sum_b_tree,
)
from birs_core.topology.sbt_kernel import HELPERS

__all__ = ["cheapest_parallel_arcs", "k_best_hyperpaths"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

# compiled where it pays (``birs_core.kernel_tier``), as the SBT; ``nogil``: the robot plans from threads
_spur_kernel = TieredKernel(spur_searches, cache=True, nogil=True, helpers=HELPERS)


def cheapest_parallel_arcs(graph: Hypergraph, arc_weight: FloatArray) -> BoolArray:
    """(m,) bool: False for a one-tail, one-head arc that a cheaper (or earlier, equal) arc duplicates.

    >>> from birs_core.topology.hypergraph import HyperEdge, HyperEdgeKind, SpaceNode, make_hypergraph
    >>> node = lambda g: SpaceNode(g, g, None, g, None, (0.0, 0.0), 1.0, (), False, None, False)
    >>> arc = lambda t, h: HyperEdge(HyperEdgeKind.DOOR, None, "", (t,), (h,), (0.0, 0.0), None)
    >>> g = make_hypergraph([node("A"), node("B")], [arc(0, 1), arc(0, 1), arc(1, 0)])
    >>> cheapest_parallel_arcs(g, np.array([6.0, 2.0, 6.0])).tolist()
    [False, True, True]
    """
    m = graph.n_edges
    keep = np.ones(m, dtype=np.bool_)
    simple = np.flatnonzero((graph.tail_count == 1) & (np.diff(graph.head_ptr) == 1))
    if simple.size == 0:
        return keep
    key = graph.tail_idx[graph.tail_ptr[simple]] * graph.n_nodes + graph.head_idx[graph.head_ptr[simple]]
    order = np.lexsort((simple, arc_weight[simple], key))  # by key, then weight, then index
    first = np.ones(order.size, dtype=np.bool_)
    first[1:] = key[order][1:] != key[order][:-1]
    keep[simple[order[~first]]] = False
    return keep


def _prune(graph: Hypergraph, path: HyperPath) -> HyperPath:
    """Drop the steps the last node does not depend on (root nodes a multi-tail spur bypassed)."""
    needed = {path.nodes[-1]}
    kept: list[int] = []
    for i in range(len(path.arcs) - 1, -1, -1):
        head, e = path.nodes[i + 1], path.arcs[i]
        if head in needed:
            kept.append(i)
            needed.update(int(t) for t in graph.tail_idx[graph.tail_ptr[e] : graph.tail_ptr[e + 1]])
    kept.reverse()
    return HyperPath(
        nodes=(path.nodes[0], *(path.nodes[i + 1] for i in kept)), arcs=tuple(path.arcs[i] for i in kept)
    )


def _deviations_one_by_one(
    graph: Hypergraph,
    node_weight: FloatArray,
    arc_weight: FloatArray,
    base: BoolArray,
    accepted: list[HyperPath],
    goal: int,
) -> list[tuple[HyperPath, float]]:
    """The deviations from the last accepted path and their weights, in the order of their spur
    nodes, one SBT call per spur node (any map; those with hyperarcs of several tails)."""
    last = accepted[-1]
    found: list[tuple[HyperPath, float]] = []
    for i in range(len(last.arcs)):
        root_nodes, root_arcs = last.nodes[: i + 1], last.arcs[:i]
        arc_mask = base.copy()
        for p in accepted:
            if len(p.arcs) > i and p.nodes[: i + 1] == root_nodes and p.arcs[:i] == root_arcs:
                arc_mask[p.arcs[i]] = False
        node_mask = np.ones(graph.n_nodes, dtype=np.bool_)
        node_mask[list(root_nodes[:-1])] = False
        spur_node = root_nodes[-1]
        if spur_node == goal:
            continue
        tree = shortest_sum_b_tree(
            graph, node_weight, arc_weight, spur_node, goal=goal, node_mask=node_mask, arc_mask=arc_mask
        )
        if not tree.reached(goal):
            continue
        spur = hyperpath(graph, tree, goal)
        candidate = _prune(graph, HyperPath(root_nodes + spur.nodes[1:], root_arcs + spur.arcs))
        found.append((candidate, float(additive_weight(graph, candidate, node_weight, arc_weight))))
    return found


def _common_prefix(a: tuple[int, ...], b: tuple[int, ...]) -> int:
    """How many leading entries ``a`` and ``b`` share."""
    size = min(len(a), len(b))
    differ = np.flatnonzero(np.asarray(a[:size]) != np.asarray(b[:size]))
    return int(differ[0]) if differ.size else size


def _deviations_in_one_call(
    graph: Hypergraph,
    node_weight: FloatArray,
    arc_weight: FloatArray,
    base: BoolArray,
    accepted: list[HyperPath],
    goal: int,
    potential: FloatArray,
) -> list[tuple[HyperPath, float]]:
    """What :func:`_deviations_one_by_one` returns, the spurs searched in one kernel call
    (single-tail maps, A* order of ``potential``).

    The arcs switched off at spur node i are those by which the accepted paths with the same root
    (the first i + 1 nodes and i arcs) leave it: for path p, its arc i for every i below its
    common node prefix with the last path, up to their common arc prefix. With one tail per arc
    :func:`_prune` keeps every step (each arc's tail is the node before it), so it is not called,
    and a deviation's weight is the plain sum :func:`additive_weight` takes, over the same values
    in the same order (so equal to the last bit).
    """
    last = accepted[-1]
    count = len(last.arcs)
    index: list[IntArray] = []
    switched_off: list[IntArray] = []
    for p in accepted:
        upto = min(_common_prefix(p.nodes, last.nodes), _common_prefix(p.arcs, last.arcs) + 1, len(p.arcs))
        index.append(np.arange(min(upto, count), dtype=np.int64))
        switched_off.append(np.asarray(p.arcs[: min(upto, count)], dtype=np.int64))
    spur_of = np.concatenate(index)
    off_arc = np.concatenate(switched_off)[np.argsort(spur_of, kind="stable")]
    off_ptr = np.zeros(count + 1, dtype=np.int64)
    np.cumsum(np.bincount(spur_of, minlength=count), out=off_ptr[1:])
    last_nodes = np.asarray(last.nodes, dtype=np.int64)
    last_arcs = np.asarray(last.arcs, dtype=np.int64)
    node_ptr, nodes, arc_ptr, arcs = _spur_kernel.run(
        count * (graph.n_nodes + graph.out_arc.size + graph.head_idx.size),
        last_nodes,
        off_ptr,
        off_arc,
        goal,
        np.ascontiguousarray(node_weight, dtype=np.float64),
        np.ascontiguousarray(arc_weight, dtype=np.float64),
        graph.tail_count,
        graph.out_ptr,
        graph.out_arc,
        graph.head_ptr,
        graph.head_idx,
        graph.tail_ptr,
        graph.tail_idx,
        base.copy(),
        np.ascontiguousarray(potential, dtype=np.float64),
    )
    found: list[tuple[HyperPath, float]] = []
    for i in range(count):
        if node_ptr[i + 1] == node_ptr[i]:
            continue  # the goal is cut off from this spur node
        path_nodes = np.concatenate((last_nodes[: i + 1], nodes[node_ptr[i] + 1 : node_ptr[i + 1]]))
        path_arcs = np.concatenate((last_arcs[:i], arcs[arc_ptr[i] : arc_ptr[i + 1]]))
        weight = float(node_weight[path_nodes].sum(axis=0) + arc_weight[path_arcs].sum(axis=0))
        found.append((HyperPath(tuple(path_nodes.tolist()), tuple(path_arcs.tolist())), weight))
    return found


def k_best_hyperpaths(
    graph: Hypergraph,
    node_weight: FloatArray,
    arc_weight: FloatArray,
    best: HyperPath,
    k: int,
) -> list[HyperPath]:
    """Up to ``k`` loopless hyperpaths from ``best``'s start to its goal, lightest first.

    ``best`` is the optimal hyperpath (from the SBT) and comes first; the others have room
    sequences distinct from it and from each other. Fewer than ``k`` come back when the map has
    fewer distinct loopless paths.
    """
    goal = best.nodes[-1]
    base = cheapest_parallel_arcs(graph, arc_weight)
    # A* order for the spur searches: exact weights to the goal of the unmasked map, a
    # consistent bound once nodes and arcs are masked (single-tail maps only).
    potential = None
    if not np.any(graph.tail_count > 1):
        potential = remaining_weight(graph, node_weight, arc_weight, goal)
    accepted: list[HyperPath] = [best]
    result: list[HyperPath] = [best]
    rooms_seen = {best.nodes}
    candidates: list[tuple[float, int, HyperPath]] = []
    queued = {(best.nodes, best.arcs)}
    counter = itertools.count()
    while len(result) < k:
        if potential is None:
            deviations = _deviations_one_by_one(graph, node_weight, arc_weight, base, accepted, goal)
        else:
            deviations = _deviations_in_one_call(
                graph, node_weight, arc_weight, base, accepted, goal, potential
            )
        for candidate, weight in deviations:
            key = (candidate.nodes, candidate.arcs)
            if key in queued:
                continue
            queued.add(key)
            heapq.heappush(candidates, (weight, next(counter), candidate))
        if not candidates:
            break
        _, _, chosen = heapq.heappop(candidates)
        accepted.append(chosen)
        if chosen.nodes not in rooms_seen:
            rooms_seen.add(chosen.nodes)
            result.append(chosen)
    return result
