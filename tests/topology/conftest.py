"""In-memory buildings for the topology tests: the sample building of docs/sample-building.md,
built from its tables with the model records (no IFC reader involved), and small helpers.

The paper runs are tested twice: on this building (the planner's logic on its own) and on the
sample read from IFC by ``bim.load`` (test_sample_building.py), which must agree.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Sequence

import numpy as np
import pytest
from hypothesis import strategies as st
from shapely.geometry import Polygon, box

from birs_core.bim.model import (
    OUTSIDE,
    BoundsMethod,
    Building,
    DirectionSource,
    Door,
    Passage,
    Space,
    SpaceStatus,
    Storey,
    Wall,
)
from birs_core.topology.build import build_hypergraph
from birs_core.topology.hypergraph import HyperEdge, HyperEdgeKind, Hypergraph, SpaceNode, make_hypergraph
from birs_core.topology.planner import Plan, PlannerConfig, plan
from birs_core.topology.sbt import HyperPath
from birs_core.topology.weights import WeightsConfig, compute_weights

STOREY = "STOREY-RDC"
NOW = dt.date(2026, 12, 13)

# Name, LongName, x0, x1, y0, y1 [m] (docs/sample-building.md, "Spaces")
SAMPLE_SPACES = (
    ("C01", "CORRIDOR OUEST", 0.15, 2.925, 0.15, 23.85),
    ("C02", "CORRIDOR CENTRAL", 2.925, 28.075, 10.075, 12.925),
    ("C03", "CORRIDOR VITRE", 2.925, 28.075, 21.075, 23.85),
    ("C04", "CORRIDOR EST", 28.075, 39.85, 0.15, 23.85),
    ("101", "BUREAU 101", 3.075, 9.925, 13.075, 20.925),
    ("102", "LABORATOIRE 102", 10.075, 19.925, 13.075, 20.925),
    ("103", "SALLE 103", 20.075, 27.925, 13.075, 20.925),
    ("104", "BUREAU 104", 3.075, 7.925, 4.075, 9.925),
    ("105", "ARCHIVES 105", 3.075, 7.925, 0.15, 3.925),
    ("106", "SALLE DE REUNION 106", 8.075, 18.925, 0.15, 9.925),
    ("107", "ATELIER 107", 19.075, 27.925, 0.15, 9.925),
)
# door, centre, the two sides (Name), the side its leaf swings into ("Doors")
SAMPLE_DOORS = (
    ("D-ENTREE", (0.0, 5.0), ("C01", OUTSIDE), "C01"),
    ("D-101", (6.5, 13.0), ("C02", "101"), "101"),
    ("D-102a", (15.0, 13.0), ("C02", "102"), "102"),
    ("D-102b", (15.0, 21.0), ("102", "C03"), "C03"),
    ("D-103", (24.0, 13.0), ("C02", "103"), "C02"),
    ("D-104", (5.5, 10.0), ("C02", "104"), "104"),
    ("D-105", (5.5, 4.0), ("104", "105"), "105"),
    ("D-106", (13.5, 10.0), ("C02", "106"), "106"),
    ("D-107a", (23.5, 10.0), ("C02", "107"), "107"),
    ("D-107b", (28.0, 5.0), ("107", "C04"), "C04"),
)
SAMPLE_PASSAGES = (
    (("C01", "C02"), (2.925, 11.5)),
    (("C02", "C04"), (28.075, 11.5)),
    (("C01", "C03"), (2.925, 22.46)),
    (("C03", "C04"), (28.075, 22.46)),
)


def gid(name: str) -> str:
    """The GlobalId the in-memory sample gives to the space or door named ``name``."""
    return f"GID-{name}"


def make_space(name: str, long_name: str | None, footprint: Polygon, walls: tuple[str, ...] = ()) -> Space:
    """A space with its centre at the footprint's centroid."""
    c = footprint.centroid
    return Space(
        global_id=gid(name),
        name=name,
        long_name=long_name,
        display_name=long_name or name,
        storey=STOREY,
        footprint=footprint,
        center=(c.x, c.y),
        area_m2=footprint.area,
        stored_area_m2=None,
        floor_z=0.0,
        walls=walls,
        bounds_method=BoundsMethod.GEOMETRY,
    )


def make_door(name: str, center: tuple[float, float], sides: tuple[str, ...], swings: str | None) -> Door:
    """A single-swing door between spaces named in ``sides`` (OUTSIDE kept as is)."""
    return Door(
        global_id=gid(name),
        name=name,
        storey=STOREY,
        center=center,
        width=0.9,
        depth=0.15,
        axis=(1.0, 0.0),
        normal=(0.0, 1.0),
        connects=tuple(s if s == OUTSIDE else gid(s) for s in sides),
        swings_into=None if swings is None else gid(swings),
        operation_type="SINGLE_SWING_LEFT" if swings else "DOUBLE_SWING_LEFT",
        direction_source=DirectionSource.OPERATION_TYPE if swings else DirectionSource.UNKNOWN,
    )


def make_wall(global_id: str, name: str, material: str, *, glass: bool) -> Wall:
    """A wall whose footprint does not matter to the topology."""
    return Wall(
        global_id=global_id,
        ifc_class="IfcCurtainWall" if glass else "IfcWall",
        name=name,
        storey=STOREY,
        materials=(material,),
        is_glass=glass,
        footprint=box(0.0, 0.0, 1.0, 0.1),
        z_min=0.0,
        z_max=3.0,
    )


def make_building(
    spaces: Sequence[Space],
    doors: Sequence[Door] = (),
    passages: Sequence[Passage] = (),
    walls: Sequence[Wall] = (),
    site_status: Sequence[tuple[str, SpaceStatus]] = (),
) -> Building:
    """A one-storey building of the given records."""
    return Building(
        name="test building",
        schema="IFC4",
        source="memory",
        storeys=(Storey(STOREY, "Rez-de-chaussée", 0.0),),
        spaces=tuple(spaces),
        walls=tuple(walls),
        doors=tuple(doors),
        passages=tuple(passages),
        verticals=(),
        site_status=tuple(site_status),
    )


def memory_sample() -> Building:
    """The sample building from the doc's tables: only CORRIDOR VITRE touches the curtain wall."""
    walls = (
        make_wall("W-EXT", "Façade", "Béton", glass=False),
        make_wall("W-INT", "Cloison", "Plaque de plâtre BA13", glass=False),
        make_wall("W-CW", "Mur-rideau nord", "Verre", glass=True),
    )
    spaces = []
    for name, long_name, x0, x1, y0, y1 in SAMPLE_SPACES:
        bounding = ("W-CW", "W-INT") if name == "C03" else ("W-EXT", "W-INT")
        spaces.append(make_space(name, long_name, box(x0, y0, x1, y1), bounding))
    doors = [make_door(*row) for row in SAMPLE_DOORS]
    passages = []
    for (a, b), center in SAMPLE_PASSAGES:
        first, second = sorted((gid(a), gid(b)))
        passages.append(Passage((first, second), STOREY, center, 2.8))
    status = ((gid("106"), SpaceStatus(last_scan_date=dt.date(2026, 12, 1))),)
    return make_building(spaces, doors, passages, walls, status)


def plan_rooms(
    building: Building,
    start: str,
    goal: str,
    *,
    hazards: Sequence[str] = (),
    config: WeightsConfig | None = None,
    alternatives: int = 3,
    now: dt.date = NOW,
) -> Plan:
    """Plan between spaces named by display name, with ``hazards`` (display names) set."""
    by_name = {s.display_name: s.global_id for s in building.spaces}
    status = dict(building.site_status)
    for room in hazards:
        status[by_name[room]] = SpaceStatus(hazard=True, hazard_description="chantier")
    graph = build_hypergraph(building, status)
    weights = compute_weights(graph, config or WeightsConfig(), now)
    return plan(graph, weights, by_name[start], by_name[goal], PlannerConfig(alternatives=alternatives))


def names(result: Plan, index: int = 0) -> list[str]:
    """The display names of path ``index + 1``."""
    return [r.display_name for r in result.paths[index].rooms]


def node(i: int) -> SpaceNode:
    return SpaceNode(f"N{i}", f"N{i}", None, f"N{i}", None, (float(i), 0.0), 10.0, (), False, None, False)


def arc(tails: tuple[int, ...], heads: tuple[int, ...]) -> HyperEdge:
    return HyperEdge(HyperEdgeKind.DOOR, None, f"{tails}->{heads}", tails, heads, (0.0, 0.0), None)


RandomGraph = tuple[Hypergraph, np.ndarray, np.ndarray]


@st.composite
def hypergraphs(
    draw: st.DrawFn, max_nodes: int, max_arcs: int, max_tails: int, max_heads: int
) -> RandomGraph:
    """A random BF-hypergraph with integer weights (exact sums, so ties compare equal)."""
    n = draw(st.integers(2, max_nodes))
    edges = []
    for _ in range(draw(st.integers(0, max_arcs))):
        members = draw(st.permutations(range(n)))
        n_tails = draw(st.integers(1, min(max_tails, n - 1)))
        n_heads = draw(st.integers(1, min(max_heads, n - n_tails)))
        edges.append(arc(tuple(members[:n_tails]), tuple(members[n_tails : n_tails + n_heads])))
    node_weight = np.array(draw(st.lists(st.integers(0, 20), min_size=n, max_size=n)), dtype=float)
    arc_weight = np.array(
        draw(st.lists(st.integers(0, 20), min_size=len(edges), max_size=len(edges))), dtype=float
    )
    return make_hypergraph([node(i) for i in range(n)], edges), node_weight, arc_weight


def is_valid_hyperpath(graph: Hypergraph, path: HyperPath, start: int, goal: int) -> bool:
    """Starts and ends right, each arc enters the next node and its tails come earlier, no repeats."""
    if path.nodes[0] != start or path.nodes[-1] != goal or len(path.nodes) != len(path.arcs) + 1:
        return False
    if len(set(path.nodes)) != len(path.nodes):
        return False
    for i, e in enumerate(path.arcs):
        edge = graph.edges[e]
        if path.nodes[i + 1] not in edge.heads or not set(edge.tails) <= set(path.nodes[: i + 1]):
            return False
    return True


@pytest.fixture(scope="session")
def sample() -> Building:
    """The in-memory sample building."""
    return memory_sample()
