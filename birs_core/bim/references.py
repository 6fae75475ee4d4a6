"""Check that every reference between the entities of an IFC model has the type its schema requires.

ifcopenshell's parser accepts a reference to an entity of any type (``IFCMAPPEDITEM(#12, ...)``
with ``#12`` a point rather than a representation map), and its geometry kernel then casts
without checking and dies with SIGSEGV; BIRS's own reader fails later with an ``AttributeError``.
No exporter writes such references, but a damaged or hand-edited file does, so
:func:`check_references` looks at every entity-valued attribute once, before any geometry, and
raises :class:`~birs_core.bim.errors.IfcImportError` naming the first wrong reference.

The allowed types of each attribute (the declared entity and its subtypes, or every member of a
select) are worked out once per entity type from ifcopenshell's schema, so the walk is one
attribute read and one set lookup per reference.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import ifcopenshell

from birs_core.bim.errors import IfcImportError

__all__ = ["check_references"]

Plan = tuple[tuple[int, str, str, frozenset[str]], ...]  # (index, attribute, declared type, allowed names)


def check_references(ifc: ifcopenshell.file, where: Path | str) -> None:
    """Raise :class:`IfcImportError` at the first entity-valued attribute holding a value of the wrong type."""
    schema = str(ifc.schema_identifier)
    for instance in ifc:
        for index, attribute, declared, allowed in _plan(schema, instance.is_a()):
            try:
                value = instance[index]
            except Exception as exc:  # ifcopenshell cannot even represent what the file holds
                raise IfcImportError(
                    f"{where}: #{instance.id()} ({instance.is_a()}) has an unreadable {attribute}"
                ) from exc
            if value is None:
                continue
            for item in _items(value):
                if not isinstance(item, ifcopenshell.entity_instance) or item.is_a() not in allowed:
                    raise IfcImportError(
                        f"{where}: #{instance.id()} ({instance.is_a()}) has {_name(item)} as its {attribute}, "
                        f"which must be an {declared}: the file is corrupt"
                    )


def _items(value: Any) -> Iterator[Any]:
    """The values of an attribute, aggregates (of aggregates) flattened."""
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, tuple):
            stack.extend(item)
        else:
            yield item


@functools.cache
def _plan(schema_name: str, entity: str) -> Plan:
    """The attributes of ``entity`` that must hold entities (or select members), with their allowed types."""
    schema: Any = ifcopenshell.ifcopenshell_wrapper.schema_by_name(schema_name)  # SWIG: no useful stubs
    plan = []
    for index, attribute in enumerate(schema.declaration_by_name(entity).all_attributes()):
        kind = attribute.type_of_attribute()
        while kind.as_aggregation_type() is not None:
            kind = kind.as_aggregation_type().type_of_element()
        named = kind.as_named_type()
        if named is None:
            continue
        declared = named.declared_type().name()
        allowed = _allowed(schema_name, declared)
        if allowed:
            plan.append((index, attribute.name(), declared, allowed))
    return tuple(plan)


@functools.cache
def _allowed(schema_name: str, declared: str) -> frozenset[str]:
    """Type names a value of ``declared`` may have; empty when ``declared`` is a plain defined type."""
    schema: Any = ifcopenshell.ifcopenshell_wrapper.schema_by_name(schema_name)
    declaration = schema.declaration_by_name(declared)
    if declaration.as_entity() is not None:
        names: set[str] = set()
        stack = [declaration.as_entity()]
        while stack:
            entity = stack.pop()
            names.add(entity.name())
            stack.extend(entity.subtypes())
        return frozenset(names)
    if declaration.as_select_type() is not None:
        names = set()
        for member in declaration.as_select_type().select_list():
            names.add(member.name())
            names |= _allowed(schema_name, member.name())
        return frozenset(names)
    return frozenset()


def _name(value: object) -> str:
    if isinstance(value, ifcopenshell.entity_instance):
        return f"#{value.id()} ({value.is_a()})" if value.id() else value.is_a()
    return type(value).__name__
