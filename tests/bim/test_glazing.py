"""Glass hidden by its host wall (``bim.glazing``): the openings that hold glass leave the host.

On the synthetic shop (``synthetic_ifc.glazing_model``) a storefront fills an opening of the
north wall, a second curtain wall sits in an opening nothing fills, and a window with a 0.9 m
sill fills an opening of the south wall. Before, the host walls covered all three.
"""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import box

from birs_core.bim.glazing import GlassOpening, fills_band, uncover_glass
from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import Building
from birs_core.bim.options import ExtractOptions
from birs_core.mapping.costmap import inflate
from birs_core.mapping.grid import OCCUPIED, OccupancyGrid
from birs_core.mapping.rasterize import rasterize_building
from birs_core.topology.build import build_hypergraph
from tests.mapping.buildings import make_wall
from tests.mapping.synthetic_ifc import glazing_model


@pytest.fixture(scope="module")
def shop(tmp_path_factory: pytest.TempPathFactory) -> Building:
    return read_building(glazing_model(tmp_path_factory.mktemp("glazing") / "shop.ifc"))


@pytest.fixture(scope="module")
def grid(shop: Building) -> OccupancyGrid:
    (only,) = rasterize_building(shop).values()
    return only


def glass_along(grid: OccupancyGrid, y: float, x0: float, x1: float) -> float:
    """Fraction of the cells along ``y`` [m] between ``x0`` and ``x1`` [m] whose column holds glass near ``y``."""
    xs = np.arange(x0, x1, grid.resolution)
    cells = grid.world_to_cell(np.stack([xs, np.full_like(xs, y)], axis=1))
    near = [grid.glass[iy - 3 : iy + 4, ix].any() for ix, iy in cells]
    return float(np.mean(near))


def test_a_curtain_wall_filling_an_opening_of_its_host_is_glass_on_the_map(grid: OccupancyGrid) -> None:
    assert glass_along(grid, 4.1, 1.1, 4.9) > 0.9


def test_a_curtain_wall_in_an_opening_nothing_fills_is_glass_too(grid: OccupancyGrid) -> None:
    assert glass_along(grid, 4.1, 7.1, 10.9) > 0.9


def test_a_window_above_a_sill_leaves_its_host_opaque(grid: OccupancyGrid) -> None:
    assert glass_along(grid, -0.1, 2.0, 4.0) == 0.0
    ix, iy = grid.world_to_cell((3.0, -0.1))
    assert grid.cells[iy, ix] == OCCUPIED


def test_the_wall_beside_the_glass_stays_opaque(grid: OccupancyGrid) -> None:
    assert glass_along(grid, 4.1, 5.3, 6.7) == 0.0
    ix, iy = grid.world_to_cell((6.0, 4.1))
    assert grid.cells[iy, ix] == OCCUPIED


def test_the_costmap_keeps_its_glass_margin_in_front_of_the_storefront(grid: OccupancyGrid) -> None:
    cost = inflate(grid).cost
    glass_x, wall_x, y = 3.0, 6.0, 3.4  # 0.6 m in front of the glass and of the opaque wall
    (gx, gy), (wx, _) = grid.world_to_cell([(glass_x, y), (wall_x, y)])
    assert cost[gy, gx] > cost[gy, wx]


def test_the_rooms_glass_walls_stay_as_they_were(shop: Building) -> None:
    """``has_glass_wall`` and w_m come from the bounding walls, which keep the whole host."""
    (space,) = shop.spaces
    classes = {shop.wall(w).ifc_class for w in space.walls}
    assert {"IfcWall", "IfcCurtainWall"} <= classes
    (node,) = build_hypergraph(shop).nodes
    assert node.has_glass


def test_a_low_window_becomes_a_glass_record_of_its_own() -> None:
    host = make_wall("host", box(0.0, 0.0, 4.0, 0.2))
    pane = make_wall("window", box(1.0, 0.0, 2.0, 0.2), glass=True, cls="IfcWindow")
    french = GlassOpening("host", box(1.0, -0.05, 2.0, 0.25), (0.05, 2.2), 0.0, pane)
    walls, cut = uncover_glass([host], [french], (0.1, 1.8), 0.3)
    assert cut == 1
    assert [w.global_id for w in walls] == ["host", "window"]
    assert walls[0].footprint.area == pytest.approx(0.6)


@pytest.mark.parametrize(
    ("z_range", "expected"),
    [((0.0, 3.0), True), ((0.15, 3.0), True), ((0.4, 2.2), True), ((0.9, 2.1), False), ((2.0, 3.0), False)],
)
def test_glass_fills_the_band_but_for_a_kerb_or_a_low_sill(
    z_range: tuple[float, float], expected: bool
) -> None:
    opening = GlassOpening("w", box(0, 0, 1, 0.2), z_range, 0.0)
    options = ExtractOptions()
    assert fills_band(opening, options.band_min, options.band_max, options.glass_tolerance) is expected
