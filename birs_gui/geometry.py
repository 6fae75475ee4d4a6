"""The map's geometry without widgets: world metres to Leaflet coordinates, arrows, room colours.

The map uses Leaflet's ``Simple`` CRS, in which a ``(lat, lng)`` pair is a plain ``(y, x)`` in
the building's world frame [m] (x east, y north): no projection, no web tiles.
"""

from __future__ import annotations

import base64
import datetime as dt
import math
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from birs_core.protocol.messages import MapReply, RoomJson

__all__ = [
    "Bounds",
    "LatLng",
    "MapStyle",
    "arrow",
    "colour_of",
    "fit_view",
    "grid_bounds",
    "label_fit",
    "latlngs",
    "png_data_url",
    "ring",
    "room_condition",
    "rooms_bounds",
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
    mission: str = "#8c564b"  # a recorded mission drawn from the missions panel, dotted
    waypoint: str = "#ffd700"  # yellow circles on room and door centres
    astar: str = "#2ca02c"  # the A* legs
    lidar: str = "#e41a1c"
    estimate: str = "#000080"  # AMCL's pose
    truth: str = "#7f7f7f"  # the simulator's ground truth
    unexpected: str = "#dc1e1e"  # something seen where the model has free floor (as inspection/report.py draws it)
    missing: str = "#c800c8"  # a wall of the model the beams went through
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
    """``hazard``, ``stale`` (scanned ``stale_days`` [d] ago or more), ``never`` (never scanned) or ``ok``.

    Only a scan past the threshold that matters (the last scan threshold of the weights in force)
    is ``stale``: at the start of a site no room has been scanned, and colouring every room orange
    would say nothing. A room never scanned gets a quieter, dotted outline instead.
    """
    if room["hazard"]:
        return "hazard"
    age = scan_age_days(room, today)
    if age is None:
        return "never"
    return "stale" if age >= stale_days else "ok"


def colour_of(condition: str, style: MapStyle) -> str:
    """The outline colour of a room in ``condition`` (see :func:`room_condition`)."""
    return {"hazard": style.room_hazard, "stale": style.room_stale}.get(condition, style.room)


Bounds = tuple[LatLng, LatLng]
"""``((south, west), (north, east))`` [m]."""


def rooms_bounds(footprints: Sequence[Sequence[Sequence[float]]]) -> Bounds | None:
    """The box around every footprint ``[[x, y], ...]`` [m], or None without any.

    >>> rooms_bounds([[[0, 0], [4, 0], [4, 2]], [[-1, 5], [2, 6]]])
    ((0.0, -1.0), (6.0, 4.0))
    """
    points = [p for f in footprints for p in f]
    if not points:
        return None
    xy = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    (x0, y0), (x1, y1) = xy.min(axis=0), xy.max(axis=0)
    return (float(y0), float(x0)), (float(y1), float(x1))


def fit_view(
    bounds: Bounds, view_px: tuple[float, float], margin: float = 0.92, snap: float = 0.25
) -> tuple[LatLng, float]:
    """The centre and zoom that show ``bounds`` as large as a ``(width, height)`` [px] view allows.

    In the Simple CRS a metre is ``2 ** zoom`` pixels; the zoom is rounded down to ``snap`` (the
    map's ``zoom_snap``) and leaves ``1 - margin`` of the view free around the storey.

    >>> fit_view(((0.0, 0.0), (24.0, 40.0)), (900.0, 560.0))
    ((12.0, 20.0), 4.25)
    """
    (south, west), (north, east) = bounds
    width_m, height_m = max(east - west, 1e-3), max(north - south, 1e-3)
    scale = min(view_px[0] * margin / width_m, view_px[1] * margin / height_m)  # [px/m]
    zoom = math.floor(math.log2(scale) / snap) * snap
    return ((south + north) / 2, (west + east) / 2), zoom


LABEL_CHAR_PX = 6.5  # width of one character of a room label [px] (11 px bold sans-serif)
LABEL_LINE_PX = 13.0  # height of one line of a room label [px]


def label_fit(name: str, width_m: float, height_m: float, zoom: float) -> tuple[str, int, int]:
    """What a room's label can show at ``zoom``: the name (on up to two lines), shortened with "…",
    or "" (hidden); its width [px] and lines. Labels never spill over their room, so neighbours'
    names cannot run together ("Labor K5Labor K4"); the full name is on hover.

    >>> label_fit("SALLE DE REUNION 106", 6.0, 4.0, 4.0)
    ('SALLE DE REUNION 106', 75, 2)
    >>> label_fit("Labor K5 Nord", 3.0, 1.0, 4.0)
    ('Labor…', 43, 1)
    >>> label_fit("CORRIDOR OUEST", 2.75, 23.7, 4.25)
    ('CORRID… OUEST', 47, 2)
    >>> label_fit("Labor K5", 1.0, 0.5, 4.0)
    ('', 0, 0)
    """
    scale = 2.0**zoom  # [px/m]
    room_w, room_h = width_m * scale * 0.9, height_m * scale * 0.9
    most = min(2, int(room_h // LABEL_LINE_PX))
    per_line = int(room_w // LABEL_CHAR_PX)
    if most < 1 or per_line < 3:
        return "", 0, 0
    lines = textwrap.wrap(name, per_line, break_long_words=False) or [""]
    cut = len(lines) > most
    lines = lines[:most]
    if cut:
        lines[-1] = lines[-1] + "…"
    lines = [line if len(line) <= per_line else line[: per_line - 1].rstrip() + "…" for line in lines]
    widest = max(len(line) for line in lines)
    return " ".join(lines), int(min(room_w, widest * LABEL_CHAR_PX + 4)), len(lines)


def ring(footprint: Sequence[Sequence[float]]) -> list[LatLng]:
    """A room footprint's outer ring as a Leaflet polygon's locations."""
    return latlngs(footprint)
