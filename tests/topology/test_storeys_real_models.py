"""Issue 12, "Done when": on every shared model the planner never returns a route across floors
without a vertical connection. A fixed sample of room pairs per model, on one storey and across
storeys; every step between floors must be a lift or ramp and be listed as a storey change, and
a refusal across storeys must say why (only stairs, or no lift or ramp)."""

from __future__ import annotations

import datetime as dt
import itertools

import numpy as np
import pytest

from birs_core.bim.doors import FLOOR_TOLERANCE
from birs_core.bim.model import OUTSIDE, UNKNOWN
from birs_core.cli import main
from birs_core.topology.build import build_hypergraph
from birs_core.topology.errors import NoPathError
from birs_core.topology.hypergraph import HyperEdgeKind
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.conftest import SHARED_MODELS, shared_building, shared_model

NOW = dt.date(2026, 12, 13)
PAIRS_PER_KIND = 25  # room pairs sampled on one storey, and as many across storeys


def sample_pairs(ids: list[str], storey: dict[str, str | None], seed: int) -> list[tuple[str, str]]:
    """Up to PAIRS_PER_KIND ordered pairs on one storey and as many across storeys, fixed by ``seed``."""
    pairs = list(itertools.permutations(ids, 2))
    rng = np.random.default_rng(seed)
    chosen: list[tuple[str, str]] = []
    for same in (True, False):
        kind = [p for p in pairs if (storey[p[0]] == storey[p[1]]) == same]
        picks = rng.permutation(len(kind))[:PAIRS_PER_KIND]
        chosen += [kind[int(i)] for i in picks]
    return chosen


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_no_route_changes_floor_without_a_lift_or_ramp(name: str) -> None:
    building = shared_building(name)
    floors = {s.global_id: s.floor_z for s in building.spaces}
    graph = build_hypergraph(building)
    weights = compute_weights(graph, WeightsConfig(), NOW)
    storey = {n.global_id: n.storey for n in graph.nodes}
    planned = refused = 0
    for start, goal in sample_pairs(sorted(graph.index), storey, seed=12):
        try:
            best = plan(graph, weights, start, goal, PlannerConfig(alternatives=1)).best
        except NoPathError as exc:
            if storey[start] != storey[goal]:
                assert "only stairs join" in str(exc) or "no lift or ramp joins" in str(exc), str(exc)
            refused += 1
            continue
        planned += 1
        vertical_steps = []
        for step, (edge, here, there) in enumerate(
            zip(best.hyperedges, best.rooms[:-1], best.rooms[1:], strict=True)
        ):
            if abs(floors[here.global_id] - floors[there.global_id]) > FLOOR_TOLERANCE:
                assert edge.kind is HyperEdgeKind.VERTICAL, (
                    f"{name}: {here.display_name} → {there.display_name}"
                )
            if edge.kind is HyperEdgeKind.VERTICAL:
                vertical_steps.append(step)
        assert [c.step for c in best.storey_changes] == vertical_steps
    assert planned + refused > 0 or len(graph.index) < 2  # AC22-Space-CurtainWall-01 has one space


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_every_door_and_passage_joins_spaces_on_its_own_floor(name: str) -> None:
    building = shared_building(name)
    floors = {s.global_id: s.floor_z for s in building.spaces}
    shafts = {v.shaft for v in building.verticals if v.shaft is not None}
    for door in building.doors:
        assert door.floor_z is not None
        for side in door.connects:
            if side not in (OUTSIDE, UNKNOWN) and side not in shafts:
                assert abs(floors[side] - door.floor_z) <= FLOOR_TOLERANCE, f"{name}: door {door.global_id}"
    for passage in building.passages:
        a, b = passage.spaces
        assert abs(floors[a] - floors[b]) <= FLOOR_TOLERANCE, f"{name}: passage {passage.spaces}"


@pytest.mark.parametrize("top", [False, True])
def test_birs_plan_refuses_the_institute_basement_to_upper_floors_naming_the_stairs(
    top: bool, capsys: pytest.CaptureFixture[str]
) -> None:
    """The institute has stairs and no lift: from the basement the robot reaches no other floor."""
    building = shared_building("AC20-Institute-Var-2.ifc")
    stairs = next(v for v in building.verticals if v.kind == "stairs")
    start = building.space(stairs.spaces[0])
    goal = building.space(stairs.spaces[1])
    if top:
        goal = max(
            (s for s in building.spaces if s.storey == building.storeys[-1].global_id),
            key=lambda s: s.area_m2,
        )
    names = {s.global_id: s.name for s in building.storeys}
    path = str(shared_model("AC20-Institute-Var-2.ifc"))
    assert main(["plan", path, "--from", start.global_id, "--to", goal.global_id]) == 2
    err = capsys.readouterr().err
    expected = f"only stairs join {names[start.storey or '']} and {names[building.space(stairs.spaces[1]).storey or '']}"
    assert f"{expected}; a wheeled robot cannot take them" in err and err.count("\n") == 1
