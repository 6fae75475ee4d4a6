"""Tunables of the IFC → building-model extraction, with their defaults in one place."""

from __future__ import annotations

import re
from dataclasses import dataclass

from birs_core.bim.errors import IfcImportError

DEFAULT_GLASS_PATTERNS: tuple[str, ...] = (
    r"glas",  # glass, glazing, glazed (en), Glas, Verglasung (de)
    r"verre",  # fr
    r"vitr",  # vitrage (fr), vitrina, vitreous
    r"vidrio",  # es
    r"vetr",  # vetro, vetrata (it)
    r"стекл",  # стекло, стеклянный (ru)
    r"szk[lł]o",  # pl
)
"""Material-name patterns (case-insensitive regular expressions) that mark a wall as glass."""

DEFAULT_NOT_GLASS_PATTERNS: tuple[str, ...] = (
    r"fib(?:er|re)[ -]?glas",  # fiberglass insulation batts (en)
    r"glass?[ -]?(?:wool|fib)",  # glass wool, glass fibre (en), Glaswolle, Glasfaser (de)
    r"laine de verre",  # fr
    r"стекловат",  # ru
    r"glasschaum|foam ?glass|cellular glass",  # foamed-glass insulation boards
)
"""Patterns that look like glass but are opaque insulation: checked before the glass patterns."""


@dataclass(frozen=True, slots=True)
class ExtractOptions:
    """How the extraction reads geometry and decides what it cannot read directly."""

    glass_patterns: tuple[str, ...] = DEFAULT_GLASS_PATTERNS  # regex, case-insensitive
    not_glass_patterns: tuple[str, ...] = DEFAULT_NOT_GLASS_PATTERNS  # opaque look-alikes, checked first
    passage_min_width: float = 0.6  # shortest open shared edge that counts as a passage [m]
    adjacency_tolerance: float = 0.05  # gap still counted as "touching" between spaces [m]
    wall_search_distance: float = 0.1  # how far from a space's edge a bounding wall may stand [m]
    wall_min_overlap: float = 0.5  # shortest run along a space's edge that makes a wall bounding [m]
    door_probe_distances: tuple[float, ...] = (0.25, 0.5, 0.8, 1.2)  # beyond the wall face [m]
    area_tolerance: float = 0.05  # relative footprint vs NetFloorArea disagreement worth a warning
    threads: int = 0  # geometry threads; 0 means one per CPU
    band_min: float = 0.1  # bottom of the robot's height band above a storey's floor (as the map's) [m]
    band_max: float = 1.8  # top of the height band [m]
    glass_tolerance: float = (
        0.3  # host wall left in the band by a glass opening that still reads as glass [m]
    )

    def __post_init__(self) -> None:
        for pattern in (*self.glass_patterns, *self.not_glass_patterns):
            try:
                re.compile(pattern)
            except re.error as exc:
                raise IfcImportError(
                    f"glass pattern {pattern!r} is not a valid regular expression: {exc}"
                ) from exc
        positives = {
            "passage_min_width": self.passage_min_width,
            "wall_search_distance": self.wall_search_distance,
            "wall_min_overlap": self.wall_min_overlap,
            "area_tolerance": self.area_tolerance,
        }
        for name, value in positives.items():
            if not value > 0:
                raise IfcImportError(f"extract option {name} must be positive, got {value}")
        if not 0 <= self.band_min < self.band_max or self.glass_tolerance < 0:
            raise IfcImportError("extract options need 0 <= band_min < band_max and glass_tolerance >= 0")
        if self.adjacency_tolerance < 0 or self.threads < 0:
            raise IfcImportError("extract options adjacency_tolerance and threads must not be negative")
        if not self.door_probe_distances or min(self.door_probe_distances) <= 0:
            raise IfcImportError("door_probe_distances must be a non-empty list of positive distances")

    def is_glass_material(self, name: str) -> bool:
        """Whether a material name means glass: a glass pattern matches and no opaque look-alike does.

        >>> options = ExtractOptions()
        >>> [options.is_glass_material(n) for n in ("Verre feuilleté", "Fiberglass Batt", "Стекло", "Béton")]
        [True, False, True, False]
        """
        if _any_match(self.not_glass_patterns, name):
            return False
        return _any_match(self.glass_patterns, name)


def _any_match(patterns: tuple[str, ...], name: str) -> bool:
    return any(re.search(p, name, re.IGNORECASE) for p in patterns)
