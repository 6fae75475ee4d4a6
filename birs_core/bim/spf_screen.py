"""Screen an IFC-SPF file's DATA section, as bytes, for the instances :mod:`typecheck` must look at.

Reading every attribute through ifcopenshell's Python API costs about 2 µs a value (a wrapper
object per reference), a second on a 4 MB Revit export. The file's text says almost everything
the check needs at once: :func:`suspects` tokenises the DATA section with numpy (string, nesting
depth and attribute index of every character from cumulative sums), classifies each value by its
first character, and compares it with what the schema allows, a reference by the type of the
instance it names. It only ever *passes* a value it is sure ifcopenshell reads as an allowed one;
everything else (a wrong value, but also a typed value wrapping a list, whitespace inside a
statement, a complex instance) makes its instance a suspect, which the exact check then
reads through ifcopenshell. A file the screen cannot follow (a comment in the DATA section, not
exactly one DATA section, statements it cannot count) returns ``None``: check everything.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator
from typing import Any

import ifcopenshell
import numpy as np

from birs_core.bim.schema_rules import Rule, rules_of

__all__ = ["suspects"]

MAX_DIGITS = 19  # an instance name longer than this is a suspect (int64)
_WHITESPACE = b" \t\r\n"
_STRUCTURE, _SPACE = 1, 2
_CATEGORY = np.zeros(256, dtype=np.uint8)
"""What matters about each byte: structure (``'(),#=/``) or whitespace."""
_CATEGORY[np.frombuffer(b"'(),#=/", dtype=np.uint8)] = _STRUCTURE
_CATEGORY[np.frombuffer(_WHITESPACE, dtype=np.uint8)] = _SPACE
# token kinds, by the first character of a value
REF, STRING, NUMBER, TRUE_FALSE, UNKNOWN, ENUM, NULL, OPEN, EMPTY, TYPED, OTHER = range(11)


def suspects(ifc: ifcopenshell.file, data: bytes) -> list[int] | None:
    """Ids of the instances whose values the screen cannot pass, or ``None`` to check every instance."""
    whole = np.frombuffer(data, dtype=np.uint8)
    quotes = np.flatnonzero(whole == ord("'"))
    section = _section(data, quotes)
    if section is None:
        return None
    start, end = section
    text = whole[start:end]
    body = data[start:end]
    # the characters that structure the text, outside strings, and the nesting depth after each
    category = _CATEGORY[text]
    where = np.flatnonzero(category == _STRUCTURE)
    chars = text[where]
    quote = chars == ord("'")
    keep = ~((np.cumsum(quote, dtype=np.uint8) & 1).astype(bool) | quote)  # parity; '' toggles twice
    where, chars = where[keep], chars[keep]
    slash = where[chars == ord("/")]
    if np.any(text[np.minimum(slash + 1, len(text) - 1)] == ord("*")):
        return None  # a comment among the instances
    opens = chars == ord("(")
    depth = np.cumsum(opens.view(np.int8) - (chars == ord(")")).view(np.int8), dtype=np.int32)
    top = depth == 0
    head = (chars == ord("#")) & top
    heads = where[head]
    equals = where[(chars == ord("=")) & top]
    first_at = np.flatnonzero(opens & (depth == 1))  # each statement's own opening parenthesis
    firsts = where[first_at]
    if not len(heads) == len(equals) == len(firsts) or not np.all((heads < equals) & (equals < firsts)):
        return None
    if len(heads) and np.any(firsts[:-1] > heads[1:]):
        return None
    ids, id_ok = _numbers(text, heads + 1)
    order = np.arange(len(ids)) if np.all(ids[1:] > ids[:-1]) else np.argsort(ids, kind="stable")
    known_ids = ids[order]
    if not id_ok.all() or not np.array_equal(
        known_ids, _ascending(np.array(ifc.entity_names(), dtype=np.int64))
    ):
        return None  # the statements read here are not the instances ifcopenshell parsed
    schema = str(ifc.schema_identifier)
    index = _entity_index(schema)
    kinds = _name_indices(
        [body[e:f] for e, f in zip((equals + 1).tolist(), firsts.tolist(), strict=True)], index
    )
    kinds[kinds >= 0] = np.where(_is_entity(schema)[kinds[kinds >= 0]], kinds[kinds >= 0], -1)
    suspect = kinds < 0  # a complex instance (#1=(A()B())) or a name the schema lacks

    # every value: the character after a separator inside a statement
    at = np.flatnonzero((opens | (chars == ord(","))) & (depth >= 1))
    at = at[where[at] + 1 < len(text)]
    seps, level = where[at], depth[at]
    statement = (np.cumsum(head, dtype=np.int32) - 1)[at]
    if np.any(statement < 0):
        return None  # a value before the first instance
    commas = np.cumsum((chars == ord(",")) & (depth == 1), dtype=np.int32)  # attribute separators so far
    attribute = commas[at] - commas[first_at[statement]]
    tok = seps + 1
    first = text[tok]
    # a typed value (a select's IFCLABEL('x')) passes by its type's name; what it wraps is not
    # checked, and one that wraps a list, or whitespace, makes the exact check read the instance
    wrapped = (text[seps] == ord("(")) & (level >= 2) & _is_name_char(text[seps - 1])
    odd = (wrapped & (first == ord("("))) | (_CATEGORY[first] == _SPACE)
    suspect[statement[odd]] = True

    allow = _allowance(schema, np.unique(kinds))
    table = allow["table"]
    kind = _kinds(text, tok, first)
    typed = _typed_names(body, where, chars, tok, kind == TYPED, index)
    entity = kinds[statement]
    valid = (entity >= 0) & (attribute < table.shape[1])
    rule = np.where(valid, table[np.maximum(entity, 0), np.minimum(attribute, table.shape[1] - 1)], -1)
    checked = (rule >= 0) & ~wrapped
    ok = np.ones(len(tok), dtype=bool)
    if checked.any():
        r = rule[checked]
        k = kind[checked]
        d = level[checked]
        fine = allow["kinds"][r, k]
        aggregate = allow["aggregate"][r]
        fine &= np.where(d == 1, (k == NULL) | (aggregate == (k == OPEN)), aggregate & (k != NULL))
        refs = np.flatnonzero(k == REF)
        if len(refs):
            target, target_ok = _numbers(text, tok[checked][refs] + 1)
            target_type = _types_named(target, target_ok, ids, known_ids, order, kinds)
            fine[refs] &= (target_type >= 0) & allow["entities"][r[refs], np.maximum(target_type, 0)]
        integral = np.flatnonzero((k == NUMBER) & allow["integer"][r])  # INTEGER: no '.', no exponent
        if len(integral):
            stops = where[(chars == ord(",")) | (chars == ord(")"))]
            fine[integral] &= ~_real_marked(text, tok[checked][integral], stops)
        named = np.flatnonzero(k == TYPED)
        if len(named):
            name = typed[checked][named]
            fine[named] &= (name >= 0) & allow["entities"][r[named], np.maximum(name, 0)]
        ok[checked] = fine
    suspect[statement[~ok]] = True
    found: list[int] = ids[suspect].tolist()
    return found


def _ascending(values: np.ndarray) -> np.ndarray:
    """``values`` sorted, without sorting when they already run up or down (as files number them)."""
    if np.all(values[1:] > values[:-1]):
        return values
    if np.all(values[1:] < values[:-1]):
        return values[::-1]
    return np.sort(values)


def _types_named(
    target: np.ndarray,
    target_ok: np.ndarray,
    ids: np.ndarray,
    known_ids: np.ndarray,
    order: np.ndarray,
    kinds: np.ndarray,
) -> np.ndarray:
    """The type index of the instance each reference ``target`` names, ``-1`` for none.

    A table by id when the ids are dense enough (they usually run 1..n), else a binary search.
    """
    if not len(known_ids):
        return np.full(len(target), -1, dtype=np.int64)
    top = int(known_ids[-1])
    if top <= 4 * len(known_ids) + 1024:
        by_id = np.full(top + 1, -1, dtype=np.int64)
        by_id[ids] = kinds
        found: np.ndarray = np.where(target_ok & (target <= top), by_id[np.clip(target, 0, top)], -1)
        return found
    at = np.minimum(np.searchsorted(known_ids, target), len(known_ids) - 1)
    found = np.where(target_ok & (known_ids[at] == target), kinds[order[at]], -1)
    return found


def _section(data: bytes, quotes: np.ndarray) -> tuple[int, int] | None:
    """Start and end of the one DATA section, outside strings (``quotes``: where every ``'`` is)."""

    def outside(at: int) -> bool:
        return int(np.searchsorted(quotes, at)) % 2 == 0

    starts = [end for at, end in _keywords(data, b"DATA", 0) if outside(at)]
    if len(starts) != 1:
        return None
    ends = [at for at, _ in _keywords(data, b"ENDSEC", starts[0]) if outside(at)]
    return (starts[0], ends[0]) if ends else None


def _keywords(data: bytes, word: bytes, start: int) -> Iterator[tuple[int, int]]:
    """Where ``word;`` stands as a keyword from ``start`` on: its start and the end of its ``;``.

    >>> list(_keywords(b"METADATA; DATA ;", b"DATA", 0))
    [(10, 16)]
    """
    at = data.find(word, start)
    while at >= 0:
        end = at + len(word)
        while end < len(data) and data[end] in _WHITESPACE:
            end += 1
        if (at == 0 or not _is_name_byte(data[at - 1])) and data[end : end + 1] == b";":
            yield at, end + 1
        at = data.find(word, at + 1)


def _is_name_byte(byte: int) -> bool:
    return chr(byte).isascii() and (chr(byte).isalnum() or byte == ord("_"))


def _is_name_char(chars: np.ndarray) -> np.ndarray:
    upper = (chars >= ord("A")) & (chars <= ord("Z"))
    lower = (chars >= ord("a")) & (chars <= ord("z"))
    digit = (chars >= ord("0")) & (chars <= ord("9"))
    names: np.ndarray = upper | lower | digit | (chars == ord("_"))
    return names


def _numbers(text: np.ndarray, at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The unsigned integers written at ``at`` and whether each is one (1–19 digits, then no digit)."""
    value = np.zeros(len(at), dtype=np.int64)
    active = np.ones(len(at), dtype=bool)
    length = np.zeros(len(at), dtype=np.int64)
    for offset in range(MAX_DIGITS + 1):
        pos = np.minimum(at + offset, len(text) - 1)
        digit = text[pos].astype(np.int64) - ord("0")
        is_digit = active & (at + offset < len(text)) & (digit >= 0) & (digit <= 9)
        value = np.where(is_digit, value * 10 + digit, value)
        length += is_digit
        active = is_digit
        if not active.any():
            break
    return value, (length > 0) & ~active


def _real_marked(text: np.ndarray, at: np.ndarray, stops: np.ndarray) -> np.ndarray:
    """Whether each number starting at ``at`` has a ``.`` or an exponent before the next of ``stops``."""
    stop = stops[np.minimum(np.searchsorted(stops, at), len(stops) - 1)]
    stop = np.where(stop > at, stop, len(text))
    marked = np.zeros(len(at), dtype=bool)
    offset = 0
    while True:
        live = at + offset < stop
        if not live.any():
            return marked
        char = text[np.where(live, at + offset, 0)]
        marked |= live & ((char == ord(".")) | (char == ord("E")) | (char == ord("e")))
        offset += 1


def _kinds(text: np.ndarray, tok: np.ndarray, first: np.ndarray) -> np.ndarray:
    """The kind of the value starting at each of ``tok`` (``first``: its first character)."""
    kind = np.full(len(tok), OTHER, dtype=np.int64)
    kind[first == ord("#")] = REF
    kind[first == ord("'")] = STRING
    kind[(first == ord("$")) | (first == ord("*"))] = NULL  # ifcopenshell reads both as None
    kind[first == ord("(")] = OPEN
    kind[first == ord(")")] = EMPTY
    kind[_is_name_char(first) & ~((first >= ord("0")) & (first <= ord("9")))] = TYPED
    number = ((first >= ord("0")) & (first <= ord("9"))) | (first == ord("-")) | (first == ord("+"))
    kind[number] = NUMBER
    dot = np.flatnonzero(first == ord("."))
    if len(dot):
        at = tok[dot]
        letter = text[np.minimum(at + 1, len(text) - 1)]
        closed = text[np.minimum(at + 2, len(text) - 1)] == ord(".")
        kind[dot] = np.where(
            closed & ((letter == ord("T")) | (letter == ord("F"))),
            TRUE_FALSE,
            np.where(closed & (letter == ord("U")), UNKNOWN, ENUM),
        )
    return kind


@functools.cache
def _entity_index(schema_name: str) -> dict[bytes, int]:
    """Upper-case SPF name of every entity of the schema → its index in :func:`_entities`."""
    return {name.upper().encode("ascii"): i for i, name in enumerate(_entities(schema_name))}


@functools.cache
def _entities(schema_name: str) -> tuple[str, ...]:
    """The names of the schema's entities and defined types (a select's values are wrapped in those)."""
    schema: Any = ifcopenshell.ifcopenshell_wrapper.schema_by_name(schema_name)
    declarations = schema.declarations()
    return tuple(
        sorted(
            d.name()
            for d in declarations
            if d.as_entity() is not None
            or d.as_type_declaration() is not None
            or d.as_enumeration_type() is not None
        )
    )


@functools.cache
def _is_entity(schema_name: str) -> np.ndarray:
    """Which of :func:`_entities` are entities (the rest are defined types)."""
    schema: Any = ifcopenshell.ifcopenshell_wrapper.schema_by_name(schema_name)
    names = {e.name() for e in schema.entities()}
    return np.array([n in names for n in _entities(schema_name)], dtype=bool)


def _name_indices(names: list[bytes], index: dict[bytes, int]) -> np.ndarray:
    """The index of each of ``names`` (SPF spelling, whitespace around allowed) in ``index``, else ``-1``."""
    codes: dict[bytes, int] = {}
    which = np.array([codes.setdefault(n, len(codes)) for n in names], dtype=np.int64)
    known = np.array([index.get(n.strip(_WHITESPACE).upper(), -1) for n in codes] + [-1], dtype=np.int64)
    found: np.ndarray = known[which] if len(which) else np.zeros(0, dtype=np.int64)
    return found


def _typed_names(
    body: bytes,
    where: np.ndarray,
    chars: np.ndarray,
    tok: np.ndarray,
    typed: np.ndarray,
    index: dict[bytes, int],
) -> np.ndarray:
    """For each value that starts with a name, the index of the type it names (``-1`` none or not one)."""
    out = np.full(len(tok), -1, dtype=np.int64)
    at = tok[typed]
    if not len(at):
        return out
    nxt = np.minimum(np.searchsorted(where, at), len(where) - 1)
    opened = (where[nxt] > at) & (chars[nxt] == ord("("))
    named = _name_indices([body[a:b] for a, b in zip(at.tolist(), where[nxt].tolist(), strict=True)], index)
    out[typed] = np.where(opened, named, -1)
    return out


def _allowance(schema_name: str, present: np.ndarray) -> dict[str, np.ndarray]:
    """The rules of the entity types ``present`` in the file (indices into :func:`_entities`).

    ``table``: ``(entities, attributes)`` index of each attribute's rule (``-1`` none); per rule:
    which value ``kinds`` pass, whether it is an ``aggregate``, whether a number must be an
    ``integer``, which ``entities`` it may name.
    """
    entities = _entities(schema_name)
    per_entity = {int(e): rules_of(schema_name, entities[e]) for e in present if e >= 0}
    width = max((r.index + 1 for rs in per_entity.values() for r in rs), default=1)
    table = np.full((len(entities), width), -1, dtype=np.int64)
    rules: list[Rule] = []
    for e, rs in per_entity.items():
        for rule in rs:
            table[e, rule.index] = len(rules)
            rules.append(rule)
    kinds = np.zeros((len(rules), OTHER + 1), dtype=bool)
    allowed = np.zeros((len(rules), len(entities)), dtype=bool)
    aggregate = np.zeros(len(rules), dtype=bool)
    integer = np.zeros(len(rules), dtype=bool)
    for i, rule in enumerate(rules):
        aggregate[i] = rule.aggregate
        kinds[i, [NULL, OPEN, EMPTY]] = True  # whether they fit is decided by the nesting level
        if rule.entities:
            kinds[i, REF] = True
            allowed[i, _positions(schema_name, rule.entities)] = True
        exact = rule.exact
        kinds[i, STRING] = str in exact and not rule.entities and rule.kind == "string"
        kinds[i, NUMBER] = int in exact or float in exact
        integer[i] = int in exact and float not in exact
        kinds[i, TRUE_FALSE] = bool in exact
        kinds[i, UNKNOWN] = rule.kind == "logical"
        kinds[i, ENUM] = rule.kind == "enumeration"
        kinds[i, TYPED] = bool(rule.entities)
    return {"table": table, "kinds": kinds, "aggregate": aggregate, "integer": integer, "entities": allowed}


@functools.cache
def _positions(schema_name: str, names: frozenset[str]) -> np.ndarray:
    """Indices into :func:`_entities` of the entity types ``names``."""
    position = {name: i for i, name in enumerate(_entities(schema_name))}
    return np.array(sorted(position[n] for n in names if n in position), dtype=np.int64)
