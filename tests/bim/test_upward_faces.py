"""A closed mesh's footprint from its upward faces alone: the same footprint, half the union.

``geometry.upward_faces`` keeps only the faces whose normal points up when every edge of the mesh
is walked once each way (closed, consistently oriented), whichever way the mesh is oriented, and
every face otherwise. Meshes here are unwelded, as ifcopenshell gives them (``weld-vertices`` off).
"""

from __future__ import annotations

import ifcopenshell
import numpy as np
import numpy.typing as npt
import pytest

from birs_core.bim.geometry import UPWARD_MIN_FACES, mesh_footprint, upward_faces
from birs_core.bim.shapes import triangulate
from tests.conftest import shared_model

Mesh = tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]


def _grid_face(
    origin: tuple[float, ...], u: tuple[float, ...], v: tuple[float, ...], n: int
) -> list[list[float]]:
    """Triangles (unwelded corners) of the parallelogram origin + [0,1]u + [0,1]v, n × n cells, wound u then v."""
    o, du, dv = np.asarray(origin), np.asarray(u) / n, np.asarray(v) / n
    triangles = []
    for i in range(n):
        for j in range(n):
            a = o + i * du + j * dv
            triangles += [[a, a + du, a + du + dv], [a, a + du + dv, a + dv]]
    return triangles


def _box(x0: float, y0: float, size: tuple[float, float, float], n: int = 6, *, top: bool = True) -> Mesh:
    """A box with outward normals, each side split into n × n cells; without its top when ``top`` is False."""
    sx, sy, sz = size
    sides = [
        ((x0, y0, 0.0), (0.0, sy, 0.0), (sx, 0.0, 0.0)),  # bottom, normal -z
        ((x0, y0, sz), (sx, 0.0, 0.0), (0.0, sy, 0.0)),  # top, normal +z
        ((x0, y0, 0.0), (sx, 0.0, 0.0), (0.0, 0.0, sz)),  # south, normal -y
        ((x0, y0 + sy, 0.0), (0.0, 0.0, sz), (sx, 0.0, 0.0)),  # north, normal +y
        ((x0, y0, 0.0), (0.0, 0.0, sz), (0.0, sy, 0.0)),  # west, normal -x
        ((x0 + sx, y0, 0.0), (0.0, sy, 0.0), (0.0, 0.0, sz)),  # east, normal +x
    ]
    triangles = [t for k, side in enumerate(sides) if top or k != 1 for t in _grid_face(*side, n)]
    verts = np.asarray(triangles, dtype=np.float64).reshape(-1, 3)
    return verts, np.arange(len(verts), dtype=np.int64).reshape(-1, 3)


def _join(*meshes: Mesh) -> Mesh:
    verts = np.concatenate([v for v, _ in meshes])
    offsets = np.cumsum([0] + [len(v) for v, _ in meshes[:-1]])
    return verts, np.concatenate([f + o for (_, f), o in zip(meshes, offsets, strict=True)])


def _same_footprint(verts: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> float:
    """The area where the footprint from the kept faces and the one from every face differ [m²]."""
    every = mesh_footprint(verts, faces)
    kept = mesh_footprint(verts, faces[upward_faces(verts, faces)])
    return float(every.symmetric_difference(kept).area)


def test_a_closed_box_keeps_only_its_top_and_the_footprint_is_the_same() -> None:
    verts, faces = _box(1.0, 2.0, (3.0, 0.5, 2.7))
    assert len(faces) >= UPWARD_MIN_FACES
    kept = upward_faces(verts, faces)
    assert kept.sum() == 2 * 6 * 6  # the top's triangles, nothing else
    assert np.allclose(verts[faces[kept]][:, :, 2], 2.7)
    assert _same_footprint(verts, faces) < 1e-12


def test_a_box_wound_inwards_keeps_its_bottom_which_projects_the_same() -> None:
    verts, faces = _box(0.0, 0.0, (2.0, 1.0, 1.0))
    inward = faces[:, ::-1].copy()
    kept = upward_faces(verts, inward)
    assert kept.sum() == 2 * 6 * 6 and np.allclose(verts[inward[kept]][:, :, 2], 0.0)
    assert _same_footprint(verts, inward) < 1e-12


def test_an_open_box_keeps_every_face() -> None:
    verts, faces = _box(0.0, 0.0, (2.0, 1.0, 1.0), top=False)
    assert upward_faces(verts, faces).all()


def test_two_overlapping_closed_boxes_of_an_l_keep_their_tops_and_unite_to_the_l() -> None:
    verts, faces = _join(_box(0.0, 0.0, (4.0, 1.0, 1.0)), _box(0.0, 0.0, (1.0, 3.0, 1.5)))
    assert upward_faces(verts, faces).sum() == 2 * 2 * 6 * 6
    assert mesh_footprint(verts, faces).area == pytest.approx(4.0 + 3.0 - 1.0)
    assert _same_footprint(verts, faces) < 1e-12


def test_a_box_given_twice_keeps_every_face() -> None:
    box = _box(0.0, 0.0, (2.0, 1.0, 1.0))
    verts, faces = _join(box, box)  # every edge walked twice each way: not a surface BIRS can reason on
    assert upward_faces(verts, faces).all()


def test_a_box_whose_two_halves_disagree_on_orientation_keeps_every_face() -> None:
    verts, faces = _box(0.0, 0.0, (2.0, 1.0, 1.0))
    flipped = faces.copy()
    flipped[: len(faces) // 2] = flipped[: len(faces) // 2, ::-1]
    assert upward_faces(verts, flipped).all()


def test_a_small_mesh_keeps_every_face() -> None:
    verts, faces = _box(0.0, 0.0, (2.0, 1.0, 1.0), n=1)
    assert len(faces) < UPWARD_MIN_FACES and upward_faces(verts, faces).all()


@pytest.mark.parametrize(
    ("name", "closed"),
    [
        ("Office_A_20110811.ifc", True),  # closed railings and spaces: upward faces only
        ("AC20-FZK-Haus.ifc", True),
        ("Duplex_A_20110907.ifc", False),  # railings are open surface models, flights touching shells
        ("AC20-Institute-Var-2.ifc", False),
    ],
)
def test_every_large_mesh_of_a_shared_model_has_the_footprint_of_all_its_faces(
    name: str, closed: bool
) -> None:
    ifc = ifcopenshell.open(str(shared_model(name)))
    classes = ("IfcRailing", "IfcStair", "IfcStairFlight", "IfcSpace", "IfcMember", "IfcWall", "IfcSlab")
    meshes = triangulate(ifc, [e for c in classes for e in ifc.by_type(c)], sweeps=False)
    large = [m for m in meshes.values() if len(m.faces) >= UPWARD_MIN_FACES]
    assert large, "no large mesh to compare"
    assert any(not upward_faces(m.verts, m.faces).all() for m in large) == closed
    for mesh in large:
        area = mesh_footprint(mesh.verts, mesh.faces).area
        assert _same_footprint(mesh.verts, mesh.faces) <= 1e-6 + 1e-6 * area
