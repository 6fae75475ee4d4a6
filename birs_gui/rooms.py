"""Finding the room a supervisor types in **Go to**: any case, its display name, Name, LongName or number.

The robot resolves room names the same way (``birs plan --to``); the dashboard does it itself, on
the building reply it already holds, so that a typed name is answered as it is typed: one room
is chosen, several are offered as candidates, none is said so. Nothing is ever silently ignored.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = ["RoomMatch", "match_room"]

MAX_CANDIDATES = 8  # candidates offered at most


@dataclass(frozen=True, slots=True)
class RoomMatch:
    """What a typed text designates."""

    room: str | None  # the GlobalId chosen, when exactly one room is meant
    candidates: tuple[str, ...]  # drop-down labels to choose from, when several could be meant
    exact: bool  # the candidates all carry the typed name exactly (ambiguous), not only contain it


def _names(room: Mapping[str, Any]) -> list[str]:
    return [
        str(n).casefold()
        for n in (room["display_name"], room["name"], room["long_name"], room["global_id"])
        if n
    ]


def match_room(text: str, rooms: Sequence[Mapping[str, Any]], labels: Mapping[str, str]) -> RoomMatch:
    """The room ``text`` names among ``rooms``; ``labels`` maps drop-down labels to GlobalIds.

    >>> rooms = [{"display_name": "Seminarraum", "name": "1.03", "long_name": "Seminarraum", "global_id": "g1"},
    ...          {"display_name": "WC Damen", "name": "1.05", "long_name": "WC Damen", "global_id": "g2"},
    ...          {"display_name": "WC Damen", "name": "2.05", "long_name": "WC Damen", "global_id": "g3"}]
    >>> labels = {"Seminarraum": "g1", "WC Damen (1.05)": "g2", "WC Damen (2.05)": "g3"}
    >>> match_room("seminarraum", rooms, labels).room
    'g1'
    >>> match_room("2.05", rooms, labels).room
    'g3'
    >>> match_room("wc damen", rooms, labels)
    RoomMatch(room=None, candidates=('WC Damen (1.05)', 'WC Damen (2.05)'), exact=True)
    >>> match_room("semi", rooms, labels)
    RoomMatch(room=None, candidates=('Seminarraum',), exact=False)
    >>> match_room("Küche", rooms, labels)
    RoomMatch(room=None, candidates=(), exact=False)
    """
    key = " ".join(text.split()).casefold()
    if not key:
        return RoomMatch(None, (), False)
    by_label = {label.casefold(): gid for label, gid in labels.items()}
    if key in by_label:
        return RoomMatch(by_label[key], (), True)
    label_of = {gid: label for label, gid in labels.items()}
    exact = [r["global_id"] for r in rooms if key in _names(r)]
    if len(exact) == 1:
        return RoomMatch(exact[0], (), True)
    if exact:
        return RoomMatch(None, tuple(sorted(label_of[g] for g in exact))[:MAX_CANDIDATES], True)
    partial = sorted(
        label_of[r["global_id"]]
        for r in rooms
        if any(key in n for n in _names(r)) or key in label_of[r["global_id"]].casefold()
    )
    return RoomMatch(None, tuple(partial[:MAX_CANDIDATES]), False)
