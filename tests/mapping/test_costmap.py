"""The costmap: Nav2's inflation formula, the glass margin, unknown space."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy import ndimage

from birs_core.mapping.costmap import (
    FREE_SPACE,
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    CostmapConfig,
    cost_table,
    inflate,
    squared_distance_cells,
)
from birs_core.mapping.drivable import drivable_building
from birs_core.mapping.errors import MapConfigError
from birs_core.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from birs_core.mapping.rasterize import rasterize_building, rasterize_storey, storey_doors
from tests.conftest import sample_building

RES = 0.05  # [m]


def make_grid(cells: npt.NDArray[np.int8], glass: npt.NDArray[np.bool_] | None = None) -> OccupancyGrid:
    return OccupancyGrid(
        storey="s",
        storey_name="s",
        resolution=RES,
        origin=(0.0, 0.0),
        cells=cells,
        glass=np.zeros(cells.shape, dtype=np.bool_) if glass is None else glass,
    )


def one_obstacle(size: int = 41) -> OccupancyGrid:
    cells = np.full((size, size), FREE, dtype=np.int8)
    cells[size // 2, size // 2] = OCCUPIED
    return make_grid(cells)


def nav2_cost(distance: float, config: CostmapConfig) -> int:
    """Nav2 InflationLayer::computeCost, one cell at a time, as a reference."""
    if distance == 0:
        return LETHAL_OBSTACLE
    if distance <= config.inscribed_radius:
        return INSCRIBED_INFLATED_OBSTACLE
    if distance > config.inflation_radius:
        return FREE_SPACE
    factor = math.exp(-config.cost_scaling_factor * (distance - config.inscribed_radius))
    return int((INSCRIBED_INFLATED_OBSTACLE - 1) * factor)


def test_the_jackal_footprint_gives_nav2_radii() -> None:
    config = CostmapConfig()
    assert config.inscribed_radius == pytest.approx(0.216)
    assert config.circumscribed_radius == pytest.approx(0.334, abs=1e-3)  # hypot(0.508, 0.432) / 2


def test_costs_around_one_obstacle_follow_nav2s_formula() -> None:
    config = CostmapConfig()
    grid = one_obstacle()
    cost = inflate(grid, config).cost
    h, w = grid.shape
    iy, ix = np.mgrid[0:h, 0:w]
    distance = np.hypot(ix - w // 2, iy - h // 2) * RES
    expected = np.vectorize(lambda d: nav2_cost(float(d), config))(distance)
    assert np.array_equal(cost, expected)
    assert cost.dtype == np.uint8


def test_inscribed_lethal_and_free_bands_sit_at_the_robots_radii() -> None:
    cost = inflate(one_obstacle()).cost
    row = cost[20, 20:]  # distance k * 0.05 m from the obstacle
    assert row[0] == LETHAL_OBSTACLE
    assert np.all(row[1:5] == INSCRIBED_INFLATED_OBSTACLE)  # up to 0.20 m <= 0.216 m
    assert 0 < row[5] < INSCRIBED_INFLATED_OBSTACLE  # 0.25 m
    assert np.all(np.diff(row[5:12].astype(int)) < 0)  # decreasing out to 0.55 m
    assert np.all(row[12:] == FREE_SPACE)


def test_glass_is_kept_a_margin_farther_than_a_wall() -> None:
    config = CostmapConfig(glass_margin=0.3)
    wall = one_obstacle()
    glass = make_grid(wall.cells, glass=wall.cells == OCCUPIED)
    wall_row = inflate(wall, config).cost[20, 20:]
    glass_row = inflate(glass, config).cost[20, 20:]
    assert glass_row[0] == LETHAL_OBSTACLE
    assert np.all(glass_row[1:11] == INSCRIBED_INFLATED_OBSTACLE)  # up to 0.5 m <= 0.216 + 0.3 m
    assert np.all(glass_row >= wall_row)
    assert glass_row[11] == wall_row[5]  # 0.55 m from glass costs what 0.25 m from a wall does
    no_margin = inflate(glass, CostmapConfig(glass_margin=0.0)).cost
    assert np.array_equal(no_margin, inflate(wall, config).cost)


def test_unknown_cells_stay_unknown_unless_within_the_inscribed_radius() -> None:
    cells = np.full((9, 30), UNKNOWN, dtype=np.int8)
    cells[:, :3] = OCCUPIED
    cost = inflate(make_grid(cells)).cost
    assert np.all(cost[:, :3] == LETHAL_OBSTACLE)
    assert np.all(cost[:, 3:7] == INSCRIBED_INFLATED_OBSTACLE)  # 0.05-0.20 m from the obstacle
    assert np.all(cost[:, 7:] == NO_INFORMATION)


def test_a_grid_without_obstacles_is_free_everywhere() -> None:
    cost = inflate(make_grid(np.zeros((5, 7), dtype=np.int8))).cost
    assert np.all(cost == FREE_SPACE)


def test_the_costmap_keeps_the_grids_frame() -> None:
    grid = one_obstacle(11)
    costmap = inflate(grid)
    assert costmap.shape == grid.shape == costmap.cost.shape
    assert costmap.origin == grid.origin and costmap.resolution == grid.resolution
    assert costmap.lethal.sum() == int(np.sum(costmap.cost >= INSCRIBED_INFLATED_OBSTACLE))


@settings(max_examples=50, deadline=None)
@given(
    hnp.arrays(np.bool_, hnp.array_shapes(min_dims=2, max_dims=2, min_side=1, max_side=40)),
    st.integers(1, 600),
)
def test_squared_distances_match_scipys_exact_transform(obstacle: npt.NDArray[np.bool_], cap: int) -> None:
    got = squared_distance_cells(obstacle, cap)
    if obstacle.any():
        exact = np.rint(ndimage.distance_transform_edt(~obstacle) ** 2).astype(np.int64)
        assert np.array_equal(got, np.minimum(exact, cap))
    else:
        assert np.all(got == cap)


def test_the_cost_table_ends_free_and_starts_lethal() -> None:
    table = cost_table(0.05, 0.216, 0.55, 10.0)
    assert table[0] == LETHAL_OBSTACLE and table[-1] == FREE_SPACE
    assert len(table) == 12**2 + 1


@pytest.mark.parametrize(
    "changes",
    [
        {"footprint_length": 0.0},
        {"footprint_width": -0.4},
        {"cost_scaling_factor": 0.0},
        {"inflation_radius": 0.1},  # inside the inscribed radius
        {"glass_margin": -0.1},
        {"glass_margin": float("nan")},
    ],
)
def test_costmap_config_rejects_out_of_range_values(changes: dict[str, float]) -> None:
    with pytest.raises(MapConfigError):
        CostmapConfig(**changes)


def test_the_robot_fits_at_every_room_and_door_centre_of_the_sample() -> None:
    building = sample_building()
    assert len(building.storeys) == 2
    for storey in building.storeys:  # the ground storey and the first
        costmap = inflate(rasterize_storey(building, storey.global_id))
        spaces = building.spaces_on(storey.global_id)
        points = [s.center for s in spaces] + [d.center for d in storey_doors(building, storey)]
        ix, iy = costmap.grid.world_to_cell(points).T
        assert np.all(costmap.cost[iy, ix] < INSCRIBED_INFLATED_OBSTACLE), storey.name


def test_the_lift_and_the_ramp_survive_the_drivability_check_with_drivable_landings_on_both_storeys() -> None:
    building = sample_building()
    checked = drivable_building(building)
    assert {v.name for v in checked.building.verticals} == {"Ascenseur A", "Rampe R"}
    grids = rasterize_building(building)
    for vertical in checked.building.verticals:
        assert len(vertical.storeys) == 2
        for storey in vertical.storeys:  # the robot waits at the centre and gets off there above
            costmap = inflate(grids[storey])
            ix, iy = costmap.grid.world_to_cell(vertical.center)
            assert costmap.cost[iy, ix] < INSCRIBED_INFLATED_OBSTACLE, (vertical.name, storey)
