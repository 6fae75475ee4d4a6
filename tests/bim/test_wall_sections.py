"""A wall's footprint is its body's section in the robot's height band (issue 22 item 7).

A brick wall whose storefront holes are part of its body (no IfcOpeningElement) must not cover,
in plan, the glass under its lintel: the wall here is its elevation (an inverted U: two piers
and a lintel from 2.4 m to 3 m over a hole from the floor) extruded through its thickness, or the
same body as a triangle mesh; an IfcWindow of glass, filling no opening, stands in the hole.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import ifcopenshell
import ifcopenshell.api
import ifcopenshell.geom
import numpy as np
import pytest
from shapely.geometry import Point, box

from birs_core.bim.geometry import closed_surface, mesh_section, spans_bands
from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import PassageKind
from birs_core.mapping.grid import FREE, OCCUPIED
from birs_core.mapping.rasterize import rasterize_storey
from tests.bim.tiny_ifc import add_space, body_context, tiny_model

ELEVATION = [(0.0, 0.0), (0.5, 0.0), (0.5, 2.4), (3.5, 2.4), (3.5, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)]
"""The wall's face in the x-z plane [m]: piers 0-0.5 and 3.5-4 m, the storefront hole between."""
THICKNESS = 0.2  # the wall spans y 0-0.2 m, as the tiny model's; its room lies beyond y = 0.2


def _elevation_extruded(ifc: ifcopenshell.file) -> ifcopenshell.entity_instance:
    """The elevation's profile in a vertical plane, extruded horizontally through the wall."""
    points = [ifc.createIfcCartesianPoint(p) for p in [*ELEVATION, ELEVATION[0]]]
    profile = ifc.createIfcArbitraryClosedProfileDef("AREA", None, ifc.createIfcPolyline(points))
    position = ifc.createIfcAxis2Placement3D(  # profile x → world x, profile y → world z
        ifc.createIfcCartesianPoint((0.0, THICKNESS, 0.0)),
        ifc.createIfcDirection((0.0, -1.0, 0.0)),
        ifc.createIfcDirection((1.0, 0.0, 0.0)),
    )
    solid = ifc.createIfcExtrudedAreaSolid(
        profile, position, ifc.createIfcDirection((0.0, 0.0, 1.0)), THICKNESS
    )
    return ifc.createIfcShapeRepresentation(body_context(ifc), "Body", "SweptSolid", [solid])


def storefront(path: Path, *, mesh: bool = False, window: bool = True) -> Path:
    """The tiny model with its wall replaced by the storefront wall, and glass in the hole."""
    ifc = tiny_model(space_bodies=(True, False))
    wall = ifc.by_type("IfcWall")[0]
    representation = _elevation_extruded(ifc)
    if mesh:  # the same body as a triangulated face set: no sweep to read
        settings = ifcopenshell.geom.settings()
        settings.set("use-world-coords", True)
        wall.Representation = ifc.createIfcProductDefinitionShape(None, None, [representation])
        shape: Any = ifcopenshell.geom.create_shape(settings, wall)
        verts = np.asarray(shape.geometry.verts).reshape(-1, 3)
        faces = np.asarray(shape.geometry.faces).reshape(-1, 3)
        representation = ifcopenshell.api.run(
            "geometry.add_mesh_representation",
            ifc,
            context=body_context(ifc),
            vertices=[[tuple(v) for v in verts.tolist()]],
            faces=[[tuple(f) for f in faces.tolist()]],
        )
    wall.Representation = ifc.createIfcProductDefinitionShape(None, None, [representation])
    brick = ifcopenshell.api.run("material.add_material", ifc, name="Brick")
    ifcopenshell.api.run("material.assign_material", ifc, products=[wall], material=brick)
    if window:
        glass = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcWindow", name="Storefront")
        matrix = np.eye(4)
        matrix[:3, 3] = (0.5, 0.09, 0.0)
        ifcopenshell.api.run("geometry.edit_object_placement", ifc, product=glass, matrix=matrix)
        pane = ifcopenshell.api.run(
            "geometry.add_wall_representation",
            ifc,
            context=body_context(ifc),
            length=3.0,
            height=2.4,
            thickness=0.02,
        )
        ifcopenshell.api.run("geometry.assign_representation", ifc, product=glass, representation=pane)
        material = ifcopenshell.api.run("material.add_material", ifc, name="Glass")
        ifcopenshell.api.run("material.assign_material", ifc, products=[glass], material=material)
        storey = ifc.by_type("IfcBuildingStorey")[0]
        ifcopenshell.api.run("spatial.assign_container", ifc, relating_structure=storey, products=[glass])
    ifc.write(str(path))
    return path


@pytest.mark.parametrize("mesh", [False, True], ids=["elevation-extruded", "mesh"])
def test_the_storefront_under_a_lintel_is_glass_on_the_map(tmp_path: Path, mesh: bool) -> None:
    building = read_building(storefront(tmp_path / "storefront.ifc", mesh=mesh))
    wall = next(w for w in building.walls if w.ifc_class == "IfcWall")
    assert wall.footprint.area == pytest.approx(2 * 0.5 * THICKNESS, rel=1e-6)  # the piers, not the lintel
    assert wall.z_max == pytest.approx(3.0)  # the body keeps its height
    window = next(w for w in building.walls if w.ifc_class == "IfcWindow")
    assert window.is_glass and window.footprint.area == pytest.approx(3.0 * 0.02, rel=1e-6)
    grid = rasterize_storey(building, building.storeys[0].global_id)
    glass_at, pier_at = grid.world_to_cell((2.0, 0.1)), grid.world_to_cell((0.25, 0.1))
    assert grid.glass[glass_at[1], glass_at[0]] and grid.cells[glass_at[1], glass_at[0]] == OCCUPIED
    assert not grid.glass[pier_at[1], pier_at[0]] and grid.cells[pier_at[1], pier_at[0]] == OCCUPIED


def test_an_unfilled_storefront_hole_is_no_wall_on_the_map(tmp_path: Path) -> None:
    building = read_building(storefront(tmp_path / "hole.ifc", window=False))
    grid = rasterize_storey(building, building.storeys[0].global_id)
    column, row = grid.world_to_cell((2.0, 0.1))
    assert grid.cells[row, column] != OCCUPIED  # open to the outside: nothing stands in the hole
    assert not any(w.footprint.contains(Point(2.0, 0.1)) for w in building.walls)


def _box(x0: float, x1: float, z0: float, z1: float) -> tuple[np.ndarray, np.ndarray]:
    """A closed box ``[x0, x1] × [0, 1] × [z0, z1]`` as 12 outward triangles."""
    verts = np.array([(x, y, z) for z in (z0, z1) for y in (0.0, 1.0) for x in (x0, x1)], dtype=np.float64)
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (1, 3, 7, 5), (3, 2, 6, 7), (2, 0, 4, 6)]
    faces = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))], dtype=np.int64)
    return verts, faces


def test_the_section_of_a_mesh_is_its_solid_between_the_band_heights() -> None:
    low, _ = _box(0.0, 1.0, 0.0, 3.0)  # a pier through the band
    high, faces = _box(1.5, 4.0, 2.4, 3.0)  # a lintel above the band, clear of the pier
    verts, both = np.concatenate([low, high]), np.concatenate([faces, faces + len(low)])
    assert closed_surface(verts, both)
    section = mesh_section(verts, both, [(0.1, 1.8)])
    assert section is not None and section.symmetric_difference(box(0, 0, 1, 1)).area < 1e-9
    inverted = mesh_section(verts, both[:, ::-1], [(0.1, 1.8)])  # inward normals: the same solid
    assert inverted is not None and inverted.symmetric_difference(box(0, 0, 1, 1)).area < 1e-9
    reaching = mesh_section(verts, both, [(0.1, 1.8), (2.5, 4.2)])  # a storey above meets the lintel
    lintel = box(0, 0, 1, 1).union(box(1.5, 0, 4, 1))
    assert reaching is not None and reaching.symmetric_difference(lintel).area < 1e-9
    assert mesh_section(verts, both[1:], [(0.1, 1.8)]) is None  # an open surface bounds nothing


def test_a_body_spanning_the_band_is_known_without_its_section() -> None:
    pier, faces = _box(0.0, 1.0, 0.0, 3.0)
    lintel, _ = _box(1.5, 4.0, 2.4, 3.0)
    assert spans_bands(pier, faces, [(0.1, 1.8)])
    assert not spans_bands(lintel, faces, [(0.1, 1.8)])  # its underside is above the band's floor
    assert not spans_bands(pier, faces, [(0.1, 1.8), (3.1, 4.8)])  # the storey above is not crossed


def between_rooms(path: Path, *, mesh: bool = False, window: bool = False) -> Path:
    """The storefront wall between its room and a hall behind it: an archway built into the body."""
    storefront(path, mesh=mesh, window=window)
    ifc = ifcopenshell.open(str(path))
    add_space(ifc, "HALL", (0.0, -3.0), (4.0, 3.0))  # on the wall's other side, y -3 to 0
    ifc.write(str(path))
    return path


@pytest.mark.parametrize("mesh", [False, True], ids=["elevation-extruded", "mesh"])
def test_an_archway_built_into_a_walls_body_is_a_passage_cut_on_the_map(tmp_path: Path, mesh: bool) -> None:
    """The hole reaches the floor and the lintel is above the band: the rooms are joined through it."""
    building = read_building(between_rooms(tmp_path / "arch.ifc", mesh=mesh))
    wall = next(w for w in building.walls if not w.is_glass)
    (passage,) = [p for p in building.passages if p.kind is PassageKind.OPENING]
    names = {s.global_id: s.name for s in building.spaces}
    assert sorted(names[g] for g in passage.spaces) == ["HALL", "S0"]
    assert passage.global_id == f"{wall.global_id}-hole1" and passage.name == "opening in W"
    assert passage.width == pytest.approx(3.0, abs=0.02)  # between the piers
    assert passage.depth == pytest.approx(THICKNESS, abs=0.01)
    assert passage.center == pytest.approx((2.0, 0.1), abs=0.01)
    grid = rasterize_storey(building, building.storeys[0].global_id)
    column, row = grid.world_to_cell((2.0, 0.1))
    assert grid.cells[row, column] == FREE  # driven through
    pier_column, pier_row = grid.world_to_cell((0.25, 0.1))
    assert grid.cells[pier_row, pier_column] == OCCUPIED


def test_glass_in_the_hole_or_a_sill_in_the_band_is_no_passage(tmp_path: Path) -> None:
    """A storefront's glass stands in the hole; a window hole with its sill above the band's floor
    leaves the wall's solid in the band there."""
    glazed = read_building(between_rooms(tmp_path / "glazed.ifc", window=True))
    assert not [p for p in glazed.passages if p.kind is PassageKind.OPENING]
    path = between_rooms(tmp_path / "sill.ifc")
    ifc = ifcopenshell.open(str(path))
    (shape,) = ifc.by_type("IfcWall")[0].Representation.Representations
    (solid,) = shape.Items  # the wall's elevation, extruded: now a face with a window hole in it
    ring = [(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0), (0.0, 0.0)]
    window = [(0.5, 0.5), (0.5, 2.4), (3.5, 2.4), (3.5, 0.5), (0.5, 0.5)]  # its sill 0.5 m up

    def polyline(points: list[tuple[float, float]]) -> ifcopenshell.entity_instance:
        return ifc.createIfcPolyline([ifc.createIfcCartesianPoint(p) for p in points])

    solid.SweptArea = ifc.createIfcArbitraryProfileDefWithVoids(
        "AREA", None, polyline(ring), [polyline(window)]
    )
    ifc.write(str(path))
    sill = read_building(path)
    assert not [p for p in sill.passages if p.kind is PassageKind.OPENING]
