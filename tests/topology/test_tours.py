"""Scan rounds (``topology.tours``) against brute force over every order, on the sample building and
on random hypergraphs; the heuristic against Held–Karp and its own local optimality.

Brute force here weighs each order from ``plan`` itself (one plan per pair of rooms), never from
``tours.leg_costs``, so the leg costs are checked too.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import box

from birs_core.bim.model import Building, SpaceStatus
from birs_core.topology.build import build_hypergraph
from birs_core.topology.errors import NoPathError, TopologyError, UnknownNodeError
from birs_core.topology.hypergraph import Hypergraph
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.tours import (
    EXACT_LIMIT,
    Tour,
    TourConfig,
    TourError,
    held_karp,
    heuristic_order,
    iterated_local_search,
    leg_costs,
    local_search,
    nearest_neighbour,
    order_text,
    order_weight,
    plan_tour,
    tour_to_json,
    with_end,
)
from birs_core.topology.weights import Weights, WeightsConfig, compute_weights
from tests.topology.conftest import NOW, RandomGraph, gid, hypergraphs, make_building, make_door, make_space

HEURISTIC_GAP = 0.02
"""The heuristic's stated worst gap to the optimum on buildings (docs/planner.md, "Scan rounds")."""
RANDOM_MEAN_GAP, RANDOM_WORST_GAP = 0.01, 0.10
"""Its stated mean and worst gaps on random asymmetric costs, harder than buildings' (same doc)."""

ONE = PlannerConfig(alternatives=1)


def weigh(building: Building, hazards: Sequence[str] = ()) -> tuple[Hypergraph, Weights]:
    status = dict(building.site_status)
    for space in building.spaces:
        if space.display_name in hazards:
            status[space.global_id] = SpaceStatus(hazard=True, hazard_description="chantier")
    graph = build_hypergraph(building, status)
    return graph, compute_weights(graph, WeightsConfig(), NOW)


def pair_weight(graph: Hypergraph, weights: Weights, a: int, b: int) -> float:
    """W(a → b) from the planner; inf when there is no path."""
    try:
        return plan(graph, weights, graph.nodes[a].global_id, graph.nodes[b].global_id, ONE).best.total_weight
    except NoPathError:
        return math.inf


def brute_force(
    graph: Hypergraph, weights: Weights, start: int, rooms: Sequence[int], back: bool
) -> tuple[float, set[int]]:
    """(least round weight over every order of the reachable rooms, the rooms left out)."""
    w = {
        (a, b): pair_weight(graph, weights, a, b) for a in (start, *rooms) for b in (start, *rooms) if a != b
    }
    out = {r for r in rooms if math.isinf(w[start, r]) or (back and math.isinf(w[r, start]))}
    kept = [r for r in rooms if r not in out]
    best = math.inf
    if not kept:
        return best, out
    for order in itertools.permutations(kept):
        stops = [start, *order, *([start] if back else [])]
        total = float(weights.node[start])
        for a, b in itertools.pairwise(stops):
            total += w[a, b] - float(weights.node[a])
        best = min(best, total)
    return best, out


def check_chain(graph: Hypergraph, weights: Weights, tour: Tour, back: bool) -> None:
    """The legs lead from the start through the order (and back), and add up to the total."""
    stops = [tour.start, *tour.order, *([tour.start] if back else [])]
    assert len(tour.legs) == len(stops) - 1
    total = float(weights.node[graph.index[tour.start.global_id]])
    for leg, a, b in zip(tour.legs, stops[:-1], stops[1:], strict=True):
        assert leg.best.rooms[0] == a and leg.best.rooms[-1] == b
        assert leg.alternatives == ()
        total += leg.best.total_weight - float(weights.node[graph.index[a.global_id]])
    assert tour.total_weight == pytest.approx(total)


# -- exact: the order equals brute force -------------------------------------------------------------


@pytest.mark.parametrize("back", [False, True])
@pytest.mark.parametrize("seed", range(8))
def test_the_round_on_the_sample_building_weighs_what_the_best_of_every_order_weighs(
    sample: Building, seed: int, back: bool
) -> None:
    rng = np.random.default_rng(seed)
    hazards = [sample.spaces[int(i)].display_name for i in rng.choice(len(sample.spaces), 1)]
    graph, weights = weigh(sample, hazards)
    chosen = [int(i) for i in rng.choice(graph.n_nodes, size=int(rng.integers(2, 7)), replace=False)]
    start, rooms = chosen[0], chosen[1:]
    config = TourConfig(return_to_start=back)
    tour = plan_tour(
        graph, weights, graph.nodes[start].global_id, [graph.nodes[r].global_id for r in rooms], config
    )
    best, out = brute_force(graph, weights, start, rooms, back)
    assert out == set()
    assert tour.method == "exact"
    assert tour.total_weight == best
    assert sorted(graph.index[r.global_id] for r in tour.order) == sorted(rooms)
    check_chain(graph, weights, tour, back)


@settings(max_examples=120, deadline=None)
@given(hypergraphs(max_nodes=8, max_arcs=20, max_tails=2, max_heads=2), st.data(), st.booleans())
def test_the_round_on_a_random_hypergraph_weighs_what_brute_force_finds(
    case: RandomGraph, data: st.DataObject, back: bool
) -> None:
    graph, node_weight, arc_weight = case
    terms = np.zeros((graph.n_nodes, 4))
    terms[:, 0] = node_weight
    weights = Weights(WeightsConfig(), terms, node_weight, arc_weight)
    chosen = data.draw(st.lists(st.integers(0, graph.n_nodes - 1), min_size=2, max_size=6, unique=True))
    start, rooms = chosen[0], chosen[1:]
    ids = [graph.nodes[r].global_id for r in rooms]
    best, out = brute_force(graph, weights, start, rooms, back)
    config = TourConfig(return_to_start=back)
    if len(out) == len(rooms) or math.isinf(best):
        with pytest.raises(TourError):
            plan_tour(graph, weights, graph.nodes[start].global_id, ids, config)
        return
    tour = plan_tour(graph, weights, graph.nodes[start].global_id, ids, config)
    assert tour.total_weight == pytest.approx(best)
    assert {graph.index[r.global_id] for r in tour.unreachable} == out
    check_chain(graph, weights, tour, back)


def test_held_karp_equals_brute_force_on_random_asymmetric_costs() -> None:
    rng = np.random.default_rng(3)
    for k in range(1, 8):
        cost = with_end(quasi_metric(rng, k + 1), False)
        order, best = held_karp(cost)
        brute = min(order_weight(cost, [0, *p, k + 1]) for p in itertools.permutations(range(1, k + 1)))
        assert best == brute
        assert order_weight(cost, [0, *order.tolist(), k + 1]) == best


def test_held_karp_reports_no_order_when_a_room_cannot_be_left() -> None:
    cost = np.array([[0, 1, 1, 0], [np.inf, 0, np.inf, 0], [np.inf, np.inf, 0, 0], [0, 0, 0, 0]], dtype=float)
    order, best = held_karp(cost)  # rooms 1 and 2 lead nowhere but to the end: only one can be last
    assert math.isinf(best)
    assert order.tolist() == [-1, -1]


def test_held_karp_refuses_more_rooms_than_its_limit() -> None:
    with pytest.raises(ValueError, match="rooms"):
        held_karp(np.zeros((EXACT_LIMIT + 3, EXACT_LIMIT + 3)))


def test_leg_costs_are_the_planner_weights_less_the_start_room(sample: Building) -> None:
    graph, weights = weigh(sample)
    nodes = [0, 4, 7, 9]
    cost = leg_costs(graph, weights, nodes)
    for i, a in enumerate(nodes):
        for j, b in enumerate(nodes):
            expected = 0.0 if a == b else pair_weight(graph, weights, a, b) - float(weights.node[a])
            assert cost[i, j] == expected


# -- the heuristic -----------------------------------------------------------------------------------


def quasi_metric(rng: np.random.Generator, n: int) -> np.ndarray:
    """Random asymmetric integer costs closed under shortest paths, as leg costs are."""
    cost = rng.integers(1, 60, (n, n)).astype(float)
    np.fill_diagonal(cost, 0.0)
    for m in range(n):  # Floyd–Warshall, one row of relaxations at a time
        cost = np.minimum(cost, cost[:, m : m + 1] + cost[m : m + 1, :])
    return cost


def improving_moves(cost: np.ndarray, path: list[int]) -> list[str]:
    """Every 2-opt and Or-opt move (ends fixed) that makes ``path`` lighter, by enumeration."""
    base = order_weight(cost, path)
    last = len(path) - 1
    found = []
    for i in range(1, last):
        for j in range(i + 1, last):
            moved = path[:i] + path[i : j + 1][::-1] + path[j + 1 :]
            if order_weight(cost, moved) < base - 1e-9:
                found.append(f"reverse {i}..{j}")
    for length in (1, 2, 3):
        for i in range(1, last - length + 1):
            segment = path[i : i + length]
            rest = path[:i] + path[i + length :]
            for j in range(1, len(rest)):
                moved = rest[:j] + segment + rest[j:]
                if order_weight(cost, moved) < base - 1e-9:
                    found.append(f"move {i}+{length} to {j}")
    return found


@pytest.mark.parametrize("seed", range(6))
def test_the_local_search_ends_where_no_2_opt_or_or_opt_move_helps(seed: int) -> None:
    rng = np.random.default_rng(seed)
    cost = with_end(quasi_metric(rng, 14), False)
    start = nearest_neighbour(cost)
    path = local_search(cost, start).tolist()
    assert sorted(path) == list(range(15))
    assert path[0] == 0 and path[-1] == 14
    assert improving_moves(cost, path) == []
    assert order_weight(cost, path) <= order_weight(cost, start.tolist())
    _, heuristic = heuristic_order(cost, 20, np.random.default_rng(seed))
    best = iterated_local_search(cost, start, 20, np.random.default_rng(seed)).tolist()
    assert improving_moves(cost, best) == []
    assert order_weight(cost, best) == heuristic <= order_weight(cost, path)


@pytest.mark.parametrize(("k", "back"), [(10, False), (12, False), (14, False), (12, True)])
def test_the_heuristic_stays_within_its_stated_gap_of_held_karp(k: int, back: bool) -> None:
    gaps = []
    for seed in range(50):
        rng = np.random.default_rng(100 * k + seed)
        cost = with_end(quasi_metric(rng, k + 1), back)
        _, exact = held_karp(cost)
        order, heuristic = heuristic_order(cost, TourConfig().kicks, np.random.default_rng(0))
        assert sorted(order.tolist()) == list(range(1, k + 1))
        assert heuristic == order_weight(cost, [0, *order.tolist(), k + 1])
        assert exact <= heuristic <= order_weight(cost, nearest_neighbour(cost).tolist())
        gaps.append(heuristic / exact - 1.0)
    assert np.mean(gaps) <= RANDOM_MEAN_GAP
    assert max(gaps) <= RANDOM_WORST_GAP


def test_iterated_local_search_is_reproducible_with_one_seed() -> None:
    cost = with_end(quasi_metric(np.random.default_rng(9), 25), False)
    start = nearest_neighbour(cost)
    first = iterated_local_search(cost, start, 50, np.random.default_rng(4))
    again = iterated_local_search(cost, start, 50, np.random.default_rng(4))
    assert first.tolist() == again.tolist()
    assert order_weight(cost, first.tolist()) <= order_weight(cost, local_search(cost, start).tolist())


def test_a_round_beyond_the_exact_limit_is_ordered_by_the_heuristic_close_to_the_optimum(
    sample: Building,
) -> None:
    graph, weights = weigh(sample)
    ids = [n.global_id for n in graph.nodes]
    exact = plan_tour(graph, weights, ids[0], ids[1:])
    heuristic = plan_tour(graph, weights, ids[0], ids[1:], TourConfig(exact_max_rooms=0))
    assert exact.method == "exact" and heuristic.method == "heuristic"
    assert exact.total_weight <= heuristic.total_weight <= exact.total_weight * (1 + HEURISTIC_GAP)
    check_chain(graph, weights, heuristic, back=False)


# -- warnings, rooms left out, refusals ---------------------------------------------------------------


def test_a_hazard_on_a_leg_is_carried_with_its_leg_number(sample: Building) -> None:
    graph, weights = weigh(sample, hazards=["BUREAU 104"])
    by_name = {n.display_name: n.global_id for n in graph.nodes}
    tour = plan_tour(
        graph, weights, by_name["CORRIDOR OUEST"], [by_name["BUREAU 101"], by_name["ARCHIVES 105"]]
    )
    into_archives = next(
        i for i, leg in enumerate(tour.legs) if leg.best.rooms[-1].display_name == "ARCHIVES 105"
    )
    assert tour.legs[into_archives].best.warning.active
    assert "BUREAU 104" in tour.legs[into_archives].best.warning.rooms
    assert tour.warning.active
    assert f"leg {into_archives + 1} (" in tour.warning.message
    assert "BUREAU 104" in tour.warning.rooms
    other = tour.legs[1 - into_archives]
    assert not other.best.warning.active


def test_a_round_without_hazards_has_no_warning(sample: Building) -> None:
    graph, weights = weigh(sample)
    by_name = {n.display_name: n.global_id for n in graph.nodes}
    tour = plan_tour(graph, weights, by_name["CORRIDOR OUEST"], [by_name["SALLE 103"], by_name["BUREAU 101"]])
    assert not tour.warning.active
    assert tour.warning.message == "" and tour.unreachable == ()


def island_building() -> Building:
    """Two rooms joined by a door, and a third with no door at all."""
    a = make_space("A", "SALLE A", box(0, 0, 4, 4))
    b = make_space("B", "SALLE B", box(4, 0, 8, 4))
    c = make_space("C", "ILOT C", box(20, 0, 24, 4))
    return make_building([a, b, c], [make_door("D-AB", (4.0, 2.0), ("A", "B"), "B")])


def test_a_room_the_start_does_not_reach_is_left_out_and_named() -> None:
    graph, weights = weigh(island_building())
    tour = plan_tour(graph, weights, gid("A"), [gid("C"), gid("B")])
    assert [r.display_name for r in tour.order] == ["SALLE B"]
    assert [r.display_name for r in tour.unreachable] == ["ILOT C"]
    assert tour.warning.active
    assert "ILOT C" in tour.warning.message and "left out" in tour.warning.message
    assert tour_to_json(tour)["unreachable"] == ["ILOT C"]


def test_a_round_whose_rooms_are_all_cut_off_is_refused() -> None:
    graph, weights = weigh(island_building())
    with pytest.raises(TourError, match="ILOT C"):
        plan_tour(graph, weights, gid("A"), [gid("C")])


def test_a_round_of_no_rooms_is_refused() -> None:
    graph, weights = weigh(island_building())
    with pytest.raises(TourError, match="no rooms to visit"):
        plan_tour(graph, weights, gid("A"), [])


@pytest.mark.parametrize("rooms", [["GID-A"], ["GID-A", "GID-A"]])
def test_a_round_of_the_start_alone_scans_it_where_the_robot_stands(rooms: list[str]) -> None:
    graph, weights = weigh(island_building())
    tour = plan_tour(graph, weights, gid("A"), rooms)
    assert tour.here and [r.global_id for r in tour.order] == [gid("A")]
    assert [[r.global_id for r in leg.best.rooms] for leg in tour.legs] == [[gid("A")]]  # to its own centre
    assert tour.total_weight == float(weights.node[graph.index[gid("A")]])
    assert order_text(tour) == "SALLE A (here)"


def test_the_start_asked_for_is_the_rounds_first_room_and_weighs_nothing_more(sample: Building) -> None:
    """Issue 26: the room the robot is taken to stand in is scanned first, not dropped from the round."""
    graph, weights = weigh(sample)
    by_name = {n.display_name: n.global_id for n in graph.nodes}
    start, rooms = by_name["SALLE 103"], [by_name["BUREAU 101"], by_name["SALLE 103"], by_name["BUREAU 104"]]
    without = plan_tour(graph, weights, start, [rooms[0], rooms[2]])
    tour = plan_tour(graph, weights, start, rooms)
    assert tour.here and not without.here
    assert tour.order == (graph.nodes[graph.index[start]], *without.order)
    assert [r.global_id for r in tour.legs[0].best.rooms] == [start]
    assert [leg.best.rooms for leg in tour.legs[1:]] == [leg.best.rooms for leg in without.legs]
    assert tour.total_weight == without.total_weight
    assert order_text(tour).startswith("SALLE 103 (here) → ")
    assert tour_to_json(tour)["here"] is True and tour_to_json(without)["here"] is False


def test_a_round_of_more_rooms_than_the_limit_is_refused(sample: Building) -> None:
    graph, weights = weigh(sample)
    ids = [n.global_id for n in graph.nodes]
    with pytest.raises(TourError, match="at most 3 rooms, 10 were asked for"):
        plan_tour(graph, weights, ids[0], ids[1:], TourConfig(max_rooms=3))


def test_repeated_rooms_are_visited_once() -> None:
    graph, weights = weigh(island_building())
    tour = plan_tour(graph, weights, gid("A"), [gid("B"), gid("B"), gid("A"), gid("A")])
    assert [r.global_id for r in tour.order] == [gid("A"), gid("B")]  # the start first, scanned where it is
    assert len(tour.legs) == 2


def test_an_unknown_global_id_is_refused() -> None:
    graph, weights = weigh(island_building())
    with pytest.raises(UnknownNodeError, match="NOPE"):
        plan_tour(graph, weights, gid("A"), ["NOPE"])


@pytest.mark.parametrize("bad", [-1, EXACT_LIMIT + 1, 2.5, True, "12"])
def test_the_tour_config_refuses_a_bad_exact_limit(bad: object) -> None:
    with pytest.raises(TopologyError, match="exact_max_rooms"):
        TourConfig(exact_max_rooms=bad)  # type: ignore[arg-type]


@pytest.mark.parametrize(("name", "bad"), [("kicks", -1), ("max_rooms", 0), ("max_rooms", 1.0)])
def test_the_tour_config_refuses_bad_kicks_and_room_limits(name: str, bad: object) -> None:
    with pytest.raises(TopologyError, match=name):
        TourConfig(**{name: bad})  # type: ignore[arg-type]


def test_the_round_json_has_the_order_legs_total_and_warning(sample: Building) -> None:
    graph, weights = weigh(sample)
    by_name = {n.display_name: n.global_id for n in graph.nodes}
    tour = plan_tour(
        graph, weights, by_name["CORRIDOR OUEST"], [by_name["SALLE 103"], by_name["ATELIER 107"]]
    )
    document = tour_to_json(tour)
    assert document["order"] == [r.display_name for r in tour.order]
    assert document["order_ids"] == [r.global_id for r in tour.order]
    assert document["total_weight"] == tour.total_weight
    assert [leg["rooms"][-1] for leg in document["legs"]] == document["order"]
    assert document["warning"] == {"active": False, "message": "", "rooms": []}
    assert document["method"] == "exact"
