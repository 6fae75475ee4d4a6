"""The planner on every shared IFC model: every pair of spaces of a storey that the doors and
passages connect gets a valid path."""

from __future__ import annotations

import datetime as dt
import itertools

import networkx as nx
import pytest

from birs_core.bim.model import Building
from birs_core.topology.build import build_hypergraph
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.conftest import SHARED_MODELS, shared_building

NOW = dt.date(2026, 12, 13)


def storey_components(building: Building) -> list[set[str]]:
    """Groups of two or more spaces of one storey joined by doors and passages on that storey."""
    groups: list[set[str]] = []
    for storey in [*building.storeys, None]:
        on = {s.global_id for s in building.spaces if s.storey == (storey.global_id if storey else None)}
        adjacency = nx.Graph()
        adjacency.add_nodes_from(on)
        for door in building.doors:
            sides = [s for s in door.connects if s in on]
            adjacency.add_edges_from(itertools.combinations(sides, 2))
        adjacency.add_edges_from(p.spaces for p in building.passages if set(p.spaces) <= on)
        groups += [c for c in nx.connected_components(adjacency) if len(c) > 1]
    return groups


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_every_connected_pair_on_a_storey_gets_a_valid_path(name: str) -> None:
    building = shared_building(name)
    graph = build_hypergraph(building)
    weights = compute_weights(graph, WeightsConfig(), NOW)
    single = PlannerConfig(alternatives=1)
    pairs = 0
    for group in storey_components(building):
        for start, goal in itertools.permutations(sorted(group), 2):
            best = plan(graph, weights, start, goal, single).best
            ids = [r.global_id for r in best.rooms]
            assert (ids[0], ids[-1]) == (start, goal)
            assert len(set(ids)) == len(ids)
            for edge, tail, head in zip(
                best.hyperedges, best.hyperpath.nodes[:-1], best.hyperpath.nodes[1:], strict=True
            ):
                assert edge.tails == (tail,)
                assert head in edge.heads
            assert best.total_weight == pytest.approx(sum(best.breakdown.as_dict().values()))
            assert best.total_weight >= float(
                weights.node[graph.index[start]] + weights.node[graph.index[goal]]
            )
            pairs += 1
    if name != "AC22-Space-CurtainWall-01.ifc":  # one space: nothing to join
        assert pairs > 0, f"{name}: no two spaces of a storey are connected"


@pytest.mark.parametrize("name", ["Office_A_20110811.ifc", "AC20-Institute-Var-2.ifc"])
def test_alternatives_on_large_models_have_distinct_rooms(name: str) -> None:
    building = shared_building(name)
    graph = build_hypergraph(building)
    weights = compute_weights(graph, WeightsConfig(), NOW)
    group = max(storey_components(building), key=len)
    start, goal = sorted(group)[0], sorted(group)[-1]
    result = plan(graph, weights, start, goal, PlannerConfig(alternatives=3))
    sequences = [tuple(r.global_id for r in p.rooms) for p in result.paths]
    assert len(set(sequences)) == len(sequences) >= 1
    assert [p.total_weight for p in result.paths] == sorted(p.total_weight for p in result.paths)
