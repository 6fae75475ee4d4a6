"""Look up, in bulk, the names an IFC-SPF text writes between given byte offsets.

The type check's screen (:mod:`birs_core.bim.spf_screen`) needs the entity name of every
statement (``#12=IFCWALL(...)``) and the type name of every typed value (``IFCLABEL('x')``):
10⁵ names on a 4 MB Revit export, among which only ~100 differ. Cutting each out as a ``bytes``
object and looking it up cost ~0.4 µs a name, a fifth of the screen (AC22: 7 ms of its ~35).

:func:`names_between` reads each name instead as up to six 8-byte words, one numpy gather per
word over all names at once, its bytes past the name masked off: the words and the length *are*
the name, byte for byte. Names are grouped by a hash of those words in a table indexed by the
hash's top bits, and every name is compared, word for word, with the one its slot holds. Only
one name per group is cut out and looked up, so each distinct name costs one dictionary
lookup. A name that shares a slot with a different name (a hash collision), one longer than
48 bytes, or one too near the end of the text to read six words, is looked up one by one, as
before. Either way, the answer is exactly the one-by-one lookup's (the tests compare them).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = ["names_between"]

Indices = npt.NDArray[np.int64]

WHITESPACE = b" \t\r\n"
_MAX_WORDS = 6  # names of up to 48 bytes are read as words; IFC4's longest entity name has 46
_SLOT_BITS = 20  # ~100 distinct names in 2²⁰ slots: a collision is rare, and only slows its names
_MIX = np.uint64(0x9E3779B97F4A7C15)  # Fibonacci hashing's multiplier, 2⁶⁴ / golden ratio
_MASKS = np.array([(1 << (8 * kept)) - 1 for kept in range(9)], dtype=np.uint64)
"""A little-endian word's first ``kept`` bytes."""


def names_between(data: bytes, starts: Indices, ends: Indices, index: dict[bytes, int]) -> Indices:
    """``index``'s entry for each name ``data[s:e]`` (SPF spelling, whitespace around allowed), else -1.

    An empty or reversed span (``e <= s``) names nothing: -1.
    """
    out = np.full(len(starts), -1, dtype=np.int64)
    lengths = ends - starts
    present = lengths > 0
    fits = present & (lengths <= 8 * _MAX_WORDS) & (starts >= 0) & (starts + 8 * _MAX_WORDS <= len(data))
    one_by_one = [np.flatnonzero(present & ~fits)]
    at = np.flatnonzero(fits)
    if len(at):
        grouped, missed = _grouped(data, starts[at], lengths[at], index)
        out[at] = grouped
        one_by_one.append(at[missed])
    rest = np.concatenate(one_by_one)
    if len(rest):
        out[rest] = _looked_up(_slices(data, starts[rest], ends[rest]), index)
    return out


def _grouped(
    data: bytes, starts: Indices, lengths: Indices, index: dict[bytes, int]
) -> tuple[Indices, npt.NDArray[np.bool_]]:
    """The lookup of names of 1–48 bytes by group, and which names it missed (a hash collision)."""
    words = np.ndarray((len(data) - 7,), dtype="<u8", buffer=data, strides=(1,))  # one at every byte
    keys = []
    hashed = lengths.astype(np.uint64)
    for k in range(-(-int(lengths.max()) // 8)):
        key = words[starts + 8 * k] & _MASKS[np.clip(lengths - 8 * k, 0, 8)]
        keys.append(key)
        hashed = (hashed * _MIX) ^ key  # wraps around: uint64 arithmetic is modulo 2⁶⁴
    slot = ((hashed * _MIX) >> np.uint64(64 - _SLOT_BITS)).astype(np.intp)
    table = np.empty(1 << _SLOT_BITS, dtype=np.intp)  # only the slots written are read
    table[slot] = np.arange(len(starts))  # each slot holds one of its names, whichever
    held = table[slot]
    same = lengths == lengths[held]
    for key in keys:
        same &= key == key[held]
    firsts = np.flatnonzero(np.bincount(held[same], minlength=len(starts)))
    code = np.full(len(starts), -1, dtype=np.int64)
    code[firsts] = _looked_up(_slices(data, starts[firsts], starts[firsts] + lengths[firsts]), index)
    return np.where(same, code[held], -1), ~same


def _slices(data: bytes, starts: Indices, ends: Indices) -> list[bytes]:
    """``data[s:e]`` for each pair of ``starts`` and ``ends``."""
    return list(map(data.__getitem__, map(slice, starts.tolist(), ends.tolist())))


def _looked_up(names: list[bytes], index: dict[bytes, int]) -> Indices:
    """The index of each of ``names`` (whitespace around allowed, any case) in ``index``, else -1.

    Each distinct name is looked up once.
    """
    codes = {name: i for i, name in enumerate(dict.fromkeys(names))}
    known = np.array([index.get(n.strip(WHITESPACE).upper(), -1) for n in codes] + [-1], dtype=np.int64)
    which = np.fromiter(map(codes.__getitem__, names), dtype=np.int64, count=len(names))
    found: Indices = known[which]
    return found
