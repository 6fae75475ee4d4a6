"""Check every attribute value of an IFC model against the type its schema declares.

ifcopenshell's parser keeps whatever a file holds: a reference to an entity of any type
(``IFCMAPPEDITEM(#12, ...)`` with ``#12`` a point rather than a representation map), a reference
or a string where a length is due (``OverallWidth``). Its geometry kernel then casts without
checking and dies with SIGSEGV, and BIRS's own reader fails later with an ``AttributeError`` or a
``TypeError``. No exporter writes such values, but a damaged or hand-edited file does, so
:func:`check_types` looks at every attribute once, before any geometry, and raises
:class:`~birs_core.bim.errors.IfcImportError` naming the first wrong value.

What each attribute may hold is worked out once per entity type from ifcopenshell's schema: the
names of the allowed entity types (the declared entity and its subtypes, or every member of a
select), or the Python types of a simple value (``REAL`` a float or an int, ``LABEL`` a str, ...),
so the walk costs one attribute read and one set lookup per value.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import ifcopenshell

from birs_core.bim.errors import IfcImportError

__all__ = ["check_types"]

SIMPLE = {
    "real": (float, int),
    "number": (float, int),
    "integer": (int,),
    "string": (str,),
    "binary": (str,),
    "boolean": (bool,),
    "logical": (bool, str),  # UNKNOWN is read as a string
}
"""Python types ifcopenshell gives each EXPRESS simple type."""


class Rule:
    """What one attribute of one entity type may hold."""

    __slots__ = ("aggregate", "attribute", "declared", "entities", "exact", "index")

    def __init__(
        self,
        index: int,
        attribute: str,
        declared: str,
        entities: frozenset[str],
        python: tuple[type, ...],
        aggregate: bool,
    ) -> None:
        self.index = index  # position among the entity's attributes
        self.aggregate = aggregate  # a list, set or array of values rather than one
        self.attribute = attribute  # its name, for the message
        self.declared = declared  # its declared type, for the message
        self.entities = entities  # allowed entity (or wrapped type) names; empty for a simple value
        self.exact = frozenset(python)  # allowed Python types of a simple value, matched exactly

    def allows(self, item: object) -> bool:
        """Whether one value (an aggregate's item) fits the attribute; a bool is no number."""
        if type(item) in self.exact:
            return True
        return isinstance(item, ifcopenshell.entity_instance) and item.is_a() in self.entities


def check_types(ifc: ifcopenshell.file, where: Path | str) -> None:
    """Raise :class:`IfcImportError` at the first attribute holding a value of the wrong type."""
    schema = str(ifc.schema_identifier)
    for instance in ifc:
        for rule in _rules(schema, instance.is_a()):
            try:
                value = instance[rule.index]
            except Exception as exc:  # ifcopenshell cannot even represent what the file holds
                raise IfcImportError(
                    f"{where}: #{instance.id()} ({instance.is_a()}) has an unreadable {rule.attribute}"
                ) from exc
            if value is None or (type(value) in rule.exact and not rule.aggregate):  # the common case
                continue
            if isinstance(value, tuple) != rule.aggregate:
                shape = "a list" if rule.aggregate else "one value"
                raise IfcImportError(
                    f"{where}: #{instance.id()} ({instance.is_a()}) has {_name(value)} as its "
                    f"{rule.attribute}, which must be {shape}: the file is corrupt"
                )
            for item in _items(value):
                if not rule.allows(item):
                    raise IfcImportError(
                        f"{where}: #{instance.id()} ({instance.is_a()}) has {_name(item)} as its "
                        f"{rule.attribute}, which must be an {rule.declared}: the file is corrupt"
                    )


def _items(value: Any) -> Iterator[Any]:
    """The values of an attribute, aggregates (of aggregates) flattened."""
    if not isinstance(value, tuple):
        yield value
        return
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, tuple):
            stack.extend(item)
        else:
            yield item


@functools.cache
def _rules(schema_name: str, entity: str) -> tuple[Rule, ...]:
    """The rule of every attribute of ``entity`` whose type BIRS can check."""
    schema: Any = ifcopenshell.ifcopenshell_wrapper.schema_by_name(schema_name)  # SWIG: no useful stubs
    rules = []
    for index, attribute in enumerate(schema.declaration_by_name(entity).all_attributes()):
        aggregate = _is_aggregate(attribute.type_of_attribute())
        kind = _element_type(attribute.type_of_attribute())
        named = kind.as_named_type()
        if named is not None:
            declared = named.declared_type().name()
            entities, python = _allowed(schema_name, declared)
        elif kind.as_simple_type() is not None:
            declared = kind.as_simple_type().declared_type()
            entities, python = frozenset(), SIMPLE.get(declared, ())
        else:
            continue
        if entities or python:
            rules.append(Rule(index, attribute.name(), declared, entities, python, aggregate))
    return tuple(rules)


def _is_aggregate(kind: Any) -> bool:
    """Whether a value of ``kind`` is a tuple: an aggregate, or a defined type made of one."""
    if kind.as_aggregation_type() is not None:
        return True
    named = kind.as_named_type()
    if named is None:
        return False
    declaration = named.declared_type().as_type_declaration()
    return declaration is not None and _is_aggregate(declaration.declared_type())


def _element_type(kind: Any) -> Any:
    """The type of the items of an aggregate type (of aggregates), or ``kind`` itself."""
    while kind.as_aggregation_type() is not None:
        kind = kind.as_aggregation_type().type_of_element()
    return kind


@functools.cache
def _allowed(schema_name: str, declared: str) -> tuple[frozenset[str], tuple[type, ...]]:
    """Entity names and Python types a value of the named type ``declared`` may have."""
    schema: Any = ifcopenshell.ifcopenshell_wrapper.schema_by_name(schema_name)
    declaration = schema.declaration_by_name(declared)
    if declaration.as_entity() is not None:
        names: set[str] = set()
        stack = [declaration.as_entity()]
        while stack:
            entity = stack.pop()
            names.add(entity.name())
            stack.extend(entity.subtypes())
        return frozenset(names), ()
    if declaration.as_select_type() is not None:  # members arrive wrapped: IFCLABEL('x') is an instance
        names = set()
        for member in declaration.as_select_type().select_list():
            names.add(member.name())
            names |= _allowed(schema_name, member.name())[0]
        return frozenset(names), ()
    if declaration.as_enumeration_type() is not None:
        return frozenset(), (str,)
    if declaration.as_type_declaration() is not None:  # a defined type: what it is defined as
        underlying = _element_type(declaration.as_type_declaration().declared_type())
        if underlying.as_named_type() is not None:
            return _allowed(schema_name, underlying.as_named_type().declared_type().name())
        if underlying.as_simple_type() is not None:
            return frozenset(), SIMPLE.get(underlying.as_simple_type().declared_type(), ())
    return frozenset(), ()


def _name(value: object) -> str:
    if isinstance(value, ifcopenshell.entity_instance):
        return f"#{value.id()} ({value.is_a()})" if value.id() else value.is_a()
    if isinstance(value, tuple):
        return f"a list of {len(value)}"
    return f"a {type(value).__name__} ({value!r:.40})"
