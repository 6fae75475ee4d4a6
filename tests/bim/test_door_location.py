"""Where a door stands (``bim.doors.locate_door``): by its opening, else its body within the band."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely import STRtree

from birs_core.bim.doors import DoorInput, band_section, locate_door
from birs_core.bim.model import Wall

Mesh = tuple[np.ndarray, np.ndarray]  # verts (V, 3) [m], faces (F, 3)


def box_mesh(x0: float, y0: float, z0: float, x1: float, y1: float, z1: float) -> Mesh:
    """The 8 corners and 12 triangles of an axis-aligned box [m]."""
    verts = np.array([(x, y, z) for z in (z0, z1) for y in (y0, y1) for x in (x0, x1)], dtype=np.float64)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))], dtype=np.int64)
    return verts, faces


def merged(*meshes: Mesh) -> Mesh:
    verts, faces, offset = [], [], 0
    for v, f in meshes:
        verts.append(v)
        faces.append(f + offset)
        offset += len(v)
    return np.concatenate(verts), np.concatenate(faces)


WALL = Wall("W", "IfcWall", "wall", None, (), False, shapely.box(0.0, 6.0, 8.0, 6.14), 0.0, 3.0)


def door(body: Mesh, opening: np.ndarray | None, width: float | None) -> DoorInput:
    matrix = np.eye(4)
    matrix[:2, 3] = (2.5, 6.0)
    return DoorInput(
        global_id="D",
        name="D",
        storey=None,
        matrix=matrix,
        mesh_verts=body[0],
        opening_verts=opening,
        overall_width=width,
        operation_type="NOTDEFINED",
        operation_source="none",
        boundary_spaces=frozenset(),
        mesh_faces=body[1],
        host="W",
    )


def test_the_band_section_of_a_box_is_its_plan_and_of_a_box_overhead_nothing() -> None:
    verts, faces = box_mesh(0.0, 0.0, 0.0, 1.0, 2.0, 3.0)
    section = band_section(verts, faces, 0.1, 1.8)
    assert section[:, 2].min() >= 0.1 - 1e-12 and section[:, 2].max() <= 1.8 + 1e-12
    assert np.ptp(section[:, 0]) == pytest.approx(1.0) and np.ptp(section[:, 1]) == pytest.approx(2.0)
    overhead = box_mesh(0.0, 0.0, 2.1, 1.0, 2.0, 2.2)
    assert len(band_section(*overhead, 0.1, 1.8)) == 0


def test_a_garage_door_without_an_opening_stands_where_its_jambs_are() -> None:
    jambs = merged(box_mesh(2.5, 6.0, 0.0, 2.55, 6.14, 2.1), box_mesh(5.45, 6.0, 0.0, 5.5, 6.14, 2.1))
    body = merged(jambs, box_mesh(2.5, 2.64, 2.1, 5.5, 6.14, 2.2))  # the open panel overhead
    center, width, depth, *_ = locate_door(door(body, None, 3.0), STRtree([WALL.footprint]), [WALL])
    assert tuple(center) == pytest.approx((4.0, 6.07))
    assert (width, depth) == pytest.approx((3.0, 0.14))


def test_an_opening_far_wider_than_its_door_does_not_place_it() -> None:
    """A door in a curtain wall whose opening is the whole curtain wall's, 6 m wide."""
    leaf = box_mesh(1.0, 6.0, 0.0, 1.9, 6.14, 2.1)
    opening, _ = box_mesh(0.5, 5.95, 0.0, 6.5, 6.19, 2.5)
    center, width, *_ = locate_door(door(leaf, opening, 0.9), STRtree([WALL.footprint]), [WALL])
    assert tuple(center) == pytest.approx((1.45, 6.07))
    assert width == pytest.approx(0.9)
