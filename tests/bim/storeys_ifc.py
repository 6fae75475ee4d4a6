"""Small multi-storey IFC models written in the test with ``ifcopenshell.api``.

Each defect class of issue 12 that concerns floors (links across floors, lifts and ramps,
duplicate doors, exterior hints) builds its own tiny building from these pieces: storeys at
given elevations, rectangular spaces extruded from their floor, doors with a real body, a
transport element, ramps and stairs as boxes. Coordinates are world metres.
"""

from __future__ import annotations

from pathlib import Path

import ifcopenshell
import ifcopenshell.api
import ifcopenshell.guid
import numpy as np
import numpy.typing as npt

Matrix = npt.NDArray[np.float64]


def _frame(origin: tuple[float, float, float], x_axis: tuple[float, float] = (1.0, 0.0)) -> Matrix:
    """A placement at ``origin`` [m] with its x axis along ``x_axis`` in the plan and z up."""
    x = np.array([x_axis[0], x_axis[1], 0.0])
    z = np.array([0.0, 0.0, 1.0])
    matrix = np.eye(4)
    matrix[:3, 0], matrix[:3, 1], matrix[:3, 2] = x, np.cross(z, x), z
    matrix[:3, 3] = origin
    return matrix


class StoreysModel:
    """An IFC4 file in metres with one building and the storeys named in ``storeys`` (name → elevation)."""

    def __init__(self, storeys: dict[str, float]) -> None:
        run = ifcopenshell.api.run
        self.ifc = run("project.create_file", version="IFC4")
        project = run("root.create_entity", self.ifc, ifc_class="IfcProject", name="Floors")
        run("unit.assign_unit", self.ifc, units=[run("unit.add_si_unit", self.ifc, unit_type="LENGTHUNIT")])
        model = run("context.add_context", self.ifc, context_type="Model")
        self.body = run(
            "context.add_context",
            self.ifc,
            context_type="Model",
            context_identifier="Body",
            target_view="MODEL_VIEW",
            parent=model,
        )
        site = run("root.create_entity", self.ifc, ifc_class="IfcSite", name="Site")
        building = run("root.create_entity", self.ifc, ifc_class="IfcBuilding", name="Floors")
        run("aggregate.assign_object", self.ifc, relating_object=project, products=[site])
        run("aggregate.assign_object", self.ifc, relating_object=site, products=[building])
        self.storeys: dict[str, ifcopenshell.entity_instance] = {}
        for name, elevation in storeys.items():
            storey = run("root.create_entity", self.ifc, ifc_class="IfcBuildingStorey", name=name)
            storey.Elevation = elevation
            run("aggregate.assign_object", self.ifc, relating_object=building, products=[storey])
            run(
                "geometry.edit_object_placement",
                self.ifc,
                product=storey,
                matrix=_frame((0.0, 0.0, elevation)),
            )
            self.storeys[name] = storey

    def _box(
        self, product: ifcopenshell.entity_instance, size: tuple[float, float, float], origin: Matrix
    ) -> None:
        """Give ``product`` a box body of ``size`` (x, y, z) [m] from its placement ``origin``."""
        run = ifcopenshell.api.run
        run("geometry.edit_object_placement", self.ifc, product=product, matrix=origin)
        sx, sy, sz = size
        rep = run(
            "geometry.add_slab_representation",
            self.ifc,
            context=self.body,
            depth=sz,
            polyline=[(0.0, 0.0), (sx, 0.0), (sx, sy), (0.0, sy)],
        )
        run("geometry.assign_representation", self.ifc, product=product, representation=rep)

    def space(
        self,
        name: str,
        storey: str,
        xy: tuple[float, float, float, float],
        floor_z: float,
        height: float = 2.8,
    ) -> ifcopenshell.entity_instance:
        """An IfcSpace over ``xy`` = (x0, y0, x1, y1) [m] from ``floor_z`` up ``height`` [m], filed under ``storey``."""
        space = ifcopenshell.api.run("root.create_entity", self.ifc, ifc_class="IfcSpace", name=name)
        ifcopenshell.api.run(
            "aggregate.assign_object", self.ifc, relating_object=self.storeys[storey], products=[space]
        )
        x0, y0, x1, y1 = xy
        self._box(space, (x1 - x0, y1 - y0, height), _frame((x0, y0, floor_z)))
        return space

    def door(
        self,
        name: str,
        storey: str,
        center: tuple[float, float],
        swing: tuple[float, float],
        floor_z: float,
        width: float = 0.9,
        depth: float = 0.2,
        is_external: bool | None = None,
    ) -> ifcopenshell.entity_instance:
        """A single-swing IfcDoor centred on ``center`` [m] in a wall ``depth`` thick, opening towards ``swing``."""
        run = ifcopenshell.api.run
        door = run("root.create_entity", self.ifc, ifc_class="IfcDoor", name=name)
        door.OperationType = "SINGLE_SWING_LEFT"
        door.OverallWidth, door.OverallHeight = width, 2.1
        run("spatial.assign_container", self.ifc, relating_structure=self.storeys[storey], products=[door])
        normal = np.asarray(swing, dtype=np.float64)
        x_axis = (float(normal[1]), float(-normal[0]))
        corner = np.asarray(center) - width / 2 * np.asarray(x_axis) - depth / 2 * normal
        run(
            "geometry.edit_object_placement",
            self.ifc,
            product=door,
            matrix=_frame((float(corner[0]), float(corner[1]), floor_z), x_axis),
        )
        rep = run(
            "geometry.add_door_representation",
            self.ifc,
            context=self.body,
            overall_height=2.1,
            overall_width=width,
            operation_type="SINGLE_SWING_LEFT",
            lining_properties={"LiningDepth": depth, "ThresholdDepth": depth, "CasingThickness": 0.0},
            panel_properties={"PanelDepth": 0.035},
        )
        run("geometry.assign_representation", self.ifc, product=door, representation=rep)
        if is_external is not None:
            pset = run("pset.add_pset", self.ifc, product=door, name="Pset_DoorCommon")
            run("pset.edit_pset", self.ifc, pset=pset, properties={"IsExternal": is_external})
        return door

    def element(
        self,
        ifc_class: str,
        name: str,
        storey: str,
        xy: tuple[float, float, float, float],
        z: tuple[float, float],
        predefined_type: str | None = None,
    ) -> ifcopenshell.entity_instance:
        """A box-shaped element (IfcRamp, IfcStair, IfcTransportElement) over ``xy`` from ``z[0]`` to ``z[1]`` [m]."""
        run = ifcopenshell.api.run
        element = run("root.create_entity", self.ifc, ifc_class=ifc_class, name=name)
        if predefined_type is not None:
            element.PredefinedType = predefined_type
        run("spatial.assign_container", self.ifc, relating_structure=self.storeys[storey], products=[element])
        x0, y0, x1, y1 = xy
        self._box(element, (x1 - x0, y1 - y0, z[1] - z[0]), _frame((x0, y0, z[0])))
        return element

    def boundary(self, space: ifcopenshell.entity_instance, element: ifcopenshell.entity_instance) -> None:
        """An IfcRelSpaceBoundary tying ``element`` to ``space`` (without geometry, as many exports write)."""
        self.ifc.create_entity(
            "IfcRelSpaceBoundary",
            GlobalId=ifcopenshell.guid.new(),
            RelatingSpace=space,
            RelatedBuildingElement=element,
            PhysicalOrVirtualBoundary="PHYSICAL",
            InternalOrExternalBoundary="INTERNAL",
        )

    def aggregate(self, whole: ifcopenshell.entity_instance, part: ifcopenshell.entity_instance) -> None:
        """Aggregate ``part`` into ``whole`` (a door into a curtain wall)."""
        ifcopenshell.api.run("aggregate.assign_object", self.ifc, relating_object=whole, products=[part])

    def write(self, path: Path) -> Path:
        """Write the model to ``path`` and return it."""
        self.ifc.write(str(path))
        return path


def cafe_model() -> StoreysModel:
    """A café and a foyer on the ground floor over a car park 2.7 m below that reaches past the façade."""
    m = StoreysModel({"Tiefgarage": -2.7, "Erdgeschoss": 0.0})
    m.space("Parking", "Tiefgarage", (-5.0, -10.0, 20.0, 10.0), -2.7, height=2.5)
    m.space("Cafe", "Erdgeschoss", (0.0, 0.0, 8.0, 6.0), 0.0, height=3.0)
    m.space("Foyer", "Erdgeschoss", (8.2, 0.0, 14.0, 6.0), 0.0, height=3.0)
    m.door("D-street", "Erdgeschoss", (4.0, -0.1), (0.0, 1.0), 0.0)  # the café's exterior door
    m.door("D-foyer", "Erdgeschoss", (8.1, 3.0), (1.0, 0.0), 0.0)
    return m


def two_corridors(ifc_class: str | None = None, name: str = "") -> StoreysModel:
    """A corridor on Keller (-3 m) and one above it on Erdgeschoss, and optionally an ``ifc_class``
    element (IfcRamp, IfcStair) beside them spanning both floors."""
    m = StoreysModel({"Keller": -3.0, "Erdgeschoss": 0.0})
    m.space("Flur KG", "Keller", (0.0, 0.0, 6.0, 4.0), -3.0)
    m.space("Flur EG", "Erdgeschoss", (0.0, 0.0, 6.0, 4.0), 0.0)
    if ifc_class is not None:
        m.element(ifc_class, name, "Keller", (0.0, 4.2, 6.0, 6.0), (-3.0, 0.0))
    return m


def shaft_model(transport: bool = False) -> StoreysModel:
    """:func:`two_corridors` and a 2 m × 2 m shaft "Schacht 1" filed under Keller spanning both
    floors, with a door from each corridor; optionally an IfcTransportElement (the car) in it."""
    m = two_corridors()
    m.space("Schacht 1", "Keller", (6.2, 1.0, 8.2, 3.0), -3.0, height=5.8)
    m.door("D-KG", "Keller", (6.1, 2.0), (1.0, 0.0), -3.0)
    m.door("D-EG", "Erdgeschoss", (6.1, 2.0), (1.0, 0.0), 0.0)
    if transport:
        m.element("IfcTransportElement", "Aufzug A", "Keller", (6.4, 1.2, 8.0, 2.8), (-3.0, -0.6), "ELEVATOR")
    return m


def walls_around(
    m: StoreysModel, storey: str, xy: tuple[float, float, float, float], z: tuple[float, float], thickness: float = 0.2
) -> None:
    """Four IfcWall boxes ``thickness`` [m] thick just outside the rectangle ``xy`` [m], from ``z[0]`` to ``z[1]``
    (doors are not cut: BIRS clears their openings itself)."""
    x0, y0, x1, y1 = xy
    t = thickness
    for i, box in enumerate(
        ((x0 - t, y0 - t, x1 + t, y0), (x0 - t, y1, x1 + t, y1 + t), (x0 - t, y0, x0, y1), (x1, y0, x1 + t, y1))
    ):
        m.element("IfcWall", f"W-{storey}-{xy}-{i}", storey, box, z)


def walled_shaft_model(column: bool = False) -> StoreysModel:
    """Issue 22, class 5: a corridor on Erdgeschoss (0 m) and one above it on Obergeschoss (3 m), each walled,
    and a 2 m × 2 m lift shaft "Schacht" beside them that exists as a space on Erdgeschoss only (filed
    there, spanning both floors) while its walls stand on both; a landing door from each corridor.

    On Obergeschoss the shaft is no space, so its inside is enclosed floor: the landing door's centre
    lies within the robot's radius of it. With ``column``, an IfcColumn on Obergeschoss stands where
    the robot leaves the lift (half a metre in front of the door), so the leg must start beside it.
    """
    m = StoreysModel({"Erdgeschoss": 0.0, "Obergeschoss": 3.0})
    for storey, z in (("Erdgeschoss", 0.0), ("Obergeschoss", 3.0)):
        name = "Flur EG" if z == 0.0 else "Flur OG"
        m.space(name, storey, (0.0, 0.0, 6.0, 4.0), z)
        walls_around(m, storey, (0.0, 0.0, 6.0, 4.0), (z, z + 3.0))
        walls_around(m, storey, (6.2, 1.0, 8.2, 3.0), (z, z + 3.0))  # the shaft's walls, on both storeys
        m.door(f"D-{name[-2:]}", storey, (6.1, 2.0), (1.0, 0.0), z)
    m.space("Schacht", "Erdgeschoss", (6.2, 1.0, 8.2, 3.0), 0.0, height=5.8)
    if column:
        m.element("IfcColumn", "Stütze", "Obergeschoss", (5.0, 2.1, 5.4, 2.5), (3.0, 6.0))
    return m


def stacked_lift_model(names: tuple[str, str] = ("Lift", "Lift"), offset: float = 0.0) -> StoreysModel:
    """Issue 22, class 6: a walled corridor on Erdgeschoss (0 m) and one on Obergeschoss (3 m), and beside
    each a 2 m × 2 m space named ``names`` (one per storey, the upper one moved ``offset`` [m] east) with a
    landing door from its corridor: no IfcTransportElement, no shaft space spanning the storeys."""
    m = StoreysModel({"Erdgeschoss": 0.0, "Obergeschoss": 3.0})
    for (storey, z), name in zip((("Erdgeschoss", 0.0), ("Obergeschoss", 3.0)), names, strict=True):
        corridor = "Flur EG" if z == 0.0 else "Flur OG"
        dx = offset if z else 0.0
        m.space(corridor, storey, (0.0, 0.0, 6.0, 4.0), z)
        walls_around(m, storey, (0.0, 0.0, 6.0, 4.0), (z, z + 3.0))
        m.space(name, storey, (6.2 + dx, 1.0, 8.2 + dx, 3.0), z)
        walls_around(m, storey, (6.2 + dx, 1.0, 8.2 + dx, 3.0), (z, z + 3.0))
        m.door(f"D-{corridor[-2:]}", storey, (6.1 + dx, 2.0), (1.0, 0.0), z)
    return m
