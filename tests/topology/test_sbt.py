"""The Shortest Sum B-Tree against brute force and networkx, on random hypergraphs."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from birs_core.topology.hypergraph import Hypergraph, make_hypergraph
from birs_core.topology.sbt import (
    HyperPath,
    _sbt_kernel,
    _walk_back,
    additive_weight,
    hyperpath,
    shortest_sum_b_tree,
)
from tests.topology.conftest import RandomGraph, arc, hypergraphs, is_valid_hyperpath, node


def brute_force_b_trees(
    graph: Hypergraph, node_weight: np.ndarray, arc_weight: np.ndarray, start: int
) -> list[float]:
    """The least weight of every node over every B-tree rooted at ``start``, by enumeration.

    A B-tree picks for each other node none or one hyperarc having it as a head; a node's weight
    is that arc's W_E plus its own W_V plus the weights of the arc's tails (additive function),
    infinite when the picks loop or a tail is not in the tree.
    """
    n = graph.n_nodes
    incoming: list[list[int | None]] = [[None] for _ in range(n)]
    for e, edge in enumerate(graph.edges):
        for h in edge.heads:
            incoming[h].append(e)
    others = [v for v in range(n) if v != start]
    best = [math.inf] * n
    best[start] = float(node_weight[start])
    for choice in itertools.product(*(incoming[v] for v in others)):
        pred = dict(zip(others, choice, strict=True))
        memo: dict[int, float] = {start: float(node_weight[start])}

        def weight(
            v: int,
            visiting: frozenset[int],
            pred: dict[int, int | None] = pred,
            memo: dict[int, float] = memo,
        ) -> float:
            if v in memo:
                return memo[v]
            e = pred[v]
            if e is None or v in visiting:
                return math.inf
            total = float(arc_weight[e] + node_weight[v])
            for t in graph.edges[e].tails:
                total += weight(t, visiting | {v})
            memo[v] = total
            return total

        for v in others:
            best[v] = min(best[v], weight(v, frozenset()))
    return best


@settings(max_examples=150, deadline=None)
@given(hypergraphs(max_nodes=5, max_arcs=6, max_tails=2, max_heads=2), st.data())
def test_sbt_equals_brute_force_enumeration_of_b_trees(case: RandomGraph, data: st.DataObject) -> None:
    graph, node_weight, arc_weight = case
    start = data.draw(st.integers(0, graph.n_nodes - 1))
    tree = shortest_sum_b_tree(graph, node_weight, arc_weight, start)
    assert tree.label.tolist() == brute_force_b_trees(graph, node_weight, arc_weight, start)


@settings(max_examples=150, deadline=None)
@given(hypergraphs(max_nodes=8, max_arcs=16, max_tails=3, max_heads=3), st.data())
def test_every_reached_node_has_a_valid_hyperpath_of_its_label(
    case: RandomGraph, data: st.DataObject
) -> None:
    graph, node_weight, arc_weight = case
    start = data.draw(st.integers(0, graph.n_nodes - 1))
    tree = shortest_sum_b_tree(graph, node_weight, arc_weight, start)
    assert np.all(tree.label[np.isfinite(tree.label)] >= 0)
    for goal in np.flatnonzero(np.isfinite(tree.label)):
        path = hyperpath(graph, tree, int(goal))
        assert is_valid_hyperpath(graph, path, start, int(goal))
        assert additive_weight(graph, path, node_weight, arc_weight) == tree.label[goal]


@settings(max_examples=100, deadline=None)
@given(hypergraphs(max_nodes=20, max_arcs=60, max_tails=1, max_heads=1), st.data())
def test_sbt_equals_networkx_dijkstra_with_single_tail_arcs(case: RandomGraph, data: st.DataObject) -> None:
    graph, node_weight, arc_weight = case
    start = data.draw(st.integers(0, graph.n_nodes - 1))
    reference = nx.MultiDiGraph()
    reference.add_nodes_from(range(graph.n_nodes))
    for e, edge in enumerate(graph.edges):
        h = edge.heads[0]
        reference.add_edge(edge.tails[0], h, weight=arc_weight[e] + node_weight[h])
    lengths = nx.single_source_dijkstra_path_length(reference, start)
    tree = shortest_sum_b_tree(graph, node_weight, arc_weight, start)
    expected = [lengths[v] + node_weight[start] if v in lengths else math.inf for v in range(graph.n_nodes)]
    assert tree.label.tolist() == expected


@settings(max_examples=150, deadline=None)
@given(hypergraphs(max_nodes=10, max_arcs=24, max_tails=3, max_heads=3), st.data())
def test_the_interpreted_and_the_compiled_kernel_return_the_same_tree(
    case: RandomGraph, data: st.DataObject
) -> None:
    """A one-shot process interprets the kernel, the robot runs it compiled (``birs_core.kernel_tier``):
    both must return the same labels and predecessors, ties, masks, goals and potentials included."""
    graph, node_weight, arc_weight = case
    n, m = graph.n_nodes, graph.n_edges
    start = data.draw(st.integers(0, n - 1))
    goal = data.draw(st.integers(-1, n - 1))
    flags = st.lists(st.booleans(), min_size=n, max_size=n)
    node_ok = np.array(data.draw(flags), dtype=np.bool_)
    arc_ok = np.array(data.draw(st.lists(st.booleans(), min_size=m, max_size=m)), dtype=np.bool_)
    potential = np.array(
        data.draw(st.lists(st.sampled_from([0.0, 1.0, 3.0, math.inf]), min_size=n, max_size=n))
    )
    arguments = (
        start,
        float(node_weight[start]),
        goal,
        node_weight,
        arc_weight,
        graph.tail_count,
        graph.out_ptr,
        graph.out_arc,
        graph.head_ptr,
        graph.head_idx,
        node_ok,
        arc_ok,
        potential,
    )
    label, pred = _sbt_kernel.function(*arguments)
    compiled_label, compiled_pred = _sbt_kernel.compiled()(*arguments)
    assert label.tolist() == compiled_label.tolist()
    assert pred.tolist() == compiled_pred.tolist()
    for v in np.flatnonzero(np.isfinite(label)):
        walk = (pred, graph.tail_ptr, graph.tail_idx, start, int(v))
        nodes, arcs, simple = _walk_back.function(*walk)
        compiled_nodes, compiled_arcs, compiled_simple = _walk_back.compiled()(*walk)
        assert (nodes.tolist(), arcs.tolist(), simple) == (
            compiled_nodes.tolist(),
            compiled_arcs.tolist(),
            compiled_simple,
        )


def test_a_b_arc_waits_for_all_its_tails_and_sums_them() -> None:
    """C is reached only through the B-arc {A, B} → C: W(C) = W_E + W_V(C) + W(A) + W(B)."""
    graph = make_hypergraph([node(0), node(1), node(2)], [arc((0,), (1,)), arc((0, 1), (2,))])
    tree = shortest_sum_b_tree(graph, np.array([1.0, 2.0, 3.0]), np.array([10.0, 20.0]), 0)
    assert tree.label.tolist() == [1.0, 13.0, 37.0]
    path = hyperpath(graph, tree, 2)
    assert path == HyperPath(nodes=(0, 1, 2), arcs=(0, 1))


def test_a_b_arc_with_an_unreachable_tail_is_never_used() -> None:
    graph = make_hypergraph([node(0), node(1), node(2)], [arc((0, 1), (2,))])
    tree = shortest_sum_b_tree(graph, np.ones(3), np.ones(1), 0)
    assert not tree.reached(2)
    with pytest.raises(ValueError, match="not reached"):
        hyperpath(graph, tree, 2)


def test_an_f_arc_reaches_every_head_at_once() -> None:
    graph = make_hypergraph([node(0), node(1), node(2)], [arc((0,), (1, 2))])
    tree = shortest_sum_b_tree(graph, np.array([1.0, 2.0, 3.0]), np.array([5.0]), 0)
    assert tree.label.tolist() == [1.0, 8.0, 9.0]
    assert tree.pred.tolist() == [-1, 0, 0]


def test_masks_switch_nodes_and_arcs_off() -> None:
    graph = make_hypergraph([node(0), node(1), node(2)], [arc((0,), (1,)), arc((1,), (2,)), arc((0,), (2,))])
    nw, aw = np.zeros(3), np.array([1.0, 1.0, 5.0])
    assert shortest_sum_b_tree(graph, nw, aw, 0).label[2] == 2.0
    no_middle = np.array([True, False, True])
    assert shortest_sum_b_tree(graph, nw, aw, 0, node_mask=no_middle).label[2] == 5.0
    no_direct = np.array([True, True, False])
    assert shortest_sum_b_tree(graph, nw, aw, 0, arc_mask=no_direct).pred[2] == 1


def test_stopping_at_the_goal_gives_the_same_path() -> None:
    edges = [arc((i,), (i + 1,)) for i in range(9)] + [arc((0,), (9,))]
    graph = make_hypergraph([node(i) for i in range(10)], edges)
    nw, aw = np.ones(10), np.ones(10)
    full = shortest_sum_b_tree(graph, nw, aw, 0)
    early = shortest_sum_b_tree(graph, nw, aw, 0, goal=3)
    assert hyperpath(graph, early, 3) == hyperpath(graph, full, 3)
    assert early.label[3] == full.label[3] == 1 + 3 * (1 + 1)
    assert np.isinf(early.label[5]), "the search stopped at the goal"


def test_a_start_outside_the_graph_is_an_index_error() -> None:
    graph = make_hypergraph([node(0)], [])
    with pytest.raises(IndexError):
        shortest_sum_b_tree(graph, np.ones(1), np.ones(0), 3)
