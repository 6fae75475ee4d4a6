"""The k best hyperpaths (Yen over the SBT) against enumeration of every loopless path."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from birs_core.topology.hypergraph import make_hypergraph
from birs_core.topology.kpaths import _spur_kernel, cheapest_parallel_arcs, k_best_hyperpaths
from birs_core.topology.sbt import (
    HyperPath,
    additive_weight,
    hyperpath,
    remaining_weight,
    shortest_sum_b_tree,
)
from tests.topology import kpaths_reference as reference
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


def grid_of_rooms(rows: int, cols: int, rng: np.random.Generator) -> RandomGraph:
    """Rooms on a grid joined both ways to their east and north neighbours, some twice, with small
    integer weights: many paths tie, so the order among equals is what is tested."""
    edges = []
    for r in range(rows):
        for c in range(cols):
            k = r * cols + c
            for other in (k + 1 if c + 1 < cols else -1, k + cols if r + 1 < rows else -1):
                if other < 0:
                    continue
                for _ in range(1 + int(rng.random() < 0.2)):  # a second door now and then
                    edges += [arc((k,), (other,)), arc((other,), (k,))]
    node_weight = rng.integers(1, 3, rows * cols).astype(float)
    arc_weight = rng.integers(0, 2, len(edges)).astype(float)
    return make_hypergraph([node(i) for i in range(rows * cols)], edges), node_weight, arc_weight


@settings(max_examples=150, deadline=None)
@given(hypergraphs(max_nodes=9, max_arcs=24, max_tails=1, max_heads=3), st.data())
def test_k_best_are_the_reference_paths_in_the_reference_order(
    case: RandomGraph, data: st.DataObject
) -> None:
    """The spur searches batched in one kernel call (single-tail maps) give Yen's paths of the code
    they replaced (``kpaths_reference``, one SBT call per spur node): same paths, same order."""
    graph, node_weight, arc_weight = case
    start = data.draw(st.integers(0, graph.n_nodes - 1))
    goal = data.draw(st.integers(0, graph.n_nodes - 1))
    k = data.draw(st.integers(1, 8))
    tree = shortest_sum_b_tree(graph, node_weight, arc_weight, start)
    if not tree.reached(goal):
        return
    best = hyperpath(graph, tree, goal)
    assert k_best_hyperpaths(graph, node_weight, arc_weight, best, k) == reference.k_best_hyperpaths(
        graph, node_weight, arc_weight, best, k
    )


@settings(max_examples=40, deadline=None)
@given(hypergraphs(max_nodes=7, max_arcs=14, max_tails=3, max_heads=2), st.data())
def test_k_best_on_bf_hypergraphs_are_the_reference_paths(case: RandomGraph, data: st.DataObject) -> None:
    graph, node_weight, arc_weight = case
    start = data.draw(st.integers(0, graph.n_nodes - 1))
    goal = data.draw(st.integers(0, graph.n_nodes - 1))
    tree = shortest_sum_b_tree(graph, node_weight, arc_weight, start)
    if not tree.reached(goal):
        return
    best = hyperpath(graph, tree, goal)
    assert k_best_hyperpaths(graph, node_weight, arc_weight, best, 4) == reference.k_best_hyperpaths(
        graph, node_weight, arc_weight, best, 4
    )


@pytest.mark.parametrize("seed", range(4))
def test_k_best_on_a_floor_of_tied_rooms_are_the_reference_paths(seed: int) -> None:
    rng = np.random.default_rng(seed)
    graph, node_weight, arc_weight = grid_of_rooms(9, 11, rng)
    tree = shortest_sum_b_tree(graph, node_weight, arc_weight, 0)
    best = hyperpath(graph, tree, graph.n_nodes - 1)
    paths = k_best_hyperpaths(graph, node_weight, arc_weight, best, 6)
    assert paths == reference.k_best_hyperpaths(graph, node_weight, arc_weight, best, 6)
    weights = [float(additive_weight(graph, p, node_weight, arc_weight)) for p in paths]
    assert len(paths) == 6 and weights == sorted(weights)


@pytest.mark.parametrize("seed", range(3))
def test_spur_kernel_interpreted_and_compiled_agree_and_restore_the_arc_mask(seed: int) -> None:
    """A one-shot process interprets the spur kernel, the robot compiles it: same spurs."""
    rng = np.random.default_rng(seed)
    graph, node_weight, arc_weight = grid_of_rooms(5, 6, rng)
    goal = graph.n_nodes - 1
    best = hyperpath(graph, shortest_sum_b_tree(graph, node_weight, arc_weight, 0), goal)
    count = len(best.arcs)
    off_ptr = np.arange(count + 1, dtype=np.int64)  # each spur node: the best path's own arc off
    base = cheapest_parallel_arcs(graph, arc_weight)
    arguments = (
        np.asarray(best.nodes, dtype=np.int64),
        off_ptr,
        np.asarray(best.arcs, dtype=np.int64),
        goal,
        node_weight,
        arc_weight,
        graph.tail_count,
        graph.out_ptr,
        graph.out_arc,
        graph.head_ptr,
        graph.head_idx,
        graph.tail_ptr,
        graph.tail_idx,
    )
    potential = remaining_weight(graph, node_weight, arc_weight, goal)
    interpreted_mask, compiled_mask = base.copy(), base.copy()
    interpreted = _spur_kernel.function(*arguments, interpreted_mask, potential)
    compiled = _spur_kernel.compiled()(*arguments, compiled_mask, potential)
    assert [a.tolist() for a in interpreted] == [a.tolist() for a in compiled]
    assert (interpreted_mask == base).all() and (compiled_mask == base).all()
    node_ptr, nodes, arc_ptr, arcs = interpreted
    found = np.diff(node_ptr) > 0  # a spur node may be cut off: its spur is empty
    assert found.sum() > count // 2
    assert (np.diff(node_ptr)[found] == np.diff(arc_ptr)[found] + 1).all()
    assert (np.diff(arc_ptr)[~found] == 0).all()
    for i in np.flatnonzero(found):  # spur i leaves the best path's node i, not by its arc i
        spur = HyperPath(
            tuple(nodes[node_ptr[i] : node_ptr[i + 1]].tolist()),
            tuple(arcs[arc_ptr[i] : arc_ptr[i + 1]].tolist()),
        )
        assert spur.nodes[0] == best.nodes[i] and spur.arcs[0] != best.arcs[i]
        assert is_valid_hyperpath(graph, spur, best.nodes[i], goal)
        assert not set(spur.nodes) & set(best.nodes[:i])
