"""Read an IFC file into a :class:`~birs_core.bim.model.Building`.

The only module of ``bim`` that opens IFC files. Supports IFC2X3, IFC4 and IFC4X3 in any
length unit; everything it returns is in metres in the world frame. What it cannot read for
one element (a space without geometry, a door whose geometry fails) becomes a warning naming
the element's GlobalId, and the rest of the building is still extracted.
"""

from __future__ import annotations

import dataclasses
from collections import defaultdict
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import ifcopenshell
import ifcopenshell.util.placement as ifc_placement
import ifcopenshell.util.unit as ifc_unit
import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from birs_core.bim import malformed, placements, spf
from birs_core.bim.bounds import WallIndex, bounding_walls, clear_center
from birs_core.bim.doors import DoorInput, SpaceIndex, blocks_at, build_door, merge_duplicates
from birs_core.bim.elements import (
    DEFAULT_DIRECTIONS,
    attribute,
    is_external,
    operation_type,
    placement_matrix,
    property_set,
    quantity,
    storey_index,
    text,
    zero_directions,
)
from birs_core.bim.errors import IfcImportError
from birs_core.bim.geometry import as_areal, clean_polygon, interior_point, largest_polygon, union_of_polygons
from birs_core.bim.glazing import GlassOpening, uncover_glass
from birs_core.bim.model import (
    BoundsMethod,
    Building,
    Door,
    Passage,
    Space,
    SpaceStatus,
    Storey,
    VerticalConnection,
    Wall,
)
from birs_core.bim.openings import OpeningInput, body_holes, open_passages
from birs_core.bim.options import ExtractOptions
from birs_core.bim.passages import find_passages
from birs_core.bim.relations import Relations
from birs_core.bim.shapes import Mesh, Triangulation, triangulate
from birs_core.bim.site_pset import PSET_NAME, status_from_properties
from birs_core.bim.units import length_scale
from birs_core.bim.vertical import find_shafts, vertical_connection

WALL_CLASSES = ("IfcWall", "IfcColumn")  # subtypes (IfcWallStandardCase, ...) included
CURTAIN_WALL_PARTS = ("IfcPlate", "IfcMember")
VERTICAL_CLASSES = ("IfcStair", "IfcStairFlight", "IfcRamp", "IfcRampFlight", "IfcTransportElement")
STORED_AREA_NAMES = ("NetFloorArea", "GrossFloorArea")  # not Revit's "GSA BIM Area": measured to wall centres
MIN_SPACE_AREA = 0.05
CENTER_CLEARANCE = 0.3  # a space centre closer than this to a wall inside the room is moved [m]  # a space footprint smaller than this is no floor at all [m²]

Progress = Callable[[int, int], None]
Hosted = tuple[
    ifcopenshell.entity_instance, ifcopenshell.entity_instance, ifcopenshell.entity_instance | None
]
"""A host wall, one of its openings, and what fills it (None: nothing does)."""


def open_ifc(path: Path) -> ifcopenshell.file:
    """Open an IFC-SPF file, turning every way it can fail into one clear IfcImportError."""
    return spf.open_spf(path)


def read_building(
    path: Path | str, options: ExtractOptions | None = None, progress: Progress | None = None
) -> Building:
    """The building model of the IFC file at ``path``.

    ``progress(done, total)`` reports the geometry, the long part (seconds on large files).
    """
    path = Path(path)
    options = options or ExtractOptions()
    ifc = open_ifc(path)
    placements.check_placements(ifc, path)  # a placement cycle crashes ifcopenshell's geometry
    with malformed.ifcopenshell_failures(path):  # ifcopenshell's helpers failing on a malformed model
        return _Reader(ifc, path, options).read(progress)


class _Reader:
    """One extraction: the IFC file, its unit scale and what has been read so far."""

    def __init__(self, ifc: ifcopenshell.file, path: Path, options: ExtractOptions) -> None:
        self.ifc = ifc
        self.path = path
        self.options = options
        self.scale = length_scale(ifc)  # project length unit → m
        self.area_scale = _area_scale(ifc, self.scale)
        self.warnings: list[str] = []
        self.relations = Relations(ifc)  # types, materials, parts, property sets: read once
        self._storeys_of = storey_index(ifc, self.relations)
        self._glass_names: dict[str, bool] = {}
        self._placements_known: dict[int, npt.NDArray[np.float64]] = {}  # ``placement_matrix``'s, per read

    def materials(self, element: ifcopenshell.entity_instance) -> tuple[str, ...]:
        """Names of the element's materials, then its type's (``Relations.material_names``)."""
        return self.relations.material_names(element)

    def is_glass(self, material: str) -> bool:
        """``ExtractOptions.is_glass_material``, each material name matched once."""
        known = self._glass_names.get(material)
        if known is None:
            known = self._glass_names[material] = self.options.is_glass_material(material)
        return known

    def storey_id(self, element: ifcopenshell.entity_instance) -> str | None:
        """GlobalId of the storey the element is contained or aggregated in (``elements.storey_index``)."""
        return self._storeys_of.get(element.id())

    def warn(self, message: str) -> None:
        self.warnings.append(message)

    def read(self, progress: Progress | None) -> Building:
        ifc = self.ifc
        spaces_ifc = ifc.by_type("IfcSpace")
        if not spaces_ifc:
            raise IfcImportError(f"{self.path}: the model has no IfcSpace, so there are no rooms to navigate")
        walls_ifc = [w for c in WALL_CLASSES for w in ifc.by_type(c)]
        curtain_ifc = ifc.by_type("IfcCurtainWall")
        parts = {cw.GlobalId: self._parts(cw) for cw in curtain_ifc}
        doors_ifc = ifc.by_type("IfcDoor")
        openings = {d.GlobalId: self._opening_of(d) for d in doors_ifc}
        verticals_ifc = self._vertical_elements()
        parts.update({v.GlobalId: self._parts(v) for v in verticals_ifc})  # stairs made of flights
        to_mesh: list[ifcopenshell.entity_instance] = [*spaces_ifc, *walls_ifc, *curtain_ifc, *doors_ifc]
        to_mesh += [p for cw in curtain_ifc for p in parts[cw.GlobalId]]
        hosted = self._hosted_glass(walls_ifc, bool(curtain_ifc))
        to_mesh += [opening for _, opening, _ in hosted]
        # a door stands where the opening it fills is (doors.locate_door)
        to_mesh += [o for o in openings.values() if o is not None]
        unfilled = self._unfilled_openings(walls_ifc)  # archways: passages (bim.openings)
        to_mesh += [opening for _, opening in unfilled]
        glazing = self._free_glazing({p.id() for cw in curtain_ifc for p in parts[cw.GlobalId]})
        to_mesh += glazing
        now = _unique(to_mesh)
        # stairs, ramps and their railings are needed last: meshed on ifcopenshell's threads meanwhile
        meshed_now = {e.id() for e in now}
        later = [
            e
            for e in _unique([*verticals_ifc, *(p for v in verticals_ifc for p in parts[v.GlobalId])])
            if e.id() not in meshed_now
        ]
        storeys = self._storeys()
        with_rooms = {self.storey_id(space) for space in spaces_ifc}
        floors = [s.elevation for s in storeys if s.global_id in with_rooms]  # where a robot drives
        meshes = triangulate(ifc, now, self.options.threads, progress, floors)  # doors' openings too
        # an elevation extruded through the wall is triangulated: its plan in the band is no
        # profile's (Mesh.section; a storefront hole under a lintel)
        sideways = [e for e in _unique([*walls_ifc, *glazing]) if _swept_sideways(meshes.get(e.GlobalId))]
        meshes.update(
            triangulate(ifc, sideways, self.options.threads, storey_elevations=floors, sweeps=False)
        )
        bands = [(f + self.options.band_min, f + self.options.band_max) for f in floors]
        # One converter of the file at a time (docs/big-models.md, the segfault of issue 22):
        # the stairs go to ifcopenshell's threads only once no other meshing of it is to come.
        stairs = Triangulation(ifc, later, self.options.threads, None, floors, background=True)
        try:
            walls = self._walls(walls_ifc, curtain_ifc, parts, meshes, bands)
            walls += self._glazing_records(glazing, meshes, bands)
            spaces = self._spaces(spaces_ifc, meshes)
            if not spaces:
                raise IfcImportError(
                    f"{self.path}: none of the {len(spaces_ifc)} IfcSpace elements has usable geometry"
                )
            wall_ids, door_ids = self._boundaries()
            elevations: dict[str | None, float] = {s.global_id: s.elevation for s in storeys}
            wall_index = WallIndex(walls)  # one search tree of the walls for bounds and doors
            spaces = self._bound(spaces, wall_index, wall_ids, elevations)
            doors = self._doors(doors_ifc, openings, meshes, spaces, wall_index, door_ids)
            floors_of = _storey_floors(spaces)

            def walls_of(storey: str | None) -> BaseGeometry:  # only storeys with spaces side by side
                if storey not in floors_of:
                    return Polygon()
                return shapely.union_all([w.footprint for w in walls if blocks_at(w, floors_of[storey])])

            passages = find_passages(
                spaces, walls_of, self.options.passage_min_width, self.options.adjacency_tolerance
            )
            holes = self._body_holes(walls, meshes, bands)  # archways built into a wall's body
            passages += self._open_passages(unfilled, meshes, spaces, wall_index, doors, holes)
            meshes.update(stairs.meshes())
            verticals, notes = find_shafts(
                spaces, doors, storeys, self._verticals(verticals_ifc, parts, meshes, storeys, spaces)
            )
            self.warnings.extend(notes)
            # only now: bounding walls, doors and passages keep the whole host (glazing.py)
            walls, _ = uncover_glass(
                walls,
                self._glass_openings(hosted, meshes, walls, elevations),
                (self.options.band_min, self.options.band_max),
                self.options.glass_tolerance,
            )
            return Building(
                name=self._building_name(),
                schema=str(ifc.schema),
                source=str(self.path),
                storeys=storeys,
                spaces=spaces,
                walls=walls,
                doors=doors,
                passages=tuple(passages),
                verticals=verticals,
                site_status=self._site_status(spaces_ifc, {s.global_id for s in spaces}),
                warnings=(*self.warnings, *self.relations.warnings),
            )
        finally:
            stairs.close()  # no meshing thread outlives the read, nor the file it reads, when it fails

    # -- elements -----------------------------------------------------------------------

    def _building_name(self) -> str:
        for cls in ("IfcBuilding", "IfcProject"):
            for entity in self.ifc.by_type(cls):
                name = text(entity.LongName if cls == "IfcBuilding" else None) or text(entity.Name)
                if name:
                    return name
        return self.path.stem

    def _parts(self, element: ifcopenshell.entity_instance) -> Sequence[ifcopenshell.entity_instance]:
        """The element's parts in the order of the file: the decomposition is a set, whose order
        follows ifcopenshell's instance counter and so what the process read before; unsorted, a
        curtain wall's materials and footprint came out in an order that changed from run to run."""
        gid = element.get_argument(0)  # GlobalId by position (IfcRoot): a tenth of the time by name
        parts = (p for p in self.relations.decomposition(element) if p.get_argument(0) != gid)
        return sorted(parts, key=lambda p: p.id())

    def _opening_of(self, door: ifcopenshell.entity_instance) -> ifcopenshell.entity_instance | None:
        return self.relations.opening_filled(door)

    def _hosted_glass(
        self, walls_ifc: Sequence[ifcopenshell.entity_instance], curtains: bool
    ) -> list[Hosted]:
        """``(host, opening, filling)`` for every opening of a wall that may hold glass.

        Glazing: a curtain wall, a window or a glass plate; an opening that nothing fills may hold
        a curtain wall Revit forgot to relate (:meth:`_glass_openings` decides).
        """
        found: list[Hosted] = []
        for host in _unique(walls_ifc):
            if not self.relations.has_openings(host):
                continue
            for rel in getattr(host, "HasOpenings", None) or ():
                opening = rel.RelatedOpeningElement
                fillings = [f.RelatedBuildingElement for f in getattr(opening, "HasFillings", None) or ()]
                if not fillings and curtains:  # only a curtain wall can sit in it unrelated
                    found.append((host, opening, None))
                found.extend((host, opening, f) for f in fillings if self._holds_glass(f))
        return found

    def _unfilled_openings(
        self, walls_ifc: Sequence[ifcopenshell.entity_instance]
    ) -> list[tuple[ifcopenshell.entity_instance, ifcopenshell.entity_instance]]:
        """``(host, opening)`` for every IfcOpeningElement of a wall that nothing fills."""
        relations = self.relations
        return [
            (host, opening)
            for host in _unique(walls_ifc)
            if relations.has_openings(host)
            for opening in relations.openings(host)
            if relations.is_a(opening, "IfcOpeningElement") and not relations.fillings(opening)
        ]

    def _open_passages(
        self,
        unfilled: Sequence[tuple[ifcopenshell.entity_instance, ifcopenshell.entity_instance]],
        meshes: dict[str, Mesh],
        spaces: tuple[Space, ...],
        wall_index: WallIndex,
        doors: Sequence[Door],
        holes: Sequence[OpeningInput] = (),
    ) -> list[Passage]:
        """The passages through the unfilled openings and the ``holes`` of walls' bodies that are
        ways through their wall (``bim.openings``)."""
        inputs = list(holes)
        for host, opening in unfilled:
            gid = text(opening.GlobalId)
            mesh = None if gid is None else meshes.get(gid)
            host_gid = text(host.GlobalId)
            what = f"opening {gid} ({text(opening.Name) or gid})"
            self._warn_zero_directions(opening, what)
            if gid is not None and mesh is None and opening.Representation is not None:
                self.warn(f"{what}: its geometry fails; not cut on the map, no passage")
            if gid is None or host_gid is None or mesh is None or mesh.footprint.is_empty:
                continue  # no geometry: nothing to cut, and no way to say where
            kinds = (text(attribute(opening, "PredefinedType")), text(attribute(opening, "ObjectType")))
            inputs.append(
                OpeningInput(
                    global_id=gid,
                    name=text(opening.Name) or gid,
                    storey=self.storey_id(opening) or self.storey_id(host),
                    host=host_gid,
                    footprint=mesh.footprint,
                    z_range=mesh.z_range,
                    recess=any(k is not None and k.upper() == "RECESS" for k in kinds),
                )
            )
        if not inputs:
            return []
        found, notes = open_passages(
            inputs,
            SpaceIndex.build(spaces),
            wall_index.tree,
            wall_index.walls,
            doors,
            (self.options.band_min, self.options.band_max),
            self.options.passage_min_width,
            self.options.door_probe_distances,
        )
        self.warnings.extend(notes)
        return found

    def _body_holes(
        self, walls: Sequence[Wall], meshes: dict[str, Mesh], bands: Sequence[tuple[float, float]]
    ) -> list[OpeningInput]:
        """The holes in the robot's band of each opaque wall's body (``openings.body_holes``): a
        body whose section there (``Mesh.section``, its footprint where none can differ) is less
        than its plan (issue 22 item 7's walls)."""
        holes: list[OpeningInput] = []
        for wall in walls:
            mesh = meshes.get(wall.global_id)
            if wall.is_glass or mesh is None:
                continue  # glass is no hole; a curtain wall's plan is its parts', not its own mesh's
            holes += body_holes(wall, mesh.footprint, bands)
        return holes

    def _holds_glass(self, element: ifcopenshell.entity_instance) -> bool:
        """Curtain walls, windows and glass plates. Not doors: a glazed door's glass is its leaf,
        which the map frees as the door's opening whatever the host says."""
        if element.is_a("IfcCurtainWall") or element.is_a("IfcWindow"):
            return True
        if element.is_a("IfcPlate"):
            return any(self.is_glass(m) for m in self.materials(element))
        return False

    def _free_glazing(self, parts: set[int]) -> list[ifcopenshell.entity_instance]:
        """Windows and glass plates that fill no opening and are no curtain wall's ``parts`` (ids).

        A storefront set in a hole built into its wall's body (no IfcOpeningElement): the wall's
        section in the band leaves the hole (:meth:`Mesh.section`), and the glass standing in
        it must be mapped as glass, not left out as a hosted window would be without its opening.
        """
        found = []
        for element in (*self.ifc.by_type("IfcWindow"), *self.ifc.by_type("IfcPlate")):
            if element.id() in parts or getattr(element, "FillsVoids", None):
                continue
            if element.is_a("IfcPlate") and not any(self.is_glass(m) for m in self.materials(element)):
                continue
            found.append(element)
        return found

    def _glazing_records(
        self,
        glazing: Sequence[ifcopenshell.entity_instance],
        meshes: dict[str, Mesh],
        bands: Sequence[tuple[float, float]],
    ) -> tuple[Wall, ...]:
        """Glass records of the free glazing whose body reaches into a band (:meth:`_free_glazing`)."""
        records = []
        for element in glazing:
            mesh = meshes.get(element.GlobalId)
            if mesh is None:
                continue
            low, high = mesh.z_range
            if not any(a < high and b > low for a, b in bands):
                continue  # a clerestory, a skylight: never in the robot's way
            record = self._wall(element, [mesh], self.materials(element), True, bands)
            if not record.footprint.is_empty:
                records.append(record)
        return tuple(records)

    def _glass_openings(
        self,
        hosted: Sequence[Hosted],
        meshes: dict[str, Mesh],
        walls: Sequence[Wall],
        elevations: dict[str | None, float],
    ) -> list[GlassOpening]:
        """The openings that hold glass, in plan and height; an unfilled one when a curtain wall sits in it."""
        records = {w.global_id: w for w in walls}
        curtains = [w for w in walls if w.ifc_class == "IfcCurtainWall" and w.footprint.area > 0]
        found: list[GlassOpening] = []
        for host, opening, filling in hosted:
            mesh = meshes.get(opening.GlobalId)
            if mesh is None:
                continue
            footprint = mesh.footprint
            if footprint.is_empty:
                continue
            z_range = mesh.z_range
            host_storey = self.storey_id(host)
            floor = elevations.get(host_storey, z_range[0])
            window = None
            filled: Wall | None
            if filling is None:
                held = [
                    c for c in curtains if c.footprint.intersection(footprint).area >= 0.5 * c.footprint.area
                ]
                if not held:
                    continue
                filled = held[0]
            else:
                filled = records.get(str(filling.GlobalId))
            if filled is not None:  # a curtain wall: glass only where its parts are
                z_range = (max(z_range[0], filled.z_min), min(z_range[1], filled.z_max))
            elif filling is not None and filling.is_a("IfcWindow"):
                host_record = records.get(str(host.GlobalId))
                plan = (
                    footprint
                    if host_record is None
                    else as_areal(footprint.intersection(host_record.footprint))
                )
                window = Wall(
                    global_id=str(filling.GlobalId),
                    ifc_class=filling.is_a(),
                    name=text(filling.Name) or "",
                    storey=self.storey_id(filling) or host_storey,
                    materials=self.materials(filling),
                    is_glass=True,
                    footprint=plan,
                    z_min=z_range[0],
                    z_max=z_range[1],
                )
            found.append(GlassOpening(str(host.GlobalId), footprint, z_range, floor, window))
        return found

    def _vertical_elements(self) -> Sequence[ifcopenshell.entity_instance]:
        """Stairs and ramps as wholes (flights only when they stand alone), and transport elements."""
        chosen = []
        for cls in VERTICAL_CLASSES:
            for element in self.ifc.by_type(cls):
                parent = self.relations.aggregate(element)
                if cls.endswith("Flight") and parent is not None and parent.is_a() in {"IfcStair", "IfcRamp"}:
                    continue
                chosen.append(element)
        return chosen

    def _storeys(self) -> tuple[Storey, ...]:
        storeys = [
            Storey(
                global_id=str(s.GlobalId),
                name=text(s.Name) or text(s.LongName) or str(s.GlobalId),
                elevation=self._elevation(s) * self.scale,
            )
            for s in self.ifc.by_type("IfcBuildingStorey")
        ]
        return tuple(sorted(storeys, key=lambda s: (s.elevation, s.name)))

    def _elevation(self, storey: ifcopenshell.entity_instance) -> float:
        """``ifcopenshell.util.placement.get_storey_elevation`` (project units), its placements read once.

        The same numbers: ``placement_matrix`` composes ifcopenshell's products in its order, and
        keeps them for the doors placed on the storey (a storey's chain cost 0.4 ms a storey).
        """
        placement = storey.ObjectPlacement
        if placement is None or not placement.is_a("IfcLocalPlacement"):
            return float(ifc_placement.get_storey_elevation(storey))
        return float(placement_matrix(storey, 1.0, self._placements_known)[2, 3])

    def _walls(
        self,
        walls_ifc: Sequence[ifcopenshell.entity_instance],
        curtain_ifc: Sequence[ifcopenshell.entity_instance],
        parts: dict[str, Sequence[ifcopenshell.entity_instance]],
        meshes: dict[str, Mesh],
        bands: Sequence[tuple[float, float]],
    ) -> tuple[Wall, ...]:
        """The obstacles' records, each footprint its body's section in the robot's ``bands`` [m]."""
        walls: list[Wall] = []
        for element in _unique(walls_ifc):
            mesh = meshes.get(element.GlobalId)
            if mesh is None:
                if element.Representation is not None:
                    self.warn(
                        f"wall {element.GlobalId} ({text(element.Name) or element.is_a()}): geometry failed"
                    )
                continue
            materials = self.materials(element)
            glass = any(self.is_glass(m) for m in materials)
            walls.append(self._wall(element, [mesh], materials, glass, bands))
        for element in curtain_ifc:
            pieces = _meshes_of(element, parts, meshes)
            if not pieces:
                self.warn(
                    f"curtain wall {element.GlobalId} ({text(element.Name) or ''}): no geometry, not mapped"
                )
                continue
            materials = _merge_names(self.materials(p) for p in [element, *parts[element.GlobalId]])
            walls.append(self._wall(element, pieces, materials, True, bands))
        return tuple(walls)

    def _wall(
        self,
        element: ifcopenshell.entity_instance,
        meshes: list[Mesh],
        materials: tuple[str, ...],
        glass: bool,
        bands: Sequence[tuple[float, float]] = (),
    ) -> Wall:
        footprint, (z_min, z_max) = _plan_of(meshes, bands)
        return Wall(
            global_id=str(element.GlobalId),
            ifc_class=element.is_a(),
            name=text(element.Name) or "",
            storey=self.storey_id(element),
            materials=materials,
            is_glass=glass,
            footprint=footprint,
            z_min=z_min,
            z_max=z_max,
        )

    def _spaces(
        self, spaces_ifc: Sequence[ifcopenshell.entity_instance], meshes: dict[str, Mesh]
    ) -> tuple[Space, ...]:
        spaces: list[Space] = []
        for element in spaces_ifc:
            gid = str(element.GlobalId)
            name = text(element.Name) or ""
            long_name = text(element.LongName)
            label = long_name or name or gid
            mesh = meshes.get(gid)
            if mesh is None:
                self.warn(f"space {gid} ({label}): no usable geometry, left out of the maps")
                continue
            whole = mesh.footprint
            if whole.is_empty or whole.area < MIN_SPACE_AREA:
                self.warn(f"space {gid} ({label}): footprint has no area, left out of the maps")
                continue
            footprint = clean_polygon(largest_polygon(whole))
            if footprint.area < 0.95 * whole.area:
                self.warn(f"space {gid} ({label}): footprint in several pieces; kept the largest")
            stored = quantity(element, STORED_AREA_NAMES, self.relations)
            stored_m2 = None if stored is None else stored[1] * self.area_scale
            area = float(footprint.area)
            if stored_m2 is not None and abs(area - stored_m2) > self.options.area_tolerance * stored_m2:
                self.warn(
                    f"space {gid} ({label}): footprint area {area:.2f} m² differs from the stored "
                    f"{stored[0] if stored else ''} {stored_m2:.2f} m² by {100 * abs(area - stored_m2) / stored_m2:.0f} %"
                )
            spaces.append(
                Space(
                    global_id=gid,
                    name=name,
                    long_name=long_name,
                    display_name=label,
                    storey=self.storey_id(element),
                    footprint=footprint,
                    center=interior_point(footprint),
                    area_m2=area,
                    stored_area_m2=stored_m2,
                    floor_z=mesh.z_range[0],
                    walls=(),
                    bounds_method=BoundsMethod.NONE,
                    top_z=mesh.z_range[1],
                )
            )
        return tuple(spaces)

    def _boundaries(self) -> tuple[dict[str, frozenset[str]], dict[str, frozenset[str]]]:
        """Space → bounding wall ids, and door → space ids, from IfcRelSpaceBoundary.

        What an element bounds for (a door, the door in an opening, a wall, a curtain wall by
        its part) is decided once per element: a wall bounds several spaces, often in several
        boundary relations each.
        """
        walls: dict[str, set[str]] = defaultdict(set)
        doors: dict[str, set[str]] = defaultdict(set)
        spaces: dict[int, str | None] = {}  # space → its GlobalId, None when it is no IfcSpace
        bounds: dict[int, tuple[bool, tuple[str, ...]]] = {}  # element → (is a door, ids it stands for)
        boundaries = self.relations.read("IfcRelSpaceBoundary", "RelatingSpace", "RelatedBuildingElement")
        for space, (element,) in boundaries:
            if space.id() not in spaces:
                spaces[space.id()] = str(space.GlobalId) if self.relations.is_a(space, "IfcSpace") else None
            space_gid = spaces[space.id()]
            if space_gid is None:
                continue
            if element.id() not in bounds:
                bounds[element.id()] = self._bounds_for(element)
            is_door, ids = bounds[element.id()]
            for gid in ids:
                if is_door:
                    doors[gid].add(space_gid)
                else:
                    walls[space_gid].add(gid)
        return ({k: frozenset(v) for k, v in walls.items()}, {k: frozenset(v) for k, v in doors.items()})

    def _bounds_for(self, element: ifcopenshell.entity_instance) -> tuple[bool, tuple[str, ...]]:
        """Whether a boundary's element stands for doors, and the GlobalIds of the doors or walls it does."""
        is_a = self.relations.is_a
        if is_a(element, "IfcDoor"):
            return True, (str(element.GlobalId),)
        if is_a(element, "IfcOpeningElement"):
            fillings = [f.RelatedBuildingElement for f in getattr(element, "HasFillings", None) or ()]
            return True, tuple(str(f.GlobalId) for f in fillings if is_a(f, "IfcDoor"))
        if element.is_a() in CURTAIN_WALL_PARTS:
            parent = self.relations.aggregate(element)
            if parent is not None and is_a(parent, "IfcCurtainWall"):
                return False, (str(parent.GlobalId),)
            return False, ()
        if is_a(element, "IfcWall") or is_a(element, "IfcCurtainWall") or is_a(element, "IfcColumn"):
            return False, (str(element.GlobalId),)
        return False, ()

    def _bound(
        self,
        spaces: tuple[Space, ...],
        index: WallIndex,
        named: dict[str, frozenset[str]],
        elevations: dict[str | None, float],
    ) -> tuple[Space, ...]:
        """Bounding walls of every space, and centres moved off walls inside the footprint."""
        bounded = []
        for space in spaces:
            ids, method = bounding_walls(
                space, index, named, self.options.wall_search_distance, self.options.wall_min_overlap
            )
            floors = {space.floor_z, elevations.get(space.storey, space.floor_z)}
            center = clear_center(space, index, floors, CENTER_CLEARANCE)
            bounded.append(dataclasses.replace(space, walls=ids, bounds_method=method, center=center))
        return tuple(bounded)

    def _doors(
        self,
        doors_ifc: Sequence[ifcopenshell.entity_instance],
        openings: dict[str, ifcopenshell.entity_instance | None],
        meshes: dict[str, Mesh],
        spaces: tuple[Space, ...],
        wall_index: WallIndex,
        hints: dict[str, frozenset[str]],
    ) -> tuple[Door, ...]:
        index = SpaceIndex.build(spaces)
        tree, walls = wall_index.tree, wall_index.walls
        doors: list[Door] = []
        inputs: list[DoorInput] = []
        placements_known = self._placements_known
        for element in doors_ifc:
            gid = str(element.GlobalId)
            mesh = meshes.get(gid)
            opening = openings.get(gid)
            opening_mesh = meshes.get(opening.GlobalId) if opening is not None else None
            width = attribute(element, "OverallWidth")
            op, source = operation_type(element, self.relations)
            name = text(element.Name) or text(attribute(element, "Tag")) or gid
            self._warn_zero_directions(element, f"door {gid} ({name})")
            door_input = DoorInput(
                global_id=gid,
                name=name,
                storey=self.storey_id(element),
                matrix=placement_matrix(element, self.scale, placements_known),
                mesh_verts=None if mesh is None else mesh.verts,
                mesh_faces=None if mesh is None else mesh.faces,
                opening_verts=None if opening_mesh is None else opening_mesh.verts,
                overall_width=float(width) * self.scale if width else None,
                operation_type=op,
                operation_source=source,
                boundary_spaces=hints.get(gid, frozenset()),
                is_external=is_external(element, self.relations),
                part_of=self._aggregate_id(element),
                host=self._host_id(opening),
            )
            door, notes = build_door(door_input, index, tree, walls, self.options.door_probe_distances)
            self.warnings.extend(notes)
            doors.append(door)
            inputs.append(door_input)
        merged, notes = merge_duplicates(doors, inputs)
        self.warnings.extend(notes)
        return tuple(merged)

    def _warn_zero_directions(self, element: ifcopenshell.entity_instance, what: str) -> None:
        """Warn that ``element`` is placed with IFC's default direction for each of its zero-length ones.

        ``placement_matrix`` reads them so (``elements.axis2placement``); unsaid, the element would
        stand turned from where it was meant to without anyone knowing why.
        """
        for attribute_name, direction in zero_directions(element):
            default = ", ".join(f"{v:g}" for v in DEFAULT_DIRECTIONS[attribute_name])
            self.warn(
                f"{what}: the {attribute_name} of its placement, #{direction.id()} (IfcDirection), has "
                f"zero length; read as absent, IFC's default ({default})"
            )

    def _verticals(
        self,
        elements: Sequence[ifcopenshell.entity_instance],
        parts: dict[str, Sequence[ifcopenshell.entity_instance]],
        meshes: dict[str, Mesh],
        storeys: tuple[Storey, ...],
        spaces: tuple[Space, ...],
    ) -> tuple[VerticalConnection, ...]:
        found: list[VerticalConnection] = []
        for element in elements:
            pieces = _meshes_of(element, parts, meshes)
            if not pieces or not storeys:
                continue
            footprint, z_range = _plan_of(pieces)
            found.append(
                vertical_connection(
                    global_id=str(element.GlobalId),
                    ifc_class=element.is_a(),
                    name=text(element.Name) or element.is_a(),
                    predefined_type=text(attribute(element, "PredefinedType")),
                    footprint=footprint,
                    z_range=z_range,
                    storeys=storeys,
                    spaces=spaces,
                )
            )
        return tuple(found)

    def _host_id(self, opening: ifcopenshell.entity_instance | None) -> str | None:
        """GlobalId of the element ``opening`` voids, if any."""
        host = None if opening is None else self.relations.host_of(opening)
        return None if host is None else text(host.GlobalId)

    def _aggregate_id(self, element: ifcopenshell.entity_instance) -> str | None:
        """GlobalId of the element ``element`` is aggregated into (a curtain wall's door), if any."""
        whole = self.relations.whole(element)
        return None if whole is None or whole.is_a("IfcSpatialStructureElement") else str(whole.GlobalId)

    def _site_status(
        self, spaces_ifc: Sequence[ifcopenshell.entity_instance], kept: set[str]
    ) -> tuple[tuple[str, SpaceStatus], ...]:
        statuses = []
        for element in spaces_ifc:
            if element.GlobalId not in kept:
                continue
            props = property_set(element, PSET_NAME, self.relations)
            if props:
                statuses.append((str(element.GlobalId), status_from_properties(props)))
        return tuple(sorted(statuses))


def _swept_sideways(mesh: Mesh | None) -> bool:
    """Whether a body was read as a sweep that is not vertical prisms, and so has no triangles
    to take its section in a height band from (``Mesh.section``)."""
    return mesh is not None and not mesh.upright and len(mesh.faces) == 0


def _unique(elements: Iterable[ifcopenshell.entity_instance]) -> list[ifcopenshell.entity_instance]:
    seen: set[int] = set()
    out = []
    for element in elements:
        if element.id() not in seen:
            seen.add(element.id())
            out.append(element)
    return out


def _merge_names(groups: Iterable[tuple[str, ...]]) -> tuple[str, ...]:
    names: list[str] = []
    for group in groups:
        names.extend(n for n in group if n not in names)
    return tuple(names)


def _area_scale(ifc: ifcopenshell.file, length_scale: float) -> float:
    """Project area unit → m²; the square of the length unit when the file declares none.

    Exporters that omit the area unit still write areas in their length unit squared (the
    xbim sample writes mm² with a millimetre length unit), so that is the sensible fallback.
    """
    for assignment in ifc.by_type("IfcUnitAssignment"):
        for unit in assignment.Units or ():
            if getattr(unit, "UnitType", None) == "AREAUNIT":
                return float(ifc_unit.calculate_unit_scale(ifc, "AREAUNIT"))
    return length_scale**2


def _storey_floors(spaces: Sequence[Space]) -> dict[str | None, float]:
    """The floor height of each storey [m]: the lowest floor of its spaces."""
    floors: dict[str | None, float] = {}
    for space in spaces:
        floors[space.storey] = min(floors.get(space.storey, space.floor_z), space.floor_z)
    return floors


def _meshes_of(
    element: ifcopenshell.entity_instance,
    parts: dict[str, Sequence[ifcopenshell.entity_instance]],
    meshes: dict[str, Mesh],
) -> list[Mesh]:
    """The meshes of an element and its parts (a curtain wall's plates, a stair's flights)."""
    members = (element, *parts.get(element.get_argument(0), ()))  # GlobalId by position (IfcRoot)
    return [m for m in (meshes.get(e.get_argument(0)) for e in members) if m is not None]


def _plan_of(
    meshes: Sequence[Mesh], bands: Sequence[tuple[float, float]] = ()
) -> tuple[Polygon | MultiPolygon, tuple[float, float]]:
    """The united plan footprint [m] and the height range [m] of several meshes; with ``bands``
    ``(low, high)`` [m], the plan of their sections in those bands (``Mesh.section``)."""
    plans = [m.section(bands) if bands else m.footprint for m in meshes]
    # several: a curtain wall's parts, a stair's flights and railings; one body: normalised by GEOS
    footprint = union_of_polygons(plans) if len(meshes) > 1 else as_areal(shapely.union_all(plans))
    z = np.array([m.z_range for m in meshes])
    return footprint, (float(z[:, 0].min()), float(z[:, 1].max()))
