"""The sample building of ``docs/sample-building.md``, written as IFC4 with ``ifcopenshell.api``.

Every command and the dashboard fall back on this building, and every test uses it, so it is
generated rather than shipped: :func:`write_sample_building` writes it anywhere and
:func:`default_sample_path` keeps one cached copy. It is modelled on the field test of Karimi et
al., "Semantic Navigation Using Building Information on Construction Sites": a west and an east
corridor joined by a short central corridor and by a longer one along a glass curtain wall.

The file is reproducible: every GlobalId derives from a name through :data:`GUID_NAMESPACE`
(site-status files are keyed by GlobalId, so regenerating the sample must not orphan them), the
unordered SETs of the relationships are written in creation order, the header carries a fixed
time stamp and there is no IfcOwnerHistory (optional in IFC4), so no clock reaches the data.
Two writes with the same ifcopenshell version are byte-for-byte identical. Change the building
and you must bump :data:`~birs_core.bim.sample_cache.SAMPLE_FILE_NAME` so stale caches are not
reused (it lives in ``bim/sample_cache.py``, below this module and ``bim/sample_path.py``, whose
:func:`~birs_core.bim.sample_path.default_sample_path` imports this module only to write the file).

Coordinates are the doc's: x east, y north, metres [m], the ground storey at elevation 0 m. Above
its east wing, a first storey (an office and a corridor) is reached by a lift and a ramp that both
land in CORRIDOR EST; the ground storey is the paper's field test, unchanged.
"""

from __future__ import annotations

import uuid
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import ifcopenshell
import ifcopenshell.api.aggregate
import ifcopenshell.api.context
import ifcopenshell.api.feature
import ifcopenshell.api.geometry
import ifcopenshell.api.material
import ifcopenshell.api.project
import ifcopenshell.api.pset
import ifcopenshell.api.root
import ifcopenshell.api.spatial
import ifcopenshell.api.type
import ifcopenshell.api.unit
import ifcopenshell.guid
import ifcopenshell.ifcopenshell_wrapper
import numpy as np
import numpy.typing as npt

from birs_core import __version__
from birs_core.atomic import atomic_output
from birs_core.bim.sample_cache import SAMPLE_FILE_NAME, sample_cache_path

__all__ = [
    "GUID_NAMESPACE",
    "SAMPLE_FILE_NAME",
    "build_sample_model",
    "default_sample_path",
    "sample_global_id",
    "write_sample_building",
]


GUID_NAMESPACE = uuid.UUID("6f1d2a4e-8c1b-5e0f-9a57-b1a5c0de0001")
"""uuid5 namespace of every GlobalId in the sample; never change it (site-status files use them)."""

_HEADER_TIME_STAMP = "2026-12-01T00:00:00+00:00"  # fixed so the file is reproducible
_Vec2 = tuple[float, float]
_Matrix = npt.NDArray[np.float64]

_STOREY_NAME = "Rez-de-chaussée"
_STOREY_ELEVATION = 0.0  # [m]
_WALL_HEIGHT = 3.0  # [m]
_EXTERIOR_THICKNESS = 0.30  # [m]
_INTERIOR_THICKNESS = 0.15  # [m]
_UPPER_STOREY_NAME = "1er étage"
_UPPER_ELEVATION = 3.0  # [m]
_CONCRETE = "Béton"
_PLASTERBOARD = "Plaque de plâtre BA13"
_GLASS = "Verre"
_ALUMINIUM = "Aluminium"


@dataclass(frozen=True, slots=True)
class _SpaceSpec:
    """A room of the doc's space table: a rectangle inset from the wall centre lines."""

    name: str  # room number (IfcSpace.Name)
    long_name: str  # display name (IfcSpace.LongName)
    x: _Vec2  # footprint west and east edges [m]
    y: _Vec2  # footprint south and north edges [m]

    @property
    def area(self) -> float:
        """Net floor area of the footprint [m²]."""
        return round((self.x[1] - self.x[0]) * (self.y[1] - self.y[0]), 9)


@dataclass(frozen=True, slots=True)
class _WallSpec:
    """A straight wall given by its centre line, drawn south to north or west to east."""

    key: str  # stable GlobalId key and the doors' reference
    name: str
    start: _Vec2  # [m]
    end: _Vec2  # [m]
    exterior: bool  # concrete façade (0.30 m) or plasterboard partition (0.15 m)

    @property
    def thickness(self) -> float:
        """Wall thickness [m]."""
        return _EXTERIOR_THICKNESS if self.exterior else _INTERIOR_THICKNESS


@dataclass(frozen=True, slots=True)
class _DoorSpec:
    """A door of the doc's door table."""

    name: str
    wall: str  # key of the host wall
    center: _Vec2  # middle of the opening on the wall's centre line [m]
    swing: _Vec2  # unit plan vector towards the "swings into" space: the placement's +Y
    operation_type: Literal["SINGLE_SWING_LEFT", "SINGLE_SWING_RIGHT"]
    width: float = 0.90  # [m]
    height: float = 2.10  # [m]


_SPACES = (
    _SpaceSpec("C01", "CORRIDOR OUEST", (0.15, 2.925), (0.15, 23.85)),
    _SpaceSpec("C02", "CORRIDOR CENTRAL", (2.925, 28.075), (10.075, 12.925)),
    _SpaceSpec("C03", "CORRIDOR VITRE", (2.925, 28.075), (21.075, 23.85)),
    _SpaceSpec("C04", "CORRIDOR EST", (28.075, 39.85), (0.15, 23.85)),
    _SpaceSpec("101", "BUREAU 101", (3.075, 9.925), (13.075, 20.925)),
    _SpaceSpec("102", "LABORATOIRE 102", (10.075, 19.925), (13.075, 20.925)),
    _SpaceSpec("103", "SALLE 103", (20.075, 27.925), (13.075, 20.925)),
    _SpaceSpec("104", "BUREAU 104", (3.075, 7.925), (4.075, 9.925)),
    _SpaceSpec("105", "ARCHIVES 105", (3.075, 7.925), (0.15, 3.925)),
    _SpaceSpec("106", "SALLE DE REUNION 106", (8.075, 18.925), (0.15, 9.925)),
    _SpaceSpec("107", "ATELIER 107", (19.075, 27.925), (0.15, 9.925)),
)

# Façades run past the corners by half their thickness so the corners are closed; partitions
# stop at the faces of the walls they meet, and the four passages are gaps in the x = 3 and
# x = 28 partitions. The curtain wall fills the north façade between x = 3 and x = 28.
_WALLS = (
    _WallSpec("W-S", "Façade sud", (-0.15, 0.0), (40.15, 0.0), exterior=True),
    _WallSpec("W-NW", "Façade nord ouest", (-0.15, 24.0), (3.0, 24.0), exterior=True),
    _WallSpec("W-NE", "Façade nord est", (28.0, 24.0), (40.15, 24.0), exterior=True),
    _WallSpec("W-W", "Façade ouest", (0.0, 0.15), (0.0, 23.85), exterior=True),
    _WallSpec("W-E", "Façade est", (40.0, 0.15), (40.0, 23.85), exterior=True),
    _WallSpec("P-X3S", "Cloison x=3 sud", (3.0, 0.15), (3.0, 10.075), exterior=False),
    _WallSpec("P-X3N", "Cloison x=3 nord", (3.0, 12.925), (3.0, 21.075), exterior=False),
    _WallSpec("P-X28S", "Cloison x=28 sud", (28.0, 0.15), (28.0, 10.075), exterior=False),
    _WallSpec("P-X28N", "Cloison x=28 nord", (28.0, 12.925), (28.0, 21.075), exterior=False),
    _WallSpec("P-Y10", "Cloison y=10", (3.075, 10.0), (27.925, 10.0), exterior=False),
    _WallSpec("P-Y13", "Cloison y=13", (3.075, 13.0), (27.925, 13.0), exterior=False),
    _WallSpec("P-Y21", "Cloison y=21", (3.075, 21.0), (27.925, 21.0), exterior=False),
    _WallSpec("P-X10", "Cloison x=10", (10.0, 13.075), (10.0, 20.925), exterior=False),
    _WallSpec("P-X20", "Cloison x=20", (20.0, 13.075), (20.0, 20.925), exterior=False),
    _WallSpec("P-X8", "Cloison x=8", (8.0, 0.15), (8.0, 9.925), exterior=False),
    _WallSpec("P-X19", "Cloison x=19", (19.0, 0.15), (19.0, 9.925), exterior=False),
    _WallSpec("P-Y4", "Cloison y=4", (3.075, 4.0), (7.925, 4.0), exterior=False),
)

_NORTH, _SOUTH, _EAST = (0.0, 1.0), (0.0, -1.0), (1.0, 0.0)
_DOORS = (
    _DoorSpec("D-ENTREE", "W-W", (0.0, 5.0), _EAST, "SINGLE_SWING_LEFT", width=1.00),
    _DoorSpec("D-101", "P-Y13", (6.5, 13.0), _NORTH, "SINGLE_SWING_LEFT"),
    _DoorSpec("D-102a", "P-Y13", (15.0, 13.0), _NORTH, "SINGLE_SWING_RIGHT"),
    _DoorSpec("D-102b", "P-Y21", (15.0, 21.0), _NORTH, "SINGLE_SWING_LEFT"),
    _DoorSpec("D-103", "P-Y13", (24.0, 13.0), _SOUTH, "SINGLE_SWING_RIGHT"),
    _DoorSpec("D-104", "P-Y10", (5.5, 10.0), _SOUTH, "SINGLE_SWING_LEFT"),
    _DoorSpec("D-105", "P-Y4", (5.5, 4.0), _SOUTH, "SINGLE_SWING_RIGHT"),
    _DoorSpec("D-106", "P-Y10", (13.5, 10.0), _SOUTH, "SINGLE_SWING_RIGHT"),
    _DoorSpec("D-107a", "P-Y10", (23.5, 10.0), _SOUTH, "SINGLE_SWING_LEFT"),
    _DoorSpec("D-107b", "P-X28S", (28.0, 5.0), _EAST, "SINGLE_SWING_RIGHT"),
)

# The first storey, above CORRIDOR EST: a corridor north of the office 201, one door between them.
_UPPER_SPACES = (
    _SpaceSpec("C11", "COULOIR ETAGE", (28.15, 39.85), (12.075, 23.85)),
    _SpaceSpec("201", "BUREAU 201", (28.15, 39.85), (0.15, 11.925)),
)
_UPPER_WALLS = (
    _WallSpec("E1-S", "Façade sud étage", (27.85, 0.0), (40.15, 0.0), exterior=True),
    _WallSpec("E1-N", "Façade nord étage", (27.85, 24.0), (40.15, 24.0), exterior=True),
    _WallSpec("E1-W", "Façade ouest étage", (28.0, 0.15), (28.0, 23.85), exterior=True),
    _WallSpec("E1-E", "Façade est étage", (40.0, 0.15), (40.0, 23.85), exterior=True),
    _WallSpec("E1-Y12", "Cloison y=12 étage", (28.15, 12.0), (39.85, 12.0), exterior=False),
)
_UPPER_DOORS = (_DoorSpec("D-201", "E1-Y12", (34.0, 12.0), _SOUTH, "SINGLE_SWING_LEFT"),)


@dataclass(frozen=True, slots=True)
class _VerticalSpec:
    """A lift or ramp between the storeys: a box over its plan footprint and height range."""

    key: str
    ifc_class: str  # IfcTransportElement | IfcRamp
    name: str
    predefined_type: str
    x: _Vec2  # [m]
    y: _Vec2  # [m]
    z: _Vec2  # bottom and top [m]


# Both start in CORRIDOR EST; the lift reaches COULOIR ETAGE, the ramp BUREAU 201. Neither blocks the ground floor's map
# (only walls, curtain-wall parts and columns do).
_VERTICALS = (
    _VerticalSpec(
        "lift/A", "IfcTransportElement", "Ascenseur A", "ELEVATOR", (37.6, 39.6), (21.0, 23.6), (0.0, 6.0)
    ),
    _VerticalSpec("ramp/R", "IfcRamp", "Rampe R", "STRAIGHT_RUN_RAMP", (30.0, 31.5), (1.0, 9.0), (0.0, 3.0)),
)

# The curtain wall: its inner face is the façade's inner face (y = 23.85), 0.30 m deep like the
# concrete; aluminium mullions bound ten equal bays, each with a bottom and a top transom and a
# glass plate on the wall's mid-plane.
_CURTAIN_X = (3.0, 28.0)  # [m]
_CURTAIN_BAYS = 10
_MULLION_WIDTH = 0.06  # along the façade [m]
_TRANSOM_HEIGHT = 0.06  # [m]
_GLASS_THICKNESS = 0.024  # [m]

_SITE_STATUS_SPACE = "106"
_SITE_STATUS = {"LastScanDate": "2026-12-01", "ConstructionActivity": ""}


def sample_global_id(key: str) -> str:
    """The GlobalId the sample gives to the object named ``key`` (22 characters, IFC base 64).

    >>> sample_global_id("space/C01") == sample_global_id("space/C01")
    True
    >>> len(sample_global_id("space/C01"))
    22
    """
    return str(ifcopenshell.guid.compress(uuid.uuid5(GUID_NAMESPACE, key).hex))


def write_sample_building(path: Path) -> Path:
    """Write the sample building to ``path`` (IFC4 STEP, metres) and return ``path``.

    The file appears atomically: it is written to a temporary file beside ``path`` and renamed
    over it, so a reader never sees half a file. ``OSError`` if the folder cannot be written.
    """
    path = Path(path)
    model = build_sample_model()
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_output(path) as tmp:
        model.write(str(tmp), format=".ifc")
    return path


def default_sample_path() -> Path:
    """The cached sample, written on first use (as :func:`birs_core.bim.sample_path.default_sample_path`)."""
    path = sample_cache_path()
    if not path.is_file():
        write_sample_building(path)
    return path


def build_sample_model() -> ifcopenshell.file:
    """The sample building as an in-memory IFC4 model, GlobalIds and header already fixed."""
    model = ifcopenshell.api.project.create_file(version="IFC4")
    _set_header(model)
    project = _create(model, "IfcProject", "project", "BIRS sample building")
    _assign_si_units(model, project)
    model_context = ifcopenshell.api.context.add_context(model, context_type="Model")
    body = ifcopenshell.api.context.add_context(
        model, context_type="Model", context_identifier="Body", target_view="MODEL_VIEW", parent=model_context
    )
    axis = ifcopenshell.api.context.add_context(
        model, context_type="Model", context_identifier="Axis", target_view="GRAPH_VIEW", parent=model_context
    )

    site = _create(model, "IfcSite", "site", "Chantier BIRS")
    building = _create(model, "IfcBuilding", "building", "Bâtiment d'essai")
    storey = _create(model, "IfcBuildingStorey", "storey", _STOREY_NAME)
    storey.Elevation = _STOREY_ELEVATION
    ifcopenshell.api.aggregate.assign_object(model, products=[site], relating_object=project)
    ifcopenshell.api.aggregate.assign_object(model, products=[building], relating_object=site)
    ifcopenshell.api.aggregate.assign_object(model, products=[storey], relating_object=building)
    for element in (site, building):
        ifcopenshell.api.geometry.edit_object_placement(model, product=element, matrix=np.eye(4))
    ifcopenshell.api.geometry.edit_object_placement(
        model, product=storey, matrix=_frame((0.0, 0.0), (1.0, 0.0), _STOREY_ELEVATION)
    )

    _add_spaces(model, body, storey)
    walls = _add_walls(model, body, axis, storey)
    _add_doors(model, body, storey, walls)
    _add_curtain_wall(model, body, storey)
    _add_upper_storey(model, body, axis, building)
    _add_verticals(model, body, storey)

    _sort_unordered_sets(model)
    _fix_derived_global_ids(model)
    return model


def _set_header(model: ifcopenshell.file) -> None:
    """A header free of the clock and the output path, so two writes are byte-identical."""
    file_name = model.header.file_name
    file_name.name = SAMPLE_FILE_NAME
    file_name.time_stamp = _HEADER_TIME_STAMP
    file_name.author = ("BIRS",)
    file_name.organization = ("BIRS",)
    file_name.originating_system = f"BIRS {__version__}"
    file_name.authorization = "none"


def _create(
    model: ifcopenshell.file,
    ifc_class: str,
    key: str,
    name: str,
    predefined_type: str | None = None,
) -> ifcopenshell.entity_instance:
    """``root.create_entity`` with the GlobalId derived from ``key``."""
    element = ifcopenshell.api.root.create_entity(
        model, ifc_class=ifc_class, name=name, predefined_type=predefined_type
    )
    element.GlobalId = sample_global_id(key)
    return element


def _assign_si_units(model: ifcopenshell.file, project: ifcopenshell.entity_instance) -> None:
    """Metres, square metres, cubic metres and radians, in a fixed order."""
    units = [
        ifcopenshell.api.unit.add_si_unit(model, unit_type=unit_type)
        for unit_type in ("LENGTHUNIT", "AREAUNIT", "VOLUMEUNIT", "PLANEANGLEUNIT")
    ]
    project.UnitsInContext = model.create_entity("IfcUnitAssignment", Units=units)


def _frame(origin: _Vec2, x_axis: _Vec2, z: float = 0.0) -> _Matrix:
    """World placement matrix (4, 4) with its x axis along ``x_axis`` in the plan, z up."""
    matrix = np.eye(4)
    matrix[:3, 0] = (x_axis[0], x_axis[1], 0.0)
    matrix[:3, 1] = (-x_axis[1], x_axis[0], 0.0)
    matrix[:3, 3] = np.round((origin[0], origin[1], z), 9)  # no 12.149999999999999 in the file
    return matrix


def _box(
    model: ifcopenshell.file,
    context: ifcopenshell.entity_instance,
    size: tuple[float, float, float],
    corner: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> ifcopenshell.entity_instance:
    """A ``SweptSolid`` body: a rectangle profile of ``size`` [m] from ``corner`` extruded up."""
    dx, dy, dz = (round(v, 9) for v in size)
    profile = model.create_entity(
        "IfcRectangleProfileDef",
        ProfileType="AREA",
        Position=model.create_entity(
            "IfcAxis2Placement2D",
            Location=model.create_entity("IfcCartesianPoint", (corner[0] + dx / 2, corner[1] + dy / 2)),
        ),
        XDim=dx,
        YDim=dy,
    )
    solid = model.create_entity(
        "IfcExtrudedAreaSolid",
        SweptArea=profile,
        Position=model.create_entity(
            "IfcAxis2Placement3D",
            Location=model.create_entity("IfcCartesianPoint", (0.0, 0.0, corner[2])),
        ),
        ExtrudedDirection=model.create_entity("IfcDirection", (0.0, 0.0, 1.0)),
        Depth=dz,
    )
    return model.create_entity(
        "IfcShapeRepresentation",
        ContextOfItems=context,
        RepresentationIdentifier="Body",
        RepresentationType="SweptSolid",
        Items=[solid],
    )


def _add_spaces(
    model: ifcopenshell.file,
    body: ifcopenshell.entity_instance,
    storey: ifcopenshell.entity_instance,
    specs: tuple[_SpaceSpec, ...] = _SPACES,
    elevation: float = _STOREY_ELEVATION,
) -> None:
    """The rooms of one storey, aggregated under it, each with its floor area and body."""
    for spec in specs:
        space = _create(model, "IfcSpace", f"space/{spec.name}", spec.name, "SPACE")
        space.LongName = spec.long_name
        space.CompositionType = "ELEMENT"
        ifcopenshell.api.aggregate.assign_object(model, products=[space], relating_object=storey)
        ifcopenshell.api.geometry.edit_object_placement(
            model, product=space, matrix=_frame((spec.x[0], spec.y[0]), (1.0, 0.0), elevation)
        )
        size = (spec.x[1] - spec.x[0], spec.y[1] - spec.y[0], _WALL_HEIGHT)
        ifcopenshell.api.geometry.assign_representation(
            model, product=space, representation=_box(model, body, size)
        )
        qto = ifcopenshell.api.pset.add_qto(model, product=space, name="Qto_SpaceBaseQuantities")
        ifcopenshell.api.pset.edit_qto(
            model,
            qto=qto,
            properties={"Height": _WALL_HEIGHT, "GrossFloorArea": spec.area, "NetFloorArea": spec.area},
        )
        if spec.name == _SITE_STATUS_SPACE:
            pset = ifcopenshell.api.pset.add_pset(model, product=space, name="BIRS_SiteStatus")
            ifcopenshell.api.pset.edit_pset(
                model,
                pset=pset,
                properties={
                    "LastScanDate": model.create_entity("IfcDate", _SITE_STATUS["LastScanDate"]),
                    "ConstructionActivity": model.create_entity(
                        "IfcText", _SITE_STATUS["ConstructionActivity"]
                    ),
                },
            )


def _wall_type(
    model: ifcopenshell.file, key: str, name: str, predefined_type: str, material: str, thickness: float
) -> ifcopenshell.entity_instance:
    """An IfcWallType carrying a one-layer IfcMaterialLayerSet."""
    wall_type = _create(model, "IfcWallType", f"type/{key}", name, predefined_type)
    layer_set = ifcopenshell.api.material.add_material_set(model, name=name, set_type="IfcMaterialLayerSet")
    layer = ifcopenshell.api.material.add_layer(
        model, layer_set=layer_set, material=ifcopenshell.api.material.add_material(model, name=material)
    )
    layer.LayerThickness = thickness
    ifcopenshell.api.material.assign_material(
        model, products=[wall_type], type="IfcMaterialLayerSet", material=layer_set
    )
    return wall_type


def _wall_types(model: ifcopenshell.file) -> dict[bool, ifcopenshell.entity_instance]:
    """The exterior (True) and interior wall types, made on the first call and found after."""
    made = {str(t.GlobalId): t for t in model.by_type("IfcWallType")}
    specs = (
        (True, "exterior", "Béton 300", "SOLIDWALL", _CONCRETE, _EXTERIOR_THICKNESS),
        (False, "interior", "BA13 150", "PARTITIONING", _PLASTERBOARD, _INTERIOR_THICKNESS),
    )
    return {
        exterior: made.get(sample_global_id(f"type/{key}"))
        or _wall_type(model, key, name, kind, material, thickness)
        for exterior, key, name, kind, material, thickness in specs
    }


def _add_walls(
    model: ifcopenshell.file,
    body: ifcopenshell.entity_instance,
    axis: ifcopenshell.entity_instance,
    storey: ifcopenshell.entity_instance,
    specs: tuple[_WallSpec, ...] = _WALLS,
    elevation: float = _STOREY_ELEVATION,
) -> dict[str, ifcopenshell.entity_instance]:
    """Façades and partitions with axis, body and layer-set usage; returned by key.

    The wall types are made on the first call and shared by the later storeys' walls.
    """
    types = _wall_types(model)
    walls: dict[str, ifcopenshell.entity_instance] = {}
    for spec in specs:
        start, end = np.asarray(spec.start), np.asarray(spec.end)
        length = round(float(np.linalg.norm(end - start)), 9)  # [m]
        direction = (end - start) / length
        wall = _create(
            model, "IfcWall", f"wall/{spec.key}", spec.name, "SOLIDWALL" if spec.exterior else "PARTITIONING"
        )
        ifcopenshell.api.spatial.assign_container(model, products=[wall], relating_structure=storey)
        ifcopenshell.api.type.assign_type(model, related_objects=[wall], relating_type=types[spec.exterior])
        usage = ifcopenshell.api.material.assign_material(
            model, products=[wall], type="IfcMaterialLayerSetUsage"
        )
        assert isinstance(usage, ifcopenshell.entity_instance)
        usage.RelatingMaterial.OffsetFromReferenceLine = -spec.thickness / 2
        ifcopenshell.api.geometry.edit_object_placement(
            model,
            product=wall,
            matrix=_frame(spec.start, (float(direction[0]), float(direction[1])), elevation),
        )
        ifcopenshell.api.geometry.assign_representation(
            model,
            product=wall,
            representation=ifcopenshell.api.geometry.add_axis_representation(
                model, context=axis, axis=((0.0, 0.0), (length, 0.0))
            ),
        )
        ifcopenshell.api.geometry.assign_representation(
            model,
            product=wall,
            representation=ifcopenshell.api.geometry.add_wall_representation(
                model,
                context=body,
                length=length,
                height=_WALL_HEIGHT,
                offset=-spec.thickness / 2,
                thickness=spec.thickness,
            ),
        )
        pset = ifcopenshell.api.pset.add_pset(model, product=wall, name="Pset_WallCommon")
        ifcopenshell.api.pset.edit_pset(model, pset=pset, properties={"IsExternal": spec.exterior})
        walls[spec.key] = wall
    return walls


def _add_doors(
    model: ifcopenshell.file,
    body: ifcopenshell.entity_instance,
    storey: ifcopenshell.entity_instance,
    walls: dict[str, ifcopenshell.entity_instance],
    specs: tuple[_DoorSpec, ...] = _DOORS,
    wall_specs_all: tuple[_WallSpec, ...] = _WALLS,
    elevation: float = _STOREY_ELEVATION,
) -> None:
    """Each door fills an opening that voids its wall; the placement's +Y is the swing side.

    The door frame's origin is the opening's corner on the pull face, x along the wall so that
    (x, y=swing, z) is right-handed; lining spans the wall, the leaf is flush with the push face.
    """
    wall_specs = {spec.key: spec for spec in wall_specs_all}
    clearance = 0.05  # the opening overshoots both wall faces so the boolean is clean [m]
    for spec in specs:
        thickness = wall_specs[spec.wall].thickness
        normal = np.asarray(spec.swing)
        x_axis = (float(normal[1]), float(-normal[0]))
        corner = np.asarray(spec.center) - spec.width / 2 * np.asarray(x_axis) - thickness / 2 * normal

        opening = _create(
            model, "IfcOpeningElement", f"opening/{spec.name}", f"Ouverture {spec.name}", "OPENING"
        )
        ifcopenshell.api.feature.add_feature(model, feature=opening, element=walls[spec.wall])
        ifcopenshell.api.geometry.edit_object_placement(
            model, product=opening, matrix=_frame((float(corner[0]), float(corner[1])), x_axis, elevation)
        )
        ifcopenshell.api.geometry.assign_representation(
            model,
            product=opening,
            representation=_box(
                model,
                body,
                (spec.width, thickness + 2 * clearance, spec.height),
                (0.0, -clearance, 0.0),
            ),
        )

        door = _create(model, "IfcDoor", f"door/{spec.name}", spec.name, "DOOR")
        door.OperationType = spec.operation_type
        door.OverallWidth = spec.width
        door.OverallHeight = spec.height
        ifcopenshell.api.spatial.assign_container(model, products=[door], relating_structure=storey)
        ifcopenshell.api.feature.add_filling(model, opening=opening, element=door)
        ifcopenshell.api.geometry.edit_object_placement(
            model, product=door, matrix=_frame((float(corner[0]), float(corner[1])), x_axis, elevation)
        )
        representation = ifcopenshell.api.geometry.add_door_representation(
            model,
            context=body,
            overall_height=spec.height,
            overall_width=spec.width,
            operation_type=spec.operation_type,
            lining_properties={
                "LiningDepth": thickness,
                "LiningToPanelOffsetY": thickness - 0.035,
                "CasingThickness": 0.0,
                "ThresholdDepth": thickness,
            },
            panel_properties={"PanelDepth": 0.035},
        )
        assert representation is not None
        ifcopenshell.api.geometry.assign_representation(model, product=door, representation=representation)


def _add_upper_storey(
    model: ifcopenshell.file,
    body: ifcopenshell.entity_instance,
    axis: ifcopenshell.entity_instance,
    building: ifcopenshell.entity_instance,
) -> None:
    """The first storey above CORRIDOR EST: its rooms, walls and door, at its elevation."""
    storey = _create(model, "IfcBuildingStorey", "storey/1", _UPPER_STOREY_NAME)
    storey.Elevation = _UPPER_ELEVATION
    ifcopenshell.api.aggregate.assign_object(model, products=[storey], relating_object=building)
    ifcopenshell.api.geometry.edit_object_placement(
        model, product=storey, matrix=_frame((0.0, 0.0), (1.0, 0.0), _UPPER_ELEVATION)
    )
    _add_spaces(model, body, storey, _UPPER_SPACES, _UPPER_ELEVATION)
    walls = _add_walls(model, body, axis, storey, _UPPER_WALLS, _UPPER_ELEVATION)
    _add_doors(model, body, storey, walls, _UPPER_DOORS, _UPPER_WALLS, _UPPER_ELEVATION)


def _add_verticals(
    model: ifcopenshell.file, body: ifcopenshell.entity_instance, storey: ifcopenshell.entity_instance
) -> None:
    """The lift and the ramp, contained in the ground storey and reaching the first."""
    for spec in _VERTICALS:
        element = _create(model, spec.ifc_class, spec.key, spec.name, spec.predefined_type)
        ifcopenshell.api.spatial.assign_container(model, products=[element], relating_structure=storey)
        ifcopenshell.api.geometry.edit_object_placement(
            model, product=element, matrix=_frame((spec.x[0], spec.y[0]), (1.0, 0.0), spec.z[0])
        )
        size = (spec.x[1] - spec.x[0], spec.y[1] - spec.y[0], spec.z[1] - spec.z[0])
        ifcopenshell.api.geometry.assign_representation(
            model, product=element, representation=_box(model, body, size)
        )


def _add_curtain_wall(
    model: ifcopenshell.file, body: ifcopenshell.entity_instance, storey: ifcopenshell.entity_instance
) -> None:
    """The glazed north façade: an IfcCurtainWall without a body, made of plates and members."""
    depth = _EXTERIOR_THICKNESS
    inner_face = 24.0 - depth / 2  # [m]
    curtain = _create(model, "IfcCurtainWall", "curtainwall/N", "Mur-rideau nord", "NOTDEFINED")
    ifcopenshell.api.spatial.assign_container(model, products=[curtain], relating_structure=storey)
    ifcopenshell.api.geometry.edit_object_placement(
        model, product=curtain, matrix=_frame((_CURTAIN_X[0], inner_face), (1.0, 0.0))
    )
    glass = ifcopenshell.api.material.add_material(model, name=_GLASS)
    aluminium = ifcopenshell.api.material.add_material(model, name=_ALUMINIUM)

    span = _CURTAIN_X[1] - _CURTAIN_X[0]
    pitch = (span - _MULLION_WIDTH) / _CURTAIN_BAYS  # mullion to mullion [m]
    clear = pitch - _MULLION_WIDTH  # glass width between two mullions [m]
    glass_height = _WALL_HEIGHT - 2 * _TRANSOM_HEIGHT
    parts: list[tuple[ifcopenshell.entity_instance, ifcopenshell.entity_instance]] = []

    def part(
        ifc_class: str,
        key: str,
        name: str,
        kind: str,
        size: tuple[float, float, float],
        corner: tuple[float, float, float],
    ) -> None:
        element = _create(model, ifc_class, f"curtainwall/N/{key}", name, kind)
        ifcopenshell.api.aggregate.assign_object(model, products=[element], relating_object=curtain)
        local = _frame((_CURTAIN_X[0] + corner[0], inner_face + corner[1]), (1.0, 0.0), corner[2])
        ifcopenshell.api.geometry.edit_object_placement(model, product=element, matrix=local)
        ifcopenshell.api.geometry.assign_representation(
            model, product=element, representation=_box(model, body, size)
        )
        parts.append((element, glass if ifc_class == "IfcPlate" else aluminium))

    for i in range(_CURTAIN_BAYS + 1):
        part(
            "IfcMember",
            f"mullion/{i}",
            f"Montant {i + 1}",
            "MULLION",
            (_MULLION_WIDTH, depth, _WALL_HEIGHT),
            (i * pitch, 0.0, 0.0),
        )
    for i in range(_CURTAIN_BAYS):
        x = i * pitch + _MULLION_WIDTH
        part(
            "IfcMember",
            f"transom-low/{i}",
            f"Traverse basse {i + 1}",
            "MULLION",
            (clear, depth, _TRANSOM_HEIGHT),
            (x, 0.0, 0.0),
        )
        part(
            "IfcMember",
            f"transom-high/{i}",
            f"Traverse haute {i + 1}",
            "MULLION",
            (clear, depth, _TRANSOM_HEIGHT),
            (x, 0.0, _WALL_HEIGHT - _TRANSOM_HEIGHT),
        )
        part(
            "IfcPlate",
            f"plate/{i}",
            f"Vitrage {i + 1}",
            "CURTAIN_PANEL",
            (clear, _GLASS_THICKNESS, glass_height),
            (x, (depth - _GLASS_THICKNESS) / 2, _TRANSOM_HEIGHT),
        )
    for element, material in parts:
        ifcopenshell.api.material.assign_material(
            model, products=[element], type="IfcMaterial", material=material
        )


def _ifc_class(entity: ifcopenshell.entity_instance) -> str:
    """The IFC class of an instance: a typed front to the wrapper's untyped ``is_a()``."""
    return str(entity.is_a())  # type: ignore[no-untyped-call]


def _is_a(entity: ifcopenshell.entity_instance, ifc_class: str) -> bool:
    """Whether an instance is of ``ifc_class`` or a subtype: a typed front to ``is_a``."""
    return bool(entity.is_a(ifc_class))  # type: ignore[no-untyped-call]


def _set_attributes(declaration: ifcopenshell.ifcopenshell_wrapper.entity) -> tuple[str, ...]:
    """Names of the attributes of an entity declared as an EXPRESS SET."""
    set_type = ifcopenshell.ifcopenshell_wrapper.aggregation_type.set_type
    return tuple(
        attribute.name()
        for attribute in declaration.all_attributes()
        if isinstance(
            kind := attribute.type_of_attribute(), ifcopenshell.ifcopenshell_wrapper.aggregation_type
        )
        and kind.type_of_aggregation() == set_type  # type: ignore[no-untyped-call]
    )


def _sort_unordered_sets(model: ifcopenshell.file) -> None:
    """Write every SET of instances in creation order.

    ifcopenshell.api builds some of them through Python sets of instances, whose order follows
    memory addresses and so changes from run to run; the order carries no meaning in a SET.
    """
    schema = ifcopenshell.ifcopenshell_wrapper.schema_by_name(model.schema)
    cache: dict[str, tuple[str, ...]] = {}
    for entity in model:
        ifc_class = _ifc_class(entity)
        if ifc_class not in cache:
            declaration = schema.declaration_by_name(ifc_class).as_entity()
            cache[ifc_class] = () if declaration is None else _set_attributes(declaration)
        for name in cache[ifc_class]:
            value = getattr(entity, name)
            if isinstance(value, tuple) and all(isinstance(v, ifcopenshell.entity_instance) for v in value):
                setattr(entity, name, sorted(value, key=lambda v: v.id()))


def _related_global_ids(entity: ifcopenshell.entity_instance) -> Iterator[str]:
    """GlobalIds of the rooted instances an instance's attributes point at, in attribute order."""
    for index in range(len(entity)):
        value = entity[index]
        items: Iterable[object] = value if isinstance(value, tuple) else (value,)
        for item in items:
            if isinstance(item, ifcopenshell.entity_instance) and _is_a(item, "IfcRoot"):
                yield str(item.GlobalId)


def _fix_derived_global_ids(model: ifcopenshell.file) -> None:
    """Replace the random GlobalIds the API gave to property sets and relationships.

    A property set is named after its set name and its owner, a relationship after the objects
    it relates, so the ids stay put when unrelated parts of the generator change.
    """
    used: set[str] = {str(e.GlobalId) for e in model.by_type("IfcObjectDefinition")}

    def assign(entity: ifcopenshell.entity_instance, key: str) -> None:
        candidate, n = key, 0
        while (guid := sample_global_id(candidate)) in used:
            n += 1
            candidate = f"{key}#{n}"
        used.add(guid)
        entity.GlobalId = guid

    for pset in sorted(model.by_type("IfcPropertySetDefinition"), key=lambda e: e.id()):
        owners = [str(o.GlobalId) for rel in pset.DefinesOccurrence for o in rel.RelatedObjects]
        assign(pset, f"pset/{pset.Name}/{','.join(owners)}")
    for rel in sorted(model.by_type("IfcRelationship"), key=lambda e: e.id()):
        assign(rel, f"{_ifc_class(rel)}/{','.join(_related_global_ids(rel))}")
