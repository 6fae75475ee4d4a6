"""Glass where the glass is: host walls lose, in plan, the openings that hold glass.

Curtain walls, storefronts and windows are hosted in ordinary walls: the host is cut by an
IfcOpeningElement (IfcRelVoidsElement) that the glazing fills (IfcRelFillsElement; Revit often
leaves a curtain wall's opening unfilled). Walls are meshed without their openings, so the
host's footprint covers the glass, and the metric map's glass layer (``glass & ~opaque``) loses
it: the lidar simulation stops at it and the costmap drops its glass margin.

An opening is subtracted from its host's footprint when the glass it holds fills the robot's
height band above the host's floor (``ExtractOptions.band_min``/``band_max``) but for at most
``glass_tolerance`` of host wall left in the band (a kerb under a storefront, a window whose sill
is low): there, what the lidar meets in the band is glass. A window with a sill at 0.9 m keeps
its opaque host (the lidar sees the wall under it). A window becomes a glass record of its own
(the opening's plan within the host), as windows are not meshed. The subtraction happens after
bounding walls, doors and passages are found, which keep the whole host: ``has_glass_wall`` and
w_m do not change, only the map does.
"""

from __future__ import annotations

import dataclasses
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass

import shapely
from shapely.geometry import MultiPolygon, Polygon

from birs_core.bim.geometry import as_areal
from birs_core.bim.model import Wall

__all__ = ["GlassOpening", "fills_band", "uncover_glass"]


@dataclass(frozen=True, slots=True)
class GlassOpening:
    """An opening of a host wall that holds glass."""

    host: str  # GlobalId of the wall the opening voids
    footprint: Polygon | MultiPolygon  # plan of the opening [m]
    z_range: tuple[float, float]  # heights of the glass it holds: the opening's, within its filling's [m]
    floor: float  # floor of the host's storey [m]
    window: Wall | None = None  # a glass record to add where the filling is no wall record itself


def fills_band(opening: GlassOpening, band_min: float, band_max: float, tolerance: float) -> bool:
    """Whether the glass fills the band ``[floor + band_min, floor + band_max]`` but for ``tolerance`` [m].

    >>> from shapely.geometry import box
    >>> curtain = GlassOpening("w", box(0, 0, 1, 0.2), (0.0, 3.0), 0.0)
    >>> window = GlassOpening("w", box(0, 0, 1, 0.2), (0.9, 2.1), 0.0)
    >>> fills_band(curtain, 0.1, 1.8, 0.3), fills_band(window, 0.1, 1.8, 0.3)
    (True, False)
    """
    low, high = opening.floor + band_min, opening.floor + band_max
    z0, z1 = opening.z_range
    if z1 <= low or z0 >= high:
        return False
    left = max(z0 - low, 0.0) + max(high - z1, 0.0)  # host wall still in the band [m]
    return left <= tolerance + 1e-9  # a sill exactly at the tolerance counts


def uncover_glass(
    walls: Sequence[Wall], openings: Sequence[GlassOpening], band: tuple[float, float], tolerance: float
) -> tuple[tuple[Wall, ...], int]:
    """The walls with the glass openings that fill the band cut out of their hosts, plus window records.

    Returns the walls and how many openings were cut. A host cut away entirely is dropped.
    """
    cut: dict[str, list[Polygon | MultiPolygon]] = defaultdict(list)
    windows: list[Wall] = []
    for opening in openings:
        if not fills_band(opening, band[0], band[1], tolerance):
            continue
        cut[opening.host].append(opening.footprint)
        if opening.window is not None:
            windows.append(opening.window)
    out: list[Wall] = []
    for wall in walls:
        holes = cut.get(wall.global_id)
        if not holes:
            out.append(wall)
            continue
        rest = as_areal(wall.footprint.difference(shapely.union_all(holes)))
        if not rest.is_empty:
            out.append(dataclasses.replace(wall, footprint=rest))
    known = {w.global_id for w in out}
    out.extend(w for w in dict((w.global_id, w) for w in windows).values() if w.global_id not in known)
    return tuple(out), sum(len(h) for h in cut.values())
