"""The paper's weights: bands, scan ages, hazards, doors, and the config's validation."""

from __future__ import annotations

import dataclasses
import datetime as dt
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import box

from birs_core.bim.model import Building, SpaceStatus
from birs_core.topology.build import build_hypergraph
from birs_core.topology.errors import WeightsError
from birs_core.topology.hypergraph import HyperEdgeKind, Hypergraph, make_hypergraph
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.topology.conftest import NOW, arc, gid, make_building, make_space, node


def one_room(area: float = 30.0, scan: dt.date | None = None, hazard: bool = False) -> Hypergraph:
    space = make_space("R", "ROOM", box(0, 0, area, 1))
    building = make_building([space], site_status=((gid("R"), SpaceStatus(scan, hazard)),))
    return build_hypergraph(building)


@pytest.mark.parametrize(
    ("area", "w_a"), [(10.0, 2.0), (49.99, 2.0), (50.0, 8.0), (99.99, 8.0), (100.0, 12.0), (279.1, 12.0)]
)
def test_area_bands(area: float, w_a: float) -> None:
    assert compute_weights(one_room(area), WeightsConfig(), NOW).node_terms[0, 1] == w_a


@pytest.mark.parametrize(
    ("days_ago", "w_s"), [(0, 10.0), (6, 10.0), (7, 6.0), (13, 6.0), (14, 0.0), (400, 0.0), (-3, 10.0)]
)
def test_scan_age_bands_with_fresh_rooms_dearest(days_ago: int, w_s: float) -> None:
    graph = one_room(scan=NOW - dt.timedelta(days=days_ago))
    assert compute_weights(graph, WeightsConfig(), NOW).node_terms[0, 2] == w_s


def test_a_room_never_scanned_costs_the_never_weight() -> None:
    assert compute_weights(one_room(), WeightsConfig(scan_never=3.0), NOW).node_terms[0, 2] == 3.0


def test_the_reference_date_moves_the_bands() -> None:
    graph = one_room(scan=dt.date(2026, 12, 1))
    assert compute_weights(graph, WeightsConfig(), dt.date(2026, 12, 2)).node_terms[0, 2] == 10.0
    assert compute_weights(graph, WeightsConfig(), dt.date(2027, 1, 2)).node_terms[0, 2] == 0.0


def test_hazard_and_material(sample: Building) -> None:
    graph = build_hypergraph(sample, {**dict(sample.site_status), gid("C02"): SpaceStatus(hazard=True)})
    weights = compute_weights(graph, WeightsConfig(), NOW)
    by_name = {v.display_name: i for i, v in enumerate(graph.nodes)}
    assert weights.node_terms[by_name["CORRIDOR CENTRAL"]].tolist() == [4.0, 8.0, 0.0, 500.0]
    assert weights.node_terms[by_name["CORRIDOR VITRE"]].tolist() == [12.0, 8.0, 0.0, 0.0]
    assert weights.node[by_name["CORRIDOR EST"]] == 16.0
    assert weights.node[by_name["SALLE DE REUNION 106"]] == 4 + 12 + 6


def test_push_pull_neutral_passage_and_vertical_weights() -> None:
    edges = [arc((0,), (1,)), arc((1,), (0,)), arc((0,), (1,)), arc((1,), (0,)), arc((0,), (1,))]
    pushes = [True, False, None]
    edges = [dataclasses.replace(e, push=p) for e, p in zip(edges[:3], pushes, strict=True)] + [
        dataclasses.replace(edges[3], kind=HyperEdgeKind.PASSAGE),
        dataclasses.replace(edges[4], kind=HyperEdgeKind.VERTICAL),
    ]
    graph = make_hypergraph([node(0), node(1)], edges)
    config = WeightsConfig(hyperedge_neutral=3.0, hyperedge_passage=0.5, hyperedge_vertical=7.0)
    assert compute_weights(graph, config, NOW).edge.tolist() == [2.0, 6.0, 3.0, 0.5, 7.0]


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"material_glass": -1.0}, "material.glass"),
        ({"hazard_active": math.inf}, "hazard.active"),
        ({"hyperedge_pull": math.nan}, "hyperedge.pull"),
        ({"door_like": 1.0}, None),
        ({"area_thresholds_m2": (100.0, 50.0)}, "area.thresholds_m2"),
        ({"area_thresholds_m2": (50.0, 50.0)}, "area.thresholds_m2"),
        ({"scan_weights": (10.0, 6.0)}, "scan.weights"),
        ({"scan_thresholds_days": (7.0, -1.0)}, "scan.thresholds_days"),
        ({"warning_max_path_weight": True}, "warning.max_path_weight"),
    ],
)
def test_bad_values_are_refused_naming_the_field(changes: dict[str, object], field: str | None) -> None:
    if field is None:
        with pytest.raises(TypeError):
            WeightsConfig(**changes)  # type: ignore[arg-type]
        return
    with pytest.raises(WeightsError, match=field) as caught:
        WeightsConfig(**changes)  # type: ignore[arg-type]
    assert caught.value.field == field


finite = st.floats(0.0, 1e6, allow_nan=False)


@settings(max_examples=100, deadline=None)
@given(
    glass=finite,
    other=finite,
    bands=st.lists(st.floats(0.0, 1e4), min_size=2, max_size=2, unique=True).map(sorted),
    area_weights=st.lists(finite, min_size=3, max_size=3),
    hazard=finite,
    areas=st.lists(st.floats(0.01, 1e4), min_size=1, max_size=8),
    ages=st.lists(st.one_of(st.none(), st.integers(-30, 1000)), min_size=8, max_size=8),
)
def test_weights_are_never_negative(
    glass: float,
    other: float,
    bands: list[float],
    area_weights: list[float],
    hazard: float,
    areas: list[float],
    ages: list[int | None],
) -> None:
    config = WeightsConfig(
        material_glass=glass,
        material_other=other,
        area_thresholds_m2=tuple(bands),
        area_weights=tuple(area_weights),
        hazard_active=hazard,
    )
    spaces = [make_space(f"S{i}", None, box(0, 0, a, 1)) for i, a in enumerate(areas)]
    status = tuple(
        (gid(f"S{i}"), SpaceStatus(None if d is None else NOW - dt.timedelta(days=d), hazard=i % 2 == 0))
        for i, d in zip(range(len(areas)), ages, strict=False)
    )
    weights = compute_weights(build_hypergraph(make_building(spaces, site_status=status)), config, NOW)
    assert np.all(weights.node_terms >= 0)
    assert np.all(np.isfinite(weights.node))
    assert np.allclose(weights.node, weights.node_terms.sum(axis=1))


def test_numbers_are_normalised_and_shapes_checked() -> None:
    config = WeightsConfig(hazard_active=np.int64(3), area_weights=[1, 2, 3])  # type: ignore[arg-type]
    assert config == WeightsConfig(hazard_active=3.0, area_weights=(1.0, 2.0, 3.0))
    assert isinstance(config.hazard_active, float)
    with pytest.raises(WeightsError, match=r"material\.glass: expected a number"):
        WeightsConfig(material_glass=(1.0, 2.0))  # type: ignore[arg-type]
    with pytest.raises(WeightsError, match=r"scan\.weights: expected a list"):
        WeightsConfig(scan_weights=3.0)  # type: ignore[arg-type]
