"""Plan footprints and height ranges of bodies that are upright extrusions, read without meshing.

Almost every body BIRS reads from a real export is a plain extrusion: walls an
``IfcExtrudedAreaSolid`` of a rectangle or a polyline, spaces one of a polyline (with voids),
doors an ``IfcMappedItem`` of one to four extrusions, openings a rectangle in a vertical plane
extruded through the wall. When every item of a body is such a solid, upright in the world, the
body's plan footprint follows from its profile in world coordinates and its height range from
the profile's height and the depth: no triangles, no union of triangles (on Office_A, 0.3 ms of
ifcopenshell's iterator and 0.3 ms of GEOS per element before). :func:`sweep_bodies` returns
that for every element it is *sure* of and leaves the rest to the meshing
(``shapes.triangulate``). It accepts only:

* the one representation the iterator would use: exactly one ``Body`` in a ``Model`` context,
  and no other representation it could choose instead (``Facetation``, unnamed ones);
* a representation context, and every placement on the way, whose world coordinate system is
  the identity, a chain of ``IfcLocalPlacement`` and rigid transforms (no shear);
* a product whose Name is not ``*`` (ifcopenshell's geometry fails on it);
* items that are all ``IfcExtrudedAreaSolid`` (not tapered), directly or through an
  ``IfcMappedItem`` whose target is an ``IfcCartesianTransformationOperator3D`` with no axes
  (or the default ones) and a uniform scale, one level deep;
* or, as a body item, a chain of ``IfcBooleanClippingResult`` / ``IfcBooleanResult`` with
  operator ``DIFFERENCE`` whose innermost first operand is such an extrusion: read as that
  extrusion with ``Sweep.unclipped``, exactly what ifcopenshell meshes with
  ``disable-boolean-result`` (pass 2 of ``shapes.triangulate``), which then meshes exactly those
  that cross a storey floor (walls clipped by a roof, mullions, gables);
* a positive finite depth along a direction vertical in the world (within :data:`FLAT`) from a
  profile plane horizontal in the world (its points within :data:`FLAT` of one height), or
  along a horizontal direction from a vertical profile plane (openings, door frames and
  curtain wall panels: their footprint is the parallelogram the profile's plan segment sweeps);
* ``AREA`` profiles that are an ``IfcRectangleProfileDef`` (exactly; not rounded or hollow),
  or an ``IfcArbitraryClosedProfileDef`` / ``IfcArbitraryProfileDefWithVoids`` whose curves are
  ``IfcPolyline`` of 2D points, ``IfcIndexedPolyCurve`` of line segments over 2D points, or an
  ``IfcCompositeCurve`` (or ``IfcCompositeCurveOnSurface``) of ``IfcCompositeCurveSegment``
  whose parent curves are either (xbim House: SameSense honoured, consecutive segments joined
  within :data:`JOINT`);
* rings that make a valid polygon once snapped as ``geometry.mesh_footprint`` snaps.

Anything else (arcs, trimmed curves, unions and intersections, tilted or tapered solids,
another WCS) is left out and meshed as before: never guessed. The footprint is normalised exactly as
``mesh_footprint`` normalises its union (snapped to ``SNAP``, ``make_valid``, ``buffer(0)``,
``as_areal``), so downstream code sees the same kind of geometry; ``tests/bim/test_sweeps.py``
compares every accepted body of every shared model with ifcopenshell's mesh.

Speed: reading an attribute by name through ifcopenshell's Python API costs ~4 µs, with
``get_argument`` by position 0.2-1 µs, so attributes are read by position (``_AT_*``, checked
against the schemas by the tests); contexts, placements, axes, mapped representations and solids
are read once per read, and the polygons are built, checked and normalised in bulk (~0.1 ms a
body in all).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import ifcopenshell
import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry import MultiPolygon, Polygon

from birs_core.bim.geometry import SNAP, as_areal
from birs_core.bim.units import length_scale

__all__ = ["FLAT", "Sweep", "sweep_bodies"]

FLAT = 1e-7  # a profile whose points differ in height, or a depth leaning sideways, by more is refused [m]
JOINT = 1e-9  # composite curve segments whose ends are further apart are refused [m] (far below SNAP)
RIGID = 1e-9  # a transform whose axes are further than this from orthonormal (after scale) is refused

_AXES = ("IfcAxis2Placement3D", "IfcAxis2Placement2D")
_EYE = np.eye(4)
_EYE.flags.writeable = False

Float = npt.NDArray[np.float64]
Entity = ifcopenshell.entity_instance

# Attribute positions, the same in IFC2X3, IFC4 and IFC4X3 (tests/bim/test_sweeps.py checks them).
_AT_NAME, _AT_PRODUCT_PLACEMENT, _AT_PRODUCT_REPRESENTATION = 2, 5, 6
_AT_REPRESENTATIONS = 2  # IfcProductRepresentation.Representations
_AT_CONTEXT, _AT_IDENTIFIER, _AT_ITEMS = 0, 1, 3  # IfcShapeRepresentation
_AT_SOURCE, _AT_TARGET = 0, 1  # IfcMappedItem
_AT_ORIGIN, _AT_MAPPED = 0, 1  # IfcRepresentationMap
_AT_AXIS1, _AT_AXIS2, _AT_LOCAL_ORIGIN, _AT_SCALE, _AT_AXIS3 = 0, 1, 2, 3, 4  # ...TransformationOperator3D
_AT_AREA, _AT_POSITION, _AT_DIRECTION, _AT_DEPTH = 0, 1, 2, 3  # IfcExtrudedAreaSolid
_AT_PROFILE_TYPE, _AT_PROFILE_POSITION, _AT_XDIM, _AT_YDIM = 0, 2, 3, 4  # IfcRectangleProfileDef
_AT_OUTER, _AT_INNER = 2, 3  # IfcArbitraryClosedProfileDef, ...WithVoids
_AT_LOCATION, _AT_AXIS, _AT_REF_3D, _AT_REF_2D = 0, 1, 2, 1  # IfcAxis2Placement3D / 2D
_AT_VALUE = 0  # IfcCartesianPoint.Coordinates, IfcDirection.DirectionRatios, IfcPolyline.Points, ...
_AT_SEGMENTS = 1  # IfcIndexedPolyCurve
_AT_RELATIVE_TO, _AT_RELATIVE_PLACEMENT = 0, 1  # IfcLocalPlacement
_AT_OPERATOR, _AT_FIRST, _AT_SECOND = 0, 1, 2  # IfcBooleanResult (and ...ClippingResult)
_AT_CURVE_SEGMENTS = 0  # IfcCompositeCurve
_AT_SAME_SENSE, _AT_PARENT = 1, 2  # IfcCompositeCurveSegment

_BOOLEANS = ("IfcBooleanClippingResult", "IfcBooleanResult")
_COMPOSITES = ("IfcCompositeCurve", "IfcCompositeCurveOnSurface")  # IFC4: the same attributes, meshed alike

ATTRIBUTE_POSITIONS: dict[tuple[str, str], int] = {
    ("IfcProduct", "Name"): _AT_NAME,
    ("IfcProduct", "ObjectPlacement"): _AT_PRODUCT_PLACEMENT,
    ("IfcProduct", "Representation"): _AT_PRODUCT_REPRESENTATION,
    ("IfcProductRepresentation", "Representations"): _AT_REPRESENTATIONS,
    ("IfcShapeRepresentation", "ContextOfItems"): _AT_CONTEXT,
    ("IfcShapeRepresentation", "RepresentationIdentifier"): _AT_IDENTIFIER,
    ("IfcShapeRepresentation", "Items"): _AT_ITEMS,
    ("IfcMappedItem", "MappingSource"): _AT_SOURCE,
    ("IfcMappedItem", "MappingTarget"): _AT_TARGET,
    ("IfcRepresentationMap", "MappingOrigin"): _AT_ORIGIN,
    ("IfcRepresentationMap", "MappedRepresentation"): _AT_MAPPED,
    ("IfcCartesianTransformationOperator3D", "Axis1"): _AT_AXIS1,
    ("IfcCartesianTransformationOperator3D", "Axis2"): _AT_AXIS2,
    ("IfcCartesianTransformationOperator3D", "LocalOrigin"): _AT_LOCAL_ORIGIN,
    ("IfcCartesianTransformationOperator3D", "Scale"): _AT_SCALE,
    ("IfcCartesianTransformationOperator3D", "Axis3"): _AT_AXIS3,
    ("IfcExtrudedAreaSolid", "SweptArea"): _AT_AREA,
    ("IfcExtrudedAreaSolid", "Position"): _AT_POSITION,
    ("IfcExtrudedAreaSolid", "ExtrudedDirection"): _AT_DIRECTION,
    ("IfcExtrudedAreaSolid", "Depth"): _AT_DEPTH,
    ("IfcRectangleProfileDef", "ProfileType"): _AT_PROFILE_TYPE,
    ("IfcRectangleProfileDef", "Position"): _AT_PROFILE_POSITION,
    ("IfcRectangleProfileDef", "XDim"): _AT_XDIM,
    ("IfcRectangleProfileDef", "YDim"): _AT_YDIM,
    ("IfcArbitraryClosedProfileDef", "ProfileType"): _AT_PROFILE_TYPE,
    ("IfcArbitraryClosedProfileDef", "OuterCurve"): _AT_OUTER,
    ("IfcArbitraryProfileDefWithVoids", "InnerCurves"): _AT_INNER,
    ("IfcAxis2Placement3D", "Location"): _AT_LOCATION,
    ("IfcAxis2Placement3D", "Axis"): _AT_AXIS,
    ("IfcAxis2Placement3D", "RefDirection"): _AT_REF_3D,
    ("IfcAxis2Placement2D", "Location"): _AT_LOCATION,
    ("IfcAxis2Placement2D", "RefDirection"): _AT_REF_2D,
    ("IfcCartesianPoint", "Coordinates"): _AT_VALUE,
    ("IfcDirection", "DirectionRatios"): _AT_VALUE,
    ("IfcPolyline", "Points"): _AT_VALUE,
    ("IfcIndexedPolyCurve", "Points"): _AT_VALUE,
    ("IfcIndexedPolyCurve", "Segments"): _AT_SEGMENTS,
    ("IfcCartesianPointList2D", "CoordList"): _AT_VALUE,
    ("IfcLocalPlacement", "PlacementRelTo"): _AT_RELATIVE_TO,
    ("IfcLocalPlacement", "RelativePlacement"): _AT_RELATIVE_PLACEMENT,
    ("IfcBooleanResult", "Operator"): _AT_OPERATOR,
    ("IfcBooleanResult", "FirstOperand"): _AT_FIRST,
    ("IfcBooleanResult", "SecondOperand"): _AT_SECOND,
    ("IfcBooleanClippingResult", "Operator"): _AT_OPERATOR,
    ("IfcBooleanClippingResult", "FirstOperand"): _AT_FIRST,
    ("IfcBooleanClippingResult", "SecondOperand"): _AT_SECOND,
    ("IfcCompositeCurve", "Segments"): _AT_CURVE_SEGMENTS,
    ("IfcCompositeCurveOnSurface", "Segments"): _AT_CURVE_SEGMENTS,
    ("IfcCompositeCurveSegment", "SameSense"): _AT_SAME_SENSE,
    ("IfcCompositeCurveSegment", "ParentCurve"): _AT_PARENT,
}
"""Every position above by entity and attribute name, for the test against the schemas."""


@dataclass(frozen=True, slots=True)
class Sweep:
    """A body that is a union of vertical prisms, in the world frame [m].

    ``verts (V, 3)``: every profile vertex at the bottom and at the top of its prism (what a
    mesh of the body has, so its extents and height range are the mesh's); ``footprint``: the
    plan projection, normalised as ``geometry.mesh_footprint`` normalises a union of triangles;
    ``unclipped``: an item was a clipping whose first operand stands for it, as in ifcopenshell's
    mesh with ``disable-boolean-result`` (the footprint is right, the top may be too high);
    ``upright``: every prism is a vertical extrusion, so the footprint is also the body's section
    at every height it spans (a horizontal extrusion of an elevation, a wall whose storefront
    holes are in its profile, is not: ``shapes.Mesh.section``).
    """

    verts: Float
    footprint: Polygon | MultiPolygon
    unclipped: bool = False
    upright: bool = True


@dataclass(frozen=True, slots=True)
class _Solid:
    """One extrusion in its own frame (project units): rings in the profile plane, where it goes."""

    position: Float  # (4, 4) the solid's Position
    rings: Float  # (N, 2) every ring's points, each ring closed, the outer ring first
    counts: tuple[int, ...]  # points per ring
    extrusion: Float  # (3,) direction × depth in the solid's frame


@dataclass
class _Known:
    """What one read has already decided, by instance id (each is shared by many elements)."""

    joint: float = 0.0  # :data:`JOINT` in project units

    contexts: dict[int, bool] = field(default_factory=dict)
    placements: dict[int, Float | None] = field(default_factory=dict)  # world matrices, None: not taken
    solids: dict[int, _Solid | None] = field(default_factory=dict)
    axes: dict[int, Float | None] = field(default_factory=dict)
    maps: dict[int, list[tuple[Float, _Solid]] | None] = field(default_factory=dict)


def sweep_bodies(ifc: ifcopenshell.file, elements: list[Entity]) -> dict[str, Sweep]:
    """GlobalId → :class:`Sweep` for every element of ``elements`` whose body is sure to be one.

    An element absent from the result is not (or not surely) a union of vertical extrusions:
    mesh it.
    """
    scale = length_scale(ifc)  # project length unit → m
    known = _Known(joint=JOINT / scale)
    candidates: list[Entity] = []
    clipped: list[bool] = []  # per candidate
    unplaced: list[tuple[Float, Float, _Solid]] = []  # per prism: world, local, solid
    candidate_of: list[int] = []  # per prism: index into ``candidates``
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused as not finite (_place_all)
        for element in elements:
            read = _prisms(element, known)
            if read is not None:
                found, unclipped = read
                candidate_of.extend([len(candidates)] * len(found))
                unplaced.extend(found)
                candidates.append(element)
                clipped.append(unclipped)
        if not candidates:
            return {}
        placed = _place_all(unplaced, scale)
    upright = np.ones(len(candidates), dtype=np.bool_)
    upright[[candidate_of[i] for i, prism in enumerate(placed) if prism is None]] = False
    kept = [e for e, ok in zip(candidates, upright, strict=True) if ok]
    clipped = [c for c, ok in zip(clipped, upright, strict=True) if ok]
    if not kept:
        return {}
    renumber = np.cumsum(upright) - 1
    owners = [int(renumber[k]) for k, prism in zip(candidate_of, placed, strict=True) if upright[k]]
    prisms = [
        prism for k, prism in zip(candidate_of, placed, strict=True) if upright[k] and prism is not None
    ]
    owner = np.asarray(owners, dtype=np.int64)
    xy = np.concatenate([p[0] for p in prisms])
    sizes = np.array([len(p[0]) for p in prisms], dtype=np.int64)
    heights = np.array([(p[2], p[3]) for p in prisms], dtype=np.float64)
    sideways = np.zeros(len(kept), dtype=np.bool_)
    sideways[owner[np.array([not p[4] for p in prisms], dtype=np.bool_)]] = True
    footprints, valid = _footprints(xy, [p[1] for p in prisms], owner, len(kept))
    point_owner = np.repeat(owner, sizes)
    bottom = np.column_stack([xy, np.repeat(heights[:, 0], sizes)])
    top = np.column_stack([xy, np.repeat(heights[:, 1], sizes)])
    starts = np.searchsorted(point_owner, np.arange(len(kept)))
    ends = np.searchsorted(point_owner, np.arange(len(kept)), side="right")
    return {
        str(kept[k].get_argument(0)): Sweep(
            np.concatenate([bottom[starts[k] : ends[k]], top[starts[k] : ends[k]]]),
            footprints[k],
            clipped[k],
            not sideways[k],
        )
        for k in np.flatnonzero(valid)
    }


def _footprints(
    xy: Float, counts: list[tuple[int, ...]], owner: npt.NDArray[np.int64], count: int
) -> tuple[list[Polygon | MultiPolygon], npt.NDArray[np.bool_]]:
    """Each element's plan footprint, and whether all its rings made valid polygons, in bulk.

    ``xy (N, 2)`` [m]: every prism's rings in turn, ``counts[i]`` the points of prism ``i``'s
    rings, ``owner[i]`` its element (ascending). Snapped and normalised as ``mesh_footprint``.
    """
    coords = np.round(xy / SNAP) * SNAP
    ring_counts = np.array([c for ring in counts for c in ring], dtype=np.int64)
    ring_prism = np.repeat(np.arange(len(counts)), [len(ring) for ring in counts])
    rings = shapely.linearrings(coords, indices=np.repeat(np.arange(len(ring_counts)), ring_counts))
    polygons = shapely.polygons(rings, indices=ring_prism)
    valid = np.ones(count, dtype=np.bool_)
    valid[owner[~shapely.is_valid(polygons)]] = False
    firsts = np.searchsorted(owner, np.arange(count))
    lasts = np.searchsorted(owner, np.arange(count), side="right")
    merged = polygons[firsts].copy()
    for k in np.flatnonzero(valid & (lasts - firsts > 1)):  # doors: a union of a few prisms
        merged[k] = shapely.union_all(polygons[firsts[k] : lasts[k]])
    normal = shapely.buffer(shapely.make_valid(merged), 0.0)
    footprints = [as_areal(g) for g in normal]
    valid &= np.array([not g.is_empty for g in footprints], dtype=np.bool_)
    return footprints, valid


# world xy [m], ring point counts, z0, z1 [m], whether a vertical extrusion (else a sideways one)
Prism = tuple[Float, tuple[int, ...], float, float, bool]
Unplaced = list[tuple[Float, Float, _Solid]]  # per extrusion: the world matrix, the mapping, the solid


def _prisms(element: Entity, known: _Known) -> tuple[Unplaced, bool] | None:
    """The element's extrusions with their transforms and whether a clipping was skipped, or None.

    None when its body is not surely upright extrusions (or clippings of one).

    A value of an unexpected type (a hostile file the type check let through) is not surely
    anything either: the iterator decides.
    """
    try:
        return _read_prisms(element, known)
    except (TypeError, ValueError, IndexError, AttributeError, RuntimeError):
        return None


def _read_prisms(element: Entity, known: _Known) -> tuple[Unplaced, bool] | None:
    if element.get_argument(_AT_NAME) is None and not _explicit(element):
        return None  # ifcopenshell's geometry fails on a ``*`` Name (xbim House's openings)
    body = _body(element, known)
    world = None if body is None else _world(element.get_argument(_AT_PRODUCT_PLACEMENT), known)
    if body is None or world is None:
        return None
    found: Unplaced = []
    clipped = False
    for written in body:
        item = written
        if written.is_a() in _BOOLEANS:
            operand = _clipped_operand(written)
            if operand is None:
                return None
            item, clipped = operand, True
        pieces = _item(item, known)
        if pieces is None:
            return None
        found.extend((world, local, solid) for local, solid in pieces)
    return (found, clipped) if found else None


def _clipped_operand(item: Entity) -> Entity | None:
    """The extrusion a chain of DIFFERENCE booleans clips (their first operands'), or None.

    With ``disable-boolean-result`` ifcopenshell meshes a boolean result as its first operand,
    so the extrusion's footprint is the body's (clipping by a roof plane or a half-space leaves
    it unchanged on every shared model) and its top may be too high: ``shapes.triangulate``
    meshes exactly such a body that crosses a storey floor. A UNION or an INTERSECTION is not
    its first operand, so it is refused.
    """
    seen: set[int] = set()
    while item.is_a() in _BOOLEANS:
        if item.id() in seen or item.get_argument(_AT_OPERATOR) != "DIFFERENCE":
            return None
        if not isinstance(item.get_argument(_AT_SECOND), ifcopenshell.entity_instance):
            return None
        seen.add(item.id())
        item = item.get_argument(_AT_FIRST)
        if item is None:
            return None
    return item if item.is_a() == "IfcExtrudedAreaSolid" else None


def _body(element: Entity, known: _Known) -> tuple[Entity, ...] | None:
    """The items of the element's one Body representation, when the iterator can use no other."""
    shape = element.get_argument(_AT_PRODUCT_REPRESENTATION)
    if shape is None:
        return None
    bodies = []
    for representation in shape.get_argument(_AT_REPRESENTATIONS) or ():
        if representation.is_a() != "IfcShapeRepresentation":
            return None
        identifier = representation.get_argument(_AT_IDENTIFIER)
        if identifier == "Body":
            bodies.append(representation)
        elif identifier in (None, "", "Facetation", "Body-FallBack"):
            return None  # another candidate for the iterator
    if len(bodies) != 1 or not _model_context(bodies[0].get_argument(_AT_CONTEXT), known):
        return None
    items: tuple[Entity, ...] = bodies[0].get_argument(_AT_ITEMS) or ()
    return items


def _model_context(context: Entity | None, known: _Known) -> bool:
    """A 3D ``Model`` context (or a subcontext of one) whose world coordinate system is the identity."""
    if context is None:
        return False
    cid = context.id()
    if cid not in known.contexts:
        root = context
        if context.is_a("IfcGeometricRepresentationSubContext"):
            root = context.ParentContext
        known.contexts[cid] = (
            root is not None
            and root.is_a() == "IfcGeometricRepresentationContext"
            and root.ContextType == "Model"
            and _identity(root.WorldCoordinateSystem)
        )
    return known.contexts[cid]


def _identity(placement: Entity | None) -> bool:
    """Whether an IfcAxis2Placement3D is the identity (every omitted attribute defaults to it)."""
    if placement is None or placement.is_a() != "IfcAxis2Placement3D":
        return False
    matrix = _axis2placement(placement)
    return matrix is not None and bool(np.array_equal(matrix, np.eye(4)))


def _world(placement: Entity | None, known: _Known) -> Float | None:
    """The world matrix (project units) of a chain of IfcLocalPlacement, each link composed once per read.

    The products of ``ifcopenshell.util.placement.get_local_placement`` in the same order
    (parent @ link), with the links read as :func:`_axis2placement` reads them (ifcopenshell's
    ``get_axis2placement`` costs ~50 µs a link, more than the rest of a wall). None when a link
    is no IfcLocalPlacement of an IfcAxis2Placement (a grid placement): not taken.
    """
    if placement is None:
        return _EYE
    chain: list[tuple[Entity, int, bool]] = []  # link, its id, whether an IfcLocalPlacement
    current = placement
    ident = current.id()
    seen: set[int] = set()
    while ident not in known.placements:
        if ident in seen:
            return None  # a cycle (read_building refuses the file before; a bare triangulate may not)
        seen.add(ident)
        local_placement = current.is_a() == "IfcLocalPlacement"
        chain.append((current, ident, local_placement))
        if not local_placement:
            break
        current = current.get_argument(_AT_RELATIVE_TO)
        if current is None:
            break
        ident = current.id()
    matrix = _EYE if current is None else known.placements.get(ident)
    for link, link_id, local_placement in reversed(chain):
        local = None
        if matrix is not None and local_placement:
            axes = link.get_argument(_AT_RELATIVE_PLACEMENT)
            kind = None if axes is None else axes.is_a()
            local = None if kind not in _AXES else _axis2placement(axes, kind)
        matrix = None if matrix is None or local is None else matrix @ local
        known.placements[link_id] = matrix
    return matrix


def _item(item: Entity, known: _Known) -> list[tuple[Float, _Solid]] | None:
    """One representation item as extrusions with their transforms (project units), or None."""
    kind = item.is_a()
    if kind == "IfcExtrudedAreaSolid":
        solid = _solid(item, known)
        return None if solid is None else [(_EYE, solid)]
    if kind != "IfcMappedItem":
        return None
    target = _operator(item.get_argument(_AT_TARGET))
    if target is None:
        return None
    source = item.get_argument(_AT_SOURCE)
    sid = source.id()
    if sid not in known.maps:
        known.maps[sid] = _mapped(source, known)
    pieces = known.maps[sid]
    return None if pieces is None else [(target @ local, solid) for local, solid in pieces]


def _mapped(source: Entity, known: _Known) -> list[tuple[Float, _Solid]] | None:
    """The extrusions of an IfcRepresentationMap, each with the map's origin, or None."""
    origin = source.get_argument(_AT_ORIGIN)
    representation = source.get_argument(_AT_MAPPED)
    if origin is None or origin.is_a() != "IfcAxis2Placement3D" or representation is None:
        return None
    matrix = _axis2placement(origin, "IfcAxis2Placement3D")
    if matrix is None or not _model_context(representation.get_argument(_AT_CONTEXT), known):
        return None
    pieces = []
    for inner in representation.get_argument(_AT_ITEMS) or ():
        if inner.is_a() != "IfcExtrudedAreaSolid":  # a mapped item inside a mapped item: not taken
            return None
        solid = _solid(inner, known)
        if solid is None:
            return None
        pieces.append((matrix, solid))
    return pieces or None


def _operator(target: Entity | None) -> Float | None:
    """An IfcCartesianTransformationOperator3D with default axes and a uniform scale as a matrix."""
    if target is None or target.is_a() != "IfcCartesianTransformationOperator3D":
        return None
    axes = [target.get_argument(at) for at in (_AT_AXIS1, _AT_AXIS2, _AT_AXIS3)]
    for axis, default in zip(axes, ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)), strict=True):
        if axis is not None and _unit(axis.get_argument(_AT_VALUE), 3) != default:
            return None
    origin = _point(target.get_argument(_AT_LOCAL_ORIGIN), 3)
    factor = target.get_argument(_AT_SCALE)
    defaults = factor is None or any(axis is None for axis in axes)
    if defaults and not _explicit(target):
        return None
    factor = 1.0 if factor is None else float(factor)
    if origin is None or not (math.isfinite(factor) and factor > 0.0):
        return None
    matrix = np.diag([factor, factor, factor, 1.0])
    matrix[:3, 3] = origin
    return matrix


def _solid(item: Entity, known: _Known) -> _Solid | None:
    """An IfcExtrudedAreaSolid in its own frame, read once per read."""
    iid = item.id()
    if iid not in known.solids:
        known.solids[iid] = _read_solid(item, known)
    return known.solids[iid]


def _read_solid(item: Entity, known: _Known) -> _Solid | None:
    depth = item.get_argument(_AT_DEPTH)
    if depth is None or not (math.isfinite(depth) and depth > 0.0):
        return None
    matrix = _position(item, _AT_POSITION, "IfcAxis2Placement3D", known)
    direction = item.get_argument(_AT_DIRECTION)
    ratios = None if direction is None else direction.get_argument(_AT_VALUE)
    if matrix is None or ratios is None or len(ratios) != 3:
        return None
    unit = _unit(ratios, 3)
    profile = None if unit is None else _profile(item.get_argument(_AT_AREA), known)
    if unit is None or profile is None:
        return None
    rings, counts = profile
    length = float(depth)
    return _Solid(matrix, rings, counts, np.array((unit[0] * length, unit[1] * length, unit[2] * length)))


def _profile(profile: Entity | None, known: _Known) -> tuple[Float, tuple[int, ...]] | None:
    """A profile's closed rings in its plane, the outer one first, and their point counts."""
    if profile is None or profile.get_argument(_AT_PROFILE_TYPE) != "AREA":
        return None
    kind = profile.is_a()
    if kind == "IfcRectangleProfileDef":
        return _rectangle(profile, known)
    if kind not in ("IfcArbitraryClosedProfileDef", "IfcArbitraryProfileDefWithVoids"):
        return None
    curves = [profile.get_argument(_AT_OUTER)]
    if kind == "IfcArbitraryProfileDefWithVoids":
        inner = profile.get_argument(_AT_INNER)
        if inner is None:
            return None
        curves += list(inner)
    rings = []
    for curve in curves:
        ring = _curve(curve, known.joint)
        if ring is None:
            return None
        if ring[0].tolist() != ring[-1].tolist():  # finite points (_lines): a plain comparison
            ring = np.vstack([ring, ring[:1]])
        if len(ring) < 4:
            return None
        rings.append(ring)
    return (rings[0] if len(rings) == 1 else np.concatenate(rings)), tuple(len(r) for r in rings)


def _rectangle(profile: Entity, known: _Known) -> tuple[Float, tuple[int, ...]] | None:
    x, y = profile.get_argument(_AT_XDIM), profile.get_argument(_AT_YDIM)
    if x is None or y is None or not (math.isfinite(x) and math.isfinite(y) and x > 0.0 and y > 0.0):
        return None
    matrix = _position(profile, _AT_PROFILE_POSITION, "IfcAxis2Placement2D", known)
    if matrix is None:
        return None
    hx, hy = 0.5 * float(x), 0.5 * float(y)
    (c, m, tx), (s, n, ty) = matrix[0, [0, 1, 3]], matrix[1, [0, 1, 3]]  # x axis (c, s), y axis (m, n)
    corners = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy)]
    return np.array([(tx + c * u + m * v, ty + s * u + n * v) for u, v in corners]), (5,)


def _curve(curve: Entity | None, joint: float) -> Float | None:
    """The points of an IfcPolyline, a line-segment IfcIndexedPolyCurve or a composite of them, in 2D.

    None for any other curve (arcs, trimmed curves, B-splines) or a hostile value.
    """
    if curve is None:
        return None
    kind = curve.is_a()
    if kind in _COMPOSITES:
        return _composite(curve, joint)
    return _lines(curve, kind)


def _composite(curve: Entity, joint: float) -> Float | None:
    """An IfcCompositeCurve(OnSurface) whose every segment is a polyline: the points end to start.

    A segment with SameSense false runs backwards (its points reversed); each segment must start
    within ``joint`` (project units) of where the one before ends, and that repeated point is
    dropped (xbim House's joints are 1e-11 mm apart; the footprint snaps to 1e-6 m), else it is
    refused.
    """
    parts: list[Float] = []
    for segment in curve.get_argument(_AT_CURVE_SEGMENTS) or ():
        if segment.is_a() != "IfcCompositeCurveSegment":  # a reparametrised segment: not taken
            return None
        sense = segment.get_argument(_AT_SAME_SENSE)
        parent = segment.get_argument(_AT_PARENT)
        points = None if parent is None else _lines(parent, parent.is_a())
        if points is None or not isinstance(sense, bool) or len(points) < 2:
            return None
        if not sense:
            points = points[::-1]
        if parts:
            if float(np.abs(parts[-1][-1] - points[0]).max()) > joint:
                return None  # a gap between segments
            points = points[1:]
        parts.append(points)
    return np.concatenate(parts) if parts else None


def _lines(curve: Entity, kind: str) -> Float | None:
    """The points of an IfcPolyline or a line-segment IfcIndexedPolyCurve (``kind``) in 2D, or None."""
    if kind == "IfcPolyline":
        coordinates = [p.get_argument(_AT_VALUE) for p in curve.get_argument(_AT_VALUE) or ()]
        # points of unequal dimensions raise ValueError here: not taken, as any hostile value
        points = np.array(coordinates, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 2:
            return None
        return points if math.isfinite(sum(map(sum, coordinates))) else None  # finite terms, as below
    elif kind == "IfcIndexedPolyCurve":
        listed = curve.get_argument(_AT_VALUE)
        if listed is None or listed.is_a() != "IfcCartesianPointList2D":
            return None
        table = np.asarray(listed.get_argument(_AT_VALUE), dtype=np.float64)
        if table.ndim != 2 or table.shape[1] != 2:
            return None
        order = _line_indices(curve.get_argument(_AT_SEGMENTS), len(table))
        if order is None:
            return None
        points = table[order]
    else:
        return None
    return points if math.isfinite(points.sum()) else None  # finite terms (a sum past 1e308 is refused too)


def _line_indices(segments: Any, count: int) -> npt.NDArray[np.int64] | None:
    """Zero-based point order of an indexed poly curve's segments; None for arcs or bad indices."""
    if segments is None:
        return np.arange(count)
    order: list[int] = []
    for segment in segments:
        if not isinstance(segment, ifcopenshell.entity_instance) or segment.is_a() != "IfcLineIndex":
            return None
        indices = [int(i) - 1 for i in segment.wrappedValue]
        if order and indices and order[-1] == indices[0]:
            indices = indices[1:]  # consecutive segments share their end point
        order.extend(indices)
    found = np.asarray(order, dtype=np.int64)
    if len(found) == 0 or found.min() < 0 or found.max() >= count:
        return None
    return found


def _explicit(entity: Entity) -> bool:
    """Whether no attribute of ``entity`` is ``*`` (derived), which the Python API reads as None.

    Asked only where None would be read as a default, or (a product's Name) where ifcopenshell's
    geometry fails on a ``*``: xbim House's openings have ``*`` Names and are not built (a ``*``
    ProfileName or Description is harmless). ~1-10 µs: the instance is written out. A ``*``
    inside a string refuses too.
    """
    written = entity.to_string()
    return written is not None and "*" not in written


def _position(owner: Entity, at: int, kind: str, known: _Known) -> Float | None:
    """``owner``'s Position (attribute ``at``, of class ``kind``) as a matrix, or None when not read.

    Optional in IFC4: omitted, it is the identity, unless the attribute is written ``*`` (which the
    Python API reads as None too).
    """
    position = owner.get_argument(at)
    if position is None:
        return _EYE if _explicit(owner) else None
    return _axes(position, kind, known) if position.is_a() == kind else None


def _axes(placement: Entity, kind: str, known: _Known) -> Float | None:
    """:func:`_axis2placement`, each placement read once per read (exporters share them)."""
    pid = placement.id()
    if pid not in known.axes:
        known.axes[pid] = _axis2placement(placement, kind)
    return known.axes[pid]


def _axis2placement(placement: Entity, kind: str | None = None) -> Float | None:
    """An IfcAxis2Placement3D or 2D as a rigid 4×4 matrix (project units), or None when degenerate.

    ``kind``: the placement's type, when the caller has it. The X axis is the RefDirection made
    orthogonal to the Z axis, as the IFC schema defines it.
    """
    if kind is None:
        kind = placement.is_a()
    if kind == "IfcAxis2Placement3D":
        location = _point(placement.get_argument(_AT_LOCATION), 3)
        axis, ref = placement.get_argument(_AT_AXIS), placement.get_argument(_AT_REF_3D)
        z = (0.0, 0.0, 1.0) if axis is None else _unit(axis.get_argument(_AT_VALUE), 3)
        x = (1.0, 0.0, 0.0) if ref is None else _unit(ref.get_argument(_AT_VALUE), 3)
    elif kind == "IfcAxis2Placement2D":
        location = _point(placement.get_argument(_AT_LOCATION), 2)
        axis, ref = None, placement.get_argument(_AT_REF_2D)
        z = (0.0, 0.0, 1.0)
        x = (1.0, 0.0, 0.0) if ref is None else _unit(ref.get_argument(_AT_VALUE), 2)
    else:
        return None
    if location is None or z is None or x is None:
        return None
    if (ref is None or (axis is None and kind == "IfcAxis2Placement3D")) and not _explicit(placement):
        return None
    if z != (0.0, 0.0, 1.0) or x != (1.0, 0.0, 0.0):
        d = x[0] * z[0] + x[1] * z[1] + x[2] * z[2]
        x = _unit((x[0] - d * z[0], x[1] - d * z[1], x[2] - d * z[2]), 3)  # orthogonal to Axis
        if x is None or d * d > 1.0 - 1e-18:
            return None  # RefDirection along Axis
    y = (z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0])
    return np.array(  # from a flat tuple: a third faster than from nested lists
        (
            *(x[0], y[0], z[0], location[0]),
            *(x[1], y[1], z[1], location[1]),
            *(x[2], y[2], z[2], location[2]),
            *(0.0, 0.0, 0.0, 1.0),
        )
    ).reshape(4, 4)


def _point(point: Entity | None, dim: int) -> tuple[float, float, float] | None:
    """An IfcCartesianPoint of ``dim`` coordinates as three floats (2D: z = 0)."""
    if point is None or point.is_a() != "IfcCartesianPoint":
        return None
    c = point.get_argument(_AT_VALUE)
    if len(c) != dim or not math.isfinite(sum(c)):  # a sum is finite only when every term is
        return None
    return (float(c[0]), float(c[1]), float(c[2]) if dim == 3 else 0.0)


def _unit(ratios: tuple[float, ...], dim: int) -> tuple[float, float, float] | None:
    """Direction ratios of ``dim`` components normalised to three floats, or None when degenerate.

    Ratios of length exactly 1 (most: the axes) are returned as they are, as dividing by
    ``sqrt(1.0)`` would return them.
    """
    if len(ratios) != dim:
        return None
    a, b = float(ratios[0]), float(ratios[1])
    c = float(ratios[2]) if dim == 3 else 0.0
    square = a * a + b * b + c * c
    if square == 1.0:
        return (a, b, c)
    norm = math.sqrt(square)
    if not (math.isfinite(norm) and norm > 0.0):
        return None
    return (a / norm, b / norm, c / norm)


def _place_all(unplaced: Unplaced, scale: float) -> list[Prism | None]:
    """:func:`_place` for every extrusion of every candidate at once; None where one is not upright.

    The vertical extrusions (walls, spaces, most of a door) are placed in bulk: their matrices
    composed, checked rigid, their rings carried into the world and their heights checked
    together, in numpy, rather than a dozen small numpy calls each (Office_A: 1 049 extrusions,
    ~40 µs each before). Any other (a horizontal extrusion, a shear, not finite) goes to
    :func:`_place`, which decides as before.
    """
    count = len(unplaced)
    worlds = np.stack([w for w, _, _ in unplaced])
    locals_ = np.stack([m for _, m, _ in unplaced])
    solids = [solid for _, _, solid in unplaced]
    matrices = worlds @ locals_ @ np.stack([solid.position for solid in solids])
    linear = matrices[:, :3, :3]
    gram = np.swapaxes(linear, 1, 2) @ linear
    size = gram[:, 0, 0]
    rigid = (size > 0.0) & (
        np.abs(gram - size[:, None, None] * _EYE[:3, :3]).max(axis=(1, 2)) <= RIGID * size
    )
    rise = (linear @ np.stack([solid.extrusion for solid in solids])[:, :, None])[:, :, 0]
    sizes = np.array([len(solid.rings) for solid in solids], dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    rings = np.concatenate([solid.rings for solid in solids])
    of = np.repeat(np.arange(count), sizes)
    lin = linear[of]
    points = (
        lin[:, :, 0] * rings[:, :1] + lin[:, :, 1] * rings[:, 1:] + matrices[of, :3, 3]
    )  # (N, 3) project units
    total = np.add.reduceat(points.sum(axis=1), starts) + rise.sum(axis=1)
    flat = FLAT / scale
    heights = points[:, 2]
    level = np.maximum.reduceat(heights, starts) - np.minimum.reduceat(heights, starts) <= flat
    vertical = (
        rigid
        & np.isfinite(total)
        & (np.hypot(rise[:, 0], rise[:, 1]) <= flat)
        & level
        & (np.abs(rise[:, 2]) > flat)
    )
    xy = points[:, :2] * scale
    z0 = heights[starts] * scale
    z1 = z0 + rise[:, 2] * scale
    low, high = np.minimum(z0, z1), np.maximum(z0, z1)
    # horizontal extrusions of a profile in a vertical plane: the parallelogram its plan segment sweeps
    normal = linear[:, :2, 2]
    length = np.hypot(normal[:, 0], normal[:, 1])
    sideways = rigid & np.isfinite(total) & ~vertical & (np.abs(rise[:, 2]) <= flat) & (length > 0.0)
    normal = normal / np.where(length > 0.0, length, 1.0)[:, None]
    across = points[:, 0] * normal[of, 0] + points[:, 1] * normal[of, 1]
    upright = np.maximum.reduceat(across, starts) - np.minimum.reduceat(across, starts) <= flat
    along = points[:, 0] * -normal[of, 1] + points[:, 1] * normal[of, 0]
    first_low = _first(along == np.minimum.reduceat(along, starts)[of], starts)
    first_high = _first(along == np.maximum.reduceat(along, starts)[of], starts)
    z_low = np.minimum.reduceat(heights, starts) * scale
    z_high = np.maximum.reduceat(heights, starts) * scale
    placed: list[Prism | None] = []
    for i, solid in enumerate(solids):
        if vertical[i]:
            placed.append(
                (xy[starts[i] : starts[i] + sizes[i]], solid.counts, float(low[i]), float(high[i]), True)
            )
        elif sideways[i] and upright[i]:
            a, b = points[first_low[i], :2], points[first_high[i], :2]
            ring = np.array([a, b, b + rise[i, :2], a + rise[i, :2], a]) * scale
            placed.append((ring, (5,), float(z_low[i]), float(z_high[i]), False))
        else:
            placed.append(None)
    return placed


def _first(hits: npt.NDArray[np.bool_], starts: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """The first index of ``hits`` at or after each start: an argmin by segment.

    A segment without a hit (a NaN: refused anyway) gets some index, never one out of range.
    """
    where = np.append(np.flatnonzero(hits), len(hits) - 1)
    return where[np.minimum(np.searchsorted(where, starts), len(where) - 1)]
