"""The comparison as people read it: the JSON report, one picture per storey, a crop per deviation.

:func:`report_document` is ``report.json`` (issue 23: ``{"mission", "rooms": [{"room",
"global_id", "coverage", "unexpected": [{"center", "area_m2"}], "missing": [{"wall",
"length_m"}]}]}``, plus what a BIM coordinator needs to find each one again: the storey, the
wall's name, sizes and centres). :func:`storey_picture` draws the deviations over the map preview
(:func:`birs_core.mapping.preview.render_preview`): unexpected objects as red rectangles, missing
walls as magenta bars. :func:`crop_png` cuts a deviation's neighbourhood out of that picture, the
BCF snapshot. Pillow only; nothing here touches a file.
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw

from birs_core.bim.model import Building
from birs_core.inspection.compare import Comparison, Missing, Unexpected
from birs_core.mapping.grid import OccupancyGrid
from birs_core.mapping.preview import PreviewConfig, preview_scale, render_preview

__all__ = ["Picture", "crop_png", "deviation_title", "report_document", "storey_picture"]

UNEXPECTED_RGB = (220, 30, 30)
MISSING_RGB = (200, 0, 200)


def deviation_title(deviation: Unexpected | Missing, room_name: str) -> str:
    """A title in plain words: ``Unexpected object 1.2 m² in SALLE 103``, ``Wall X missing over 3.4 m in BUREAU 101``."""
    if isinstance(deviation, Unexpected):
        return f"Unexpected object {deviation.area_m2:.1f} m² in {room_name}"
    return f"Wall {deviation.wall_name} missing over {deviation.length_m:.1f} m in {room_name}"


def report_document(comparison: Comparison, building: Building) -> dict[str, object]:
    """``report.json`` as a JSON-ready dict: the issue's keys first, then what helps find each deviation."""
    storeys = {s.global_id: s.name for s in building.storeys}
    return {
        "mission": comparison.mission,
        "tolerance_m": comparison.tolerance,
        "scans_used": comparison.scans_used,
        "scans_skipped": comparison.scans_skipped,
        "rooms": [
            {
                "room": room.name,
                "global_id": room.global_id,
                "coverage": room.coverage,
                "unexpected": [
                    {"center": list(u.center), "area_m2": u.area_m2, "size_m": list(u.size), "hits": u.hits}
                    for u in room.unexpected
                ],
                "missing": [
                    {
                        "wall": m.wall,
                        "length_m": m.length_m,
                        "wall_name": m.wall_name,
                        "center": list(m.center),
                        "passes": m.passes,
                    }
                    for m in room.missing
                ],
                "storey": storeys.get(room.storey, room.storey),
                "storey_global_id": room.storey,
            }
            for room in comparison.rooms
        ],
    }


@dataclass(frozen=True, slots=True)
class Picture:
    """A storey's picture and how world metres map onto its pixels."""

    png: bytes
    origin: tuple[float, float]  # world position of the grid's lower-left corner [m]
    resolution: float  # [m/cell]
    scale: int  # pixels per cell
    height_px: int

    def to_pixel(self, x: float, y: float) -> tuple[float, float]:
        """The pixel of world point ``(x, y) [m]`` (north up)."""
        u = (x - self.origin[0]) / self.resolution * self.scale
        v = self.height_px - (y - self.origin[1]) / self.resolution * self.scale
        return u, v


def storey_picture(
    grid: OccupancyGrid, building: Building, comparison: Comparison, config: PreviewConfig | None = None
) -> Picture:
    """The map preview of ``grid``'s storey with that storey's deviations drawn over it."""
    config = config or PreviewConfig()
    scale = preview_scale(grid, config)
    image = Image.open(io.BytesIO(render_preview(grid, building, config))).convert("RGB")
    picture = Picture(b"", grid.origin, grid.resolution, scale, image.height)
    draw = ImageDraw.Draw(image)
    width = max(2, scale)
    for room in comparison.rooms:
        if room.storey != grid.storey:
            continue
        for u in room.unexpected:
            half = np.asarray(u.size) / 2.0
            a = picture.to_pixel(u.center[0] - half[0], u.center[1] + half[1])
            b = picture.to_pixel(u.center[0] + half[0], u.center[1] - half[1])
            box = (min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1]))
            draw.rectangle(box, outline=UNEXPECTED_RGB, width=width)
        for m in room.missing:
            x0, y0, x1, y1 = m.extent
            a = picture.to_pixel(x0, y1)
            b = picture.to_pixel(x1, y0)
            box = (
                min(a[0], b[0]) - width,
                min(a[1], b[1]) - width,
                max(a[0], b[0]) + width,
                max(a[1], b[1]) + width,
            )
            draw.rectangle(box, fill=MISSING_RGB)
    buffer = io.BytesIO()
    image.save(buffer, format="PNG")
    return Picture(buffer.getvalue(), grid.origin, grid.resolution, scale, image.height)


def crop_png(picture: Picture, center: tuple[float, float], half_size: float) -> bytes:
    """PNG of the square ``center ± half_size [m]`` of ``picture`` (clipped to it)."""
    image = Image.open(io.BytesIO(picture.png))
    u0, v0 = picture.to_pixel(center[0] - half_size, center[1] + half_size)
    u1, v1 = picture.to_pixel(center[0] + half_size, center[1] - half_size)
    box = (
        int(np.clip(u0, 0, image.width - 1)),
        int(np.clip(v0, 0, image.height - 1)),
        int(np.clip(u1, 1, image.width)),
        int(np.clip(v1, 1, image.height)),
    )
    buffer = io.BytesIO()
    image.crop(box).save(buffer, format="PNG")
    return buffer.getvalue()
