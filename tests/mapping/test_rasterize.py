"""Occupancy grids from building models: the small in-memory building, the sample, the shared IFC models."""

from __future__ import annotations

import dataclasses
import functools

import networkx as nx
import numpy as np
import numpy.typing as npt
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from shapely.geometry import MultiPolygon, Polygon, box

from birs_core.bim.model import Building, Door, Storey
from birs_core.mapping.errors import EmptyStoreyError, GridTooLargeError, MapConfigError, StoreyNotFoundError
from birs_core.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from birs_core.mapping.rasterize import (
    GridConfig,
    band_walls,
    find_storey,
    geometry_mask,
    rasterize_building,
    rasterize_storey,
    storey_doors,
)
from tests.conftest import SHARED_MODELS, sample_building, shared_building
from tests.mapping.buildings import GROUND, make_wall, small_building

# --- helpers ---------------------------------------------------------------------------------


def cell_value(grid: OccupancyGrid, xy: tuple[float, float]) -> int:
    ix, iy = grid.world_to_cell(xy)
    return int(grid.cells[iy, ix])


def cell_centres(grid: OccupancyGrid) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """World x, y ``(H, W)`` of every cell centre [m]."""
    h, w = grid.shape
    ix, iy = np.meshgrid(np.arange(w), np.arange(h))
    xy = grid.cell_to_world(np.stack([ix, iy], axis=-1))
    return xy[..., 0], xy[..., 1]


def door_rectangle(door: Door, half_depth: float) -> Polygon:
    c, a, n = (np.asarray(v) for v in (door.center, door.axis, door.normal))
    along, across = a * door.width / 2, n * half_depth
    return Polygon([c - along - across, c + along - across, c + along + across, c - along + across])


def free_label(grid: OccupancyGrid) -> npt.NDArray[np.int32]:
    labels: npt.NDArray[np.int32] = ndimage.label(grid.cells == FREE)[0]  # 4-connected: no diagonal squeeze
    return labels


def connection_graph(building: Building, storey: Storey) -> nx.Graph[str]:
    """Spaces of a storey joined by its doors and passages."""
    ids = {s.global_id for s in building.spaces_on(storey.global_id)}
    graph: nx.Graph[str] = nx.Graph()
    graph.add_nodes_from(ids)
    for door in storey_doors(building, storey):
        inside = [s for s in door.connects if s in ids]
        graph.add_edges_from((a, b) for a in inside for b in inside if a < b)
    graph.add_edges_from(p.spaces for p in building.passages if set(p.spaces) <= ids)
    return graph


def centre_labels(building: Building, grid: OccupancyGrid) -> dict[str, int]:
    labels = free_label(grid)
    out = {}
    for space in building.spaces_on(grid.storey):
        ix, iy = grid.world_to_cell(space.center)
        out[space.global_id] = int(labels[iy, ix])
    return out


# --- the small in-memory building ------------------------------------------------------------


@pytest.fixture(scope="module")
def grid() -> OccupancyGrid:
    return rasterize_storey(small_building(), GROUND)


def test_room_centres_are_free(building: Building, grid: OccupancyGrid) -> None:
    assert all(cell_value(grid, s.center) == FREE for s in building.spaces)


def test_door_centres_and_the_opening_through_the_wall_are_free(
    building: Building, grid: OccupancyGrid
) -> None:
    for door in building.doors:
        n = np.asarray(door.normal)
        for t in np.linspace(-door.depth / 2, door.depth / 2, 9):
            assert cell_value(grid, tuple(np.asarray(door.center) + t * n)) == FREE, (door.name, t)


def test_cells_inside_wall_footprints_are_occupied_except_door_openings(
    building: Building, grid: OccupancyGrid
) -> None:
    x, y = cell_centres(grid)
    walls = shapely.union_all([w.footprint for w in band_walls(building, building.storeys[0], GridConfig())])
    openings = shapely.union_all([door_rectangle(d, d.depth / 2 + 0.1) for d in building.doors])
    inside = shapely.contains_xy(walls, x, y) & ~shapely.intersects_xy(openings, x, y)
    assert inside.sum() > 1000
    assert np.all(grid.cells[inside] == OCCUPIED)


def test_rooms_joined_by_a_door_or_a_passage_share_free_space(
    building: Building, grid: OccupancyGrid
) -> None:
    label = centre_labels(building, grid)
    assert label["A"] == label["B1"] == label["B2"] != 0


def test_a_room_without_door_or_passage_is_cut_off(building: Building, grid: OccupancyGrid) -> None:
    label = centre_labels(building, grid)
    assert label["C"] not in (0, label["A"])


def test_outside_the_building_is_unknown_and_an_enclosed_shaft_is_occupied(grid: OccupancyGrid) -> None:
    assert cell_value(grid, (-0.8, -0.8)) == UNKNOWN
    assert cell_value(grid, (13.0, 3.0)) == UNKNOWN
    assert cell_value(grid, (10.5, 2.5)) == OCCUPIED


def test_the_outside_of_an_exterior_door_is_reached_through_its_opening(grid: OccupancyGrid) -> None:
    assert cell_value(grid, (-0.15, 1.5)) == FREE
    assert cell_value(grid, (-0.5, 1.5)) == UNKNOWN


def test_walls_outside_the_height_band_do_not_block(grid: OccupancyGrid) -> None:
    assert cell_value(grid, (2.0, 3.0)) == FREE  # under the bulkhead (z 2.2-3.0 m)
    assert cell_value(grid, (6.0, 4.0)) == FREE  # on the slab (z -0.2-0.0 m)
    assert cell_value(grid, (1.0, 4.5)) == OCCUPIED  # the column


def test_the_height_band_is_measured_from_the_storey_elevation(building: Building) -> None:
    upper = Storey("storey-1", "Upper", 2.0)  # band 2.1-3.8 m: only the bulkhead and the full-height walls
    names = {w.global_id for w in band_walls(building, upper, GridConfig())}
    assert "bulkhead" in names and "column" in names and "slab" not in names


def test_furniture_blocks_only_when_asked(building: Building, grid: OccupancyGrid) -> None:
    assert cell_value(grid, (5.5, 1.25)) == FREE
    with_desk = rasterize_storey(building, GROUND, GridConfig(furniture=True))
    assert cell_value(with_desk, (5.5, 1.25)) == OCCUPIED


def test_glass_layer_marks_the_glass_plate_and_nothing_else(grid: OccupancyGrid) -> None:
    assert np.all(grid.cells[grid.glass] == OCCUPIED)
    ix0, iy = grid.world_to_cell((8.2, 6.0))
    ix1, _ = grid.world_to_cell((11.8, 6.0))
    assert grid.glass[iy, ix0 : ix1 + 1].all()
    xs, _ = cell_centres(grid)
    assert not grid.glass[xs < 8.0].any()


def test_a_two_centimetre_glass_plate_seals_its_room(building: Building, grid: OccupancyGrid) -> None:
    labels = free_label(grid)
    ix, iy = grid.world_to_cell(building.space("C").center)
    room = labels == labels[iy, ix]
    grown = ndimage.binary_dilation(room)  # 4-neighbours of the room's free cells
    assert not np.any(grown & (grid.cells == UNKNOWN))


def test_grid_covers_the_storey_with_a_margin_on_whole_cells(grid: OccupancyGrid) -> None:
    config = GridConfig()
    h, w = grid.shape
    assert grid.origin[0] <= -0.1 - config.margin and grid.origin[1] <= -0.1 - config.margin
    assert grid.origin[0] + w * grid.resolution >= 12.1 + config.margin
    assert grid.origin[1] + h * grid.resolution >= 6.1 + config.margin
    assert np.allclose(
        np.asarray(grid.origin) / grid.resolution, np.round(np.asarray(grid.origin) / grid.resolution)
    )
    assert grid.cells.dtype == np.int8 and grid.glass.dtype == np.bool_ and grid.glass.shape == grid.shape


def test_resolution_changes_the_cell_count_not_the_building(building: Building) -> None:
    coarse = rasterize_storey(building, GROUND, GridConfig(resolution=0.1))
    assert all(cell_value(coarse, s.center) == FREE for s in building.spaces)
    label = centre_labels(building, coarse)
    assert label["A"] == label["B2"] != label["C"]


def test_an_unknown_storey_is_refused(building: Building) -> None:
    with pytest.raises(StoreyNotFoundError):
        rasterize_storey(building, "no-such-storey")


def test_a_storey_with_nothing_to_map_raises_and_is_left_out_of_the_building(building: Building) -> None:
    with pytest.raises(EmptyStoreyError):
        rasterize_storey(building, "storey-empty")
    assert set(rasterize_building(building)) == {GROUND}


def test_a_storey_whose_only_space_has_no_footprint_is_empty(building: Building) -> None:
    hollow = dataclasses.replace(building.space("A"), footprint=Polygon())
    alone = dataclasses.replace(building, spaces=(hollow,), walls=())
    with pytest.raises(EmptyStoreyError):
        rasterize_storey(alone, GROUND)


def test_a_grid_over_the_cell_budget_is_refused(building: Building) -> None:
    with pytest.raises(GridTooLargeError):
        rasterize_storey(building, GROUND, GridConfig(max_cells=1000))


def test_storeys_are_found_by_global_id_or_unique_name(building: Building) -> None:
    assert find_storey(building, "Ground").global_id == GROUND
    assert find_storey(building, GROUND).name == "Ground"
    with pytest.raises(StoreyNotFoundError, match="Ground"):
        find_storey(building, "Cellar")
    twins = dataclasses.replace(building, storeys=(Storey("a", "Same", 0.0), Storey("b", "Same", 3.0)))
    with pytest.raises(StoreyNotFoundError, match="GlobalId"):
        find_storey(twins, "Same")


@pytest.mark.parametrize(
    "changes",
    [
        {"resolution": 0.0},
        {"resolution": float("nan")},
        {"band_min": 1.8, "band_max": 0.1},
        {"margin": -1.0},
        {"door_margin": -0.1},
        {"passage_tolerance": float("inf")},
        {"max_cells": 0},
    ],
)
def test_grid_config_rejects_out_of_range_values(changes: dict[str, float]) -> None:
    with pytest.raises(MapConfigError):
        GridConfig(**changes)  # type: ignore[arg-type]


def test_a_passage_bridges_a_sliver_between_two_footprints() -> None:
    building = small_building()
    gap = dataclasses.replace(building.space("B2"), footprint=box(4.05, 3.04, 7.95, 5.9))  # 4 cm seam
    spaces = tuple(gap if s.global_id == "B2" else s for s in building.spaces)
    grid = rasterize_storey(dataclasses.replace(building, spaces=spaces), GROUND)
    label = centre_labels(building, grid)
    assert label["B1"] == label["B2"] != 0
    no_passage = rasterize_storey(dataclasses.replace(building, spaces=spaces, passages=()), GROUND)
    label = centre_labels(building, no_passage)
    assert label["B1"] != label["B2"]


# --- geometry_mask: the scanline ---------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(st.floats(0.3, 9.7), st.floats(0.3, 9.7)), min_size=3, max_size=12),
    st.floats(0.05, 0.5),
)
def test_scanline_fill_agrees_with_shapely_away_from_the_boundary(
    points: list[tuple[float, float]], resolution: float
) -> None:
    polygon = shapely.make_valid(
        shapely.convex_hull(shapely.multipoints(points)).union(Polygon(points).buffer(0))
    )
    if not isinstance(polygon, Polygon | MultiPolygon) or polygon.area < 1e-3:
        return
    shape = (int(10 / resolution) + 1, int(10 / resolution) + 1)
    mask = geometry_mask([polygon], (0.0, 0.0), resolution, shape)
    ix, iy = np.meshgrid(np.arange(shape[1]), np.arange(shape[0]))
    x, y = (ix + 0.5) * resolution, (iy + 0.5) * resolution
    clear = shapely.distance(polygon.boundary, shapely.points(x, y)) > 1e-6
    assert np.array_equal(mask[clear], shapely.contains_xy(polygon, x, y)[clear])


def test_overlapping_polygons_and_holes_fill_as_their_union() -> None:
    ring = box(0, 0, 1, 1).difference(box(0.3, 0.3, 0.7, 0.7))
    mask = geometry_mask([ring, box(0.5, 0.5, 1.5, 1.5)], (0.0, 0.0), 0.1, (15, 15))
    assert not mask[4, 4]  # in the hole, outside the second box
    assert mask[6, 6]  # in the hole, inside the second box
    assert mask[1, 1] and mask[12, 12] and not mask[14, 0]


def test_the_outline_of_a_thin_diagonal_wall_is_a_4_connected_barrier() -> None:
    wall = shapely.LineString([(0.0, 0.13), (3.0, 2.71)]).buffer(0.005)  # 1 cm thick, at 41°
    mask = geometry_mask([wall], (0.0, 0.0), 0.05, (60, 60), outline=True)
    _, parts = ndimage.label(~mask)
    assert parts == 2
    _, leaky = ndimage.label(~geometry_mask([wall], (0.0, 0.0), 0.05, (60, 60)))
    assert leaky == 1  # cell centres alone leave gaps


def test_lines_and_empty_geometries_draw_nothing() -> None:
    mask = geometry_mask(
        [shapely.LineString([(0, 0), (1, 1)]), Polygon()], (0.0, 0.0), 0.1, (10, 10), outline=True
    )
    assert not mask.any()


# --- the sample building and the shared IFC models ---------------------------------------------


@functools.cache
def building_grids(name: str) -> tuple[Building, dict[str, OccupancyGrid]]:
    building = sample_building() if name == "sample" else shared_building(name)
    return building, rasterize_building(building)


MODELS = ("sample", *SHARED_MODELS)


@pytest.mark.parametrize("name", MODELS)
def test_every_room_centre_of_a_real_model_is_free(name: str) -> None:
    building, grids = building_grids(name)
    centres = [(g, s) for g in grids.values() for s in building.spaces_on(g.storey)]
    assert centres
    blocked = [s.display_name for g, s in centres if cell_value(g, s.center) != FREE]
    assert not blocked


@pytest.mark.parametrize("name", MODELS)
def test_every_door_of_a_real_model_is_open_through_its_wall(name: str) -> None:
    building, grids = building_grids(name)
    closed = []
    for grid in grids.values():
        for door in storey_doors(building, building.storey(grid.storey)):
            across = np.linspace(-door.depth / 2, door.depth / 2, 5)
            points = np.asarray(door.center) + across[:, None] * np.asarray(door.normal)
            closed += [
                (door.name, round(float(t), 3))
                for t, p in zip(across, points, strict=True)
                if cell_value(grid, tuple(p)) != FREE
            ]
    assert not closed


@pytest.mark.parametrize("name", MODELS)
def test_wall_footprints_of_a_real_model_are_occupied_outside_door_openings(name: str) -> None:
    building, grids = building_grids(name)
    for grid in grids.values():
        storey = building.storey(grid.storey)
        walls = [w.footprint for w in band_walls(building, storey, GridConfig())]
        openings = [door_rectangle(d, d.depth / 2 + 0.1) for d in storey_doors(building, storey)]
        x, y = cell_centres(grid)
        inside = shapely.contains_xy(shapely.union_all(walls), x, y)
        if openings:
            inside &= ~shapely.intersects_xy(shapely.union_all(openings).buffer(grid.resolution), x, y)
        assert np.all(grid.cells[inside] == OCCUPIED), storey.name


@pytest.mark.parametrize("name", MODELS)
def test_rooms_joined_by_doors_or_passages_are_joined_in_free_space(name: str) -> None:
    building, grids = building_grids(name)
    split = []
    for grid in grids.values():
        label = centre_labels(building, grid)
        components = nx.connected_components(connection_graph(building, building.storey(grid.storey)))
        split += [
            sorted(building.space(r).display_name for r in rooms)
            for rooms in components
            if len({label[r] for r in rooms}) > 1
        ]
    assert not split


@pytest.mark.parametrize("name", MODELS)
def test_rooms_with_no_connection_are_apart_in_free_space(name: str) -> None:
    building, grids = building_grids(name)
    joined = []
    for grid in grids.values():
        label = centre_labels(building, grid)
        graph = connection_graph(building, building.storey(grid.storey))
        component = {r: i for i, rooms in enumerate(nx.connected_components(graph)) for r in rooms}
        by_label: dict[int, set[int]] = {}
        for room, lab in label.items():
            by_label.setdefault(lab, set()).add(component[room])
        joined += [lab for lab, comps in by_label.items() if lab != 0 and len(comps) > 1]
    assert not joined


def test_the_sample_building_has_one_connected_floor_and_its_curtain_wall_as_glass() -> None:
    building, grids = building_grids("sample")
    ground, upper = (grids[s.global_id] for s in sorted(building.storeys, key=lambda s: s.elevation))
    for floor in (ground, upper):
        label = centre_labels(building, floor)
        assert len(set(label.values())) == 1 and 0 not in label.values(), floor.storey_name
    assert not upper.glass.any()  # the first storey is concrete all round
    grid = ground
    xs, ys = cell_centres(grid)
    north = grid.glass & (ys > 23.0)
    assert north.sum() > 0.8 * 25 / grid.resolution  # most of the 25 m curtain wall
    assert not grid.glass[ys < 23.0].any()
    assert xs[north].min() >= 2.9 and xs[north].max() <= 28.1


def test_a_model_storey_grid_is_the_same_for_a_wall_listed_twice() -> None:
    building = small_building()
    twice = dataclasses.replace(
        building, walls=(*building.walls, make_wall("x4-again", box(3.95, 0.1, 4.05, 5.9)))
    )
    a, b = rasterize_storey(building, GROUND), rasterize_storey(twice, GROUND)
    assert np.array_equal(a.cells, b.cells)
