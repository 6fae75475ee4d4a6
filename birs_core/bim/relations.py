"""The relations BIRS follows, read once per file: types, materials, parts, wholes, property sets.

``ifcopenshell.util.element`` answers one element at a time through inverse attributes and
Python-level attribute lookups (``get_type`` of an IFC2X3 element asks ``is_a`` of each of its
~10 IsDefinedBy relations; ``get_decomposition`` asks six inverses of every part, four of them
attributes the part does not have, each a failed search of the schema's derived attributes): a
quarter of a cold read of Office_A went there. :class:`Relations` reads each kind of relation
once per file by attribute index and answers from dictionaries.

Every answer is the helper's own, which ``tests/bim/test_relations.py`` checks on every element
of every shared model. Where the helper's answer depends on the order of an inverse attribute
(an element in two relations of one kind, whose order ifcopenshell does not tie to the file),
the helper is asked instead.
"""

from __future__ import annotations

import copy
from collections import defaultdict
from collections.abc import Sequence
from typing import Any

import ifcopenshell
import ifcopenshell.ifcopenshell_wrapper as ifc_wrapper
import ifcopenshell.util.element as ifc_element

__all__ = ["Relations"]

Entity = ifcopenshell.entity_instance

_PROPERTY_HOLDERS = ("IfcTypeObject", "IfcMaterialDefinition", "IfcProfileDef", "IfcMaterial")
"""Classes whose property sets ``get_pset`` reads otherwise than through IsDefinedBy."""


class Relations:
    """One pass over a file's relations; questions about its elements answered from it."""

    def __init__(self, ifc: ifcopenshell.file) -> None:
        self.ifc = ifc
        self.is_ifc2x3 = ifc.schema == "IFC2X3"
        self._schema = ifc_wrapper.schema_by_name(ifc.schema_identifier)
        self._supertypes: dict[str, frozenset[str]] = {}
        # relating id -> the related tuples of its relations of one kind (get_decomposition's order)
        self.aggregates = self.read("IfcRelAggregates", "RelatingObject", "RelatedObjects")
        nests = self.read("IfcRelNests", "RelatingObject", "RelatedObjects")
        self.contained = self.read(
            "IfcRelContainedInSpatialStructure", "RelatingStructure", "RelatedElements"
        )
        self.voids = self.read("IfcRelVoidsElement", "RelatingBuildingElement", "RelatedOpeningElement")
        self.fills = self.read("IfcRelFillsElement", "RelatingOpeningElement", "RelatedBuildingElement")
        adheres = (
            self.read("IfcRelAdheresToElement", "RelatingElement", "RelatedSurfaceFeatures")
            if self._declares("IfcRelAdheresToElement")
            else []
        )
        decomposing = [(r, c, True) for r, c in self.aggregates]
        if self.is_ifc2x3:  # IFC2X3's IsDecomposedBy holds its nests too; it has no IsNestedBy
            decomposing += [(r, c, False) for r, c in nests]
            nests = []
        self._children = {
            "contains": _by_relating(self.contained),
            "decomposed": _by_relating([(r, c) for r, c, _ in decomposing]),
            "openings": _by_relating(self.voids),
            "fillings": _by_relating(self.fills),
            "nested": _by_relating(nests),
            "features": _by_relating(adheres),
        }
        self._wholes: dict[int, list[tuple[Entity, bool]]] = defaultdict(list)  # Decomposes
        for whole, parts, aggregates in decomposing:
            for part in parts:
                self._wholes[part.id()].append((whole, aggregates))
        self._filled: dict[int, list[Entity]] = defaultdict(list)  # FillsVoids
        for opening, fillings in self.fills:
            for filling in fillings:
                self._filled[filling.id()].append(opening)
        self._hosts: dict[int, list[Entity]] = defaultdict(list)  # VoidsElements
        for host, voids in self.voids:
            for opening in voids:
                self._hosts[opening.id()].append(host)
        self._types = _by_related(self.read("IfcRelDefinesByType", "RelatingType", "RelatedObjects"))
        self._materials = _by_related(
            self.read("IfcRelAssociatesMaterial", "RelatingMaterial", "RelatedObjects")
        )
        self._definitions: dict[int, list[Entity]] = {}
        self._type_psets: dict[tuple[int, str, str | None], Any] = {}
        self._relating_definition = self._entity("IfcRelDefinesByProperties").attribute_index(
            "RelatingPropertyDefinition"
        )
        self._name = self._entity("IfcRoot").attribute_index("Name")  # of every property set definition
        self._material_names: dict[int, tuple[str, ...]] = {}
        self.warnings: list[str] = []
        """What was skipped while answering, one line naming the entity each (the reader's warnings)."""
        self._skipped: set[int] = set()

    # -- classes ------------------------------------------------------------------------

    def is_a(self, entity: Entity, ifc_class: str) -> bool:
        """``entity.is_a(ifc_class)``, the class's supertypes looked up once per read."""
        name = _class_of(entity)
        known = self._supertypes.get(name)
        if known is None:
            chain = [name]  # a defined type's instance (no entity) is only itself
            declaration = self._schema.declaration_by_name(name).as_entity()
            while declaration is not None:
                chain.append(declaration.name())
                declaration = declaration.supertype()
            known = self._supertypes[name] = frozenset(chain)
        return ifc_class in known

    def _entity(self, ifc_class: str) -> ifc_wrapper.entity:
        declaration = self._schema.declaration_by_name(ifc_class).as_entity()
        if declaration is None:
            raise ValueError(f"{ifc_class} is no entity of {self._schema.name()}")
        return declaration

    def _declares(self, ifc_class: str) -> bool:
        try:
            self._schema.declaration_by_name(ifc_class)
        except RuntimeError:
            return False
        return True

    def read(self, ifc_class: str, relating: str, related: str) -> list[tuple[Entity, tuple[Entity, ...]]]:
        """``(relating, related)`` of every relation of ``ifc_class``, read by attribute index.

        ``related`` as a tuple even where it names one instance; relations missing either are left
        out (the type check refuses them in any case where the schema requires them).
        """
        declaration = self._entity(ifc_class)
        i, j = declaration.attribute_index(relating), declaration.attribute_index(related)
        found = []
        for rel in self.ifc.by_type(ifc_class):
            one, other = rel.get_argument(i), rel.get_argument(j)
            if one is not None and other is not None:
                found.append((one, other if isinstance(other, tuple) else (other,)))
        return found

    # -- types and materials ------------------------------------------------------------

    def type_of(self, element: Entity) -> Entity | None:
        """``ifcopenshell.util.element.get_type``."""
        if self.is_a(element, "IfcTypeObject"):
            return element
        types = self._types.get(element.id(), ())
        if len(types) > 1:
            return ifc_element.get_type(element)
        return types[0] if types else None

    def material_of(self, element: Entity) -> Entity | None:
        """``get_material(element, should_skip_usage=True, should_inherit=False)``."""
        materials = self._materials.get(element.id(), ())
        if len(materials) > 1:
            return ifc_element.get_material(element, should_skip_usage=True, should_inherit=False)
        if not materials:
            return None
        material = materials[0]
        if _is(material, "IfcMaterialLayerSetUsage"):
            layers: Entity = material.ForLayerSet
            return layers
        if _is(material, "IfcMaterialProfileSetUsage"):
            profiles: Entity = material.ForProfileSet
            return profiles
        return material

    def material_names(self, element: Entity) -> tuple[str, ...]:
        """Names of the element's materials, then its type's; unique, in order.

        ``get_materials(element)`` (inherited from the type when the element has none), then
        ``get_materials`` of its type, each material's names read once per read.
        """
        own = self.material_of(element)
        element_type = self.type_of(element)
        typed = None
        if element_type is not None and element_type.id() != element.id():
            typed = self.material_of(element_type)
        names = list(self._names(own if own is not None else typed))
        if element_type is not None:
            names += [
                n for n in self._names(typed if element_type.id() != element.id() else own) if n not in names
            ]
        return tuple(names)

    def _names(self, material: Entity | None) -> tuple[str, ...]:
        """The names of ``get_materials``' list for ``material`` (a material or a set of them)."""
        if material is None:
            return ()
        known = self._material_names.get(material.id())
        if known is None:
            names: list[str] = []
            for member in _members(material):
                name = getattr(member, "Name", None)
                stripped = str(name).strip() if name is not None else ""
                if stripped and stripped not in names:
                    names.append(stripped)
            known = self._material_names[material.id()] = tuple(names)
        return known

    # -- parts and wholes ---------------------------------------------------------------

    def decomposition(self, element: Entity) -> set[Entity]:
        """``ifcopenshell.util.element.get_decomposition`` (recursive), in the helper's order."""
        children = self._children
        queue = [element]
        results: set[Entity] = set()
        while queue:
            current = queue.pop()
            key = current.id()
            for kind in ("contains", "decomposed", "openings", "fillings", "nested", "features"):
                related = children[kind].get(key)
                if related is None:
                    continue
                if len(related) > 1:  # the order of the inverse decides: the helper's own
                    return ifc_element.get_decomposition(element)
                queue.extend(related[0])
                results.update(related[0])
        return results

    def aggregate(self, element: Entity) -> Entity | None:
        """``ifcopenshell.util.element.get_aggregate``."""
        wholes = self._wholes.get(element.id(), ())
        if len(wholes) > 1:
            return ifc_element.get_aggregate(element)
        if not wholes:
            return None
        whole, aggregates = wholes[0]
        return whole if aggregates or not self.is_ifc2x3 else None

    def whole(self, element: Entity) -> Entity | None:
        """The RelatingObject of the element's first Decomposes relation (aggregate or nest)."""
        wholes = self._wholes.get(element.id(), ())
        if len(wholes) > 1:
            for rel in getattr(element, "Decomposes", None) or ():
                first: Entity | None = rel.RelatingObject
                return first
        return wholes[0][0] if wholes else None

    def opening_filled(self, element: Entity) -> Entity | None:
        """The opening of the element's first FillsVoids relation, if any."""
        openings = self._filled.get(element.id(), ())
        if len(openings) > 1:
            for rel in getattr(element, "FillsVoids", None) or ():
                first: Entity = rel.RelatingOpeningElement
                return first
        return openings[0] if openings else None

    def openings(self, host: Entity) -> tuple[Entity, ...]:
        """The openings voiding ``host`` (IfcRelVoidsElement), in the order of the file's relations."""
        return tuple(o for parts in self._children["openings"].get(host.id(), ()) for o in parts)

    def host_of(self, opening: Entity) -> Entity | None:
        """The element an opening voids (its first IfcRelVoidsElement), if any."""
        hosts = self._hosts.get(opening.id(), ())
        return hosts[0] if hosts else None

    def fillings(self, opening: Entity) -> tuple[Entity, ...]:
        """What fills an opening (IfcRelFillsElement), in the order of the file's relations."""
        return tuple(f for parts in self._children["fillings"].get(opening.id(), ()) for f in parts)

    def has_openings(self, element: Entity) -> bool:
        """Whether any IfcRelVoidsElement voids ``element``."""
        return element.id() in self._children["openings"]

    # -- property sets ------------------------------------------------------------------

    def definitions(self, element: Entity) -> list[Entity] | None:
        """The property definitions of the element's IsDefinedBy, in order; None without IsDefinedBy.

        IfcPropertySetDefinitionSets are unpacked, as ``get_pset`` and ``get_psets`` do.
        """
        key = element.id()
        known = self._definitions.get(key)
        if known is None:
            rels = getattr(element, "IsDefinedBy", None)
            if rels is None:
                return None
            known = []
            for rel in rels:
                if not self.is_a(rel, "IfcRelDefinesByProperties"):
                    continue
                definition = rel.get_argument(self._relating_definition)
                if definition is None:  # required, yet `$` passes the parser: nothing to read
                    self._skip(rel, "its RelatingPropertyDefinition is $ (none)")
                    continue
                if _class_of(definition) == "IfcPropertySetDefinitionSet":
                    known.extend(definition.wrappedValue)
                else:
                    known.append(definition)
            self._definitions[key] = known
        return known

    def _skip(self, entity: Entity, why: str) -> None:
        """Warn once that ``entity`` is skipped, however many elements it relates."""
        if entity.id() not in self._skipped:
            self._skipped.add(entity.id())
            self.warnings.append(f"#{entity.id()} ({_class_of(entity)}) skipped: {why}")

    def pset(self, element: Entity, name: str, prop: str | None = None, psets_only: bool = False) -> Any:
        """``ifcopenshell.util.element.get_pset(element, name, prop, psets_only)``."""
        definitions = None if self._holds_own_psets(element) else self.definitions(element)
        if definitions is None:
            return ifc_element.get_pset(element, name, prop, psets_only=psets_only)
        element_type = self.type_of(element)
        type_pset = self._type_pset(element_type, name, prop) if element_type else None
        pset = next((d for d in definitions if d.get_argument(self._name) == name), None)
        if pset and psets_only and not self._is_property_set(pset):
            pset = None
        if (
            type_pset is not None
            and not prop
            and psets_only
            and not self._is_property_set(self.ifc.by_id(type_pset["id"]), extended=False)
        ):
            type_pset = None
        if pset is None and type_pset is None:
            return None
        if not prop:
            if type_pset:
                occurrence = ifc_element.get_property_definition(pset)
                if occurrence:
                    type_pset.update(occurrence)
                return type_pset
            return ifc_element.get_property_definition(pset)
        value = ifc_element.get_property_definition(pset, prop=prop)
        if value is None and type_pset is not None:
            return type_pset
        return value

    def _type_pset(self, element_type: Entity, name: str, prop: str | None) -> Any:
        """``get_pset(element_type, name, prop, should_inherit=False)``, read once per type.

        The doors of one type share it; each caller gets its own copy of a dict or list.
        """
        key = (element_type.id(), name, prop)
        if key not in self._type_psets:
            self._type_psets[key] = ifc_element.get_pset(element_type, name, prop, should_inherit=False)
        found = self._type_psets[key]
        return copy.copy(found) if isinstance(found, dict | list) else found  # get_pset updates the dict

    def quantity_sets(self, element: Entity) -> dict[str, dict[str, Any]]:
        """``ifcopenshell.util.element.get_psets(element, qtos_only=True)``."""
        definitions = None if self._holds_own_psets(element) else self.definitions(element)
        if definitions is None:
            found: dict[str, dict[str, Any]] = ifc_element.get_psets(element, qtos_only=True)
            return found
        element_type = self.type_of(element)
        qtos: dict[str, dict[str, Any]] = {}
        if element_type:
            qtos = ifc_element.get_psets(element_type, qtos_only=True, should_inherit=False)
        for definition in definitions:
            if self.is_a(definition, "IfcElementQuantity"):
                qtos.setdefault(definition.get_argument(self._name), {}).update(
                    ifc_element.get_property_definition(definition)
                )
        return qtos

    def _holds_own_psets(self, element: Entity) -> bool:
        """Whether ``get_pset`` reads the element's sets elsewhere than in IsDefinedBy."""
        return any(self.is_a(element, c) for c in _PROPERTY_HOLDERS)

    def _is_property_set(self, definition: Entity, extended: bool = True) -> bool:
        if _is(definition, "IfcPropertySet") or _is(definition, "IfcPreDefinedPropertySet"):
            return True
        return extended and self.is_ifc2x3 and _is(definition, "IfcExtendedMaterialProperties")

    # -- storeys ------------------------------------------------------------------------

    def storey_index(self) -> dict[int, str]:
        """Element id → GlobalId of its storey, for every element contained or aggregated under one.

        The same answer as ``elements.storey_id`` for every element, from the containment,
        aggregation and voiding relations read once (``elements.storey_index``).
        """
        parent: dict[int, Entity] = {}
        for whole, parts in self.aggregates:
            for child in parts:
                parent.setdefault(child.id(), whole)
        for host, openings in self.voids:  # an opening belongs where its host wall does
            for opening in openings:
                parent.setdefault(opening.id(), host)
        for structure, elements in self.contained:
            for child in elements:
                parent[child.id()] = structure  # containment first, as storey_of asks
        found: dict[int, str] = {}
        for start in list(parent):
            chain = [start]
            current = parent.get(start)
            for _ in range(16):  # as storey_of: short chains, bounded against cycles
                if current is None:
                    break
                if self.is_a(current, "IfcBuildingStorey"):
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


def _class_of(entity: Entity) -> str:
    return str(entity.is_a())  # type: ignore[no-untyped-call]


def _is(entity: Entity, ifc_class: str) -> bool:
    """``entity.is_a(ifc_class)`` (ifcopenshell's own, for the few instances asked once)."""
    return bool(entity.is_a(ifc_class))  # type: ignore[no-untyped-call]


def _by_relating(
    read: Sequence[tuple[Entity, tuple[Entity, ...]]],
) -> dict[int, list[tuple[Entity, ...]]]:
    out: dict[int, list[tuple[Entity, ...]]] = defaultdict(list)
    for whole, parts in read:
        out[whole.id()].append(parts)
    return dict(out)


def _by_related(read: Sequence[tuple[Entity, tuple[Entity, ...]]]) -> dict[int, list[Entity]]:
    out: dict[int, list[Entity]] = defaultdict(list)
    for relating, objects in read:
        for obj in objects:
            out[obj.id()].append(relating)
    return dict(out)


def _members(material: Entity) -> list[Entity | None]:
    """``get_materials``' list for a material or set (``should_skip_usage`` already applied).

    A single layer, profile or constituent (IfcMaterialSelect allows them; ``get_materials``
    fails on them with an AssertionError) stands for its material.
    """
    if _is(material, "IfcMaterial"):
        return [material]
    if _is(material, "IfcMaterialLayerSet"):
        return [layer.Material for layer in material.MaterialLayers]
    if _is(material, "IfcMaterialProfileSet"):
        return [profile.Material for profile in material.MaterialProfiles]
    if _is(material, "IfcMaterialConstituentSet"):
        return [constituent.Material for constituent in material.MaterialConstituents]
    if _is(material, "IfcMaterialList"):
        return list(material.Materials)
    if (
        _is(material, "IfcMaterialLayer")
        or _is(material, "IfcMaterialProfile")
        or _is(material, "IfcMaterialConstituent")
    ):
        return [material.Material]
    return []  # no other class is an IfcMaterialSelect
