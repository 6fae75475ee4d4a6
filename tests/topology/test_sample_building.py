"""The paper's runs on the sample building as the IFC reader sees it (docs/sample-building.md).

The same runs are tested on an in-memory copy in test_planner.py; these check that the reader,
the map and the planner agree end to end.
"""

from __future__ import annotations

import functools

from birs_core.bim.load import load_building
from birs_core.bim.model import Building, SpaceStatus
from birs_core.bim.rooms import resolve_space
from birs_core.bim.sample import default_sample_path
from birs_core.topology.build import build_hypergraph
from birs_core.topology.planner import Plan, plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.topology.conftest import NOW


@functools.cache
def sample_from_ifc() -> Building:
    return load_building(default_sample_path())


def plan_named(start: str, goal: str, hazards: tuple[str, ...] = ()) -> Plan:
    building = sample_from_ifc()
    status = dict(building.site_status)
    for room in hazards:
        status[resolve_space(building, room).global_id] = SpaceStatus(hazard=True)
    graph = build_hypergraph(building, status)
    weights = compute_weights(graph, WeightsConfig(), NOW)
    s, g = resolve_space(building, start), resolve_space(building, goal)
    return plan(graph, weights, s.global_id, g.global_id)


def rooms(result: Plan) -> list[str]:
    return [r.display_name for r in result.best.rooms]


def test_only_the_glass_corridor_is_bounded_by_glass() -> None:
    graph = build_hypergraph(sample_from_ifc())
    assert [v.display_name for v in graph.nodes if v.has_glass] == ["CORRIDOR VITRE"]


def test_run_1_the_central_corridor_weighs_40() -> None:
    result = plan_named("corridor ouest", "CORRIDOR EST")
    assert rooms(result) == ["CORRIDOR OUEST", "CORRIDOR CENTRAL", "CORRIDOR EST"]
    assert result.best.total_weight == 40.0
    assert result.paths[1].total_weight == 48.0


def test_run_2_a_hazard_on_the_central_corridor_takes_the_glass_corridor_without_warning() -> None:
    result = plan_named("CORRIDOR OUEST", "CORRIDOR EST", hazards=("CORRIDOR CENTRAL",))
    assert rooms(result) == ["CORRIDOR OUEST", "CORRIDOR VITRE", "CORRIDOR EST"]
    assert result.best.total_weight == 48.0
    assert not result.best.warning.active


def test_the_archives_behind_a_hazardous_office_are_reached_with_a_warning() -> None:
    result = plan_named("CORRIDOR OUEST", "ARCHIVES 105", hazards=("BUREAU 104",))
    assert rooms(result)[-2:] == ["BUREAU 104", "ARCHIVES 105"]
    assert result.best.warning.active
    assert result.best.warning.rooms == ("BUREAU 104",)


def test_the_laboratory_is_entered_by_pushing_from_the_central_corridor() -> None:
    there = plan_named("CORRIDOR CENTRAL", "LABORATOIRE 102").best
    back = plan_named("LABORATOIRE 102", "CORRIDOR CENTRAL").best
    assert [(e.name, e.push) for e in there.hyperedges] == [("D-102a", True)]
    assert [(e.name, e.push) for e in back.hyperedges] == [("D-102a", False)]
