"""Mesh footprints united by Clipper (``geometry.union_of_triangles``) are GEOS's union of the same triangles.

Before, ``mesh_footprint`` handed every snapped triangle to ``shapely.union_all``; the reference
below is that code. Every mesh of every shared model (sweeps off, so every body is meshed) must
give the same region within 1e-6 m² + 1e-6 × area (rounding a crossing to the 1 µm grid moves an
edge by at most half a micrometre), and the small cases show what the union must get right:
mixed orientations, holes, islands in holes, duplicates, many batches. (The seams between
batches that the closing fills are caught by AC20-FZK-Haus's railings: 7 slits of 1 µm without it.)
"""

from __future__ import annotations

import ifcopenshell
import numpy as np
import numpy.typing as npt
import pytest
import shapely
from shapely.geometry import MultiPolygon, Polygon

from birs_core.bim.geometry import (
    SNAP,
    UNION_BATCH,
    as_areal,
    mesh_footprint,
    union_of_polygons,
    union_of_triangles,
    upward_faces,
)
from birs_core.bim.shapes import triangulate
from tests.bim.test_sweeps import MESHED
from tests.conftest import SHARED_MODELS, shared_model


def geos_footprint(verts: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> Polygon | MultiPolygon:
    """The footprint as ``mesh_footprint`` computed it before: GEOS's union of the snapped triangles."""
    if len(faces) == 0:
        return Polygon()
    faces = faces[upward_faces(verts, faces)]
    tri = np.round(verts[faces][:, :, :2] / SNAP) * SNAP
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    area2 = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    tri = tri[np.abs(area2) > 2e-8]
    if len(tri) == 0:
        return Polygon()
    union = shapely.union_all(shapely.polygons(np.concatenate([tri, tri[:, :1]], axis=1)))
    return as_areal(shapely.make_valid(union).buffer(0))


def assert_same_region(
    found: Polygon | MultiPolygon, expected: Polygon | MultiPolygon, label: object
) -> None:
    assert found.is_valid, label
    assert found.is_empty == expected.is_empty, label
    difference = shapely.symmetric_difference(found, expected).area
    assert difference <= 1e-6 + 1e-6 * expected.area, (label, difference, expected.area)


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_every_mesh_of_a_shared_model_has_the_footprint_geos_gave_it(name: str) -> None:
    ifc = ifcopenshell.open(str(shared_model(name)))
    elements = [e for cls in (*MESHED, "IfcRailing") for e in ifc.by_type(cls)]
    meshes = triangulate(ifc, elements, sweeps=False)
    assert meshes
    for gid, mesh in meshes.items():
        assert_same_region(
            mesh_footprint(mesh.verts, mesh.faces), geos_footprint(mesh.verts, mesh.faces), gid
        )


def _units(triangles: list[list[tuple[float, float]]]) -> npt.NDArray[np.int64]:
    return np.round(np.asarray(triangles, dtype=np.float64) / SNAP).astype(np.int64)


def test_overlapping_triangles_of_either_orientation_unite_to_their_union() -> None:
    triangles = [
        [(0, 0), (2, 0), (0, 2)],
        [(2, 2), (2, 0), (0, 2)],
        [(1, 1), (3, 1), (1, 3)],
    ]  # the 2nd clockwise
    found = union_of_triangles(_units(triangles))
    expected = shapely.union_all([Polygon(t) for t in triangles])
    assert_same_region(found, expected, "overlap")
    assert found.area == pytest.approx(4.0 + 2.0 - 1.0)


def test_a_frame_of_triangles_keeps_its_hole_and_an_island_in_it() -> None:
    def square(x0: float, y0: float, x1: float, y1: float) -> list[list[tuple[float, float]]]:
        return [[(x0, y0), (x1, y0), (x1, y1)], [(x0, y0), (x1, y1), (x0, y1)]]

    frame = square(0, 0, 6, 1) + square(0, 5, 6, 6) + square(0, 0, 1, 6) + square(5, 0, 6, 6)
    island = square(2.5, 2.5, 3.5, 3.5)
    found = union_of_triangles(_units(frame + island))
    assert isinstance(found, MultiPolygon) and len(found.geoms) == 2
    ring = max(found.geoms, key=lambda p: p.area)
    assert len(ring.interiors) == 1 and Polygon(ring.interiors[0]).area == pytest.approx(16.0)
    assert found.area == pytest.approx(36.0 - 16.0 + 1.0)


def test_a_fine_triangulation_with_every_triangle_twice_unites_without_seams() -> None:
    """Far more triangles than one batch: the batches' results must meet with no sliver between them."""
    n = 24
    x, y = np.meshgrid(np.linspace(0.0, 3.0, n + 1), np.linspace(0.0, 2.0, n + 1), indexing="ij")
    corners = np.stack([x, y], axis=-1)
    a, b, c, d = corners[:-1, :-1], corners[1:, :-1], corners[1:, 1:], corners[:-1, 1:]
    lower = np.stack([a, b, c], axis=2).reshape(-1, 3, 2)
    upper = np.stack([a, c, d], axis=2).reshape(-1, 3, 2)
    skew = np.stack([a, b, d], axis=2).reshape(-1, 3, 2)  # overlaps both: crossings off the grid
    triangles = np.concatenate([lower, upper, upper[:, ::-1], skew])
    assert len(triangles) > 4 * UNION_BATCH
    found = union_of_triangles(np.round(triangles / SNAP).astype(np.int64))
    assert isinstance(found, Polygon) and not found.interiors
    assert found.area == pytest.approx(6.0, abs=1e-9)


def test_triangles_without_plan_area_give_an_empty_footprint() -> None:
    assert union_of_triangles(_units([[(0, 0), (1, 1), (2, 2)]])).is_empty


def test_a_mesh_with_a_coordinate_out_of_range_has_no_footprint() -> None:
    faces = np.array([[0, 1, 2]])
    for bad in (np.nan, np.inf, 1e12):
        verts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [bad, 1.0, 0.0]])
        assert mesh_footprint(verts, faces).is_empty


# -- several bodies' footprints (a curtain wall's parts, a stair's flights and railings) --------------


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_the_parts_of_every_curtain_wall_and_stair_unite_as_geos_unites_them(name: str) -> None:
    ifc = ifcopenshell.open(str(shared_model(name)))
    wholes = [*ifc.by_type("IfcCurtainWall"), *ifc.by_type("IfcStair"), *ifc.by_type("IfcRamp")]
    groups = [
        [whole, *(p for rel in whole.IsDecomposedBy or () for p in rel.RelatedObjects)] for whole in wholes
    ]
    meshes = triangulate(ifc, [e for group in groups for e in group])
    compared = 0
    for whole, group in zip(wholes, groups, strict=True):
        footprints = [meshes[e.GlobalId].footprint for e in group if e.GlobalId in meshes]
        if len(footprints) < 2:
            continue
        expected = as_areal(shapely.union_all(footprints))
        assert_same_region(union_of_polygons(footprints), expected, whole.GlobalId)
        compared += 1
    if name in ("AC22-Space-CurtainWall-01.ifc", "Duplex_A_20110907.ifc", "Office_A_20110811.ifc"):
        assert compared  # a curtain wall of plates and mullions, stairs of flights and railings


def test_a_polygon_in_the_hole_of_another_fills_only_its_own_part_of_the_hole() -> None:
    frame = Polygon([(0, 0), (6, 0), (6, 6), (0, 6)], [[(1, 1), (1, 5), (5, 5), (5, 1)]])  # hole wound CCW
    island = Polygon([(2, 2), (3, 2), (3, 3), (2, 3)])
    bar = Polygon([(-1, 2.5), (7, 2.5), (7, 3.5), (-1, 3.5)])  # across frame, hole and island
    found = union_of_polygons([frame, MultiPolygon([island]), bar])
    expected = shapely.union_all([frame, island, bar])
    assert_same_region(found, expected, "frame")
    assert found.area == pytest.approx(expected.area)


def test_no_polygons_unite_to_an_empty_footprint() -> None:
    assert union_of_polygons([Polygon(), MultiPolygon()]).is_empty
