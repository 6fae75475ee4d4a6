"""The hypergraph's checks and its CSR layout."""

from __future__ import annotations

import datetime as dt

import numpy as np
import pytest

from birs_core.bim.model import Building, SpaceStatus
from birs_core.topology.build import build_hypergraph
from birs_core.topology.errors import HypergraphError
from birs_core.topology.hypergraph import Crossing, make_hypergraph
from tests.topology.conftest import arc, gid, node


def test_the_forward_star_lists_each_arc_under_each_of_its_tails() -> None:
    graph = make_hypergraph(
        [node(0), node(1), node(2), node(3)],
        [arc((0,), (1,)), arc((0, 1), (2,)), arc((2,), (0, 3)), arc((1, 2), (3,))],
    )
    star = {v: graph.out_arc[graph.out_ptr[v] : graph.out_ptr[v + 1]].tolist() for v in range(4)}
    assert star == {0: [0, 1], 1: [1, 3], 2: [2, 3], 3: []}
    assert graph.tail_count.tolist() == [1, 2, 1, 2]
    assert graph.head_idx[graph.head_ptr[2] : graph.head_ptr[3]].tolist() == [0, 3]
    assert graph.index["N2"] == 2


def test_the_arrays_are_read_only() -> None:
    graph = make_hypergraph([node(0), node(1)], [arc((0,), (1,))])
    with pytest.raises(ValueError, match="read-only"):
        graph.out_arc[0] = 5


def test_an_empty_map_has_empty_arrays() -> None:
    graph = make_hypergraph([], [])
    assert graph.n_nodes == graph.n_edges == 0
    assert graph.out_ptr.tolist() == [0]


@pytest.mark.parametrize(
    ("tails", "heads", "message"),
    [
        ((), (1,), "at least one tail"),
        ((0,), (), "at least one tail"),
        ((0, 0), (1,), "repeats"),
        ((0,), (1, 1), "repeats"),
        ((0, 1), (1,), "both tail and head"),
        ((0,), (7,), "outside"),
    ],
)
def test_malformed_arcs_are_refused(tails: tuple[int, ...], heads: tuple[int, ...], message: str) -> None:
    with pytest.raises(HypergraphError, match=message):
        make_hypergraph([node(0), node(1)], [arc(tails, heads)])


def test_two_nodes_with_one_global_id_are_refused() -> None:
    with pytest.raises(HypergraphError, match="N0"):
        make_hypergraph([node(0), node(0)], [])


def test_the_weighed_attributes_are_laid_out_as_arrays(sample: Building) -> None:
    graph = build_hypergraph(sample, {gid("C02"): SpaceStatus(dt.date(2026, 12, 1), hazard=True)})
    central = graph.index[gid("C02")]
    assert graph.hazard.tolist() == [i == central for i in range(graph.n_nodes)]
    assert graph.scan_day[central] == dt.date(2026, 12, 1).toordinal()
    assert np.isnan(graph.scan_day[graph.index[gid("106")]])  # the given status replaces the IFC's
    assert graph.has_glass.tolist() == [v.has_glass for v in graph.nodes]
    assert graph.area_m2.tolist() == [v.area_m2 for v in graph.nodes]
    crossings = {
        (e.name, graph.nodes[e.heads[0]].name): Crossing(c)
        for e, c in zip(graph.edges, graph.crossing, strict=True)
    }
    assert crossings[("D-104", "104")] is Crossing.PUSH
    assert crossings[("D-104", "C02")] is Crossing.PULL
    assert crossings[("CORRIDOR OUEST – CORRIDOR CENTRAL", "C02")] is Crossing.PASSAGE
