"""Small readers of IFC entities: storeys, names, materials, property sets, placements.

Everything that needs to know how exporters spell things lives here, so the extraction steps
can ask plain questions ("which storey?", "which materials?").
"""

from __future__ import annotations

from typing import Any

import ifcopenshell
import ifcopenshell.util.element as ifc_element
import ifcopenshell.util.placement as ifc_placement
import numpy as np
import numpy.typing as npt


def text(value: Any) -> str | None:
    """An IFC label as a stripped str, or None for $ and empty labels."""
    if value is None:
        return None
    stripped = str(value).strip()
    return stripped or None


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


def storey_index(ifc: ifcopenshell.file) -> dict[int, str]:
    """Element id → GlobalId of its storey, for every element contained or aggregated under one.

    The same answer as :func:`storey_id` for every element, from one pass over the containment
    and aggregation relations: asking each element's inverse attributes in turn costs 0.2 ms an
    element, 0.2 s on Office_A.
    """
    parent: dict[int, ifcopenshell.entity_instance] = {}
    for rel in ifc.by_type("IfcRelAggregates"):
        for child in rel.RelatedObjects or ():
            parent.setdefault(child.id(), rel.RelatingObject)
    for rel in ifc.by_type("IfcRelVoidsElement"):  # an opening belongs where its host wall does
        parent.setdefault(rel.RelatedOpeningElement.id(), rel.RelatingBuildingElement)
    for rel in ifc.by_type("IfcRelContainedInSpatialStructure"):
        for child in rel.RelatedElements or ():
            parent[child.id()] = rel.RelatingStructure  # containment first, as storey_of asks
    found: dict[int, str] = {}
    for start in list(parent):
        chain = [start]
        current = parent.get(start)
        for _ in range(16):  # as storey_of: short chains, bounded against cycles
            if current is None:
                break
            if current.is_a("IfcBuildingStorey"):
                for member in chain:
                    found[member] = str(current.GlobalId)
                break
            if current.id() in found:
                for member in chain:
                    found[member] = found[current.id()]
                break
            chain.append(current.id())
            current = parent.get(current.id())
    return found


def storey_id(element: ifcopenshell.entity_instance) -> str | None:
    """GlobalId of :func:`storey_of`, or None."""
    storey = storey_of(element)
    return None if storey is None else str(storey.GlobalId)


def material_names(
    element: ifcopenshell.entity_instance, known_types: dict[int, tuple[str, ...]] | None = None
) -> tuple[str, ...]:
    """Names of the element's materials, its layers and constituents, and its type's; unique, in order.

    ``known_types`` keeps each element type's names across calls: the walls of one type share them.
    """
    names = list(_names_of_materials(element))
    element_type = ifc_element.get_type(element)
    if element_type is not None:
        known = {} if known_types is None else known_types
        if element_type.id() not in known:
            known[element_type.id()] = _names_of_materials(element_type)
        typed = known[element_type.id()]
        names += [n for n in typed if n not in names]
    return tuple(names)


def _names_of_materials(source: ifcopenshell.entity_instance) -> tuple[str, ...]:
    names: list[str] = []
    for material in ifc_element.get_materials(source, should_inherit=True) or ():
        name = text(getattr(material, "Name", None))
        if name and name not in names:
            names.append(name)
    return tuple(names)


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
        matrix = np.dot(matrix, ifc_placement.get_axis2placement(link.RelativePlacement))
        known[link.id()] = matrix
    return matrix


def operation_type(element: ifcopenshell.entity_instance) -> tuple[str, str]:
    """A door's operation type and where it came from: ``("SINGLE_SWING_LEFT", "element")``.

    IFC4 puts it on the IfcDoor itself; IFC2X3 only on the IfcDoorStyle; both may carry it on the
    type. Returns ``("NOTDEFINED", "none")`` when nobody says.
    """
    own = text(getattr(element, "OperationType", None))
    if own and own not in {"NOTDEFINED", "USERDEFINED"}:
        return own, "element"
    element_type = ifc_element.get_type(element)
    if element_type is not None:
        typed = text(getattr(element_type, "OperationType", None))
        if typed and typed not in {"NOTDEFINED", "USERDEFINED"}:
            return typed, "type"
    user = text(getattr(element, "UserDefinedOperationType", None))
    return (own or user or "NOTDEFINED"), "none"


def quantity(element: ifcopenshell.entity_instance, names: tuple[str, ...]) -> tuple[str, float] | None:
    """The first of ``names`` found in the element's quantity sets, with its value."""
    qtos = ifc_element.get_psets(element, qtos_only=True)
    for name in names:
        for qto_name in ("Qto_SpaceBaseQuantities", "BaseQuantities", *sorted(qtos)):
            values = qtos.get(qto_name) or {}
            value = values.get(name)
            if isinstance(value, int | float) and value > 0:
                return name, float(value)
    return None


def property_set(element: ifcopenshell.entity_instance, name: str) -> dict[str, Any]:
    """One property set of the element (its own, over its type's), or an empty dict."""
    found = ifc_element.get_pset(element, name, psets_only=True)  # one set: 5x faster than get_psets
    return dict(found) if isinstance(found, dict) else {}
