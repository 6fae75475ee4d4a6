"""networkx and JSON exports: the same graph, the documented keys."""

from __future__ import annotations

import json

import networkx as nx
import numpy as np

from birs_core.bim.model import Building
from birs_core.topology.build import build_hypergraph
from birs_core.topology.export import (
    HyperEdgeJson,
    HypergraphJson,
    NodeJson,
    PathJson,
    PlanJson,
    WarningJson,
    hypergraph_to_json,
    plan_to_json,
    to_networkx,
)
from birs_core.topology.hypergraph import make_hypergraph
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.topology.conftest import NOW, arc, gid, node, plan_rooms


def test_networkx_dijkstra_on_the_export_finds_the_planner_weight(sample: Building) -> None:
    graph = build_hypergraph(sample)
    weights = compute_weights(graph, WeightsConfig(), NOW)
    exported = to_networkx(graph, weights)
    assert exported.number_of_nodes() == graph.n_nodes
    assert exported.number_of_edges() == graph.n_edges
    start = gid("C01")
    length, path = nx.single_source_dijkstra(exported, start, gid("C04"))
    assert length + exported.nodes[start]["weight"] == 40.0
    assert path == [gid("C01"), gid("C02"), gid("C04")]
    assert exported.nodes[gid("C03")]["has_glass"] is True
    pushes = {d["name"]: d["push"] for _, h, d in exported.edges(data=True) if h == gid("102")}
    assert pushes == {"D-102a": True, "D-102b": False}


def test_a_multi_tail_arc_becomes_a_hub_node() -> None:
    graph = make_hypergraph([node(0), node(1), node(2)], [arc((0, 1), (2,))])
    exported = to_networkx(graph)
    hub = ("hyperarc", 0)
    assert set(exported.predecessors(hub)) == {"N0", "N1"}
    assert list(exported.successors(hub)) == ["N2"]


def test_the_plan_json_has_the_documented_keys_and_round_trips(sample: Building) -> None:
    result = plan_rooms(sample, "CORRIDOR VITRE", "ARCHIVES 105", hazards=["BUREAU 104"], alternatives=3)
    document = plan_to_json(result)
    assert json.loads(json.dumps(document)) == document
    assert set(document) == set(PlanJson.__required_keys__)
    assert set(document["warning"]) == set(WarningJson.__required_keys__)
    for path in [document, *document["alternatives"]]:
        assert set(path) - {"alternatives"} == set(PathJson.__required_keys__)
        assert all(set(e) == set(HyperEdgeJson.__required_keys__) for e in path["hyperedges"])
        assert len(path["waypoints"]) == 2 * len(path["rooms"]) - 1
        assert np.isclose(sum(path["breakdown"].values()), path["total_weight"])
    assert len(document["alternatives"]) == 2
    assert document["rooms"][-2:] == ["BUREAU 104", "ARCHIVES 105"]
    assert document["room_ids"][-1] == gid("105")
    assert document["warning"] == {
        "active": True,
        "message": document["warning"]["message"],
        "rooms": ["BUREAU 104"],
    }
    assert [e["push"] for e in document["hyperedges"]][-2:] == [True, True]
    assert {e["kind"] for e in document["hyperedges"]} <= {"door", "passage", "vertical"}


def test_the_hypergraph_json_lists_every_node_and_arc(sample: Building) -> None:
    graph = build_hypergraph(sample)
    document = hypergraph_to_json(graph)
    assert json.loads(json.dumps(document)) == document
    assert set(document) == set(HypergraphJson.__required_keys__)
    assert all(set(n) == set(NodeJson.__required_keys__) for n in document["nodes"])
    assert len(document["hyperedges"]) == graph.n_edges
    reunion = next(n for n in document["nodes"] if n["global_id"] == gid("106"))
    assert reunion["last_scan_date"] == "2026-12-01"
    door = next(e for e in document["hyperedges"] if e["name"] == "D-105" and e["heads"] == [gid("105")])
    assert door["tails"] == [gid("104")]
    assert door["push"] is True
