"""Find a space by the name a person types: display name, Name, LongName or GlobalId.

Supervisors name rooms the way the drawings do ("salle de réunion 106", "Коридор", "C01"), in
any case and any language, so matching folds case and Unicode forms instead of looking for
English words. An exact GlobalId always wins, because IFC GlobalIds are case-sensitive and two
may differ only in case; anything else that matches more than one space is ambiguous, and the
error lists the candidates so the person can retype a unique one (the GlobalId always is).
"""

from __future__ import annotations

import contextlib
import difflib
import unicodedata

from birs_core.bim.errors import AmbiguousSpaceError, UnknownSpaceError
from birs_core.bim.model import Building, Space

__all__ = ["describe_space", "normalize_name", "resolve_space", "strip_accents"]


def normalize_name(text: str) -> str:
    """Fold a room name for comparison: Unicode NFKC, case folded, runs of blanks as one space.

    >>> normalize_name("  Salle de  RÉUNION ")
    'salle de réunion'
    >>> normalize_name("Re\\u0301union") == normalize_name("Réunion")
    True
    """
    return " ".join(unicodedata.normalize("NFKC", text).casefold().split())


def strip_accents(text: str) -> str:
    """``text`` without combining marks, for people who type "reunion" for "Réunion".

    >>> strip_accents("salle de réunion")
    'salle de reunion'
    """
    return "".join(c for c in unicodedata.normalize("NFD", text) if not unicodedata.combining(c))


def describe_space(building: Building, space: Space) -> str:
    """One line naming a space unambiguously, for error messages and tables."""
    parts = [space.display_name]
    if space.name and space.name != space.display_name:
        parts.append(f"Name {space.name!r}")
    if space.storey is not None:
        with contextlib.suppress(KeyError):  # a storey the model does not list: leave it out
            parts.append(f"on {building.storey(space.storey).name}")
    return f"{' '.join(parts)} [{space.global_id}]"


def _keys(space: Space) -> set[str]:
    names = {space.display_name, space.name, space.global_id}
    if space.long_name is not None:
        names.add(space.long_name)
    return {normalize_name(n) for n in names if n}


def resolve_space(building: Building, query: str, *, max_suggestions: int = 8) -> Space:
    """The one space ``query`` names.

    Names are compared after :func:`normalize_name`; only when nothing matches that way are
    accents ignored too ("reunion" finds "Réunion"). Raises :class:`UnknownSpaceError` (with at
    most ``max_suggestions`` near names) when none matches and :class:`AmbiguousSpaceError`
    (with every match) when several do.
    """
    for space in building.spaces:
        if space.global_id == query.strip():
            return space
    wanted = normalize_name(query)
    matches = [s for s in building.spaces if wanted and wanted in _keys(s)]
    if not matches:
        bare = strip_accents(wanted)
        matches = [s for s in building.spaces if bare and bare in {strip_accents(k) for k in _keys(s)}]
    if len(matches) == 1:
        return matches[0]
    if matches:
        listing = "; ".join(describe_space(building, s) for s in matches)
        raise AmbiguousSpaceError(
            f"room {query!r} is ambiguous, {len(matches)} spaces match: {listing}. "
            "Give the Name or the GlobalId.",
            query,
            tuple(s.global_id for s in matches),
        )
    near = _nearest(building, wanted, max_suggestions)
    if near:
        hint = "did you mean: " + "; ".join(describe_space(building, s) for s in near)
    elif building.spaces:
        hint = "the building has no room of a similar name"
    else:
        hint = "the building has no spaces"
    raise UnknownSpaceError(
        f"no room {query!r} in {building.name or 'the building'}: {hint}",
        query,
        tuple(s.global_id for s in near),
    )


def _nearest(building: Building, wanted: str, limit: int) -> list[Space]:
    """Spaces whose names contain the query, else those difflib finds close, best first."""
    if not wanted:
        return []
    containing = [s for s in building.spaces if any(wanted in key for key in _keys(s))]
    if containing:
        return containing[:limit]
    by_key: dict[str, list[Space]] = {}
    for space in building.spaces:
        for key in _keys(space):
            by_key.setdefault(key, []).append(space)
    close = difflib.get_close_matches(wanted, list(by_key), n=limit, cutoff=0.6)
    found: dict[str, Space] = {}
    for key in close:
        for space in by_key[key]:
            found.setdefault(space.global_id, space)
    return list(found.values())[:limit]
