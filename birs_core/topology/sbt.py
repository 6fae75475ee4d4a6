"""Shortest Sum B-Tree (SBT): Gallo, Longo, Pallottino and Nguyen (1993), *Directed hypergraphs
and applications*, Discrete Applied Mathematics 42 (2–3), 177–201, with the additive weighting
function.

Under the additive function the weight of a node v reached by the hyperarc e = p(v) of a B-tree is
W(v) = w(e, v) + Σ_{t ∈ T(e)} W(t), and W(start) is the start's own weight. The SBT procedure is
Dijkstra's label setting over hyperarcs: a node is settled in order of weight; each time a tail
of e is settled its weight is added to e's running sum, and when the last tail is settled e
becomes usable and offers that sum plus w(e, h) to each head h. With non-negative weights a
settled label is final, so each hyperarc is scanned once per tail: O(size · log n).

Node weights are folded into the hyperarc that enters the node, w(e, h) = W_E(e) + W_V(h), so a
path's W = Σ W_V + Σ W_E (Karimi et al.) is the label of its last node. The kernel
(``topology.sbt_kernel``) is an indexed binary heap with decrease-key over flat arrays, no Python
objects, compiled by numba where that pays and interpreted where loading numba would cost a
one-shot query more than it saves (``birs_core.kernel_tier``).

Written for BIRS from the paper; no code is taken from other implementations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from birs_core.kernel_tier import TieredKernel
from birs_core.topology.hypergraph import Hypergraph
from birs_core.topology.sbt_kernel import HELPERS, label_setting, walk_back

__all__ = ["BTree", "HyperPath", "additive_weight", "hyperpath", "remaining_weight", "shortest_sum_b_tree"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True, slots=True, eq=False)
class BTree:
    """The SBT from ``start``: the weight of every node and the hyperarc that reaches it."""

    start: int
    label: FloatArray  # (n,) W(v); inf where v is not reached
    pred: IntArray  # (n,) p(v), the hyperarc entering v; -1 for the start and unreached nodes
    goal: int  # the node the search stopped at, or -1 when every node was settled

    def reached(self, node: int) -> bool:
        """Whether the tree reaches ``node``."""
        return bool(np.isfinite(self.label[node]))


@dataclass(frozen=True, slots=True)
class HyperPath:
    """A hyperpath laid out in order: ``arcs[i]`` enters ``nodes[i + 1]``.

    Every tail of ``arcs[i]`` is among ``nodes[: i + 1]``; with single-tail arcs this is a plain
    path, and with several tails it is the B-tree unfolded in dependency order.
    """

    nodes: tuple[int, ...]
    arcs: tuple[int, ...]


# compiled where it pays (``birs_core.kernel_tier``); ``nogil`` lets the robot's threads plan at once
_sbt_kernel = TieredKernel(label_setting, cache=True, nogil=True, helpers=HELPERS)
_walk_back = TieredKernel(walk_back, cache=True, nogil=True)


def _work(n_nodes: int, out_entries: int, head_entries: int) -> int:
    """What one label setting may touch: every node, outgoing-arc entry and head entry once."""
    return n_nodes + out_entries + head_entries


def shortest_sum_b_tree(
    graph: Hypergraph,
    node_weight: FloatArray,
    arc_weight: FloatArray,
    start: int,
    *,
    goal: int = -1,
    node_mask: BoolArray | None = None,
    arc_mask: BoolArray | None = None,
    potential: FloatArray | None = None,
) -> BTree:
    """The SBT rooted at ``start`` under the additive weighting function.

    ``node_weight`` (n,) is W_V, ``arc_weight`` (m,) is W_E, both >= 0. With ``goal`` >= 0 the
    search stops once the goal is settled: its label and its ancestors' are final, the others
    may not be. ``node_mask`` (n,) and ``arc_mask`` (m,) switch nodes and hyperarcs off (a node
    off is never entered; the start is always on). ``potential`` (n,), for single-tail maps
    only, is a consistent lower bound of the weight still to go to ``goal`` (such as
    :func:`remaining_weight` of the unmasked map): nodes are then settled by label + potential,
    as in A* (Hart, Nilsson and Raphael 1968), and nodes with an infinite potential are skipped.

    >>> from birs_core.topology.hypergraph import HyperEdge, HyperEdgeKind, SpaceNode, make_hypergraph
    >>> node = lambda g: SpaceNode(g, g, None, g, None, (0.0, 0.0), 1.0, (), False, None, False)
    >>> arc = lambda t, h: HyperEdge(HyperEdgeKind.DOOR, None, "", t, h, (0.0, 0.0), None)
    >>> g = make_hypergraph([node("A"), node("B"), node("C")], [arc((0,), (1,)), arc((0, 1), (2,))])
    >>> tree = shortest_sum_b_tree(g, np.array([1.0, 2.0, 3.0]), np.array([10.0, 20.0]), 0)
    >>> tree.label.tolist(), tree.pred.tolist()  # W(C) = 20 + 3 + W(A) + W(B)
    ([1.0, 13.0, 37.0], [-1, 0, 1])
    """
    n, m = graph.n_nodes, graph.n_edges
    if not 0 <= start < n:
        raise IndexError(f"start node {start} outside 0..{n - 1}")
    if potential is None:
        potential = np.zeros(n)
    elif np.any(graph.tail_count > 1):
        raise ValueError("a potential needs a map whose hyperarcs all have one tail")
    nodes_on = np.ones(n, dtype=np.bool_) if node_mask is None else np.asarray(node_mask, dtype=np.bool_)
    arcs_on = np.ones(m, dtype=np.bool_) if arc_mask is None else np.asarray(arc_mask, dtype=np.bool_)
    nw = np.ascontiguousarray(node_weight, dtype=np.float64)
    aw = np.ascontiguousarray(arc_weight, dtype=np.float64)
    label, pred = _sbt_kernel.run(
        _work(n, graph.out_arc.size, graph.head_idx.size),
        start,
        float(nw[start]),
        goal,
        nw,
        aw,
        graph.tail_count,
        graph.out_ptr,
        graph.out_arc,
        graph.head_ptr,
        graph.head_idx,
        nodes_on,
        arcs_on,
        np.ascontiguousarray(potential, dtype=np.float64),
    )
    return BTree(start=start, label=label, pred=pred, goal=goal)


def remaining_weight(
    graph: Hypergraph, node_weight: FloatArray, arc_weight: FloatArray, goal: int
) -> FloatArray:
    """(n,) the least weight still to go from each node to ``goal``, its own W_V excluded.

    The SBT of the reversed map rooted at the goal, for maps whose hyperarcs all have one tail
    (an F-arc reverses into one arc per head); inf where the goal cannot be reached. It is the
    exact, hence consistent, potential for A*-ordered spur searches (``topology.kpaths``).

    >>> from birs_core.topology.hypergraph import HyperEdge, HyperEdgeKind, SpaceNode, make_hypergraph
    >>> node = lambda g: SpaceNode(g, g, None, g, None, (0.0, 0.0), 1.0, (), False, None, False)
    >>> arc = lambda t, h: HyperEdge(HyperEdgeKind.DOOR, None, "", t, h, (0.0, 0.0), None)
    >>> g = make_hypergraph([node("A"), node("B"), node("C")], [arc((0,), (1, 2)), arc((1,), (2,))])
    >>> remaining_weight(g, np.array([1.0, 2.0, 3.0]), np.array([10.0, 0.0]), 2).tolist()
    [13.0, 3.0, 0.0]
    """
    if np.any(graph.tail_count > 1):
        raise ValueError("remaining_weight needs a map whose hyperarcs all have one tail")
    n = graph.n_nodes
    arc_of_head = np.repeat(np.arange(graph.n_edges), np.diff(graph.head_ptr))
    reversed_heads = graph.tail_idx[graph.tail_ptr[arc_of_head]]  # each reversed arc enters a tail
    reversed_weight = arc_weight[arc_of_head] + node_weight[graph.head_idx]
    count = reversed_heads.size
    out_ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(graph.head_idx, minlength=n), out=out_ptr[1:])
    label, _ = _sbt_kernel.run(
        _work(n, count, count),
        goal,
        0.0,
        -1,
        np.zeros(n),
        np.ascontiguousarray(reversed_weight, dtype=np.float64),
        np.ones(count, dtype=np.int64),
        out_ptr,
        np.argsort(graph.head_idx, kind="stable").astype(np.int64),
        np.arange(count + 1, dtype=np.int64),
        np.ascontiguousarray(reversed_heads, dtype=np.int64),
        np.ones(n, dtype=np.bool_),
        np.ones(count, dtype=np.bool_),
        np.zeros(n),
    )
    result: FloatArray = label
    return result


def hyperpath(graph: Hypergraph, tree: BTree, goal: int) -> HyperPath:
    """The hyperpath of ``tree`` from its start to ``goal``, unfolded in dependency order.

    Each node appears once, after every tail of the hyperarc that enters it. ``ValueError`` if
    the tree does not reach ``goal``.
    """
    if not tree.reached(goal):
        raise ValueError(f"node {goal} is not reached from {tree.start}")
    nodes_array, arcs_array, simple = _walk_back.run(
        tree.pred.size, tree.pred, graph.tail_ptr, graph.tail_idx, tree.start, goal
    )
    if simple:
        return HyperPath(nodes=tuple(nodes_array.tolist()), arcs=tuple(arcs_array.tolist()))
    nodes: list[int] = []
    arcs: list[int] = []
    placed = {tree.start}
    stack: list[tuple[int, bool]] = [(goal, False)]  # (node, its tails already pushed)
    while stack:
        v, expanded = stack.pop()
        if v in placed:
            continue
        e = int(tree.pred[v])
        if expanded:
            placed.add(v)
            nodes.append(v)
            arcs.append(e)
            continue
        stack.append((v, True))
        tails = graph.tail_idx[graph.tail_ptr[e] : graph.tail_ptr[e + 1]]
        stack.extend((int(t), False) for t in tails[::-1] if int(t) not in placed)
    return HyperPath(nodes=(tree.start, *nodes), arcs=tuple(arcs))


def additive_weight(
    graph: Hypergraph, path: HyperPath, node_values: FloatArray, arc_values: FloatArray
) -> FloatArray:
    """The additive weight of the last node of ``path``, for one or several value columns.

    ``node_values`` (n,) or (n, k) and ``arc_values`` (m,) or (m, k); returns () or (k,). With
    weights this is the path's W; with the terms of W as columns it is W's breakdown, which sums
    to W.
    """
    arcs = np.asarray(path.arcs, dtype=np.int64)
    if np.all(graph.tail_count[arcs] == 1):  # a plain path: every node counts once
        total: FloatArray = node_values[list(path.nodes)].sum(axis=0) + arc_values[arcs].sum(axis=0)
        return total
    label: dict[int, FloatArray] = {path.nodes[0]: np.asarray(node_values[path.nodes[0]], dtype=np.float64)}
    for e, h in zip(path.arcs, path.nodes[1:], strict=True):
        tails = graph.tail_idx[graph.tail_ptr[e] : graph.tail_ptr[e + 1]]
        value = np.asarray(arc_values[e] + node_values[h], dtype=np.float64)
        for t in tails:
            value = value + label[int(t)]
        label[h] = value
    return label[path.nodes[-1]]
