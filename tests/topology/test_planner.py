"""The planner on the in-memory sample building and small hand-made buildings."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from shapely.geometry import box

from birs_core.bim.model import Building, SpaceStatus
from birs_core.topology.build import build_hypergraph
from birs_core.topology.errors import NoPathError, TopologyError, UnknownNodeError
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.topology.conftest import NOW, gid, make_building, make_door, make_space, names, plan_rooms


def test_paper_run_1_takes_the_short_central_route(sample: Building) -> None:
    result = plan_rooms(sample, "CORRIDOR OUEST", "CORRIDOR EST")
    best = result.best
    assert names(result) == ["CORRIDOR OUEST", "CORRIDOR CENTRAL", "CORRIDOR EST"]
    assert best.total_weight == 40.0
    assert best.breakdown.as_dict() == {"w_m": 12.0, "w_a": 28.0, "w_s": 0.0, "w_h": 0.0, "w_d": 0.0}
    assert [e.kind for e in best.hyperedges] == ["passage", "passage"]
    assert not best.warning.active


def test_paper_run_1_offers_the_curtain_wall_corridor_as_path_2(sample: Building) -> None:
    result = plan_rooms(sample, "CORRIDOR OUEST", "CORRIDOR EST")
    assert names(result, 1) == ["CORRIDOR OUEST", "CORRIDOR VITRE", "CORRIDOR EST"]
    assert result.paths[1].total_weight == 48.0
    assert result.paths[1].breakdown.w_m == 4 + 12 + 4


def test_paper_run_2_a_hazard_on_the_central_corridor_sends_the_robot_along_the_curtain_wall(
    sample: Building,
) -> None:
    result = plan_rooms(sample, "CORRIDOR OUEST", "CORRIDOR EST", hazards=["CORRIDOR CENTRAL"])
    assert names(result) == ["CORRIDOR OUEST", "CORRIDOR VITRE", "CORRIDOR EST"]
    assert result.best.total_weight == 48.0
    assert not result.best.warning.active
    hazardous = result.paths[1]
    assert "CORRIDOR CENTRAL" in [r.display_name for r in hazardous.rooms]
    assert hazardous.warning.active
    assert hazardous.warning.rooms == ("CORRIDOR CENTRAL",)


def test_the_only_access_being_hazardous_still_gives_a_path_with_a_warning(sample: Building) -> None:
    result = plan_rooms(sample, "CORRIDOR OUEST", "ARCHIVES 105", hazards=["BUREAU 104"])
    best = result.best
    assert names(result) == ["CORRIDOR OUEST", "CORRIDOR CENTRAL", "BUREAU 104", "ARCHIVES 105"]
    # 12 + 12 + (4 + 2 + 500) + (4 + 2), pushing D-104 and D-105: 2 + 2
    assert best.total_weight == 540.0
    assert best.breakdown.w_h == 500.0
    assert best.breakdown.w_d == 4.0
    assert best.warning.active
    assert best.warning.rooms == ("BUREAU 104",)
    assert "BUREAU 104" in best.warning.message
    assert all(p.warning.active for p in result.paths)


def test_the_laboratory_doors_are_both_pushed_one_way_and_both_pulled_the_other(sample: Building) -> None:
    there = plan_rooms(sample, "CORRIDOR CENTRAL", "LABORATOIRE 102").best
    on = plan_rooms(sample, "LABORATOIRE 102", "CORRIDOR VITRE").best
    back = plan_rooms(sample, "CORRIDOR VITRE", "LABORATOIRE 102").best
    assert [(e.name, e.push) for e in there.hyperedges] == [("D-102a", True)]
    assert [(e.name, e.push) for e in on.hyperedges] == [("D-102b", True)]
    assert [(e.name, e.push) for e in back.hyperedges] == [("D-102b", False)]
    assert on.total_weight == (4 + 8) + 2 + (12 + 8)
    assert back.total_weight == (12 + 8) + 6 + (4 + 8)


def _room_with_two_doors() -> Building:
    """A hall and a room joined by two doors, D-in swinging into the room, D-out into the hall."""
    hall = make_space("H", "HALL", box(0, 0, 10, 3))
    room = make_space("R", "ROOM", box(0, 3, 10, 8))
    doors = [
        make_door("D-in", (2.0, 3.0), ("H", "R"), "R"),
        make_door("D-out", (8.0, 3.0), ("H", "R"), "H"),
    ]
    return make_building([hall, room], doors)


def test_a_room_with_a_door_opening_each_way_is_entered_by_one_and_left_by_the_other() -> None:
    building = _room_with_two_doors()
    entering = plan_rooms(building, "HALL", "ROOM").best
    leaving = plan_rooms(building, "ROOM", "HALL").best
    assert [(e.name, e.push) for e in entering.hyperedges] == [("D-in", True)]
    assert [(e.name, e.push) for e in leaving.hyperedges] == [("D-out", True)]
    assert entering.waypoints[1] == (2.0, 3.0)
    assert leaving.waypoints[1] == (8.0, 3.0)


def test_parallel_doors_give_one_room_sequence_among_the_alternatives() -> None:
    result = plan_rooms(_room_with_two_doors(), "HALL", "ROOM", alternatives=3)
    assert len(result.paths) == 1


def test_door_direction_picks_different_rooms_out_and_back() -> None:
    """S → T through X pushes twice; T → S through Y pushes twice; the other ways pull twice."""
    spaces = [
        make_space("S", "S", box(0, 0, 4, 4)),
        make_space("X", "X", box(4, 4, 8, 8)),
        make_space("Y", "Y", box(4, -4, 8, 0)),
        make_space("T", "T", box(8, 0, 12, 4)),
    ]
    doors = [
        make_door("SX", (4, 4), ("S", "X"), "X"),
        make_door("XT", (8, 4), ("X", "T"), "T"),
        make_door("SY", (4, 0), ("S", "Y"), "S"),
        make_door("YT", (8, 0), ("Y", "T"), "Y"),
    ]
    building = make_building(spaces, doors)
    out = plan_rooms(building, "S", "T")
    back = plan_rooms(building, "T", "S")
    assert names(out) == ["S", "X", "T"]
    assert names(back) == ["T", "Y", "S"]
    assert out.best.breakdown.w_d == back.best.breakdown.w_d == 4.0
    assert out.paths[1].breakdown.w_d == 12.0  # S → Y → T pulls both


def test_a_door_without_a_swing_side_costs_the_neutral_weight() -> None:
    spaces = [make_space("A", "A", box(0, 0, 4, 4)), make_space("B", "B", box(4, 0, 8, 4))]
    building = make_building(spaces, [make_door("D", (4, 2), ("A", "B"), None)])
    config = WeightsConfig(hyperedge_neutral=3.5)
    best = plan_rooms(building, "A", "B", config=config).best
    assert best.hyperedges[0].push is None
    assert best.breakdown.w_d == 3.5


def test_waypoints_interleave_room_and_hyperedge_centres(sample: Building) -> None:
    best = plan_rooms(sample, "BUREAU 101", "ARCHIVES 105").best
    assert len(best.waypoints) == 2 * len(best.rooms) - 1
    assert best.waypoints[0::2] == tuple(r.center for r in best.rooms)
    assert best.waypoints[1::2] == tuple(e.center for e in best.hyperedges)
    assert [e.name for e in best.hyperedges] == ["D-101", "D-104", "D-105"]


def test_the_breakdown_sums_to_the_total_and_scans_make_rooms_dearer(sample: Building) -> None:
    result = plan_rooms(sample, "CORRIDOR OUEST", "SALLE DE REUNION 106")
    best = result.best
    assert sum(best.breakdown.as_dict().values()) == pytest.approx(best.total_weight)
    assert best.breakdown.w_s == 6.0  # scanned 2026-12-01, 12 days before NOW


def test_a_heavy_path_without_hazard_warns_and_names_the_heaviest_rooms(sample: Building) -> None:
    config = WeightsConfig(warning_max_path_weight=39.0)
    result = plan_rooms(sample, "CORRIDOR OUEST", "CORRIDOR EST", config=config)
    warning = result.best.warning
    assert warning.active
    assert "the route costs 40, more than the warning limit 39" in warning.message
    assert warning.rooms[0] == "CORRIDOR EST"  # 4 + 12, the heaviest room
    assert set(warning.rooms) <= {"CORRIDOR OUEST", "CORRIDOR CENTRAL", "CORRIDOR EST"}


def test_a_path_exactly_at_the_threshold_does_not_warn(sample: Building) -> None:
    config = WeightsConfig(warning_max_path_weight=40.0)
    assert not plan_rooms(sample, "CORRIDOR OUEST", "CORRIDOR EST", config=config).best.warning.active


def test_start_and_goal_in_one_room_is_a_path_of_one_room(sample: Building) -> None:
    result = plan_rooms(sample, "BUREAU 104", "BUREAU 104")
    assert names(result) == ["BUREAU 104"]
    assert result.best.total_weight == 4 + 2
    assert result.best.waypoints == (result.best.rooms[0].center,)
    assert len(result.paths) == 1


def test_alternatives_are_distinct_ordered_and_as_many_as_asked(sample: Building) -> None:
    result = plan_rooms(sample, "BUREAU 101", "CORRIDOR EST", alternatives=4)
    assert len(result.paths) == 4
    sequences = [tuple(r.global_id for r in p.rooms) for p in result.paths]
    assert len(set(sequences)) == 4
    weights = [p.total_weight for p in result.paths]
    assert weights == sorted(weights)
    assert result.alternatives == result.paths[1:]


def test_fewer_paths_come_back_when_the_building_has_fewer(sample: Building) -> None:
    """BUREAU 101 and SALLE 103 each open only onto the central corridor."""
    result = plan_rooms(sample, "BUREAU 101", "SALLE 103", alternatives=5)
    assert names(result) == ["BUREAU 101", "CORRIDOR CENTRAL", "SALLE 103"]
    assert len(result.paths) == 1


def test_an_unreachable_destination_names_the_disconnected_part() -> None:
    spaces = [
        make_space("A", "HALL A", box(0, 0, 4, 4)),
        make_space("B", "ROOM B", box(4, 0, 8, 4)),
        make_space("C", "ISLAND C", box(20, 0, 24, 4)),
        make_space("D", "ISLAND D", box(24, 0, 28, 4)),
    ]
    doors = [make_door("AB", (4, 2), ("A", "B"), "B"), make_door("CD", (24, 2), ("C", "D"), "D")]
    building = make_building(spaces, doors)
    with pytest.raises(NoPathError) as caught:
        plan_rooms(building, "HALL A", "ISLAND D")
    assert caught.value.disconnected == ("ISLAND C", "ISLAND D")
    assert "ISLAND C" in str(caught.value)
    assert "HALL A" in str(caught.value)
    assert caught.value.goal == gid("D")


def test_an_unknown_global_id_is_refused(sample: Building) -> None:
    graph = build_hypergraph(sample)
    weights = compute_weights(graph, WeightsConfig(), NOW)
    with pytest.raises(UnknownNodeError, match="NOPE"):
        plan(graph, weights, gid("C01"), "NOPE")


@pytest.mark.parametrize("value", [0, -1, True])
def test_planner_config_refuses_non_positive_counts(value: int) -> None:
    with pytest.raises(TopologyError, match="alternatives"):
        PlannerConfig(alternatives=value)


def test_a_hazard_from_the_site_status_of_the_building_is_used(sample: Building) -> None:
    status = (*sample.site_status, (gid("C02"), SpaceStatus(hazard=True)))
    building = dataclasses.replace(sample, site_status=status)
    graph = build_hypergraph(building)
    weights = compute_weights(graph, WeightsConfig(), NOW)
    result = plan(graph, weights, gid("C01"), gid("C04"))
    assert [r.display_name for r in result.best.rooms][1] == "CORRIDOR VITRE"
    assert np.count_nonzero(weights.node_terms[:, 3]) == 1


def test_a_b_arc_path_lists_its_tails_first_and_its_breakdown_sums_to_the_sbt_weight() -> None:
    """C is entered by the B-arc {A, B} → C: the plan lists A, B, C and W(C) counts both tails."""
    from birs_core.topology.hypergraph import make_hypergraph
    from tests.topology.conftest import arc, node

    graph = make_hypergraph([node(0), node(1), node(2)], [arc((0,), (1,)), arc((0, 1), (2,))])
    weights = compute_weights(graph, WeightsConfig(), NOW)  # every node: 4 + 2, every arc neutral 4
    result = plan(graph, weights, "N0", "N2")
    best = result.best
    assert [r.global_id for r in best.rooms] == ["N0", "N1", "N2"]
    # W(N1) = 6 + 4 + 6 = 16; W(N2) = 4 + 6 + W(N0) + W(N1) = 32
    assert best.total_weight == 32.0
    assert best.breakdown.as_dict() == {"w_m": 16.0, "w_a": 8.0, "w_s": 0.0, "w_h": 0.0, "w_d": 8.0}
