"""Small synthetic IFC buildings for the metric-map tests, written with ``ifcopenshell.api``.

Every body is an axis-aligned box or an extruded polygon in world coordinates [m] on one storey
at elevation 0, so a test reads like its plan. Doors and glazing fill openings that void their
host walls (IfcRelVoidsElement / IfcRelFillsElement), as Revit and ArchiCAD export them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import ifcopenshell
import ifcopenshell.api.aggregate
import ifcopenshell.api.context
import ifcopenshell.api.feature
import ifcopenshell.api.geometry
import ifcopenshell.api.material
import ifcopenshell.api.project
import ifcopenshell.api.root
import ifcopenshell.api.spatial
import ifcopenshell.api.unit
import numpy as np

Box = tuple[float, float, float, float]  # min x, min y, max x, max y [m]
Box3 = tuple[float, float, float, float, float, float]  # min x, min y, max x, max y, z0, z1 [m]


class PlanModel:
    """One storey of walls, spaces, doors and glazing, built up call by call."""

    def __init__(self, name: str = "Synthetic") -> None:
        ifc = ifcopenshell.api.project.create_file(version="IFC4")
        self.ifc = ifc
        project = ifcopenshell.api.root.create_entity(ifc, ifc_class="IfcProject", name=name)
        length = ifcopenshell.api.unit.add_si_unit(ifc, unit_type="LENGTHUNIT")
        ifcopenshell.api.unit.assign_unit(ifc, units=[length])
        model = ifcopenshell.api.context.add_context(ifc, context_type="Model")
        self.body = ifcopenshell.api.context.add_context(
            ifc, context_type="Model", context_identifier="Body", target_view="MODEL_VIEW", parent=model
        )
        site = ifcopenshell.api.root.create_entity(ifc, ifc_class="IfcSite", name="Site")
        building = ifcopenshell.api.root.create_entity(ifc, ifc_class="IfcBuilding", name=name)
        self.storey = ifcopenshell.api.root.create_entity(ifc, ifc_class="IfcBuildingStorey", name="Ground")
        ifcopenshell.api.aggregate.assign_object(ifc, relating_object=project, products=[site])
        ifcopenshell.api.aggregate.assign_object(ifc, relating_object=site, products=[building])
        ifcopenshell.api.aggregate.assign_object(ifc, relating_object=building, products=[self.storey])
        self.glass = ifcopenshell.api.material.add_material(ifc, name="Glass")
        self.aluminium = ifcopenshell.api.material.add_material(ifc, name="Aluminium")

    # -- geometry -----------------------------------------------------------------------

    def _solid(
        self, points: Sequence[tuple[float, float]], z: tuple[float, float]
    ) -> ifcopenshell.entity_instance:
        ifc = self.ifc
        ring = [ifc.createIfcCartesianPoint((float(x), float(y))) for x, y in points]
        profile = ifc.createIfcArbitraryClosedProfileDef(
            "AREA", None, ifc.createIfcPolyline([*ring, ring[0]])
        )
        position = ifc.createIfcAxis2Placement3D(ifc.createIfcCartesianPoint((0.0, 0.0, float(z[0]))))
        solid = ifc.createIfcExtrudedAreaSolid(
            profile, position, ifc.createIfcDirection((0.0, 0.0, 1.0)), float(z[1] - z[0])
        )
        return ifc.createIfcShapeRepresentation(self.body, "Body", "SweptSolid", [solid])

    def _solids(self, bodies: Sequence[Box3]) -> ifcopenshell.entity_instance:
        """One Body representation of several boxes ``(min x, min y, max x, max y, z0, z1)`` [m]."""
        items = [self._solid(_corners(b[:4]), b[4:]).Items[0] for b in bodies]
        return self.ifc.createIfcShapeRepresentation(self.body, "Body", "SweptSolid", items)

    def _element(
        self,
        ifc_class: str,
        name: str,
        points: Sequence[tuple[float, float]],
        z: tuple[float, float],
        *,
        contained: bool = True,
        matrix: np.ndarray | None = None,
        representation: ifcopenshell.entity_instance | None = None,
    ) -> ifcopenshell.entity_instance:
        element = ifcopenshell.api.root.create_entity(self.ifc, ifc_class=ifc_class, name=name)
        ifcopenshell.api.geometry.edit_object_placement(
            self.ifc, product=element, matrix=np.eye(4) if matrix is None else matrix
        )
        ifcopenshell.api.geometry.assign_representation(
            self.ifc, product=element, representation=representation or self._solid(points, z)
        )
        if contained:
            ifcopenshell.api.spatial.assign_container(
                self.ifc, relating_structure=self.storey, products=[element]
            )
        return element

    # -- building elements -----------------------------------------------------------------

    def wall(self, name: str, box: Box, height: float = 3.0) -> ifcopenshell.entity_instance:
        """An opaque wall filling ``box`` from the floor to ``height`` [m]."""
        return self._element("IfcWall", name, _corners(box), (0.0, height))

    def glass_wall(self, name: str, box: Box, height: float = 3.0) -> ifcopenshell.entity_instance:
        """A glass partition: an IfcWall of material Glass filling ``box`` to ``height`` [m]."""
        wall = self.wall(name, box, height)
        ifcopenshell.api.material.assign_material(
            self.ifc, products=[wall], type="IfcMaterial", material=self.glass
        )
        return wall

    def space(
        self, name: str, outline: Sequence[tuple[float, float]], height: float = 3.0, floor: float = 0.0
    ) -> ifcopenshell.entity_instance:
        """An IfcSpace whose footprint is the polygon ``outline`` [m], from ``floor`` up to ``height``."""
        space = ifcopenshell.api.root.create_entity(self.ifc, ifc_class="IfcSpace", name=name)
        ifcopenshell.api.aggregate.assign_object(self.ifc, relating_object=self.storey, products=[space])
        ifcopenshell.api.geometry.edit_object_placement(self.ifc, product=space, matrix=np.eye(4))
        ifcopenshell.api.geometry.assign_representation(
            self.ifc, product=space, representation=self._solid(outline, (floor, height))
        )
        return space

    def opening(
        self, host: ifcopenshell.entity_instance, name: str, box: Box, z: tuple[float, float]
    ) -> ifcopenshell.entity_instance:
        """An IfcOpeningElement voiding ``host`` over ``box`` and heights ``z`` [m]."""
        opening = self._element("IfcOpeningElement", name, _corners(box), z, contained=False)
        ifcopenshell.api.feature.add_feature(self.ifc, feature=opening, element=host)
        return opening

    def door(
        self,
        host: ifcopenshell.entity_instance,
        name: str,
        center: tuple[float, float],
        width: float,
        thickness: float,
        along_x: bool,
    ) -> ifcopenshell.entity_instance:
        """A 2.1 m door of ``width`` [m] in the wall ``host`` of ``thickness`` [m], filling its opening."""
        cx, cy = center
        hw, ht = width / 2, thickness / 2 + 0.05
        box = (cx - hw, cy - ht, cx + hw, cy + ht) if along_x else (cx - ht, cy - hw, cx + ht, cy + hw)
        opening = self.opening(host, f"Opening {name}", box, (0.0, 2.1))
        x_axis = np.array([1.0, 0.0]) if along_x else np.array([0.0, 1.0])
        normal = np.array([-x_axis[1], x_axis[0]])
        corner = np.asarray(center) - hw * x_axis - thickness / 2 * normal
        matrix = np.eye(4)
        matrix[:2, 0], matrix[:2, 1], matrix[:2, 3] = x_axis, normal, corner
        door = self._element(
            "IfcDoor",
            name,
            [(0.0, 0.0), (width, 0.0), (width, thickness), (0.0, thickness)],
            (0.0, 2.1),
            matrix=matrix,
        )
        door.OverallWidth, door.OverallHeight = width, 2.1
        ifcopenshell.api.feature.add_filling(self.ifc, opening=opening, element=door)
        return door

    def garage_door(
        self,
        host: ifcopenshell.entity_instance,
        name: str,
        corner: tuple[float, float],
        *,
        fills_opening: bool = True,
    ) -> ifcopenshell.entity_instance:
        """An overhead sectional door 3 m wide in a wall along x of 0.14 m from ``corner`` [m].

        Like Revit's "Door_Garage-Residential": one body of two jambs in the wall (floor to
        2.1 m) and the open panel overhead (2.1-2.2 m), reaching 3.5 m towards -y; the body's
        box is centred 1.68 m off the wall. With ``fills_opening`` it fills an opening of
        ``host`` 3 m wide from the floor to 2.2 m.
        """
        x, y = corner
        matrix = np.eye(4)
        matrix[:2, 3] = corner
        jambs_and_panel: list[Box3] = [
            (0.0, 0.0, 0.05, 0.14, 0.0, 2.1),
            (2.95, 0.0, 3.0, 0.14, 0.0, 2.1),
            (0.0, -3.36, 3.0, 0.14, 2.1, 2.2),
        ]
        door = self._element(
            "IfcDoor", name, [], (0.0, 0.0), matrix=matrix, representation=self._solids(jambs_and_panel)
        )
        door.OverallWidth, door.OverallHeight = 3.0, 2.1
        if fills_opening:
            opening = self.opening(host, f"Opening {name}", (x, y - 0.05, x + 3.0, y + 0.19), (0.0, 2.2))
            ifcopenshell.api.feature.add_filling(self.ifc, opening=opening, element=door)
        return door

    def curtain_wall(
        self, host: ifcopenshell.entity_instance | None, name: str, box: Box, *, fill: bool = True
    ) -> ifcopenshell.entity_instance:
        """A curtain wall of one glass plate between two mullions over ``box``, floor to 3 m.

        With ``host`` it sits in an opening cut through that wall over ``box``, filling it when ``fill``.
        """
        along_x = box[2] - box[0] >= box[3] - box[1]
        curtain = ifcopenshell.api.root.create_entity(self.ifc, ifc_class="IfcCurtainWall", name=name)
        ifcopenshell.api.spatial.assign_container(
            self.ifc, relating_structure=self.storey, products=[curtain]
        )
        ifcopenshell.api.geometry.edit_object_placement(self.ifc, product=curtain, matrix=np.eye(4))
        x0, y0, x1, y1 = box
        m = 0.05  # mullion size along the facade [m]
        if along_x:
            mid = (y0 + y1) / 2
            pieces = [
                ("IfcMember", (x0, y0, x0 + m, y1)),
                ("IfcPlate", (x0 + m, mid - 0.01, x1 - m, mid + 0.01)),
                ("IfcMember", (x1 - m, y0, x1, y1)),
            ]
        else:
            mid = (x0 + x1) / 2
            pieces = [
                ("IfcMember", (x0, y0, x1, y0 + m)),
                ("IfcPlate", (mid - 0.01, y0 + m, mid + 0.01, y1 - m)),
                ("IfcMember", (x0, y1 - m, x1, y1)),
            ]
        for i, (ifc_class, piece) in enumerate(pieces):
            part = self._element(ifc_class, f"{name} part {i}", _corners(piece), (0.0, 3.0), contained=False)
            ifcopenshell.api.aggregate.assign_object(self.ifc, relating_object=curtain, products=[part])
            material = self.glass if ifc_class == "IfcPlate" else self.aluminium
            ifcopenshell.api.material.assign_material(
                self.ifc, products=[part], type="IfcMaterial", material=material
            )
        if host is not None:
            opening = self.opening(host, f"Opening {name}", box, (0.0, 3.0))
            if fill:
                ifcopenshell.api.feature.add_filling(self.ifc, opening=opening, element=curtain)
        return curtain

    def window(
        self, host: ifcopenshell.entity_instance, name: str, box: Box, z: tuple[float, float]
    ) -> ifcopenshell.entity_instance:
        """A glazed window over ``box`` and heights ``z`` [m], filling an opening of ``host``."""
        opening = self.opening(host, f"Opening {name}", box, z)
        window = self._element("IfcWindow", name, _corners(box), z)
        ifcopenshell.api.material.assign_material(
            self.ifc, products=[window], type="IfcMaterial", material=self.glass
        )
        ifcopenshell.api.feature.add_filling(self.ifc, opening=opening, element=window)
        return window

    def write(self, path: Path) -> Path:
        """Write the model as IFC-SPF to ``path``."""
        self.ifc.write(str(path))
        return path


def _corners(box: Box) -> list[tuple[float, float]]:
    x0, y0, x1, y1 = box
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def rectangle(x0: float, y0: float, x1: float, y1: float) -> list[tuple[float, float]]:
    """A space outline [m]."""
    return _corners((x0, y0, x1, y1))


def drivability_model(path: Path) -> Path:
    """Three rooms in a row, written to ``path``; what a real export gets wrong about driving::

        y=4  +-----------+----:----------+-----------+
             |           |    :          |           |
             |     A    D1 B  :  (B)   ->|     C     |    B's footprint pokes 0.28 m
             |           |    :          |           |    through the wall into C
        y=0  +-----------+----:----------+-----------+
            x=0          4   4.95        8           12

    A door D1 joins A and B; a partition at x = 4.95 cuts B into the strip the door opens into
    and a closed-off piece holding B's centroid; B and C share no opening, only a footprint
    that pokes past the wall between them (so the extraction finds a passage B-C).
    """
    m = PlanModel("Drivability")
    t = 0.2
    m.wall("south", (-t, -t, 12 + t, 0))
    m.wall("north", (-t, 4, 12 + t, 4 + t))
    m.wall("west", (-t, 0, 0, 4))
    m.wall("east", (12, 0, 12 + t, 4))
    x4 = m.wall("x4", (3.9, 0, 4.1, 4))
    m.wall("x8", (7.9, 0, 8.1, 4))
    m.wall("closet", (4.95, 0, 5.05, 4))
    m.space("A", rectangle(0, 0, 3.9, 4))
    m.space("B", rectangle(4.1, 0, 8.38, 4))
    m.space("C", rectangle(8.1, 0, 12, 4))
    m.door(x4, "D1", (4.0, 1.5), 0.9, 0.2, along_x=False)
    return m.write(path)


def glazing_model(path: Path) -> Path:
    """A 12 m x 4 m shop whose glazing sits in openings of its walls, written to ``path``::

        y=4.2 +==storefront==+--------+==curtain (unfilled)==+----+   north wall, 3 m
              |                 Shop                             |
        y=0   +-------+==window 0.9-2.1 m==+---------------------+   south wall
             x=0      2                    4                     12

    The storefront (x 1-5) fills its opening; the second curtain wall (x 7-11) sits in an
    opening nothing fills, as Revit exports them; the window has a 0.9 m sill.
    """
    m = PlanModel("Glazing")
    t = 0.2
    north = m.wall("north", (-t, 4, 12 + t, 4 + t))
    south = m.wall("south", (-t, -t, 12 + t, 0))
    m.wall("west", (-t, 0, 0, 4))
    m.wall("east", (12, 0, 12 + t, 4))
    m.space("Shop", rectangle(0, 0, 12, 4))
    m.curtain_wall(north, "Storefront", (1.0, 4.0, 5.0, 4.2))
    m.curtain_wall(north, "Revit curtain wall", (7.0, 4.0, 11.0, 4.2), fill=False)
    m.window(south, "Sill window", (2.0, -0.2, 4.0, 0.0), (0.9, 2.1))
    return m.write(path)


def glass_door_model(path: Path, *, curtain: bool = False) -> Path:
    """A meeting room whose only door (1.0 m) stands in an interior glass partition, to ``path``::

        y=6   +-------------------+----------------+
              |      Meeting      |     Office     |
        y=2.1 +=glass==[D1]=glass=+------[D2]------+   glass partition 0.1 m, opaque wall
              |             Corridor               |
        y=0   +------------------------------------+
             x=0       2.5        5      7.5       10

    The glass keeps the robot 0.516 m away; a 1.0 m door in it must stay as wide as D2. The
    partition is an IfcWall of glass, or with ``curtain`` a curtain wall (one IfcPlate of glass
    between two mullions) the door is set in.
    """
    m = PlanModel("Glass door")
    t = 0.2
    m.wall("south", (-t, -t, 10 + t, 0))
    m.wall("north", (-t, 6, 10 + t, 6 + t))
    m.wall("west", (-t, 0, 0, 6))
    m.wall("east", (10, 0, 10 + t, 6))
    m.wall("split", (4.95, 2.1, 5.05, 6))
    box = (0, 2.0, 4.95, 2.1)
    glass = m.curtain_wall(None, "Glass partition", box) if curtain else m.glass_wall("Glass partition", box)
    opaque = m.wall("Office wall", (4.95, 2.0, 10, 2.1))
    m.space("Corridor", rectangle(0, 0, 10, 2.0))
    m.space("Meeting", rectangle(0, 2.1, 4.95, 6))
    m.space("Office", rectangle(5.05, 2.1, 10, 6))
    m.door(glass, "D1", (2.5, 2.05), 1.0, 0.1, along_x=True)
    m.door(opaque, "D2", (7.5, 2.05), 1.0, 0.1, along_x=True)
    return m.write(path)


def split_room_model(path: Path) -> Path:
    """A dining room cut by a full-height partition into a hall and a vestibule, to ``path``::

        y=7   +------+-----------------------------+
              | vest.|                             |
              | ibule|       Dining (one IfcSpace) |
        y=2.1 +-[D1]-+------------[D2]-------------+
              |                Corridor            |
        y=0   +------------------------------------+
             x=0  1  2.1           6.5             10

    Each piece has its own door to the corridor; the corridor joins them on the map, so the
    storey's drivable floor is one piece while the room's footprint holds two.
    """
    m = PlanModel("Split room")
    t = 0.2
    m.wall("south", (-t, -t, 10 + t, 0))
    m.wall("north", (-t, 7, 10 + t, 7 + t))
    m.wall("west", (-t, 0, 0, 7))
    m.wall("east", (10, 0, 10 + t, 7))
    m.wall("partition", (2.0, 2.1, 2.1, 7))
    front = m.wall("front", (0, 2.0, 10, 2.1))
    m.space("Corridor", rectangle(0, 0, 10, 2.0))
    m.space("Dining", rectangle(0, 2.1, 10, 7))
    m.door(front, "D1", (1.0, 2.05), 0.9, 0.1, along_x=True)
    m.door(front, "D2", (6.5, 2.05), 0.9, 0.1, along_x=True)
    return m.write(path)


def vestibule_model(path: Path) -> Path:
    """The split dining room of a real export: its vestibule has most doors, its hall one, to ``path``::

        y=9.1 +------+
              | Porch|
        y=7   +-[D3]-+------------------------+---------+
              | vest.|                        |         |
              | ibule|   Dining (one IfcSpace)D2 Terrace|
        y=2.1 +-[D1]-+------------------------+---------+
              |                 Corridor                |
        y=0   +-----------------------------------------+
             x=0  1  2.1                      10        13

    The hall is reached only from the terrace. Voting by doors put the room's one node in the
    vestibule (two doors to one) and removed D2, so the terrace led nowhere.
    """
    m = PlanModel("Vestibule")
    t = 0.2
    m.wall("south", (-t, -t, 13 + t, 0))
    m.wall("west", (-t, 0, 0, 9.1))
    m.wall("north", (-t, 9.1, 13 + t, 9.1 + t))
    m.wall("east", (13, 0, 13 + t, 9.1))
    front = m.wall("front", (0, 2.0, 13, 2.1))
    back = m.wall("back", (0, 7.0, 13, 7.1))
    m.wall("partition", (2.0, 2.1, 2.1, 7.0))
    m.wall("porch side", (2.0, 7.1, 2.1, 9.1))
    terrace_wall = m.wall("terrace wall", (10.0, 2.1, 10.1, 7.0))
    m.space("Corridor", rectangle(0, 0, 13, 2.0))
    m.space("Dining", rectangle(0, 2.1, 10, 7.0))
    m.space("Terrace", rectangle(10.1, 2.1, 13, 7.0))
    m.space("Porch", rectangle(0, 7.1, 2.0, 9.1))
    m.door(front, "D1", (1.0, 2.05), 0.9, 0.1, along_x=True)
    m.door(back, "D3", (1.0, 7.05), 0.9, 0.1, along_x=True)
    m.door(terrace_wall, "D2", (10.05, 4.5), 0.9, 0.1, along_x=False)
    return m.write(path)


def openings_model(path: Path, *, garage_fills_opening: bool = True) -> Path:
    """Seven spaces, written to ``path``; what real exports put in their walls besides doors::

        y=10   +-----------------+----------------+
               |     Banquet    arch   Office     |   arch: an opening 1.2 m wide, floor to
        y=6.14 +==garage door====+                |         2.4 m, that nothing fills
        y=6    |     Dining      |----------------+
               |                 |   Lift shaft   |   shaft: -1.5 m to 9 m, no doors
        y=4    |                 |---landing------|   landing: an unfilled opening, floor to 2.3 m
        y=3.6  +-----------------+                |   window: an unfilled opening, sill 0.9 m
               |     Kitchen  window/slot  Shop   |   slot: 0.4 m wide at floor level
        y=0    +-----------------+----------------+
              x=0                8  8.2           14

    The garage door (3 m, in a 0.14 m wall) has its overhead panel 3.5 m deep over the dining
    room, past the dining room's south wall: its body's box is centred 1.7 m off its wall, and
    the nearest wall across that centre is the dining room's south wall.
    """
    m = PlanModel("Openings")
    t = 0.2
    m.wall("south", (-t, -t, 14 + t, 0))
    m.wall("north", (-t, 10, 14 + t, 10 + t))
    m.wall("west", (-t, 0, 0, 10))
    m.wall("east", (14, 0, 14 + t, 10))
    middle = m.wall("x8", (8, 0, 8.2, 10))
    m.wall("y3", (0, 3.4, 8, 3.6))
    garage = m.wall("y6", (0, 6, 8, 6.14))
    m.wall("office south", (8.2, 6, 14, 6.14))
    m.space("Kitchen", rectangle(0, 0, 8, 3.4))
    m.space("Dining", rectangle(0, 3.6, 8, 6))
    m.space("Banquet", rectangle(0, 6.14, 8, 10))
    m.space("Office", rectangle(8.2, 6.14, 14, 10))
    m.space("Shop", rectangle(8.2, 0, 14, 4))
    shaft = m.wall("shaft south", (8.2, 4, 14, 4.2))
    m.space("Lift shaft", rectangle(8.2, 4.2, 14, 6), height=9.0, floor=-1.5)
    m.opening(shaft, "Landing", (10.5, 3.9, 11.7, 4.3), (0.0, 2.3))
    m.garage_door(garage, "Garage", (2.5, 6.0), fills_opening=garage_fills_opening)
    m.opening(middle, "Arch", (7.9, 7.5, 8.3, 8.7), (-0.05, 2.4))
    m.opening(middle, "Window", (7.9, 1.0, 8.3, 2.2), (0.9, 2.1))
    m.opening(middle, "Slot", (7.9, 2.5, 8.3, 2.9), (0.0, 2.1))
    return m.write(path)


GLASS_CORRIDOR_LENGTH = 34.0  # [m]


def glass_corridor_model(path: Path, *, rooms_behind: bool = True) -> Path:
    """A 34 m corridor glazed along its whole north side, to ``path`` (issue 22, item 8)::

        y=8.2 +==========glazed facade (curtain wall)=========+
              |  M1  |  M2  |  M3  |  M4  |  M5  |  M6  |        meeting rooms, opaque partitions
        y=2.5 +==[ ]===[ ]====[ ]====[ ]====[ ]====[ ]==+        one curtain wall, 34 m, doors in it
        Lobby D                Corridor                  D Lobby
          W   |                                          |   E
        y=0   +---------+[ ]+--------------+[ ]+---------+       opaque wall, two office doors
                        | Office S1 |      | Office S2 |
        y=-5            +-----------+      +-----------+
             x=0                                        34

    Through the glass the lidar sees the partitions between the meeting rooms and, through the
    façade behind them, nothing: only the opaque south wall bounds the robot across the corridor.
    Without ``rooms_behind`` the corridor's glass is the façade itself, with the street behind it.
    The spaces meet the glass plate, as Revit bounds a room at a curtain wall's location line.
    """
    m = PlanModel("Glass corridor")
    t, length, rooms = 0.2, GLASS_CORRIDOR_LENGTH, 6
    south = m.wall("south", (-t, -t, length + t, 0))
    depth = 8.2 if rooms_behind else 2.5  # the glass façade's inner line [m]
    west = m.wall("west", (-t, 0, 0, depth))
    east = m.wall("east", (length, 0, length + t, depth))
    m.curtain_wall(None, "Facade", (-t, depth - 0.1, length + t, depth + 0.1))
    m.space("Corridor", rectangle(0, 0, length, 2.5))
    if rooms_behind:
        glass = m.curtain_wall(None, "Corridor glazing", (0, 2.4, length, 2.6))
        width = length / rooms
        for i in range(rooms):
            x0, x1 = i * width, (i + 1) * width
            if i:
                m.wall(f"partition {i}", (x0 - 0.05, 2.51, x0 + 0.05, depth - 0.01))
            inner = (x0 + (0.05 if i else 0.0), x1 - (0.05 if i < rooms - 1 else 0.0))
            m.space(f"Meeting {i + 1}", rectangle(inner[0], 2.5, inner[1], depth))
            m.door(glass, f"DM{i + 1}", ((x0 + x1) / 2, 2.5), 1.0, 0.2, along_x=True)
    for name, x0, x1, host in (("Lobby W", -5.0, -t, west), ("Lobby E", length + t, length + 5.0, east)):
        m.wall(f"{name} south", (x0 - t, -t, x1 + t, 0))
        m.wall(f"{name} north", (x0 - t, 4.0, x1 + t, 4.0 + t))
        m.wall(f"{name} end", (x0 - t, 0, x0, 4.0) if x0 < 0 else (x1, 0, x1 + t, 4.0))
        m.space(name, rectangle(x0, 0, x1, 4.0))
        m.door(host, f"D {name}", (x1 + t / 2 if x0 < 0 else x0 - t / 2, 1.2), 1.2, t, along_x=False)
    for i, (x0, x1) in enumerate(((8.0, 13.0), (21.0, 26.0))):
        m.wall(f"Office S{i + 1} west", (x0 - 0.1, -5.0, x0, -t))
        m.wall(f"Office S{i + 1} east", (x1, -5.0, x1 + 0.1, -t))
        m.wall(f"Office S{i + 1} south", (x0 - 0.1, -5.1, x1 + 0.1, -5.0))
        m.space(f"Office S{i + 1}", rectangle(x0, -5.0, x1, -t))
        m.door(south, f"DS{i + 1}", ((x0 + x1) / 2, -t / 2), 1.0, t, along_x=True)
    return m.write(path)
