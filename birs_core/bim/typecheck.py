"""Check every attribute value of an IFC model against the type its schema declares.

ifcopenshell's parser keeps whatever a file holds: a reference to an entity of any type
(``IFCMAPPEDITEM(#12, ...)`` with ``#12`` a point rather than a representation map), a reference
or a string where a length is due (``OverallWidth``). Its geometry kernel then casts without
checking and dies with SIGSEGV, and BIRS's own reader fails later with an ``AttributeError`` or a
``TypeError``. No exporter writes such values, but a damaged or hand-edited file does, so
:func:`check_types` looks at every attribute once, before any geometry, and raises
:class:`~birs_core.bim.errors.IfcImportError` naming the first wrong value.

Reading every value through ifcopenshell's Python API costs about 2 µs a value (a second on a
4 MB export), so given the file's bytes the values are first screened in bulk on its text
(:mod:`birs_core.bim.spf_screen`), while ifcopenshell parses when the file is opened
(:mod:`birs_core.bim.early_screen`); only the instances the screen cannot pass, typically the
property values wrapped in their select type and any wrong one, are read here exactly.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import ifcopenshell

from birs_core.bim.early_screen import EarlyScreen
from birs_core.bim.errors import IfcImportError
from birs_core.bim.schema_rules import rules_of
from birs_core.bim.spf_screen import suspects

__all__ = ["check_types"]


def check_types(
    ifc: ifcopenshell.file, where: Path | str, data: bytes | None = None, early: EarlyScreen | None = None
) -> None:
    """Raise :class:`IfcImportError` at the first attribute holding a value of the wrong type.

    ``data``, the file's bytes, lets the screen pass most instances without reading them;
    ``early``, the same screen already running beside the parse, gives its verdict instead.
    """
    ids = early.suspects(ifc) if early is not None else None if data is None else suspects(ifc, data)
    instances: Iterable[ifcopenshell.entity_instance] = ifc if ids is None else map(ifc.by_id, sorted(ids))
    schema = str(ifc.schema_identifier)
    for instance in instances:
        _check_instance(instance, schema, where)


def _check_instance(instance: ifcopenshell.entity_instance, schema: str, where: Path | str) -> None:
    for rule in rules_of(schema, instance.is_a()):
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


def _name(value: object) -> str:
    if isinstance(value, ifcopenshell.entity_instance):
        return f"#{value.id()} ({value.is_a()})" if value.id() else value.is_a()
    if isinstance(value, tuple):
        return f"a list of {len(value)}"
    return f"a {type(value).__name__} ({value!r:.40})"
