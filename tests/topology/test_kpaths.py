"""The k best hyperpaths (Yen over the SBT) against enumeration of every loopless path."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from birs_core.topology.hypergraph import make_hypergraph
from birs_core.topology.kpaths import cheapest_parallel_arcs, k_best_hyperpaths
from birs_core.topology.sbt import additive_weight, hyperpath, shortest_sum_b_tree
from tests.topology.conftest import RandomGraph, arc, hypergraphs, is_valid_hyperpath, node


@settings(max_examples=100, deadline=None)
@given(hypergraphs(max_nodes=7, max_arcs=18, max_tails=1, max_heads=1), st.data())
def test_k_best_equal_the_lightest_loopless_room_sequences(case: RandomGraph, data: st.DataObject) -> None:
    graph, node_weight, arc_weight = case
    start = data.draw(st.integers(0, graph.n_nodes - 1))
    goal = data.draw(st.integers(0, graph.n_nodes - 1))
    k = data.draw(st.integers(1, 6))
    tree = shortest_sum_b_tree(graph, node_weight, arc_weight, start)
    if not tree.reached(goal):
        return
    paths = k_best_hyperpaths(graph, node_weight, arc_weight, hyperpath(graph, tree, goal), k)

    cheapest: dict[tuple[int, int], float] = {}
    for e, edge in enumerate(graph.edges):
        key = (edge.tails[0], edge.heads[0])
        cheapest[key] = min(cheapest.get(key, np.inf), float(arc_weight[e]))
    simple = nx.DiGraph(list(cheapest))
    simple.add_nodes_from(range(graph.n_nodes))
    sequences = [[start]] if start == goal else list(nx.all_simple_paths(simple, start, goal))
    every = sorted(
        float(node_weight[p].sum()) + sum(cheapest[(a, b)] for a, b in itertools.pairwise(p))
        for p in sequences
    )
    weights = [float(additive_weight(graph, p, node_weight, arc_weight)) for p in paths]
    assert weights == every[:k]
    assert len({p.nodes for p in paths}) == len(paths)
    assert all(is_valid_hyperpath(graph, p, start, goal) for p in paths)


def test_parallel_arcs_keep_only_the_cheapest() -> None:
    graph = make_hypergraph(
        [node(0), node(1)], [arc((0,), (1,)), arc((0,), (1,)), arc((1,), (0,)), arc((0,), (1,))]
    )
    assert cheapest_parallel_arcs(graph, np.array([6.0, 2.0, 6.0, 2.0])).tolist() == [
        False,
        True,
        True,
        False,
    ]


def test_multi_tail_and_multi_head_arcs_are_never_merged() -> None:
    graph = make_hypergraph(
        [node(0), node(1), node(2)], [arc((0, 1), (2,)), arc((0, 1), (2,)), arc((0,), (1, 2))]
    )
    assert cheapest_parallel_arcs(graph, np.array([1.0, 2.0, 3.0])).all()


def test_k_best_on_a_ladder_lists_every_rung() -> None:
    """Start 0, goal 5; three parallel two-step routes of weights 1, 2 and 3 through 1..3 and 4."""
    edges = [
        arc((0,), (1,)),
        arc((1,), (5,)),
        arc((0,), (2,)),
        arc((2,), (5,)),
        arc((0,), (3,)),
        arc((3,), (5,)),
    ]
    graph = make_hypergraph([node(i) for i in range(6)], edges)
    nw = np.zeros(6)
    aw = np.array([0.0, 1.0, 1.0, 1.0, 1.0, 2.0])
    best = hyperpath(graph, shortest_sum_b_tree(graph, nw, aw, 0), 5)
    paths = k_best_hyperpaths(graph, nw, aw, best, 10)
    assert [p.nodes for p in paths] == [(0, 1, 5), (0, 2, 5), (0, 3, 5)]


@settings(max_examples=100, deadline=None)
@given(hypergraphs(max_nodes=7, max_arcs=14, max_tails=3, max_heads=2), st.data())
def test_k_best_on_bf_hypergraphs_gives_valid_distinct_hyperpaths(
    case: RandomGraph, data: st.DataObject
) -> None:
    graph, node_weight, arc_weight = case
    start = data.draw(st.integers(0, graph.n_nodes - 1))
    goal = data.draw(st.integers(0, graph.n_nodes - 1))
    tree = shortest_sum_b_tree(graph, node_weight, arc_weight, start)
    if not tree.reached(goal):
        return
    paths = k_best_hyperpaths(graph, node_weight, arc_weight, hyperpath(graph, tree, goal), 4)
    assert paths[0] == hyperpath(graph, tree, goal)
    assert len({p.nodes for p in paths}) == len(paths)
    assert all(is_valid_hyperpath(graph, p, start, goal) for p in paths)
    weights = [float(additive_weight(graph, p, node_weight, arc_weight)) for p in paths]
    assert min(weights) == weights[0] == tree.label[goal]
