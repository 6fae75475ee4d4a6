"""Yen's k best hyperpaths as ``birs_core/topology/kpaths.py`` had them before issue 24 (commit
1f4d8c4): one SBT call per spur node. Kept unchanged as the reference that the batched spur
searches must agree with, path for path and in the same order (``tests/topology/test_kpaths.py``);
BIRS does not use it.
"""

from __future__ import annotations

import heapq
import itertools

import numpy as np
import numpy.typing as npt

from birs_core.topology.hypergraph import Hypergraph
from birs_core.topology.sbt import (
    HyperPath,
    additive_weight,
    hyperpath,
    remaining_weight,
    shortest_sum_b_tree,
)

__all__ = ["k_best_hyperpaths"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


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
        last = accepted[-1]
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
                graph,
                node_weight,
                arc_weight,
                spur_node,
                goal=goal,
                node_mask=node_mask,
                arc_mask=arc_mask,
                potential=potential,
            )
            if not tree.reached(goal):
                continue
            spur = hyperpath(graph, tree, goal)
            candidate = _prune(graph, HyperPath(root_nodes + spur.nodes[1:], root_arcs + spur.arcs))
            key = (candidate.nodes, candidate.arcs)
            if key in queued:
                continue
            queued.add(key)
            weight = float(additive_weight(graph, candidate, node_weight, arc_weight))
            heapq.heappush(candidates, (weight, next(counter), candidate))
        if not candidates:
            break
        _, _, chosen = heapq.heappop(candidates)
        accepted.append(chosen)
        if chosen.nodes not in rooms_seen:
            rooms_seen.add(chosen.nodes)
            result.append(chosen)
    return result
