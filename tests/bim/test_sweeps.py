"""Bodies read as sweeps (``bim.sweeps``) have the footprint and height range of ifcopenshell's mesh.

Every body the sweep path accepts on every shared model is compared with the mesh BIRS made of it
before (``shapes.triangulate(..., sweeps=False)``: CGAL, then Open CASCADE); small IFCs built
here show each accepted form, and that each refused form is meshed exactly as before.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import ifcopenshell
import ifcopenshell.api
import ifcopenshell.geom
import ifcopenshell.ifcopenshell_wrapper as wrapper
import ifcopenshell.util.unit
import numpy as np
import pytest
import shapely

from birs_core.bim.elements import placement_matrix
from birs_core.bim.shapes import Mesh, triangulate
from birs_core.bim.sweeps import ATTRIBUTE_POSITIONS, sweep_bodies
from tests.conftest import SHARED_MODELS, shared_model

Entity = ifcopenshell.entity_instance
MESHED = (  # what ifc_io meshes: bench/extract.py's classes and the openings of doors and glass
    "IfcSpace",
    "IfcWall",
    "IfcCurtainWall",
    "IfcPlate",
    "IfcMember",
    "IfcColumn",
    "IfcDoor",
    "IfcStair",
    "IfcStairFlight",
    "IfcRamp",
    "IfcRampFlight",
    "IfcTransportElement",
    "IfcOpeningElement",
)
Z_TOLERANCE = 1e-6  # [m]


def assert_same_plan(sweep: Mesh, mesh: Mesh, label: object) -> None:
    """Footprints within 1e-6 m² + 1e-6 × area of each other, height ranges within 1e-6 m."""
    difference = shapely.symmetric_difference(sweep.footprint, mesh.footprint).area
    assert difference <= 1e-6 + 1e-6 * mesh.footprint.area, (label, difference, mesh.footprint.area)
    assert sweep.z_range == pytest.approx(mesh.z_range, abs=Z_TOLERANCE), label
    # a clipping read as its first operand is what Open CASCADE's pass 2 made of it (booleans skipped)
    assert mesh.unclipped or not sweep.unclipped, label
    assert len(sweep.faces) == 0 and len(mesh.faces) > 0, label  # the one read, the other meshed


# -- the shared models ----------------------------------------------------------------------------

# The share of bodies of these classes each model's sweep path must accept (what it accepts today,
# rounded down): a change that silently falls back to meshing fails here.
MINIMUM_SHARE: dict[str, dict[str, float]] = {
    "Office_A_20110811.ifc": {"IfcWall": 1.0, "IfcSpace": 1.0, "IfcDoor": 1.0, "IfcOpeningElement": 0.99},
    "Duplex_A_20110907.ifc": {
        "IfcWall": 0.98,  # 4 clipped walls; 1 IfcFaceBasedSurfaceModel meshed
        "IfcSpace": 0.9,
        "IfcDoor": 1.0,
        "IfcOpeningElement": 0.95,  # 2 composite curves with trimmed segments meshed
        "IfcMember": 1.0,
    },
    "AC22-Space-CurtainWall-01.ifc": {
        "IfcWall": 1.0,
        "IfcPlate": 1.0,
        "IfcMember": 1.0,
    },  # 8 clipped mullions
    "smallhouse_revit2016.ifc": {"IfcWall": 1.0, "IfcSpace": 1.0, "IfcDoor": 1.0, "IfcOpeningElement": 1.0},
    "AC20-Institute-Var-2.ifc": {"IfcWall": 1.0, "IfcOpeningElement": 1.0},  # 10 walls clipped by the roof
    "AC20-FZK-Haus.ifc": {"IfcWall": 1.0, "IfcOpeningElement": 1.0},
    "Ifc4_SampleHouse.ifc": {"IfcSpace": 1.0, "IfcOpeningElement": 1.0, "IfcWall": 0.4, "IfcMember": 0.75},
    "xbim_House_broken_door_geometry.ifc": {
        "IfcWall": 1.0,
        "IfcSpace": 1.0,
        "IfcColumn": 1.0,
    },  # composite curves
}


def _bodies(ifc: ifcopenshell.file) -> list[Entity]:
    found: dict[int, Entity] = {}
    for cls in MESHED:
        for element in ifc.by_type(cls):
            if element.Representation is not None:
                found.setdefault(element.id(), element)
    return list(found.values())


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_every_body_read_as_a_sweep_has_the_footprint_and_heights_of_its_mesh(name: str) -> None:
    ifc = ifcopenshell.open(str(shared_model(name)))
    bodies = _bodies(ifc)
    swept = triangulate(ifc, bodies)
    accepted = [e for e in bodies if e.GlobalId in swept and len(swept[e.GlobalId].faces) == 0]
    meshed = triangulate(ifc, accepted, sweeps=False)
    for element in accepted:
        assert element.GlobalId in meshed, element  # ifcopenshell builds every body read as a sweep
        assert_same_plan(swept[element.GlobalId], meshed[element.GlobalId], element)
    read = {e.GlobalId for e in accepted}
    print(f"{name}: {len(read)} of {len(bodies)} bodies read as sweeps")
    for cls, minimum in MINIMUM_SHARE.get(name, {}).items():
        of_class = [e.GlobalId for e in bodies if e.is_a(cls)]
        taken = sum(gid in read for gid in of_class)
        print(f"  {cls}: {taken} of {len(of_class)}")
        assert taken >= minimum * len(of_class), (cls, taken, len(of_class))


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_the_placement_chain_is_elements_placement_matrix(name: str) -> None:
    """sweeps composes placements with its own reader of IfcAxis2Placement (4x faster): the same matrices."""
    from birs_core.bim import sweeps

    ifc = ifcopenshell.open(str(shared_model(name)))
    matrices: dict[int, np.typing.NDArray[np.float64]] = {}
    known = sweeps._Known()
    compared = 0
    for product in ifc.by_type("IfcProduct"):
        placement = product.ObjectPlacement
        if placement is None or not placement.is_a("IfcLocalPlacement"):
            continue
        ours = sweeps._world(placement, known)
        assert ours is not None, product
        np.testing.assert_allclose(ours, placement_matrix(product, 1.0, matrices), rtol=0, atol=1e-12)
        compared += 1
    assert compared > 0


def test_attribute_positions_match_every_schema() -> None:
    for schema in ("IFC2X3", "IFC4", "IFC4X3_ADD2"):
        declarations = wrapper.schema_by_name(schema)
        for (entity, attribute), position in ATTRIBUTE_POSITIONS.items():
            try:
                declaration = declarations.declaration_by_name(entity)
            except RuntimeError:
                assert schema == "IFC2X3" and entity in (
                    "IfcIndexedPolyCurve",
                    "IfcCartesianPointList2D",
                    "IfcCompositeCurveOnSurface",
                )
                continue
            assert declaration.attribute_index(attribute) == position, (schema, entity, attribute)


# -- small models -----------------------------------------------------------------------------------


class Model:
    """A project with one storey, a Body context and helpers writing geometry in the project unit."""

    def __init__(self, version: str = "IFC4", prefix: str | None = None, wcs: Sequence[float] = (0, 0, 0)):
        ifc = ifcopenshell.api.run("project.create_file", version=version)
        self.ifc = ifc
        if version == "IFC2X3":  # owner histories are required: the api takes the file's first user
            person = ifcopenshell.api.run("owner.add_person", ifc)
            organisation = ifcopenshell.api.run("owner.add_organisation", ifc)
            ifcopenshell.api.run(
                "owner.add_person_and_organisation", ifc, person=person, organisation=organisation
            )
            ifcopenshell.api.run("owner.add_application", ifc)
        project = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcProject", name="Sweeps")
        length = ifcopenshell.api.run("unit.add_si_unit", ifc, unit_type="LENGTHUNIT", prefix=prefix)
        ifcopenshell.api.run("unit.assign_unit", ifc, units=[length])
        model = ifcopenshell.api.run("context.add_context", ifc, context_type="Model")
        model.WorldCoordinateSystem = self.axes(wcs)
        self.body = ifcopenshell.api.run(
            "context.add_context",
            ifc,
            context_type="Model",
            context_identifier="Body",
            target_view="MODEL_VIEW",
            parent=model,
        )
        building = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcBuilding", name="B")
        self.storey = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcBuildingStorey", name="S")
        ifcopenshell.api.run("aggregate.assign_object", ifc, relating_object=project, products=[building])
        ifcopenshell.api.run("aggregate.assign_object", ifc, relating_object=building, products=[self.storey])

    def point(self, *xyz: float) -> Entity:
        return self.ifc.createIfcCartesianPoint([float(v) for v in xyz])

    def direction(self, *xyz: float) -> Entity:
        return self.ifc.createIfcDirection([float(v) for v in xyz])

    def axes(
        self,
        origin: Sequence[float] = (0, 0, 0),
        z: Sequence[float] | None = None,
        x: Sequence[float] | None = None,
    ) -> Entity:
        return self.ifc.createIfcAxis2Placement3D(
            self.point(*origin),
            None if z is None else self.direction(*z),
            None if x is None else self.direction(*x),
        )

    def polyline(self, points: Sequence[tuple[float, float]]) -> Entity:
        return self.ifc.createIfcPolyline([self.point(*p) for p in [*points, points[0]]])

    def profile(self, outer: Entity, *inner: Entity) -> Entity:
        if inner:
            return self.ifc.createIfcArbitraryProfileDefWithVoids("AREA", None, outer, list(inner))
        return self.ifc.createIfcArbitraryClosedProfileDef("AREA", None, outer)

    def rectangle(self, x: float, y: float, at: tuple[float, float] = (0, 0), angle: float = 0.0) -> Entity:
        position = self.ifc.createIfcAxis2Placement2D(
            self.point(*at), self.direction(math.cos(angle), math.sin(angle))
        )
        return self.ifc.createIfcRectangleProfileDef("AREA", None, position, float(x), float(y))

    def extrusion(
        self,
        profile: Entity,
        depth: float,
        position: Entity | None = None,
        direction: Sequence[float] = (0, 0, 1),
    ) -> Entity:
        return self.ifc.createIfcExtrudedAreaSolid(
            profile, position or self.axes(), self.direction(*direction), float(depth)
        )

    def element(
        self, items: Sequence[Entity], placement: Entity | None = None, cls: str = "IfcWall"
    ) -> Entity:
        element = ifcopenshell.api.run("root.create_entity", self.ifc, ifc_class=cls, name=cls)
        ifcopenshell.api.run(
            "spatial.assign_container", self.ifc, relating_structure=self.storey, products=[element]
        )
        element.ObjectPlacement = placement or self.ifc.createIfcLocalPlacement(None, self.axes())
        representation = self.ifc.createIfcShapeRepresentation(self.body, "Body", "SweptSolid", list(items))
        ifcopenshell.api.run(
            "geometry.assign_representation", self.ifc, product=element, representation=representation
        )
        return element

    def mapped(
        self, items: Sequence[Entity], origin: Entity, target_origin: Sequence[float], scale: float | None
    ) -> Entity:
        source = self.ifc.createIfcRepresentationMap(
            origin, self.ifc.createIfcShapeRepresentation(self.body, "Body", "SweptSolid", list(items))
        )
        target = self.ifc.createIfcCartesianTransformationOperator3D(
            None, None, self.point(*target_origin), scale, None
        )
        return self.ifc.createIfcMappedItem(source, target)


def _rotated_offset_chain(m: Model) -> Entity:
    """A placement 30° about z and 1.2 m up, relative to one at (5, -3, 0) turned 90°."""
    outer = m.ifc.createIfcLocalPlacement(None, m.axes((5, -3, 0), (0, 0, 1), (0, 1, 0)))
    angle = math.radians(30)
    return m.ifc.createIfcLocalPlacement(
        outer, m.axes((1, 2, 1.2), (0, 0, 1), (math.cos(angle), math.sin(angle), 0))
    )


def _rectangle_rotated_position(m: Model) -> list[Entity]:
    angle = math.radians(25)
    solid = m.extrusion(
        m.rectangle(2.0, 0.3, (1.0, 0.5), math.radians(30)),
        3.0,
        m.axes((0.5, 0, 0.2), (0, 0, 1), (math.cos(angle), math.sin(angle), 0)),
    )
    return [solid]


def _polyline_downwards(m: Model) -> list[Entity]:
    outline = m.polyline([(0, 0), (4, 0), (4, 1), (1, 1), (1, 3), (0, 3)])
    return [m.extrusion(m.profile(outline), 2.5, m.axes((0, 0, 2.5)), (0, 0, -1))]


def _indexed_lines(m: Model) -> list[Entity]:
    points = m.ifc.createIfcCartesianPointList2D([(0.0, 0.0), (3.0, 0.0), (3.0, 2.0), (0.5, 2.5)])
    segments = [m.ifc.createIfcLineIndex((1, 2, 3)), m.ifc.createIfcLineIndex((3, 4, 1))]
    return [m.extrusion(m.profile(m.ifc.createIfcIndexedPolyCurve(points, segments, False)), 2.0)]


def _indexed_without_segments(m: Model) -> list[Entity]:
    points = m.ifc.createIfcCartesianPointList2D([(0.0, 0.0), (3.0, 0.0), (3.0, 2.0), (0.0, 0.0)])
    return [m.extrusion(m.profile(m.ifc.createIfcIndexedPolyCurve(points, None, False)), 2.0)]


def _with_voids(m: Model) -> list[Entity]:
    outer = m.polyline([(0, 0), (4, 0), (4, 4), (0, 4)])
    inner = m.polyline([(1, 1), (1, 2), (2, 2), (2, 1)])
    return [m.extrusion(m.profile(outer, inner), 3.0)]


def _mapped_item(m: Model, scale: float | None = 1.0) -> list[Entity]:
    frame = m.extrusion(
        m.profile(m.polyline([(0, 0), (1, 0), (1, 2), (0.9, 2), (0.9, 0.1), (0, 0.1)])),
        0.05,
        m.axes((0, 0, 0), (0, 1, 0), (1, 0, 0)),
    )
    leaf = m.extrusion(m.rectangle(0.8, 0.04, (0.45, 0.02)), 2.0)
    return [m.mapped([frame, leaf], m.axes((0.3, 0.1, 0), (0, 0, 1), (0, 1, 0)), (1.0, 2.0, 0.5), scale)]


def _vertical_profile_extruded_across(m: Model) -> list[Entity]:
    """An opening: a rectangle in a vertical plane, extruded horizontally through a wall."""
    return [m.extrusion(m.rectangle(0.9, 2.1, (0.45, 1.05)), 0.3, m.axes((2, 0.1, 0), (0, -1, 0), (1, 0, 0)))]


def _clipped_by_a_half_space(m: Model) -> list[Entity]:
    """A wall whose top is cut by a sloped plane (a roof): read as the unclipped extrusion."""
    wall = m.extrusion(m.rectangle(4.0, 0.2, (2.0, 0.1)), 3.0)
    plane = m.ifc.createIfcPlane(m.axes((0, 0, 2.5), (0, 0.3, 1), (1, 0, 0)))
    return [
        m.ifc.createIfcBooleanClippingResult("DIFFERENCE", wall, m.ifc.createIfcHalfSpaceSolid(plane, False))
    ]


def _clipped_twice_by_bounded_half_spaces(m: Model) -> list[Entity]:
    """Revit's gable: a clipping of a clipping, each by a polygonal bounded half-space."""
    wall = m.extrusion(m.profile(m.polyline([(0, 0), (5, 0), (5, 0.3), (0, 0.3)])), 4.0)
    clipped = wall
    for x, normal in ((0.0, (0.5, 0, 1)), (5.0, (-0.5, 0, 1))):
        plane = m.ifc.createIfcPlane(m.axes((x, 0, 2.5), normal, (0, 1, 0)))
        boundary = m.polyline([(-1, -1), (6, -1), (6, 2), (-1, 2)])
        space = m.ifc.createIfcPolygonalBoundedHalfSpace(plane, False, m.axes((0, 0, 0)), boundary)
        clipped = m.ifc.createIfcBooleanClippingResult("DIFFERENCE", clipped, space)
    return [clipped]


def _difference_of_a_solid(m: Model) -> list[Entity]:
    """xbim House's walls: an IfcBooleanResult DIFFERENCE whose second operand is another solid."""
    wall = m.extrusion(m.rectangle(4.0, 0.3, (2.0, 0.15)), 3.0)
    notch = m.extrusion(m.rectangle(1.0, 1.0, (2.0, 0.15)), 1.0, m.axes((0, 0, 2.5)))
    return [m.ifc.createIfcBooleanResult("DIFFERENCE", wall, notch)]


def _segment(m: Model, curve: Entity, same_sense: bool = True) -> Entity:
    return m.ifc.createIfcCompositeCurveSegment("CONTINUOUS", same_sense, curve)


def _open_polyline(m: Model, points: Sequence[tuple[float, float]]) -> Entity:
    return m.ifc.createIfcPolyline([m.point(*p) for p in points])


def _composite_with_a_reversed_segment(m: Model, kind: str = "IfcCompositeCurve") -> list[Entity]:
    """xbim House's walls and spaces: polyline segments, here one written backwards (SameSense false)."""
    segments = [
        _segment(m, _open_polyline(m, [(0, 0), (4, 0), (4, 1)])),
        _segment(m, _open_polyline(m, [(1, 3), (1, 1), (4, 1)]), same_sense=False),  # runs 4,1 → 1,1 → 1,3
        _segment(m, _open_polyline(m, [(1, 3), (0, 3), (0, 0)])),
    ]
    return [m.extrusion(m.profile(m.ifc.create_entity(kind, segments, False)), 2.5)]


def _composite_of_an_indexed_curve(m: Model) -> list[Entity]:
    """A composite of a line-only indexed poly curve and a polyline, as the void of a profile."""
    points = m.ifc.createIfcCartesianPointList2D([(1.0, 1.0), (1.0, 2.0), (2.0, 2.0)])
    indexed = m.ifc.createIfcIndexedPolyCurve(points, [m.ifc.createIfcLineIndex((1, 2, 3))], False)
    inner = m.ifc.createIfcCompositeCurve(
        [_segment(m, indexed), _segment(m, _open_polyline(m, [(2, 2), (2, 1), (1, 1)]))], False
    )
    return [m.extrusion(m.profile(m.polyline([(0, 0), (4, 0), (4, 4), (0, 4)]), inner), 3.0)]


CLIPPED = {"clipped by a half-space", "clipped twice by bounded half-spaces", "difference of a solid"}
ACCEPTED: dict[str, tuple[Callable[[Model], list[Entity]], dict[str, object]]] = {
    "rectangle with a rotated 2D position": (_rectangle_rotated_position, {}),
    "rectangle in IFC2X3": (_rectangle_rotated_position, {"version": "IFC2X3"}),
    "polyline extruded downwards": (_polyline_downwards, {}),
    "indexed poly curve of line segments": (_indexed_lines, {}),
    "indexed poly curve without segments": (_indexed_without_segments, {}),
    "profile with voids": (_with_voids, {}),
    "mapped item": (_mapped_item, {}),
    "mapped item scaled by 2": (lambda m: _mapped_item(m, 2.0), {}),
    "millimetres": (_polyline_downwards, {"prefix": "MILLI"}),
    "vertical profile extruded across": (_vertical_profile_extruded_across, {}),
    "clipped by a half-space": (_clipped_by_a_half_space, {}),
    "clipped twice by bounded half-spaces": (_clipped_twice_by_bounded_half_spaces, {}),
    "difference of a solid": (_difference_of_a_solid, {}),
    "composite curve with a reversed segment": (_composite_with_a_reversed_segment, {}),
    "composite curve in millimetres": (_composite_with_a_reversed_segment, {"prefix": "MILLI"}),
    "composite curve on surface": (
        lambda m: _composite_with_a_reversed_segment(m, "IfcCompositeCurveOnSurface"),
        {},
    ),
    "composite curve in IFC2X3": (_composite_with_a_reversed_segment, {"version": "IFC2X3"}),
    "composite curve of an indexed poly curve": (_composite_of_an_indexed_curve, {}),
}


def _scaled(m: Model, items: list[Entity]) -> list[Entity]:
    """The model's items written in its unit: every point, offset and depth divided by it."""
    unit = ifcopenshell.util.unit.calculate_unit_scale(m.ifc)
    if unit == 1.0:
        return items
    for point in m.ifc.by_type("IfcCartesianPoint"):
        point.Coordinates = [v / unit for v in point.Coordinates]
    for entity in m.ifc.by_type("IfcExtrudedAreaSolid"):
        entity.Depth = entity.Depth / unit
    for entity in m.ifc.by_type("IfcRectangleProfileDef"):
        entity.XDim, entity.YDim = entity.XDim / unit, entity.YDim / unit
    return items


@pytest.mark.parametrize("placed", [False, True], ids=["at the origin", "rotated and offset chain"])
@pytest.mark.parametrize("form", list(ACCEPTED))
def test_an_accepted_form_is_read_as_a_sweep_with_the_footprint_of_its_mesh(form: str, placed: bool) -> None:
    build, options = ACCEPTED[form]
    m = Model(**options)  # type: ignore[arg-type]
    items = build(m)
    element = m.element(items, _rotated_offset_chain(m) if placed else None)
    _scaled(m, items)
    swept = sweep_bodies(m.ifc, [element])
    assert str(element.GlobalId) in swept, form
    meshes = triangulate(m.ifc, [element])
    meshed = triangulate(m.ifc, [element], sweeps=False)
    assert_same_plan(meshes[element.GlobalId], meshed[element.GlobalId], form)
    sweep = swept[str(element.GlobalId)]
    assert sweep.footprint.area > 0.01  # a real plan, in m² whatever the unit
    # a clipping is read as its first operand, as Open CASCADE meshes it without booleans (pass 2)
    assert sweep.unclipped == (form in CLIPPED) == meshed[element.GlobalId].unclipped, form


def _tilted(m: Model) -> list[Entity]:
    return [m.extrusion(m.rectangle(1.0, 1.0), 3.0, None, (0.1, 0.0, 1.0))]


def _arc(m: Model) -> list[Entity]:
    points = m.ifc.createIfcCartesianPointList2D([(0.0, 0.0), (2.0, 0.0), (2.5, 1.0), (2.0, 2.0), (0.0, 2.0)])
    segments = [
        m.ifc.createIfcLineIndex((1, 2)),
        m.ifc.createIfcArcIndex((2, 3, 4)),
        m.ifc.createIfcLineIndex((4, 5, 1)),
    ]
    return [m.extrusion(m.profile(m.ifc.createIfcIndexedPolyCurve(points, segments, False)), 2.0)]


def _union(m: Model) -> list[Entity]:
    """A UNION is not its first operand: meshed."""
    wall = m.extrusion(m.rectangle(4.0, 0.2, (2.0, 0.1)), 3.0)
    pier = m.extrusion(m.rectangle(0.6, 0.6, (2.0, 0.1)), 3.0)
    return [m.ifc.createIfcBooleanResult("UNION", wall, pier)]


def _difference_of_a_union(m: Model) -> list[Entity]:
    """A clipping whose first operand is no extrusion (a union): meshed."""
    plane = m.ifc.createIfcPlane(m.axes((0, 0, 2.5), (0, 0.3, 1), (1, 0, 0)))
    (union,) = _union(m)
    return [
        m.ifc.createIfcBooleanClippingResult("DIFFERENCE", union, m.ifc.createIfcHalfSpaceSolid(plane, False))
    ]


def _trimmed_segment(m: Model) -> list[Entity]:
    """A composite curve with a trimmed line segment (Duplex's stair flights): meshed."""
    line = m.ifc.createIfcLine(m.point(4.0, 3.0), m.ifc.createIfcVector(m.direction(-1.0, 0.0), 1.0))
    trimmed = m.ifc.createIfcTrimmedCurve(line, [m.point(4.0, 3.0)], [m.point(0.0, 3.0)], True, "CARTESIAN")
    segments = [
        _segment(m, _open_polyline(m, [(0, 0), (4, 0), (4, 3)])),
        _segment(m, trimmed),
        _segment(m, _open_polyline(m, [(0, 3), (0, 0)])),
    ]
    return [m.extrusion(m.profile(m.ifc.createIfcCompositeCurve(segments, False)), 2.0)]


def _composite_with_a_gap(m: Model) -> list[Entity]:
    """Segments 1 mm apart: not surely what ifcopenshell joins, meshed."""
    segments = [
        _segment(m, _open_polyline(m, [(0, 0), (4, 0), (4, 3)])),
        _segment(m, _open_polyline(m, [(4, 3.001), (0, 3), (0, 0)])),
    ]
    return [m.extrusion(m.profile(m.ifc.createIfcCompositeCurve(segments, False)), 2.0)]


REFUSED: dict[str, tuple[Callable[[Model], list[Entity]], dict[str, object]]] = {
    "tilted extrusion": (_tilted, {}),
    "arc segment": (_arc, {}),
    "boolean union": (_union, {}),
    "clipping of a union": (_difference_of_a_union, {}),
    "composite curve with a trimmed segment": (_trimmed_segment, {}),
    "composite curve with a gap": (_composite_with_a_gap, {}),
    "world coordinate system offset": (_with_voids, {"wcs": (5.0, 0.0, 0.0)}),
}


@pytest.mark.parametrize("form", list(REFUSED))
def test_a_refused_form_is_meshed_as_before(form: str) -> None:
    build, options = REFUSED[form]
    m = Model(**options)  # type: ignore[arg-type]
    element = m.element(build(m), _rotated_offset_chain(m))
    assert sweep_bodies(m.ifc, [element]) == {}
    now = triangulate(m.ifc, [element])[element.GlobalId]
    before = triangulate(m.ifc, [element], sweeps=False)[element.GlobalId]
    np.testing.assert_array_equal(now.verts, before.verts)
    np.testing.assert_array_equal(now.faces, before.faces)
    assert now.footprint.equals(before.footprint) and len(now.faces) > 0


def _derived(m: Model, before: str, after: str) -> tuple[ifcopenshell.file, Entity]:
    """The model's file with ``before`` written as ``after`` (a ``*`` the API cannot write), and its element."""
    (element,) = m.ifc.by_type("IfcWall")
    text = m.ifc.to_string()
    assert before in text
    hostile = ifcopenshell.file.from_string(text.replace(before, after))
    return hostile, hostile.by_guid(element.GlobalId)


def test_a_derived_name_is_left_to_ifcopenshell_which_fails_on_it() -> None:
    """xbim House's openings have a ``*`` Name: ifcopenshell's geometry refuses them, so must sweeps."""
    m = Model(version="IFC2X3")
    element = m.element([m.extrusion(m.rectangle(1.0, 2.0), 3.0)])
    assert sweep_bodies(m.ifc, [element]).keys() == {element.GlobalId}
    hostile, again = _derived(m, ",'IfcWall',$,$,#", ",*,$,$,#")
    assert sweep_bodies(hostile, [again]) == {}
    assert triangulate(hostile, [again], sweeps=False) == {}


def test_a_derived_profile_name_is_read_as_ifcopenshell_meshes_it() -> None:
    """xbim House's walls and spaces have a ``*`` ProfileName, which no default stands for."""
    m = Model(version="IFC2X3")
    m.element([m.extrusion(m.rectangle(1.0, 2.0), 3.0)])
    hostile, again = _derived(m, "IFCRECTANGLEPROFILEDEF(.AREA.,$,", "IFCRECTANGLEPROFILEDEF(.AREA.,*,")
    assert sweep_bodies(hostile, [again]).keys() == {again.GlobalId}
    assert_same_plan(
        triangulate(hostile, [again])[again.GlobalId],
        triangulate(hostile, [again], sweeps=False)[again.GlobalId],
        "profile name *",
    )


def test_progress_counts_bodies_read_as_sweeps_and_meshed() -> None:
    m = Model()
    elements = [m.element(_with_voids(m)), m.element(_union(m)), m.element(_polyline_downwards(m))]
    calls: list[tuple[int, int]] = []
    meshes = triangulate(m.ifc, elements, progress=lambda done, total: calls.append((done, total)))
    assert len(meshes) == 3
    assert calls[0] == (2, 3) and calls[-1] == (3, 3)
    assert [len(meshes[e.GlobalId].faces) == 0 for e in elements] == [True, False, True]


def _iterators(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Records the kernel of every ifcopenshell geometry iterator started (they still run)."""
    started: list[str] = []
    real = ifcopenshell.geom.iterator

    def counted(*args: object, **kwargs: object) -> object:
        started.append(str(kwargs.get("geometry_library")))
        return real(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(ifcopenshell.geom, "iterator", counted)
    return started


def test_a_clipped_wall_crossing_a_storey_floor_is_meshed_exactly_as_before(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Pass 3 still meshes exactly a clipping whose unclipped top reaches over a floor with rooms."""
    m = Model()
    high, low = m.element(_clipped_by_a_half_space(m)), m.element(_difference_of_a_solid(m))
    floors = (0.0, 2.7)  # the clipping reaches 3 m unclipped; the difference of a solid too
    started = _iterators(monkeypatch)
    now = triangulate(m.ifc, [high, low], storey_elevations=floors)
    assert started == ["opencascade"]  # pass 3 alone: no CGAL pass, no pass 2 iterator
    before = triangulate(m.ifc, [high, low], storey_elevations=floors, sweeps=False)
    for element in (high, low):
        exact, old = now[element.GlobalId], before[element.GlobalId]
        assert not exact.unclipped and len(exact.faces) > 0
        np.testing.assert_array_equal(exact.verts, old.verts)
        assert exact.footprint.equals(old.footprint)
    assert now[high.GlobalId].z_range[1] < 3.0 - 0.1  # the roof plane's cut, not the extrusion's top


def test_a_clipped_wall_below_every_floor_starts_no_iterator(monkeypatch: pytest.MonkeyPatch) -> None:
    """A clipping under the next floor keeps its unclipped sweep; no Open CASCADE pass is set up."""
    m = Model()
    wall = m.element(_clipped_by_a_half_space(m), _rotated_offset_chain(m))
    started = _iterators(monkeypatch)
    meshes = triangulate(m.ifc, [wall], storey_elevations=(1.2, 4.5))
    assert started == []
    mesh = meshes[wall.GlobalId]
    assert mesh.unclipped and len(mesh.faces) == 0
    assert mesh.z_range == pytest.approx((1.2, 4.2), abs=1e-9)


def test_a_placement_cycle_is_refused_without_looping() -> None:
    """``read_building`` refuses a cycle before any geometry; a bare ``sweep_bodies`` must still end."""
    m = Model()
    first = m.ifc.createIfcLocalPlacement(None, m.axes((1, 0, 0)))
    second = m.ifc.createIfcLocalPlacement(first, m.axes((0, 1, 0)))
    first.PlacementRelTo = second
    element = m.element(_with_voids(m), second)
    assert sweep_bodies(m.ifc, [element]) == {}


def test_coordinates_whose_sum_overflows_are_refused() -> None:
    m = Model()
    huge = m.ifc.createIfcLocalPlacement(None, m.axes((1.5e308, 0, 0)))
    element = m.element([m.extrusion(m.rectangle(1.0, 1.0, (1.5e308, 0.0)), 3.0)], huge)
    assert sweep_bodies(m.ifc, [element]) == {}
