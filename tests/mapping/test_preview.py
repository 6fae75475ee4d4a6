"""PNG previews: the map with doors and names, and the dashboard's grey grid."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from birs_core.bim.model import Building
from birs_core.mapping.errors import MapConfigError
from birs_core.mapping.grid import OccupancyGrid
from birs_core.mapping.preview import PreviewConfig, grid_png, render_preview
from birs_core.mapping.rasterize import rasterize_storey
from tests.mapping.buildings import GROUND


@pytest.fixture(scope="module")
def grid(building: Building) -> OccupancyGrid:
    return rasterize_storey(building, GROUND)


def decode(png: bytes) -> Image.Image:
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    image = Image.open(io.BytesIO(png))
    image.load()
    return image


def to_pixel(grid: OccupancyGrid, xy: tuple[float, float], scale: int) -> tuple[int, int]:
    """Image column and row of a world point, north up."""
    h, _ = grid.shape
    u, v = (np.asarray(xy) - np.asarray(grid.origin)) / grid.resolution
    return int(u * scale), int((h - v) * scale)


def test_the_preview_is_the_grid_scaled_north_up(building: Building, grid: OccupancyGrid) -> None:
    config = PreviewConfig(target_width=grid.shape[1] * 3)
    image = np.asarray(decode(render_preview(grid, building, config)).convert("RGB"))
    h, w = grid.shape
    assert image.shape == (h * 3, w * 3, 3)
    assert tuple(image[0, 0]) == config.unknown
    column, row = to_pixel(grid, (1.0, 4.5), 3)  # the column, away from any label
    assert tuple(image[row, column]) == config.occupied
    column, row = to_pixel(grid, (10.0, 6.0), 3)
    assert tuple(image[row, column]) == config.glass


def test_the_preview_draws_doors_and_room_names(building: Building, grid: OccupancyGrid) -> None:
    config = PreviewConfig(target_width=grid.shape[1] * 4)
    image = np.asarray(decode(render_preview(grid, building, config)).convert("RGB"))
    for door in building.doors:
        column, row = to_pixel(grid, door.center, 4)
        assert tuple(image[row, column]) == config.door, door.name
    for space in building.spaces:
        column, row = to_pixel(grid, space.center, 4)
        label = image[row - 6 : row + 6, column - 30 : column + 30]
        assert np.any(np.all(label == config.text, axis=-1)), space.display_name


def test_grid_png_is_one_grey_pixel_per_cell_north_up(grid: OccupancyGrid) -> None:
    image = decode(grid_png(grid))
    assert image.mode == "L" and image.size == grid.shape[::-1]
    grey = np.asarray(image)[::-1]
    config = PreviewConfig()
    assert np.array_equal(grey == config.grey_glass, grid.glass)
    assert np.array_equal(grey == config.grey_occupied, grid.occupied & ~grid.glass)
    assert np.array_equal(grey == config.grey_free, grid.free)


def test_a_missing_font_falls_back_to_pillows_own(building: Building, grid: OccupancyGrid) -> None:
    image = decode(render_preview(grid, building, PreviewConfig(font="no-such-font.ttf")))
    assert image.size[0] >= grid.shape[1]


@pytest.mark.parametrize("changes", [{"target_width": 0}, {"font_size": 0}, {"door": (0, 0, 300)}])
def test_preview_config_rejects_out_of_range_values(changes: dict[str, object]) -> None:
    with pytest.raises(MapConfigError):
        PreviewConfig(**changes)  # type: ignore[arg-type]
