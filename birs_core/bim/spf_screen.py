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

All of it but one comparison needs only the bytes: :func:`screen_text` gives the verdict of the
text alone (it can run while ifcopenshell parses, :mod:`birs_core.bim.early_screen`), and
:func:`confirmed` holds it only if the statements read are the instances ifcopenshell parsed.
"""

from __future__ import annotations

import dataclasses
import functools
import threading
from collections.abc import Iterator
from typing import Any

import ifcopenshell
import numpy as np

from birs_core.bim.schema_rules import Rule, rules_of
from birs_core.bim.spf_names import WHITESPACE, names_between

__all__ = ["TextVerdict", "confirmed", "parsed_ids", "screen_text", "suspects"]

MAX_DIGITS = 19  # an instance name longer than this is a suspect (int64)
_STRUCTURE, _SPACE = 1, 2
_CATEGORY = np.zeros(256, dtype=np.uint8)
"""What matters about each byte: structure (``'(),#=/``) or whitespace."""
_CATEGORY[np.frombuffer(b"'(),#=/", dtype=np.uint8)] = _STRUCTURE
_CATEGORY[np.frombuffer(WHITESPACE, dtype=np.uint8)] = _SPACE
_STRUCTURE_BYTES = bytes(c if c in b"'(),#=/" else 0 for c in range(256))
"""``bytes.translate`` table keeping the structural characters and zeroing the rest (one C pass)."""
_NAME_CHAR = np.zeros(256, dtype=bool)
"""Which bytes may be part of a name: ASCII letters, digits and ``_``."""
_NAME_CHAR[
    np.frombuffer(b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_", dtype=np.uint8)
] = True
# token kinds, by the first character of a value
REF, STRING, NUMBER, TRUE_FALSE, UNKNOWN, ENUM, NULL, OPEN, EMPTY, TYPED, OTHER = range(11)
_KIND_OF_FIRST = np.full(256, OTHER, dtype=np.int64)
"""The kind of a value by its first character; a ``.`` (boolean, logical or enumeration) is looked at further."""
_KIND_OF_FIRST[_NAME_CHAR] = TYPED  # letters and _; digits are numbers, below
_KIND_OF_FIRST[ord("#")] = REF
_KIND_OF_FIRST[ord("'")] = STRING
_KIND_OF_FIRST[[ord("$"), ord("*")]] = NULL  # ifcopenshell reads both as None
_KIND_OF_FIRST[ord("(")] = OPEN
_KIND_OF_FIRST[ord(")")] = EMPTY
_KIND_OF_FIRST[np.frombuffer(b"0123456789-+", dtype=np.uint8)] = NUMBER


def suspects(ifc: ifcopenshell.file, data: bytes) -> list[int] | None:
    """Ids of the instances whose values the screen cannot pass, or ``None`` to check every instance."""
    schema = str(ifc.schema_identifier)
    return confirmed(screen_text(data, schema), schema, parsed_ids(ifc))


@dataclasses.dataclass(frozen=True, slots=True)
class TextVerdict:
    """What a file's text alone says: the ids its statements define and the suspects among them.

    It holds only once the statements are known to be the instances ifcopenshell parsed
    (:func:`confirmed`): the screen needs nothing else of the parsed file, so it can run while
    ifcopenshell parses (:mod:`birs_core.bim.early_screen`).
    """

    schema: str  # the schema the values were judged by
    ids: np.ndarray  # (n,) int64, ascending: the instance names the DATA section defines
    found: tuple[int, ...]  # the ids of the suspects, in the order of the statements


def parsed_ids(ifc: ifcopenshell.file) -> np.ndarray:
    """``(n,) int64``, ascending: the ids of the instances ifcopenshell parsed."""
    return _ascending(np.array(ifc.entity_names(), dtype=np.int64))


def confirmed(verdict: TextVerdict | None, schema: str, parsed: np.ndarray) -> list[int] | None:
    """``verdict``'s suspects when it judged by ``schema`` the instances ``parsed`` (:func:`parsed_ids`).

    ``None`` (check every instance) otherwise.
    """
    if verdict is None or verdict.schema != schema:
        return None
    if not np.array_equal(verdict.ids, parsed):
        return None  # the statements read here are not the instances ifcopenshell parsed
    return list(verdict.found)


def screen_text(data: bytes, schema: str, stop: threading.Event | None = None) -> TextVerdict | None:
    """The screen's verdict on the DATA section of ``data`` against ``schema``, from the bytes alone.

    ``None`` when the text cannot be followed (check every instance), or when ``stop`` is set
    (the caller no longer wants the verdict; checked between stages).
    """
    section = _section(data, exact=False)
    if section is None or _stopped(stop):
        return None
    start, end = section
    whole = np.frombuffer(data, dtype=np.uint8)
    # the characters that structure the text, outside strings, and the nesting depth after each
    structure = np.frombuffer(data.translate(_STRUCTURE_BYTES), dtype=np.uint8)
    where, chars, quote = _structure_of(structure, start, end)
    if np.count_nonzero(quote) % 2:  # the section's first ENDSEC lies inside a string: the one outside
        section = _section(data, exact=True)
        if section is None:
            return None
        start, end = section
        where, chars, quote = _structure_of(structure, start, end)
    text = whole[start:end]
    keep = ~(np.logical_xor.accumulate(quote) | quote)  # odd parity: inside a string; '' toggles twice
    where, chars = where[keep], chars[keep]
    slash = where[chars == ord("/")]
    if np.any(text[np.minimum(slash + 1, len(text) - 1)] == ord("*")):
        return None  # a comment among the instances
    opens = chars == ord("(")
    comma = chars == ord(",")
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
    if not id_ok.all() or (len(ids) and ids.min() < 0):  # < 0: more than int64 holds, no instance's
        return None
    order = np.arange(len(ids)) if np.all(ids[1:] > ids[:-1]) else np.argsort(ids, kind="stable")
    known_ids = ids[order]
    if _stopped(stop):
        return None
    index = _entity_index(schema)
    kinds = names_between(data, equals + (start + 1), firsts + start, index)
    kinds = np.where(_is_entity(schema)[kinds], kinds, -1)  # index -1: the appended False
    suspect = kinds < 0  # a complex instance (#1=(A()B())) or a name the schema lacks

    # every value: the character after a separator inside a statement
    at = np.flatnonzero((opens | comma) & (depth >= 1))
    at = at[where[at] + 1 < len(text)]
    seps, level = where[at], depth[at]
    statement = (np.cumsum(head, dtype=np.int32) - 1)[at]
    if np.any(statement < 0):
        return None  # a value before the first instance
    commas = np.cumsum(comma & (depth == 1), dtype=np.int32)  # attribute separators so far
    attribute = commas[at] - commas[first_at[statement]]
    tok = seps + 1
    first = text[tok]
    # a typed value (a select's IFCLABEL('x')) passes by its type's name; what it wraps is not
    # checked, and one that wraps a list, or whitespace, makes the exact check read the instance
    wrapped = (text[seps] == ord("(")) & (level >= 2) & _NAME_CHAR[text[seps - 1]]
    odd = (wrapped & (first == ord("("))) | (_CATEGORY[first] == _SPACE)
    suspect[statement[odd]] = True
    if _stopped(stop):
        return None

    allow = _allowance(schema, np.flatnonzero(np.bincount(kinds + 1)) - 1)
    table = allow["table"]
    kind = _kinds(text, tok, first)
    typed = _typed_names(data, start, where, chars, tok, kind == TYPED, index)
    width = table.shape[1] - 1  # its last column and row: attributes past the rules', names the schema lacks
    row = np.where(kinds >= 0, kinds, table.shape[0] - 1)[statement]
    rule = table.ravel()[row * table.shape[1] + np.minimum(attribute, width)]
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
            stops = where[comma | (chars == ord(")"))]
            fine[integral] &= ~_real_marked(text, tok[checked][integral], stops)
        named = np.flatnonzero(k == TYPED)
        if len(named):
            name = typed[checked][named]
            fine[named] &= (name >= 0) & allow["entities"][r[named], np.maximum(name, 0)]
        ok[checked] = fine
    suspect[statement[~ok]] = True
    return TextVerdict(schema, known_ids, tuple(ids[suspect].tolist()))


def _structure_of(structure: np.ndarray, start: int, end: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where ``structure[start:end]`` holds a structural character (from ``start``), which, and its quotes."""
    where = np.flatnonzero(structure[start:end].view(bool))
    chars = structure[start:end][where]
    return where, chars, chars == ord("'")


def _stopped(stop: threading.Event | None) -> bool:
    return stop is not None and stop.is_set()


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


def _section(data: bytes, *, exact: bool) -> tuple[int, int] | None:
    """Start and end of the one DATA section: its keywords outside strings (an even number of ``'`` before).

    Not ``exact``: the section ends at the first ENDSEC keyword after DATA, whether or not it lies
    in a string. It lies outside strings when the section holds an even number of ``'``, which
    :func:`screen_text` counts in the section's structure at no cost, where counting them here
    would read the whole file once more (~1 ms on a 1.4 MB file).
    """
    starts = [end for at, end in _keywords(data, b"DATA", 0) if _outside(data, at)]
    if len(starts) != 1:
        return None
    ends = (at for at, _ in _keywords(data, b"ENDSEC", starts[0]) if not exact or _outside(data, at))
    end = next(ends, None)
    return None if end is None else (starts[0], end)


def _outside(data: bytes, at: int) -> bool:
    """Whether ``at`` lies outside strings: an even number of ``'`` before it (``''`` counts two)."""
    return data.count(b"'", 0, at) % 2 == 0


def _keywords(data: bytes, word: bytes, start: int) -> Iterator[tuple[int, int]]:
    """Where ``word;`` stands as a keyword from ``start`` on: its start and the end of its ``;``.

    >>> list(_keywords(b"METADATA; DATA ;", b"DATA", 0))
    [(10, 16)]
    """
    at = data.find(word, start)
    while at >= 0:
        end = at + len(word)
        while end < len(data) and data[end] in WHITESPACE:
            end += 1
        if (at == 0 or not _is_name_byte(data[at - 1])) and data[end : end + 1] == b";":
            yield at, end + 1
        at = data.find(word, at + 1)


def _is_name_byte(byte: int) -> bool:
    return chr(byte).isascii() and (chr(byte).isalnum() or byte == ord("_"))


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
    kind: np.ndarray = _KIND_OF_FIRST[first]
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
    """Which of :func:`_entities` are entities (the rest are defined types), and ``False`` after them.

    The last ``False`` answers index ``-1``, a name the schema lacks.
    """
    schema: Any = ifcopenshell.ifcopenshell_wrapper.schema_by_name(schema_name)
    names = {e.name() for e in schema.entities()}
    return np.array([n in names for n in _entities(schema_name)] + [False], dtype=bool)


def _typed_names(
    data: bytes,
    start: int,
    where: np.ndarray,
    chars: np.ndarray,
    tok: np.ndarray,
    typed: np.ndarray,
    index: dict[bytes, int],
) -> np.ndarray:
    """For each value that starts with a name, the index of the type it names (``-1`` none or not one).

    ``tok`` and ``where`` count from ``start``, the DATA section's first byte in ``data``.
    """
    out = np.full(len(tok), -1, dtype=np.int64)
    at = tok[typed]
    if not len(at):
        return out
    nxt = np.minimum(np.searchsorted(where, at), len(where) - 1)
    opened = (where[nxt] > at) & (chars[nxt] == ord("("))
    named = names_between(data, at + start, where[nxt] + start, index)
    out[typed] = np.where(opened, named, -1)
    return out


def _allowance(schema_name: str, present: np.ndarray) -> dict[str, np.ndarray]:
    """The rules of the entity types ``present`` in the file (indices into :func:`_entities`).

    ``table``: ``(entities + 1, attributes + 1)`` index of each attribute's rule (``-1`` none; the
    last row for a name the schema lacks, the last column for an attribute past all rules); per rule:
    which value ``kinds`` pass, whether it is an ``aggregate``, whether a number must be an
    ``integer``, which ``entities`` it may name.
    """
    entities = _entities(schema_name)
    per_entity = {int(e): rules_of(schema_name, entities[e]) for e in present if e >= 0}
    width = max((r.index + 1 for rs in per_entity.values() for r in rs), default=1)
    table = np.full((len(entities) + 1, width + 1), -1, dtype=np.int64)
    rules: list[Rule] = []
    for e, rs in per_entity.items():
        for rule in rs:
            table[e, rule.index] = len(rules)
            rules.append(rule)
    rows = [_rule_row(schema_name, rule) for rule in rules]
    kinds = np.array([row[0] for row in rows], dtype=bool).reshape(len(rules), OTHER + 1)
    aggregate = np.array([row[1] for row in rows], dtype=bool)
    integer = np.array([row[2] for row in rows], dtype=bool)
    allowed = np.zeros((len(rules), len(entities)), dtype=bool)
    named = [row[3] for row in rows]
    if rows:
        allowed[np.repeat(np.arange(len(rules)), [len(n) for n in named]), np.concatenate(named)] = True
    return {"table": table, "kinds": kinds, "aggregate": aggregate, "integer": integer, "entities": allowed}


@functools.cache
def _rule_row(schema_name: str, rule: Rule) -> tuple[tuple[bool, ...], bool, bool, np.ndarray]:
    """One rule's row of :func:`_allowance`: the value kinds that pass, aggregate, integer, entities named.

    Cached like :func:`schema_rules.rules_of`, whose rules it reads: the schema's, not the file's.
    """
    kinds = [False] * (OTHER + 1)
    for kind in (NULL, OPEN, EMPTY):
        kinds[kind] = True  # whether they fit is decided by the nesting level
    exact = rule.exact
    kinds[REF] = bool(rule.entities)
    kinds[STRING] = str in exact and not rule.entities and rule.kind == "string"
    kinds[NUMBER] = int in exact or float in exact
    kinds[TRUE_FALSE] = bool in exact
    kinds[UNKNOWN] = rule.kind == "logical"
    kinds[ENUM] = rule.kind == "enumeration"
    kinds[TYPED] = bool(rule.entities)
    named = _positions(schema_name, rule.entities) if rule.entities else np.zeros(0, dtype=np.int64)
    return tuple(kinds), rule.aggregate, int in exact and float not in exact, named


@functools.cache
def _positions(schema_name: str, names: frozenset[str]) -> np.ndarray:
    """Indices into :func:`_entities` of the entity types ``names``."""
    position = {name: i for i, name in enumerate(_entities(schema_name))}
    return np.array(sorted(position[n] for n in names if n in position), dtype=np.int64)
