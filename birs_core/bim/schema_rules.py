"""What each attribute of each IFC entity type may hold, worked out once from ifcopenshell's schema.

For an attribute: the names of the allowed entity types (the declared entity and its subtypes, or
every member of a select), or the Python types ifcopenshell gives a simple value (``REAL`` a
float or an int, ``LABEL`` a str, ...) and the EXPRESS kind behind them (``string``,
``enumeration``, ``logical``, ...), which the text screen (:mod:`birs_core.bim.spf_screen`)
needs to tell ``'x'`` from ``.X.``. Shared by the exact check and the screen.
"""

from __future__ import annotations

import functools
from typing import Any

import ifcopenshell

__all__ = ["SIMPLE", "Rule", "rules_of"]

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

    __slots__ = ("aggregate", "attribute", "declared", "entities", "exact", "index", "kind")

    def __init__(
        self,
        index: int,
        attribute: str,
        declared: str,
        allowed: tuple[frozenset[str], tuple[type, ...], str],
        aggregate: bool,
    ) -> None:
        self.index = index  # position among the entity's attributes
        self.aggregate = aggregate  # a list, set or array of values rather than one
        self.attribute = attribute  # its name, for the message
        self.declared = declared  # its declared type, for the message
        self.entities = allowed[0]  # allowed entity (or wrapped type) names; empty for a simple value
        self.exact = frozenset(allowed[1])  # allowed Python types of a simple value, matched exactly
        self.kind = allowed[2]  # EXPRESS kind of a simple value: a SIMPLE key or "enumeration"; else ""

    def allows(self, item: object) -> bool:
        """Whether one value (an aggregate's item) fits the attribute; a bool is no number."""
        if type(item) in self.exact:
            return True
        if not isinstance(item, ifcopenshell.entity_instance):
            return False
        entity: Any = item  # ifcopenshell's methods carry no annotations
        return entity.is_a() in self.entities


@functools.cache
def rules_of(schema_name: str, entity: str) -> tuple[Rule, ...]:
    """The rule of every attribute of ``entity`` whose type BIRS can check."""
    schema: Any = ifcopenshell.ifcopenshell_wrapper.schema_by_name(schema_name)  # SWIG: no useful stubs
    rules = []
    for index, attribute in enumerate(schema.declaration_by_name(entity).all_attributes()):
        aggregate = _is_aggregate(attribute.type_of_attribute())
        kind = _element_type(attribute.type_of_attribute())
        named = kind.as_named_type()
        if named is not None:
            declared = named.declared_type().name()
            allowed = _allowed(schema_name, declared)
        elif kind.as_simple_type() is not None:
            declared = kind.as_simple_type().declared_type()
            allowed = _simple(declared)
        else:
            continue
        if allowed[0] or allowed[1]:
            rules.append(Rule(index, attribute.name(), declared, allowed, aggregate))
    return tuple(rules)


def _simple(declared: str) -> tuple[frozenset[str], tuple[type, ...], str]:
    python = SIMPLE.get(declared, ())
    return frozenset(), python, declared if python else ""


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
def _allowed(schema_name: str, declared: str) -> tuple[frozenset[str], tuple[type, ...], str]:
    """Entity names, Python types and simple kind a value of the named type ``declared`` may have."""
    schema: Any = ifcopenshell.ifcopenshell_wrapper.schema_by_name(schema_name)
    declaration = schema.declaration_by_name(declared)
    if declaration.as_entity() is not None:
        names: set[str] = set()
        stack = [declaration.as_entity()]
        while stack:
            entity = stack.pop()
            names.add(entity.name())
            stack.extend(entity.subtypes())
        return frozenset(names), (), ""
    if declaration.as_select_type() is not None:  # members arrive wrapped: IFCLABEL('x') is an instance
        names = set()
        for member in declaration.as_select_type().select_list():
            names.add(member.name())
            names |= _allowed(schema_name, member.name())[0]
        return frozenset(names), (), ""
    if declaration.as_enumeration_type() is not None:
        return frozenset(), (str,), "enumeration"
    if declaration.as_type_declaration() is not None:  # a defined type: what it is defined as
        underlying = _element_type(declaration.as_type_declaration().declared_type())
        if underlying.as_named_type() is not None:
            return _allowed(schema_name, underlying.as_named_type().declared_type().name())
        if underlying.as_simple_type() is not None:
            return _simple(underlying.as_simple_type().declared_type())
    return frozenset(), (), ""
