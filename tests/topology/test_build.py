"""Building → hypergraph: nodes, door directions, passages, verticals, site status."""

from __future__ import annotations

import dataclasses
import datetime as dt

from shapely.geometry import box

from birs_core.bim.model import OUTSIDE, Building, SpaceStatus, VerticalConnection
from birs_core.topology.build import build_hypergraph
from birs_core.topology.hypergraph import HyperEdgeKind
from tests.topology.conftest import STOREY, gid, make_building, make_door, make_space


def test_every_space_becomes_a_node_with_its_attributes(sample: Building) -> None:
    graph = build_hypergraph(sample)
    assert [v.global_id for v in graph.nodes] == [s.global_id for s in sample.spaces]
    vitre = graph.nodes[graph.index[gid("C03")]]
    assert vitre.display_name == "CORRIDOR VITRE"
    assert vitre.has_glass
    assert {w.name for w in vitre.walls} == {"Mur-rideau nord", "Cloison"}
    assert [v.display_name for v in graph.nodes if v.has_glass] == ["CORRIDOR VITRE"]
    reunion = graph.nodes[graph.index[gid("106")]]
    assert reunion.last_scan_date == dt.date(2026, 12, 1)  # from the IFC site status
    assert reunion.area_m2 == sample.space(gid("106")).area_m2


def test_each_interior_door_gives_a_push_arc_and_a_pull_arc(sample: Building) -> None:
    graph = build_hypergraph(sample)
    arcs = {(e.name, graph.nodes[e.tails[0]].name, graph.nodes[e.heads[0]].name): e.push for e in graph.edges}
    assert arcs[("D-102a", "C02", "102")] is True
    assert arcs[("D-102a", "102", "C02")] is False
    assert arcs[("D-103", "103", "C02")] is True  # D-103 swings into the corridor
    assert arcs[("D-103", "C02", "103")] is False


def test_exterior_doors_give_no_arc(sample: Building) -> None:
    graph = build_hypergraph(sample)
    assert "D-ENTREE" not in {e.name for e in graph.edges}
    kinds = [e.kind for e in graph.edges]
    assert kinds.count(HyperEdgeKind.DOOR) == 2 * 9
    assert kinds.count(HyperEdgeKind.PASSAGE) == 2 * 4


def test_passages_go_both_ways_with_no_door() -> None:
    from birs_core.bim.model import Passage

    a, b = make_space("A", "HALL", box(0, 0, 4, 4)), make_space("B", "ANNEX", box(4, 0, 8, 4))
    graph = build_hypergraph(
        make_building([a, b], passages=[Passage((gid("A"), gid("B")), STOREY, (4, 2), 4)])
    )
    assert [(e.kind, e.tails, e.heads, e.global_id, e.push) for e in graph.edges] == [
        (HyperEdgeKind.PASSAGE, (0,), (1,), None, None),
        (HyperEdgeKind.PASSAGE, (1,), (0,), None, None),
    ]
    assert graph.edges[0].name == "HALL – ANNEX"


def test_a_door_with_unknown_swing_or_unknown_spaces() -> None:
    a, b = make_space("A", "A", box(0, 0, 4, 4)), make_space("B", "B", box(4, 0, 8, 4))
    doors = [
        make_door("N", (4, 1), ("A", "B"), None),
        make_door("GHOST", (4, 3), ("A", "NOT-A-SPACE"), "A"),
        make_door("OUT", (0, 2), ("A", OUTSIDE), "A"),
    ]
    graph = build_hypergraph(make_building([a, b], doors))
    assert [(e.name, e.push) for e in graph.edges] == [("N", None), ("N", None)]


def test_a_passable_vertical_gives_f_arcs_between_its_spaces() -> None:
    spaces = [make_space(f"S{i}", f"LEVEL {i}", box(0, 0, 4, 4)) for i in range(3)]
    lift = VerticalConnection(
        "LIFT",
        "IfcTransportElement",
        "Lift",
        ("L0", "L1", "L2"),
        tuple(gid(f"S{i}") for i in range(3)),
        (2, 2),
        True,
    )
    stair = dataclasses.replace(lift, global_id="STAIR", ifc_class="IfcStair", passable=False)
    building = dataclasses.replace(make_building(spaces), verticals=(lift, stair))
    graph = build_hypergraph(building)
    assert [(e.global_id, e.tails, e.heads) for e in graph.edges] == [
        ("LIFT", (0,), (1, 2)),
        ("LIFT", (1,), (0, 2)),
        ("LIFT", (2,), (0, 1)),
    ]
    assert {e.kind for e in graph.edges} == {HyperEdgeKind.VERTICAL}


def test_the_status_given_wins_over_the_ifc_site_status(sample: Building) -> None:
    status = {gid("106"): SpaceStatus(hazard=True, hazard_description="peinture")}
    graph = build_hypergraph(sample, status)
    reunion = graph.nodes[graph.index[gid("106")]]
    assert reunion.hazard
    assert reunion.hazard_description == "peinture"
    assert reunion.last_scan_date is None
    assert sum(v.hazard for v in graph.nodes) == 1
