"""Plan geometry from triangle meshes: footprints, height ranges, interior points.

Pure functions on numpy arrays and shapely geometries; the IFC side lives in ``shapes.py``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
import pyclipper
import shapely
from shapely.geometry import LineString, MultiPolygon, Point, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import polylabel

MIN_TRIANGLE_AREA = 1e-8  # plan area under which a projected triangle is a vertical face [m²]
SNAP = 1e-6  # coordinates are rounded to this before union, so shared edges coincide [m]
MAX_SNAPPED = 1e15  # |x| / SNAP above which a mesh has no footprint (10⁹ m; Clipper takes 4.6e18)
SEAM, SEAM_MITER = 2, 16.0  # a closing by 2 SNAP (mitred) fills the seams between batches
UNION_BATCH = 64  # triangles united at once, then batches of results (profiled: 16-256 are alike)
UPWARD_MIN_FACES = 200  # below, checking that a mesh is closed costs more than its union saves (profiled)


def mesh_footprint(verts: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> Polygon | MultiPolygon:
    """The plan projection of a triangle mesh.

    ``verts`` is ``(V, 3)`` [m], ``faces`` ``(F, 3)`` vertex indices. Vertical faces project to
    nothing and are dropped; the rest are united (:func:`union_of_triangles`). Returns an empty
    Polygon for a mesh without any horizontal extent.
    """
    if len(faces) == 0:
        return Polygon()
    faces = faces[upward_faces(verts, faces)]
    plan = verts[faces][:, :, :2] / SNAP  # (F, 3, 2) in units of SNAP
    if not np.isfinite(plan).all() or np.abs(plan).max(initial=0.0) > MAX_SNAPPED:
        return Polygon()  # no footprint is further than 10⁶ km from the origin
    return union_of_triangles(np.round(plan).astype(np.int64))


def union_of_triangles(tri: npt.NDArray[np.int64]) -> Polygon | MultiPolygon:
    """The union of plan triangles ``(F, 3, 2)`` given in units of SNAP, as a normalised polygon [m].

    Clipper's sweep (``pyclipper``, exact on integer coordinates) rather than GEOS's cascaded
    union: a railing of 1 200 non-vertical triangles 39 → 6 ms, a stair flight of 300 12 → 2 ms,
    a wall's box 0.23 → 0.19 ms. Crossings are rounded to the SNAP grid, so an edge may move by
    half a micrometre: the same region within 1e-6 m² + 1e-6 × area on every mesh of every
    shared model (``tests/bim/test_union_of_triangles.py``; at most 6.5e-7 m², a 3.3 m² body of
    AC20-Institute). Triangles without plan area are dropped, every
    triangle turned counter-clockwise (so that overlapping ones add up under the non-zero rule)
    and duplicates removed (a tube's top and bottom halves project onto each other), then the
    triangles are united in batches of :data:`UNION_BATCH` whose results are united in turn: one
    sweep over a thousand coincident edges is an order of magnitude slower than that; where
    two batches' rounded crossings miss each other by a unit, a closing by :data:`SEAM` fills the
    1 µm seam (FZK-Haus's railings had seven such slits before it). Holes
    come out of Clipper's polygon tree; the result is normalised as before (``make_valid``,
    ``buffer(0)``, :func:`as_areal`), so callers see the same kind of geometry.
    """
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    area2 = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    keep = np.abs(area2) > 2 * MIN_TRIANGLE_AREA / SNAP**2
    tri = tri[keep]
    if len(tri) == 0:
        return Polygon()
    clockwise = area2[keep] < 0
    tri[clockwise] = tri[clockwise][:, ::-1]
    if len(tri) > UNION_BATCH:
        order = np.lexsort((tri[:, :, 1], tri[:, :, 0]), axis=-1)  # each triangle's corners sorted: a key
        corners = np.take_along_axis(tri, order[:, :, None], axis=1).reshape(len(tri), 6)
        _, first = np.unique(corners, axis=0, return_index=True)
        tri = tri[np.sort(first)]
    return _union_paths([part.tolist() for part in np.array_split(tri, -(-len(tri) // UNION_BATCH))])


def union_of_polygons(geometries: Sequence[Polygon | MultiPolygon]) -> Polygon | MultiPolygon:
    """The union of plan polygons [m] (with holes), as :func:`union_of_triangles` makes it.

    For the footprint of a body of several parts (a curtain wall's plates and mullions, a stair's
    flights and railings). Every vertex is rounded to the SNAP grid first (footprints are on it
    already, but for the crossings GEOS computed); outer rings run anticlockwise and holes
    clockwise, so that a hole cancels its polygon and nothing else under the non-zero rule.
    """
    parts = shapely.get_parts(np.asarray(list(geometries), dtype=object))
    parts = shapely.orient_polygons(parts[~shapely.is_empty(parts)])  # outer rings anticlockwise
    if len(parts) == 0:
        return Polygon()
    coords, ring = shapely.get_coordinates(shapely.get_rings(parts), return_index=True)
    scaled = coords / SNAP
    if not np.isfinite(scaled).all() or np.abs(scaled).max(initial=0.0) > MAX_SNAPPED:
        return as_areal(shapely.union_all(list(geometries)))  # let GEOS decide
    ends = np.cumsum(np.bincount(ring))
    starts = np.concatenate([[0], ends[:-1]])
    points = np.round(scaled).astype(np.int64).tolist()
    paths = [points[start : end - 1] for start, end in zip(starts.tolist(), ends.tolist(), strict=True)]
    return _union_paths([paths[i : i + UNION_BATCH] for i in range(0, len(paths), UNION_BATCH)])


def _union_paths(batches: list[list[Any]]) -> Polygon | MultiPolygon:
    """Clipper's union of integer paths given in batches, normalised as ``mesh_footprint`` normalises."""
    if len(batches) == 1:  # one sweep
        clipper = pyclipper.Pyclipper()
        clipper.AddPaths(batches[0], pyclipper.PT_SUBJECT, True)
        tree = clipper.Execute2(pyclipper.CT_UNION, pyclipper.PFT_NONZERO, pyclipper.PFT_NONZERO)
    else:
        united = [_clipper_union(batch) for batch in batches]
        while len(united) > 1:
            step = UNION_BATCH // 8
            united = [
                _clipper_union([p for batch in united[i : i + step] for p in batch])
                for i in range(0, len(united), step)
            ]
        # close the seams where batches' rounded crossings miss each other by a unit
        offset = pyclipper.PyclipperOffset(miter_limit=SEAM_MITER)
        offset.AddPaths(united[0], pyclipper.JT_MITER, pyclipper.ET_CLOSEDPOLYGON)
        grown = offset.Execute(SEAM)
        offset = pyclipper.PyclipperOffset(miter_limit=SEAM_MITER)
        offset.AddPaths(grown, pyclipper.JT_MITER, pyclipper.ET_CLOSEDPOLYGON)
        tree = offset.Execute2(-SEAM)
    polygons: list[Polygon] = []
    _polygons_of(tree, polygons)
    union: BaseGeometry = polygons[0] if len(polygons) == 1 else MultiPolygon(polygons)
    return as_areal(shapely.make_valid(union).buffer(0))


def _clipper_union(paths: Any) -> list[Any]:
    """Clipper's union of closed integer paths (non-zero rule), as its outer and hole paths."""
    clipper = pyclipper.Pyclipper()
    clipper.AddPaths(paths, pyclipper.PT_SUBJECT, True)
    result: list[Any] = clipper.Execute(pyclipper.CT_UNION, pyclipper.PFT_NONZERO, pyclipper.PFT_NONZERO)
    return result


def _polygons_of(node: Any, out: list[Polygon]) -> None:
    """The polygons of a Clipper polygon tree [m]: each outer contour with its holes, islands in turn."""
    for outer in node.Childs:
        holes = [np.asarray(hole.Contour, dtype=np.float64) * SNAP for hole in outer.Childs]
        out.append(Polygon(np.asarray(outer.Contour, dtype=np.float64) * SNAP, holes))
        for hole in outer.Childs:
            _polygons_of(hole, out)


def upward_faces(verts: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> npt.NDArray[np.bool_]:
    """Which faces a footprint needs: the upward ones of a closed mesh, else every face.

    Every vertical line through a closed, consistently oriented surface enters and leaves it,
    crossing a face whose normal points up and one whose normal points down: either set alone
    projects to the whole footprint, and uniting half the triangles, which no longer overlap
    pairwise top and bottom, takes half the time (a railing of 2 400 triangles: 24 → 13 ms).
    Closed means every edge between snapped vertices is walked once in each direction; an open
    surface, a T-junction or an edge of more than two faces keeps every face.

    Tested on closed, open, inverted and doubled meshes in ``tests/bim/test_upward_faces.py``.
    """
    every = np.ones(len(faces), dtype=bool)
    if len(faces) < UPWARD_MIN_FACES or not closed_surface(verts, faces):
        return every
    tri = verts[faces]
    normal_z = (tri[:, 1, 0] - tri[:, 0, 0]) * (tri[:, 2, 1] - tri[:, 0, 1]) - (
        tri[:, 1, 1] - tri[:, 0, 1]
    ) * (tri[:, 2, 0] - tri[:, 0, 0])
    up = normal_z > 0.0
    return up if up.any() else every


def closed_surface(verts: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> bool:
    """Whether the triangles bound solids consistently: every edge between snapped vertices is
    walked once in each direction (no open edge, no T-junction, no edge of more than two faces)."""
    if len(faces) == 0 or not np.isfinite(verts).all() or np.abs(verts).max() / SNAP > MAX_SNAPPED:
        return False
    snapped = np.round(verts / SNAP).astype(np.int64)
    key = snapped @ np.array([73856093, 19349663, 83492791], dtype=np.int64)  # wraps: only a key
    _, first, ids = np.unique(key, return_index=True, return_inverse=True)
    if not np.array_equal(snapped[first][ids], snapped):
        return False  # two vertices share a key: do not guess
    corners = ids.reshape(-1)[faces]  # (F, 3) snapped vertex ids
    count = int(corners.max()) + 1
    ahead = np.roll(corners, -1, axis=1)
    edges = np.sort((corners * count + ahead).ravel())
    if np.any(edges[1:] == edges[:-1]):
        return False  # an edge walked twice the same way: inconsistent, or more than two faces
    return bool(np.array_equal(edges, np.sort((ahead * count + corners).ravel())))  # else open


def mesh_section(
    verts: npt.NDArray[np.float64], faces: npt.NDArray[np.int64], bands: Sequence[tuple[float, float]]
) -> Polygon | MultiPolygon | None:
    """The plan of the part of a closed mesh's solid between the heights of each band, united [m].

    What a lidar sweeping ``[low, high]`` meets of a body whose holes are part of it (a brick
    wall's storefronts under a lintel): not the plan of the whole body. ``verts (V, 3)`` [m],
    ``faces (F, 3)``; ``bands``: ``(low, high)`` [m]. None when the mesh bounds no solid
    (:func:`closed_surface`): the caller keeps the whole footprint, never less.

    A vertical line meets the solid within ``[low, high]`` iff it crosses the surface there or
    lies inside the solid at ``high``. The first is the union of the triangles clipped to the slab
    (vertical ones project to nothing); the second is where the faces above ``high``, each
    projected with its orientation (upward +1, downward -1), sum to a non-zero winding: along an
    upward ray from inside, exits outnumber entries by one (or, with the faces below ``low``,
    from the other side; the side with fewer faces is taken). Both are Clipper unions on the SNAP
    grid, vectorised over the triangles.
    """
    if len(faces) == 0 or not closed_surface(verts, faces):
        return None
    tri = verts[faces]
    up = _plan_area2(tri)  # (F,) twice the projected signed area: the side each face faces
    pieces: list[Polygon | MultiPolygon] = []
    slabs = []
    for low, high in bands:
        slabs.append(_clip(_clip(tri, low, above=True)[0], high, above=False)[0])
        over, under = tri[:, :, 2].max(axis=1) > high, tri[:, :, 2].min(axis=1) < low
        if over.sum() <= under.sum():
            cut, owner = _clip(tri, high, above=True)
        else:
            cut, owner = _clip(tri, low, above=False)
        inside = _winding_union(cut, up[owner])
        if inside is None:
            return None
        pieces.append(inside)
    slab = np.concatenate(slabs)
    plan = slab[:, :, :2] / SNAP
    if len(slab):
        pieces.append(union_of_triangles(np.round(plan).astype(np.int64)))
    return union_of_polygons(pieces)


def spans_bands(
    verts: npt.NDArray[np.float64], faces: npt.NDArray[np.int64], bands: Sequence[tuple[float, float]]
) -> bool:
    """Whether every vertical line through the body crosses each band ``(low, high)`` [m] whole.

    True when every face turned down lies at or below ``low`` and every face turned up at or
    above ``high``: each interval of the solid along a line then starts under the band and ends
    over it, and the section is the footprint (a wall's box: ~50 µs instead of the section's ~1
    ms). A storefront's lintel has its underside, turned down, above ``low``: not spanned.
    Vertical faces bound no interval; a mesh this does not fit (inward, mixed, open) is False or
    gets the footprint :func:`mesh_section` would fall back to.
    """
    tri = verts[faces]
    area2 = _plan_area2(tri)
    z = tri[:, :, 2]
    flat = np.abs(area2) <= 2 * MIN_TRIANGLE_AREA
    down, up = (area2 < 0) & ~flat, (area2 > 0) & ~flat
    lows, highs = z.max(axis=1)[down], z.min(axis=1)[up]
    return all(bool(np.all(lows <= low) and np.all(highs >= high)) for low, high in bands)


def _plan_area2(tri: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """``(F,)``: twice the signed area of each triangle ``(F, 3, 3)`` projected on the plan."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    area2: npt.NDArray[np.float64] = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (
        c[:, 0] - a[:, 0]
    )
    return area2


def _clip(
    tri: npt.NDArray[np.float64], z0: float, *, above: bool
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """The parts of triangles ``(F, 3, 3)`` at or above (or at or below) ``z0`` [m], as triangles,
    and the triangle each came from. A triangle with two corners kept becomes two."""
    sign = 1.0 if above else -1.0
    z = tri[:, :, 2] * sign
    order = np.argsort(z, axis=1)
    s = np.take_along_axis(tri, order[:, :, None], axis=1)
    zs = np.take_along_axis(z, order, axis=1)
    kept = (zs >= z0 * sign).sum(axis=1)
    a, b, c = s[:, 0], s[:, 1], s[:, 2]
    za, zb, zc = zs[:, 0], zs[:, 1], zs[:, 2]
    level = z0 * sign

    def cross(u: npt.NDArray[np.float64], v: npt.NDArray[np.float64], zu: Any, zv: Any) -> Any:
        return u + ((level - zu) / (zv - zu))[:, None] * (v - u)

    whole = np.flatnonzero(kept == 3)
    two, one = np.flatnonzero(kept == 2), np.flatnonzero(kept == 1)
    ab = cross(a[two], b[two], za[two], zb[two])
    ac2 = cross(a[two], c[two], za[two], zc[two])
    ac1 = cross(a[one], c[one], za[one], zc[one])
    bc1 = cross(b[one], c[one], zb[one], zc[one])
    out = np.concatenate(
        [
            tri[whole],
            np.stack([b[two], c[two], ac2], axis=1),
            np.stack([b[two], ac2, ab], axis=1),
            np.stack([c[one], ac1, bc1], axis=1),
        ]
    )
    owner = np.concatenate([whole, two, two, one]).astype(np.int64)
    return out, owner


def _winding_union(
    tri: npt.NDArray[np.float64], facing: npt.NDArray[np.float64]
) -> Polygon | MultiPolygon | None:
    """Where plan triangles ``(F, 3, 3)``, each turned to the side its face ``facing`` (its signed
    plan area), cover with a non-zero winding [m]; None when they cannot be snapped."""
    plan = tri[:, :, :2] / SNAP
    if not np.isfinite(plan).all() or np.abs(plan).max(initial=0.0) > MAX_SNAPPED:
        return None
    snapped = np.round(plan).astype(np.int64)
    a, b, c = snapped[:, 0], snapped[:, 1], snapped[:, 2]
    area2 = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    keep = (np.abs(area2) > 2 * MIN_TRIANGLE_AREA / SNAP**2) & (np.abs(facing) > 2 * MIN_TRIANGLE_AREA)
    snapped, turned = snapped[keep], (area2[keep] > 0) != (facing[keep] > 0)
    if len(snapped) == 0:
        return Polygon()
    snapped[turned] = snapped[turned][:, ::-1]
    return _union_paths([snapped.tolist()])


def as_areal(geometry: BaseGeometry) -> Polygon | MultiPolygon:
    """Keep only the polygonal parts of ``geometry`` (unions can leave stray lines or points)."""
    if isinstance(geometry, Polygon | MultiPolygon):
        return geometry
    parts = [g for g in getattr(geometry, "geoms", ()) if isinstance(g, Polygon) and not g.is_empty]
    parts += [p for g in getattr(geometry, "geoms", ()) if isinstance(g, MultiPolygon) for p in g.geoms]
    if not parts:
        return Polygon()
    return parts[0] if len(parts) == 1 else MultiPolygon(parts)


def largest_polygon(geometry: Polygon | MultiPolygon) -> Polygon:
    """The largest part of a (multi)polygon; the footprint of a space is one piece of floor."""
    if isinstance(geometry, Polygon):
        return geometry
    return max(geometry.geoms, key=lambda p: p.area)


def clean_polygon(polygon: Polygon, tolerance: float = 1e-4) -> Polygon:
    """Drop collinear vertices and slivers left by triangle unions (within ``tolerance`` [m])."""
    simplified = polygon.simplify(tolerance, preserve_topology=True)
    return simplified if isinstance(simplified, Polygon) and not simplified.is_empty else polygon


def interior_point(polygon: Polygon) -> tuple[float, float]:
    """A point inside ``polygon`` and well away from its edges [m].

    The centroid when it is at least half as far from the edges as the pole of inaccessibility
    (so a rectangle gets its middle); the pole itself otherwise (an L-shaped room, whose
    centroid may lie in the corner or outside).
    """
    pole = polylabel(polygon, tolerance=0.01)
    centroid = polygon.centroid
    if polygon.contains(centroid):
        pole_clearance = polygon.exterior.distance(pole)
        for ring in polygon.interiors:
            pole_clearance = min(pole_clearance, ring.distance(pole))
        if polygon.boundary.distance(centroid) >= 0.5 * pole_clearance:
            return float(centroid.x), float(centroid.y)
    return float(pole.x), float(pole.y)


def chord_through(
    geometry: BaseGeometry, center: tuple[float, float], direction: tuple[float, float], reach: float
) -> tuple[float, float] | None:
    """Where the line ``center ± reach·direction`` crosses ``geometry``, nearest ``center``.

    Returns ``(t_min, t_max)``, the parameters [m] along ``direction`` of the piece of the crossing
    that is closest to ``center``, or None when the line misses. Used to find a door's wall
    thickness and mid-plane.
    """
    cx, cy = center
    dx, dy = direction
    line = LineString([(cx - reach * dx, cy - reach * dy), (cx + reach * dx, cy + reach * dy)])
    hit = line.intersection(geometry)
    pieces = [g for g in getattr(hit, "geoms", [hit]) if isinstance(g, LineString) and not g.is_empty]
    if not pieces:
        return None

    def params(piece: LineString) -> tuple[float, float]:
        coords = np.asarray(piece.coords)
        t = (coords[:, 0] - cx) * dx + (coords[:, 1] - cy) * dy
        return float(t.min()), float(t.max())

    spans = sorted(
        (params(p) for p in pieces), key=lambda s: 0.0 if s[0] <= 0 <= s[1] else min(abs(s[0]), abs(s[1]))
    )
    return spans[0]


def point(xy: tuple[float, float]) -> Point:
    """A shapely point from a plain pair."""
    return Point(xy[0], xy[1])
