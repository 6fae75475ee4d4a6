"""The building model: what BIRS knows of a building, in SI metres in the world frame.

Every record is frozen: a model is read once from IFC (``bim.ifc_io``) or from the XML
database (``bim.xml_db``) and then only passed around. Coordinates are the building's world
frame, x east and y north, after all IFC placements are applied; ``z`` values are absolute
heights [m]. ifcopenshell entities never appear here.
"""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass, field
from enum import StrEnum

from shapely.geometry import MultiPolygon, Polygon

Point2 = tuple[float, float]
"""A point or vector in the plan [m]."""

OUTSIDE = "OUTSIDE"
"""The pseudo space id on the far side of an exterior door."""

UNKNOWN = "UNKNOWN"
"""The pseudo space id on a side of an interior door where no space on the door's floor was found."""


class BoundsMethod(StrEnum):
    """How the bounding walls of a space were found."""

    BOUNDARIES = "boundaries"  # IfcRelSpaceBoundary, judged sensible
    GEOMETRY = "geometry"  # walls within a small distance of the footprint's edge
    NONE = "none"  # the space has no footprint to search from


class DirectionSource(StrEnum):
    """How a door's swing side was decided; ``UNKNOWN`` doors have no push or pull side."""

    OPERATION_TYPE = "operation_type+placement"  # IfcDoor.OperationType and the placement's +Y
    TYPE = "type+placement"  # IfcDoorType / IfcDoorStyle operation type and the placement's +Y
    BOUNDARIES = "boundaries"  # the space boundaries tie the door to its spaces
    GEOMETRY = "geometry"  # no operation type: the leaf's side taken from the door's geometry
    UNKNOWN = "unknown"  # double-acting, sliding, revolving, or nothing to decide from


@dataclass(frozen=True, slots=True)
class Storey:
    """An IfcBuildingStorey."""

    global_id: str
    name: str
    elevation: float  # floor level [m]


@dataclass(frozen=True, slots=True)
class Wall:
    """Anything a wheeled robot's lidar meets and cannot cross: walls, curtain walls, columns."""

    global_id: str
    ifc_class: str  # IfcWall, IfcWallStandardCase, IfcCurtainWall, IfcColumn, ...
    name: str
    storey: str | None  # GlobalId of the containing storey, if any
    materials: tuple[str, ...]  # material names, layers and constituents, through the type too
    is_glass: bool  # a curtain wall, or a material matching the glass patterns
    footprint: Polygon | MultiPolygon  # plan projection of the body [m]
    z_min: float  # lowest point of the body [m]
    z_max: float  # highest point of the body [m]


@dataclass(frozen=True, slots=True)
class Space:
    """An IfcSpace: a node of the topological map."""

    global_id: str
    name: str
    long_name: str | None
    display_name: str  # LongName, else Name, else the GlobalId
    storey: str | None  # GlobalId of the storey
    footprint: Polygon  # at floor level [m]
    center: Point2  # inside the footprint, away from its walls [m]
    area_m2: float  # from the footprint [m²]
    stored_area_m2: float | None  # Qto_SpaceBaseQuantities.NetFloorArea, a cross-check only [m²]
    floor_z: float  # lowest point of the space body [m]
    walls: tuple[str, ...]  # GlobalIds of the bounding walls
    bounds_method: BoundsMethod
    top_z: float | None = None  # highest point of the space body [m]; a lift shaft spans storeys
    # GlobalId of the IfcSpace this is a separate piece of drivable floor of (its own global_id is
    # then "<that>#<k>"; mapping.drivable splits such spaces); None for a space as the IFC has it
    piece_of: str | None = None


@dataclass(frozen=True, slots=True)
class Door:
    """An IfcDoor: two directed hyperedges of the topological map when it joins two spaces."""

    global_id: str
    name: str
    storey: str | None
    center: Point2  # middle of the opening, on the wall's mid-plane [m]
    width: float  # clear width of the opening [m]
    depth: float  # thickness of the wall the door sits in [m]
    axis: Point2  # unit vector along the opening's width
    normal: Point2  # unit vector across the wall, towards the leaf's swing side when known
    connects: tuple[str, ...]  # the space GlobalIds on either side; OUTSIDE for the exterior
    swings_into: str | None  # the space on the leaf's side; None when there is no push/pull side
    operation_type: str  # SINGLE_SWING_LEFT, DOUBLE_SWING_RIGHT, SLIDING_TO_LEFT, NOTDEFINED, ...
    direction_source: DirectionSource
    floor_z: float | None = None  # height of the threshold [m]: which floor of a shaft it opens on


class PassageKind(StrEnum):
    """What joins the two spaces of a passage."""

    EDGE = "edge"  # their footprints share an edge with no wall along it
    OPENING = "opening"  # an IfcOpeningElement through a wall that nothing fills (an archway)


@dataclass(frozen=True, slots=True)
class Passage:
    """Two spaces joined without a door: a shared open edge, or an opening no door fills.

    An opening is cut through its wall on the map as a door is: the rectangle ``width`` along
    ``axis`` by ``depth`` across it, at ``center``.
    """

    spaces: tuple[str, str]  # GlobalIds, sorted
    storey: str | None
    center: Point2  # middle of the open edge, or of the opening on the wall's mid-plane [m]
    width: float  # length of the open edge, or the opening's clear width [m]
    kind: PassageKind = PassageKind.EDGE
    global_id: str | None = None  # openings: the IfcOpeningElement's GlobalId
    name: str = ""  # openings: its Name, else its GlobalId
    axis: Point2 | None = None  # openings: unit vector along the width
    depth: float = 0.0  # openings: the thickness of the wall it goes through [m]


@dataclass(frozen=True, slots=True)
class VerticalConnection:
    """A stair, ramp or elevator and the storeys it joins.

    A lift is either an IfcTransportElement or a shaft: an IfcSpace spanning storeys with doors
    on several of them (how Revit models lifts); ``shaft`` names that space, which is then no
    room of the map, and ``doors`` the doors the robot waits at. A lift modelled as one space per
    storey, stacked at the same plan position, lists those spaces in ``cabins`` (``shaft`` is the
    lowest): none of them is a room either.
    """

    global_id: str
    ifc_class: str  # IfcStair, IfcStairFlight, IfcRamp, IfcRampFlight, IfcTransportElement, IfcSpace
    name: str
    storeys: tuple[str, ...]  # GlobalIds of the storeys it reaches, lowest first
    spaces: tuple[str, ...]  # the spaces it opens into, lowest storey first
    center: Point2  # [m]
    passable: bool  # can a wheeled robot use it (ramps, elevators: yes; stairs: no)
    shaft: str | None = None  # GlobalId of the IfcSpace that is its shaft, if any
    doors: tuple[str, ...] = ()  # GlobalIds of the doors into its shaft, lowest storey first
    cabins: tuple[str, ...] = ()  # GlobalIds of its spaces, one per storey, lowest first (stacked lift spaces)

    @property
    def kind(self) -> str:
        """``ramp``, ``stairs``, ``lift``, ``escalator`` or ``void``: what a supervisor calls it.

        A ``void`` is a space open over several storeys that nothing marks as a lift (an atrium).
        """
        if self.ifc_class.startswith("IfcRamp"):
            return "ramp"
        if self.ifc_class.startswith("IfcStair"):
            return "stairs"
        if self.ifc_class == "IfcTransportElement":
            return "lift" if self.passable else "escalator"
        return "lift" if self.passable else "void"


@dataclass(frozen=True, slots=True)
class SpaceStatus:
    """What the site knows of a space and the BIM does not."""

    last_scan_date: dt.date | None = None
    hazard: bool = False  # an active construction activity: a hazard for the robot
    hazard_description: str = ""


@dataclass(frozen=True, slots=True)
class Building:
    """A whole building model."""

    name: str
    schema: str  # IFC2X3, IFC4, IFC4X3 ...
    source: str  # the file it was read from
    storeys: tuple[Storey, ...]
    spaces: tuple[Space, ...]
    walls: tuple[Wall, ...]
    doors: tuple[Door, ...]
    passages: tuple[Passage, ...]
    verticals: tuple[VerticalConnection, ...]
    site_status: tuple[tuple[str, SpaceStatus], ...] = ()  # from the IFC's BIRS_SiteStatus sets
    warnings: tuple[str, ...] = field(default=())

    def space(self, global_id: str) -> Space:
        """The space with this GlobalId; ``KeyError`` if there is none."""
        for space in self.spaces:
            if space.global_id == global_id:
                return space
        raise KeyError(global_id)

    def wall(self, global_id: str) -> Wall:
        """The wall with this GlobalId; ``KeyError`` if there is none."""
        for wall in self.walls:
            if wall.global_id == global_id:
                return wall
        raise KeyError(global_id)

    def storey(self, global_id: str) -> Storey:
        """The storey with this GlobalId; ``KeyError`` if there is none."""
        for storey in self.storeys:
            if storey.global_id == global_id:
                return storey
        raise KeyError(global_id)

    def spaces_on(self, storey_id: str | None) -> tuple[Space, ...]:
        """The spaces of one storey."""
        return tuple(s for s in self.spaces if s.storey == storey_id)
