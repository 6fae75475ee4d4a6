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
    "Office_A_20110811.ifc": {"IfcWall": 0.9, "IfcSpace": 0.9, "IfcDoor": 0.9, "IfcOpeningElement": 0.9},
    "Duplex_A_20110907.ifc": {"IfcWall": 0.9, "IfcSpace": 0.85, "IfcDoor": 0.9, "IfcOpeningElement": 0.9},
    "AC22-Space-CurtainWall-01.ifc": {"IfcWall": 1.0, "IfcPlate": 1.0, "IfcMember": 0.85},
    "smallhouse_revit2016.ifc": {"IfcWall": 1.0, "IfcSpace": 1.0, "IfcDoor": 1.0},
    "AC20-Institute-Var-2.ifc": {"IfcWall": 0.9, "IfcOpeningElement": 0.9},
    "AC20-FZK-Haus.ifc": {"IfcWall": 0.65, "IfcOpeningElement": 0.9},
    "Ifc4_SampleHouse.ifc": {"IfcSpace": 1.0, "IfcOpeningElement": 1.0},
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
                assert schema == "IFC2X3" and entity in ("IfcIndexedPolyCurve", "IfcCartesianPointList2D")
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


def _boolean(m: Model) -> list[Entity]:
    wall = m.extrusion(m.rectangle(4.0, 0.2, (2.0, 0.1)), 3.0)
    plane = m.ifc.createIfcPlane(m.axes((0, 0, 2.5), (0, 0.3, 1), (1, 0, 0)))
    return [
        m.ifc.createIfcBooleanClippingResult("DIFFERENCE", wall, m.ifc.createIfcHalfSpaceSolid(plane, False))
    ]


REFUSED: dict[str, tuple[Callable[[Model], list[Entity]], dict[str, object]]] = {
    "tilted extrusion": (_tilted, {}),
    "arc segment": (_arc, {}),
    "boolean clipping": (_boolean, {}),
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


def test_a_derived_profile_name_is_left_to_ifcopenshell() -> None:
    """xbim House writes ``*`` for a ProfileName, which ifcopenshell's geometry refuses: so must sweeps."""
    m = Model(version="IFC2X3")
    element = m.element([m.extrusion(m.rectangle(1.0, 2.0), 3.0)])
    text = m.ifc.to_string()
    assert "IFCRECTANGLEPROFILEDEF(.AREA.,$," in text
    hostile = ifcopenshell.file.from_string(
        text.replace("IFCRECTANGLEPROFILEDEF(.AREA.,$,", "IFCRECTANGLEPROFILEDEF(.AREA.,*,")
    )
    again = hostile.by_guid(element.GlobalId)
    assert sweep_bodies(hostile, [again]) == {}
    assert sweep_bodies(m.ifc, [element]).keys() == {element.GlobalId}


def test_progress_counts_bodies_read_as_sweeps_and_meshed() -> None:
    m = Model()
    elements = [m.element(_with_voids(m)), m.element(_boolean(m)), m.element(_polyline_downwards(m))]
    calls: list[tuple[int, int]] = []
    meshes = triangulate(m.ifc, elements, progress=lambda done, total: calls.append((done, total)))
    assert len(meshes) == 3
    assert calls[0] == (2, 3) and calls[-1] == (3, 3)
    assert [len(meshes[e.GlobalId].faces) == 0 for e in elements] == [True, False, True]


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
