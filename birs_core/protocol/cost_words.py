"""A route's or a room's cost in words, for the dashboard and the command line alike.

A site supervisor knows buildings, not the paper's symbols: a path reads "cost 566 = 500 for
construction activity + ...", not ``w_h 500``. The keys are the planner's breakdown terms; the
JSON output and the protocol keep them.
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["TERMS", "cost_words"]

TERMS: dict[str, str] = {
    "w_m": "walls (glass costs more)",
    "w_a": "room sizes",
    "w_s": "time since the last scans",
    "w_h": "construction activity",
    "w_d": "doors to open",
}
"""A path's breakdown term → what it adds up."""


def cost_words(total: float, breakdown: Mapping[str, float]) -> str:
    """A path's or a room's cost in words, the largest part first, parts of 0 left out.

    >>> cost_words(566, {"w_m": 12, "w_a": 28, "w_s": 20, "w_h": 500, "w_d": 6})
    'cost 566 = 500 for construction activity + 28 for room sizes + 20 for time since the last scans + 12 for walls (glass costs more) + 6 for doors to open'
    >>> cost_words(0, {"w_m": 0})
    'cost 0'
    """
    parts = sorted(((v, k) for k, v in breakdown.items() if v), key=lambda p: -p[0])
    return " + ".join([f"cost {total:g}", *(f"{v:g} for {TERMS.get(k, k)}" for v, k in parts)]).replace(
        " + ", " = ", 1
    )
