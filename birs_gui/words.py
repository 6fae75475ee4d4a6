"""Plain words for what the supervisor reads: each weight, each term of a path's weight, each band.

A site supervisor knows buildings, not the paper's symbols: the editor says "Room has a glass
wall", not ``material.glass``; a path reads "cost 566: 500 for construction activity, ...", not
``w_h 500``. The keys here are the protocol's (``WeightsConfig`` field names, breakdown terms), and a
test checks that every one has its words.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Sequence
from dataclasses import dataclass

from birs_core.protocol.cost_words import TERMS, cost_words

__all__ = [
    "EVENTS",
    "STATES",
    "TERMS",
    "WEIGHTS",
    "WeightWords",
    "band_names",
    "cost_words",
    "event_line",
    "plain",
    "state_words",
]


@dataclass(frozen=True, slots=True)
class WeightWords:
    """How the editor names one weight or threshold."""

    label: str  # what the box is called
    unit: str  # "points" for a cost, "m²" or "days" for a threshold
    help: str  # one line under the box


WEIGHTS: dict[str, WeightWords] = {
    "material_glass": WeightWords(
        "Room has a glass wall", "points",
        "The lidar sees through glass, so the robot localises worse there: higher avoids such rooms.",
    ),
    "material_other": WeightWords(
        "Room has only solid walls", "points", "Cost of a room whose walls the lidar sees (concrete, brick, plaster).",
    ),
    "area_thresholds_m2": WeightWords(
        "Room size limits", "m²", "Floor areas where the size cost changes; '50, 100' makes three sizes.",
    ),
    "area_weights": WeightWords(
        "Cost by room size", "points", "One cost per size, smallest first: large rooms take longer to cross.",
    ),
    "scan_thresholds_days": WeightWords(
        "Scan age limits", "days", "Days since the last scan where the scan cost changes; '7, 14' makes three ages.",
    ),
    "scan_weights": WeightWords(
        "Cost by time since the last scan", "points",
        "One cost per age, freshest first: low costs for old scans send the robot where data is due.",
    ),
    "scan_never": WeightWords(
        "Never scanned", "points", "Cost of a room with no scan on record; 0 makes it the most attractive.",
    ),
    "hazard_active": WeightWords(
        "Construction activity in the room (hazard)", "points",
        "Added to a room marked as a hazard: high enough, routes go round it.",
    ),
    "hyperedge_push": WeightWords(
        "Door opens away from the robot (push)", "points", "Cost of passing a door the robot pushes open.",
    ),
    "hyperedge_pull": WeightWords(
        "Door opens towards the robot (pull)", "points", "Cost of passing a door that must be pulled open: harder.",
    ),
    "hyperedge_neutral": WeightWords(
        "Sliding, swinging or unknown door", "points", "Cost of a door with no push or pull side.",
    ),
    "hyperedge_passage": WeightWords(
        "Open passage (no door)", "points", "Cost of going through an opening without a door.",
    ),
    "hyperedge_vertical": WeightWords(
        "Ramp or lift", "points", "Cost of taking a passable ramp or lift to another level.",
    ),
    "warning_max_path_weight": WeightWords(
        "Warn when a route costs more than", "points",
        "A route above this cost shows the warning banner, as a hazard on the way does.",
    ),
}  # fmt: skip
"""``WeightsConfig`` field name → its words."""

EVENTS: dict[str, str] = {
    "ack": "Done",
    "error": "Not done",
    "arrived": "Arrived",
    "failed": "Could not finish",
    "stopped": "Stopped",
    "blocked": "Held up",
    "replanned": "Took another way",
    "emergency_stop": "Stopped for an obstacle close ahead",
    "hazard_warning": "Hazard on the way",
    "warning": "Warning",
    "scanned": "Scanned",
    "waiting_lift": "Waiting at the lift",
    "storey_changed": "Changed floor",
    "recorded": "Saved",
    "compared": "Compared with the model",
}
"""An event's kind (the protocol's ``EVENT_KINDS``) → how the message line starts."""

STATES: dict[str, str] = {
    "idle": "idle",
    "planning": "planning",
    "moving": "moving",
    "blocked": "held up",
    "arrived": "arrived",
    "failed": "could not finish",
    "stopped": "stopped",
    "waiting_lift": "waiting at the lift",
}
"""The robot's ``status.state`` (the protocol's ``STATES``) → the status line's first word."""


def state_words(state: str) -> str:
    """The robot's state in words: ``waiting_lift`` → ``waiting at the lift``."""
    return STATES.get(state, state.replace("_", " "))


_SAVED_TO = re.compile(r"\(saved to [^\s()]+")


def event_line(kind: str, message: str) -> str:
    """An event as the message line shows it: ``Hazard on the way: the route crosses …``.

    >>> event_line("ack", "goal CORRIDOR EST")
    'Done: goal CORRIDOR EST'
    >>> event_line("storey_changed", "")
    'Changed floor'
    >>> event_line("arrived", "arrived at CORRIDOR EST")
    'Arrived at CORRIDOR EST'
    >>> event_line("scanned", "scanned 2026-12-13: BUREAU 101 (saved to sample.site.json)")
    'Scanned 2026-12-13: BUREAU 101 (saved)'
    """
    message = _SAVED_TO.sub("(saved", message)  # the file's name is for experts (birs missions, the docs)
    lead = EVENTS.get(kind, kind.replace("_", " ").capitalize())
    if message.lower().startswith(lead.lower()):  # "stopped by the supervisor" says it already
        return message[:1].upper() + message[1:]
    return f"{lead}: {message}" if message else lead


def _days(d: float) -> str:
    """``14`` → ``2 weeks``, ``10`` → ``10 days``, ``7`` → ``1 week``."""
    if d and d % 7 == 0:
        weeks = int(d // 7)
        return f"{weeks} week{'s' if weeks > 1 else ''}"
    return f"{d:g} day{'s' if d != 1 else ''}"


def band_names(name: str, thresholds: Sequence[float]) -> list[str]:
    """The bands that ``thresholds`` of ``area_weights`` or ``scan_weights`` make, in words.

    >>> band_names("scan_weights", (7, 14))
    ['Scanned less than 1 week ago', 'Not scanned for 1–2 weeks', 'Not scanned for over 2 weeks']
    >>> band_names("area_weights", (50, 100))
    ['Under 50 m²', '50–100 m²', 'Over 100 m²']
    """
    t = list(thresholds)
    if not t:
        return ["Any"]
    if name == "scan_weights":
        names = [f"Scanned less than {_days(t[0])} ago"]
        for a, b in itertools.pairwise(t):
            same = a % 7 == 0 and b % 7 == 0 and a and b
            low = f"{a // 7:g}" if same else _days(a)
            names.append(f"Not scanned for {low}–{_days(b)}")
        return [*names, f"Not scanned for over {_days(t[-1])}"]
    names = [f"Under {t[0]:g} m²"]
    names += [f"{a:g}–{b:g} m²" for a, b in itertools.pairwise(t)]
    return [*names, f"Over {t[-1]:g} m²"]


def plain(message: str) -> str:
    """An error of the weights codec with every weights-file path replaced by its words.

    >>> plain("scan.weights: needs 3 values, one per band of scan.thresholds_days, got 2")
    '“Cost by time since the last scan”: needs 3 values, one per band of “Scan age limits”, got 2'
    """
    for name, words in sorted(WEIGHTS.items(), key=lambda item: -len(item[0])):
        table, _, key = name.partition("_")
        message = message.replace(f"{table}.{key}", f"“{words.label}”")
    return message
