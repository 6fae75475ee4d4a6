"""PNG pictures of an occupancy grid, for people who would rather look than read.

``render_preview`` draws a storey's map with its doors and room names; ``grid_png`` is one grey
pixel per cell for the dashboard to lay over its map (north up, the image's corners are the grid's).
Both return PNG bytes and draw with Pillow only (no matplotlib in the algorithms).
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw, ImageFont

from birs_core.bim.model import Building
from birs_core.mapping.errors import MapConfigError
from birs_core.mapping.grid import FREE, OCCUPIED, OccupancyGrid
from birs_core.mapping.rasterize import storey_doors

__all__ = ["PreviewConfig", "grid_png", "preview_scale", "render_preview"]

RGB = tuple[int, int, int]


@dataclass(frozen=True, slots=True)
class PreviewConfig:
    """Size and colours of a preview."""

    target_width: int = 1600  # the picture is scaled by whole pixels per cell towards this width [px]
    max_pixels_per_cell: int = 8  # upper bound of that scale [px]
    font_size: int = 14  # room names [px]
    font: str = "DejaVuSans.ttf"  # a TrueType font with Latin and Cyrillic; Pillow's own font when missing
    free: RGB = (255, 255, 255)
    occupied: RGB = (60, 60, 60)
    unknown: RGB = (205, 205, 205)
    glass: RGB = (0, 160, 230)
    door: RGB = (240, 130, 0)
    text: RGB = (0, 0, 0)
    grey_free: int = 254  # grid_png shades, map_saver's for free, occupied and unknown
    grey_occupied: int = 0
    grey_unknown: int = 205
    grey_glass: int = 128

    def __post_init__(self) -> None:
        if self.target_width < 1 or self.max_pixels_per_cell < 1 or self.font_size < 1:
            raise MapConfigError("target_width, max_pixels_per_cell and font_size must be positive")
        greys = (self.grey_free, self.grey_occupied, self.grey_unknown, self.grey_glass)
        colours = (self.free, self.occupied, self.unknown, self.glass, self.door, self.text)
        if not all(0 <= v <= 255 for v in (*greys, *(c for rgb in colours for c in rgb))):
            raise MapConfigError("colours and greys must be in 0..255")


def preview_scale(grid: OccupancyGrid, config: PreviewConfig | None = None) -> int:
    """Pixels per cell of :func:`render_preview`'s picture, for drawing over it."""
    config = config or PreviewConfig()
    return int(np.clip(round(config.target_width / grid.shape[1]), 1, config.max_pixels_per_cell))


def render_preview(grid: OccupancyGrid, building: Building, config: PreviewConfig | None = None) -> bytes:
    """PNG of ``grid`` with the storey's doors (orange) and room names at the space centres, north up."""
    config = config or PreviewConfig()
    h, w = grid.shape
    scale = preview_scale(grid, config)
    rgb = np.empty((h, w, 3), dtype=np.uint8)
    rgb[:] = config.unknown
    rgb[grid.cells == FREE] = config.free
    rgb[grid.cells == OCCUPIED] = config.occupied
    rgb[grid.glass] = config.glass
    rgb = np.repeat(np.repeat(rgb[::-1], scale, axis=0), scale, axis=1)
    image = Image.fromarray(rgb, mode="RGB")
    draw = ImageDraw.Draw(image)

    def to_pixels(points: npt.NDArray[np.float64]) -> list[tuple[float, float]]:
        cell = (points - np.asarray(grid.origin)) / grid.resolution
        return [(float(u * scale), float((h - v) * scale)) for u, v in cell]

    try:
        storey = building.storey(grid.storey)
    except KeyError:
        storey = None
    if storey is not None:
        for door in storey_doors(building, storey):
            c, a, n = (np.asarray(v, dtype=np.float64) for v in (door.center, door.axis, door.normal))
            along, across = a * door.width / 2, n * max(door.depth, grid.resolution) / 2
            corners = np.stack(
                [c - along - across, c + along - across, c + along + across, c - along + across]
            )
            draw.polygon(to_pixels(corners), fill=config.door)
    font = _font(config)
    for space in building.spaces_on(grid.storey):
        (x, y), *_ = to_pixels(np.asarray([space.center], dtype=np.float64))
        draw.text(
            (x, y),
            space.display_name,
            fill=config.text,
            font=font,
            anchor="mm",
            stroke_width=2,
            stroke_fill=config.free,
        )
    return _png(image)


def grid_png(grid: OccupancyGrid, config: PreviewConfig | None = None) -> bytes:
    """PNG, one grey pixel per cell, north up: free 254, occupied 0, unknown 205, glass 128 (by default)."""
    config = config or PreviewConfig()
    grey = np.full(grid.shape, config.grey_unknown, dtype=np.uint8)
    grey[grid.cells == FREE] = config.grey_free
    grey[grid.cells == OCCUPIED] = config.grey_occupied
    grey[grid.glass] = config.grey_glass
    return _png(Image.fromarray(np.ascontiguousarray(grey[::-1]), mode="L"))


def _font(config: PreviewConfig) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """The configured font, else Pillow's default (which has no Cyrillic: names then show as boxes)."""
    try:
        return ImageFont.truetype(config.font, config.font_size)
    except OSError:
        return ImageFont.load_default(size=config.font_size)


def _png(image: Image.Image) -> bytes:
    buffer = io.BytesIO()
    image.save(buffer, format="PNG", optimize=False)
    return buffer.getvalue()
