"""Small readers of IFC entities: storeys, names, materials, property sets, placements.

Everything that needs to know how exporters spell things lives here, so the extraction steps
can ask plain questions ("which storey?", "which materials?").
"""

from __future__ import annotations

import math
from typing import Any

import ifcopenshell
import ifcopenshell.util.element as ifc_element
import ifcopenshell.util.placement as ifc_placement
import numpy as np
import numpy.typing as npt

from birs_core.bim.relations import Relations


def text(value: Any) -> str | None:
    """An IFC label as a stripped str, or None for $ and empty labels."""
    if value is None:
        return None
    stripped = str(value).strip()
    return stripped or None


_FORWARD, _INVERSE = 1, 2  # ifcopenshell's attribute categories (0: none, or a DERIVE of the schema)


def attribute(entity: ifcopenshell.entity_instance, name: str) -> Any:
    """``getattr(entity, name, None)`` for an attribute the schema states explicitly where it has it.

    An IFC2X3 door has no OperationType: ``getattr`` then searches the schema's rules for a
    derived attribute of that name, ~50 µs each time. ``name`` must be no DERIVE attribute of
    any IFC schema (Dim, P, U, ...), which this would miss.
    """
    category = entity.get_attribute_category(name)
    if category == _FORWARD:
        return entity.get_argument(entity.get_argument_index(name))
    if category == _INVERSE:
        return getattr(entity, name)
    return None


def storey_of(element: ifcopenshell.entity_instance) -> ifcopenshell.entity_instance | None:
    """The IfcBuildingStorey an element is contained in or aggregated under, if any."""
    current: ifcopenshell.entity_instance | None = element
    for _ in range(16):  # containment chains are short; the bound guards against cycles
        if current is None:
            return None
        parent = ifc_element.get_container(current) or ifc_element.get_aggregate(current)
        if parent is None:
            return None
        if parent.is_a("IfcBuildingStorey"):
            return parent
        current = parent
    return None


def storey_index(ifc: ifcopenshell.file, relations: Relations | None = None) -> dict[int, str]:
    """Element id → GlobalId of its storey, for every element contained or aggregated under one.

    The same answer as :func:`storey_id` for every element, from one pass over the containment
    and aggregation relations (:meth:`Relations.storey_index`): asking each element's inverse
    attributes in turn costs 0.2 ms an element, 0.2 s on Office_A.
    """
    return (relations or Relations(ifc)).storey_index()


def storey_id(element: ifcopenshell.entity_instance) -> str | None:
    """GlobalId of :func:`storey_of`, or None."""
    storey = storey_of(element)
    return None if storey is None else str(storey.GlobalId)


def placement_matrix(
    element: ifcopenshell.entity_instance,
    length_scale: float,
    known: dict[int, npt.NDArray[np.float64]] | None = None,
) -> npt.NDArray[np.float64]:
    """The element's world placement as a 4×4 matrix with its translation in metres.

    ``known`` keeps the world matrix of every placement met, in project units, across calls:
    doors share their storey's chain of placements, which ifcopenshell would compose again for
    each (a millisecond a door). The products are ifcopenshell's own, in the same order.
    """
    placement = getattr(element, "ObjectPlacement", None)
    if placement is None:
        return np.eye(4)
    matrix = np.array(_world(placement, {} if known is None else known), dtype=np.float64)
    matrix[:3, 3] *= length_scale
    return matrix


def _world(
    placement: ifcopenshell.entity_instance, known: dict[int, npt.NDArray[np.float64]]
) -> npt.NDArray[np.float64]:
    """``ifcopenshell.util.placement.get_local_placement``, remembering every placement's result."""
    chain = []  # the placement and its ancestors up to one already known (cycles are refused earlier)
    current: ifcopenshell.entity_instance | None = placement
    while current is not None and current.id() not in known:
        chain.append(current)
        current = current.PlacementRelTo
    matrix = np.eye(4) if current is None else known[current.id()]
    for link in reversed(chain):
        matrix = np.dot(matrix, axis2placement(link.RelativePlacement))
        known[link.id()] = matrix
    return matrix


def axis2placement(placement: ifcopenshell.entity_instance) -> npt.NDArray[np.float64]:
    """``ifcopenshell.util.placement.get_axis2placement``, bit for bit, for a 2D or 3D axis placement.

    The same floating-point operations in the same order (the norms as ``x.dot(x)``, the cross
    product's terms as ``np.cross`` computes them), without numpy's overhead on 3-vectors; a
    matrix of the same memory layout, so the products of a chain are the same too. An Axis or
    RefDirection of zero length, which ifcopenshell divides by (numpy's RuntimeWarning, then NaNs
    that lose the element), is read as absent: IFC's default (:data:`DEFAULT_DIRECTIONS`); the
    reader warns about it (:func:`zero_directions`). Anything else (a linear or 1D placement, a
    location that is no point, a malformed vector) is ifcopenshell's to read, and to fail on.
    """
    ifc_class = placement.is_a()
    # attributes by index (IfcPlacement.Location first, then Axis and RefDirection or RefDirection)
    if ifc_class == "IfcAxis2Placement3D":
        axis, ref = _given(placement.get_argument(1)), _given(placement.get_argument(2))
        z = axis.get_argument(0) if axis else DEFAULT_DIRECTIONS["Axis"]
        x = ref.get_argument(0) if ref else DEFAULT_DIRECTIONS["RefDirection"]
        origin = _point(placement.get_argument(0))
    elif ifc_class == "IfcAxis2Placement2D":
        ref = _given(placement.get_argument(1))
        z = DEFAULT_DIRECTIONS["Axis"]
        x = (*ref.get_argument(0), 0.0)[:3] if ref else DEFAULT_DIRECTIONS["RefDirection"]
        location = _point(placement.get_argument(0))
        origin = None if location is None else (*location, 0.0)
        if ref is not None and len(ref.get_argument(0)) != 2:
            origin = None
    else:
        origin = None
    if origin is None or len(origin) != 3 or len(x) != 3 or len(z) != 3:
        return ifc_placement.get_axis2placement(placement)
    try:
        x, z = _normalised(x), _normalised(z)
        y = _normalised((z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]))
    except ArithmeticError:  # a zero or non-finite vector: numpy's warnings and NaNs, as before
        return ifc_placement.get_axis2placement(placement)
    rows = np.array(((*x, 0.0), (*y, 0.0), (*z, 0.0), (*origin, 1.0)), dtype=np.float64)
    return rows.T


DEFAULT_DIRECTIONS = {"Axis": (0.0, 0.0, 1.0), "RefDirection": (1.0, 0.0, 0.0)}
"""What IFC's IfcAxis2Placement takes when an Axis or a RefDirection is absent."""


def zero_directions(element: ifcopenshell.entity_instance) -> list[tuple[str, ifcopenshell.entity_instance]]:
    """The Axis and RefDirection of the element's own placement that have zero length, by attribute name.

    :func:`axis2placement` reads them as absent, IFC's defaults; this names them, so that the
    reader can warn that the element stands where the default puts it rather than where it was
    meant to.
    """
    placement = getattr(element, "ObjectPlacement", None)
    if placement is None or not placement.is_a("IfcLocalPlacement"):
        return []
    axes = placement.RelativePlacement
    found = []
    for name in DEFAULT_DIRECTIONS:
        direction = getattr(axes, name, None)  # a 2D placement has no Axis
        if direction is not None and _given(direction) is None:
            found.append((name, direction))
    return found


def _given(direction: ifcopenshell.entity_instance | None) -> ifcopenshell.entity_instance | None:
    """``direction``, or None when it is absent or of zero length (IFC's default then holds).

    Zero length as :func:`_normalised` measures it: every square 0, so tiny ratios whose squares
    underflow count too. Python floats, not numpy: this runs for every placement of a read.
    """
    if direction is None:
        return None
    ratios = direction.get_argument(0)
    zero = isinstance(ratios, tuple) and bool(ratios) and all(isinstance(r, int | float) and r * r == 0.0 for r in ratios)
    return None if zero else direction


def _point(location: ifcopenshell.entity_instance | None) -> tuple[float, ...] | None:
    """The coordinates of an IfcCartesianPoint; None for any other location."""
    if location is None or location.is_a() != "IfcCartesianPoint":
        return None
    coordinates: tuple[float, ...] = location.get_argument(0)
    return coordinates


def _normalised(v: tuple[float, ...]) -> tuple[float, float, float]:
    """``v / np.linalg.norm(v)`` for a 3-vector, as Python floats; ArithmeticError unless finite and non-zero."""
    array = np.asarray(v, dtype=np.float64)
    n = math.sqrt(array.dot(array))
    if not (math.isfinite(n) and n > 0.0):
        raise ArithmeticError("no direction")
    return (v[0] / n, v[1] / n, v[2] / n)


def operation_type(element: ifcopenshell.entity_instance, relations: Relations) -> tuple[str, str]:
    """A door's operation type and where it came from: ``("SINGLE_SWING_LEFT", "element")``.

    IFC4 puts it on the IfcDoor itself; IFC2X3 only on the IfcDoorStyle; both may carry it on the
    type. Returns ``("NOTDEFINED", "none")`` when nobody says.
    """
    own = text(attribute(element, "OperationType"))
    if own and own not in {"NOTDEFINED", "USERDEFINED"}:
        return own, "element"
    element_type = relations.type_of(element)
    if element_type is not None:
        typed = text(attribute(element_type, "OperationType"))
        if typed and typed not in {"NOTDEFINED", "USERDEFINED"}:
            return typed, "type"
    user = text(attribute(element, "UserDefinedOperationType"))
    return (own or user or "NOTDEFINED"), "none"


def quantity(
    element: ifcopenshell.entity_instance, names: tuple[str, ...], relations: Relations
) -> tuple[str, float] | None:
    """The first of ``names`` found in the element's quantity sets, with its value."""
    qtos = relations.quantity_sets(element)
    for name in names:
        for qto_name in ("Qto_SpaceBaseQuantities", "BaseQuantities", *sorted(qtos)):
            values = qtos.get(qto_name) or {}
            value = values.get(name)
            if isinstance(value, int | float) and value > 0:
                return name, float(value)
    return None


def property_set(element: ifcopenshell.entity_instance, name: str, relations: Relations) -> dict[str, Any]:
    """One property set of the element (its own, over its type's), or an empty dict."""
    found = relations.pset(element, name, psets_only=True)
    return dict(found) if isinstance(found, dict) else {}


def is_external(door: ifcopenshell.entity_instance, relations: Relations) -> bool | None:
    """Pset_DoorCommon.IsExternal of the door (or its type), None when the file does not say."""
    value = relations.pset(door, "Pset_DoorCommon", "IsExternal")
    return value if isinstance(value, bool) else None
