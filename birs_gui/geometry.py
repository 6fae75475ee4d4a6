"""The map's geometry without widgets: world metres to Leaflet coordinates, arrows, room colours.

The map uses Leaflet's ``Simple`` CRS, in which a ``(lat, lng)`` pair is a plain ``(y, x)`` in
the building's world frame [m] (x east, y north): no projection, no web tiles.
"""

from __future__ import annotations

import base64
import datetime as dt
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from birs_core.protocol.messages import MapReply, RoomJson

__all__ = [
    "LatLng",
    "MapStyle",
    "arrow",
    "colour_of",
    "grid_bounds",
    "latlngs",
    "png_data_url",
    "ring",
    "room_condition",
    "scan_age_days",
    "subsample",
]

LatLng = tuple[float, float]
"""A Leaflet ``(lat, lng)``, here ``(y, x)`` [m]."""


@dataclass(frozen=True, slots=True)
class MapStyle:
    """Colours and sizes of the map's layers (CSS colours, sizes [m] or [px])."""

    room: str = "#3b6fb6"  # an ordinary room's outline
    room_hazard: str = "#d62728"  # a room with an active construction hazard
    room_stale: str = "#ff9f1c"  # a room not scanned within the last scan threshold
    room_selected: str = "#2ca02c"  # the destination
    door: str = "#8c564b"
    path: str = "#1f77b4"  # path 1
    alternatives: tuple[str, ...] = ("#9467bd", "#e377c2", "#17becf")  # paths 2..k, dashed
    waypoint: str = "#ffd700"  # yellow circles on room and door centres
    astar: str = "#2ca02c"  # the A* legs
    lidar: str = "#e41a1c"
    estimate: str = "#000080"  # AMCL's pose
    truth: str = "#7f7f7f"  # the simulator's ground truth
    arrow_length_m: float = 0.9  # robot arrow, tip to base [m]
    arrow_width_m: float = 0.6  # robot arrow, base width [m]
    waypoint_radius_px: int = 6
    lidar_radius_px: int = 2


def latlngs(points: npt.ArrayLike) -> list[LatLng]:
    """World points ``(n, 2) [m]`` as Leaflet ``(lat, lng)`` pairs.

    >>> latlngs([[1.0, 2.0], [3.0, 4.0]])
    [(2.0, 1.0), (4.0, 3.0)]
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return [(float(y), float(x)) for x, y in p]


def arrow(x: float, y: float, yaw: float, length: float, width: float) -> list[LatLng]:
    """A triangle pointing along ``yaw`` [rad] with its centre at ``(x, y)`` [m]: tip, left, right.

    >>> [tuple(round(v, 2) for v in p) for p in arrow(0.0, 0.0, 0.0, 1.0, 0.5)]
    [(0.0, 0.5), (0.25, -0.5), (-0.25, -0.5)]
    """
    local = np.array([[0.5 * length, 0.0], [-0.5 * length, 0.5 * width], [-0.5 * length, -0.5 * width]])
    c, s = np.cos(yaw), np.sin(yaw)
    world = local @ np.array([[c, s], [-s, c]]) + np.array([x, y])
    return latlngs(world)


def grid_bounds(reply: MapReply) -> tuple[LatLng, LatLng]:
    """The ``((south, west), (north, east))`` corners of a map reply's grid [m].

    >>> grid_bounds({"origin": [-1.0, -2.0], "resolution": 0.5, "width": 4, "height": 2})
    ((-2.0, -1.0), (-1.0, 1.0))
    """
    ox, oy = (float(v) for v in reply["origin"])
    res = float(reply["resolution"])
    return (oy, ox), (oy + reply["height"] * res, ox + reply["width"] * res)


def png_data_url(png: bytes) -> str:
    """PNG bytes as a ``data:`` URL an image overlay can show without any server."""
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def subsample(points: npt.ArrayLike, max_points: int) -> npt.NDArray[np.float64]:
    """At most ``max_points`` of ``(n, 2)`` points, evenly spread over the scan; ``(k, 2)``.

    >>> subsample(np.arange(20.0).reshape(10, 2), 3).tolist()
    [[0.0, 1.0], [6.0, 7.0], [12.0, 13.0]]
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(p) <= max_points:
        return p
    return p[np.linspace(0, len(p), max_points, endpoint=False).astype(np.int64)]


def scan_age_days(room: RoomJson, today: dt.date) -> int | None:
    """Whole days since the room's last scan [d]; None when never scanned."""
    day = room["last_scan_date"]
    return None if day is None else (today - dt.date.fromisoformat(day)).days


def room_condition(room: RoomJson, today: dt.date, stale_days: float) -> str:
    """``hazard``, ``stale`` (never scanned, or ``stale_days`` [d] ago or more) or ``ok``."""
    if room["hazard"]:
        return "hazard"
    age = scan_age_days(room, today)
    return "stale" if age is None or age >= stale_days else "ok"


def colour_of(condition: str, style: MapStyle) -> str:
    """The outline colour of a room in ``condition`` (see :func:`room_condition`)."""
    return {"hazard": style.room_hazard, "stale": style.room_stale}.get(condition, style.room)


def ring(footprint: Sequence[Sequence[float]]) -> list[LatLng]:
    """A room footprint's outer ring as a Leaflet polygon's locations."""
    return latlngs(footprint)
