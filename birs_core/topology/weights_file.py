"""The weights file: TOML, one table per term, checked against :class:`WeightsConfig` field by field.

Its schema is the config itself: table ``area`` key ``weights`` is the field ``area_weights``,
read by the protocol's one weights codec (``protocol.weights.config_from_tables``). A missing key
keeps the paper's default; an unknown table or key, a wrong type, a negative, non-finite or too
large value, or thresholds that do not increase is refused with a message naming the field
(``area.thresholds_m2``), because a typo silently ignored would plan through a hazard.
``default_weights.toml`` beside this module is the paper's file; it is what
:func:`dump_weights` writes for the defaults, and a test keeps the two identical.
"""

from __future__ import annotations

import math
import tomllib
from importlib import resources
from pathlib import Path

from birs_core.protocol.errors import WeightsError
from birs_core.protocol.weights import MAX_WEIGHT, TABLES, WeightsConfig, config_from_tables

__all__ = ["default_weights_text", "dump_weights", "load_weights", "parse_weights"]

_COMMENTS = {
    "material": "w_m: the bounding walls' material",
    "area": "w_a: the floor area [m²], one weight per band",
    "scan": "w_s: days since the last scan [d]; stale rooms are cheaper, so missions collect data",
    "hazard": "w_h: an active construction activity in the space",
    "hyperedge": "w_d: crossing a door (push into the leaf's swing side, pull out of it), a passage, a ramp or lift",
    "warning": "warn when the optimal path is heavier than this (it warns on any hazard anyway)",
}


def parse_weights(text: str, source: str = "weights file") -> WeightsConfig:
    """The configuration a weights file's text describes; ``source`` prefixes every error.

    >>> parse_weights("[hazard]\\nactive = 1000").hazard_active
    1000.0
    >>> parse_weights("[area]\\nthresholds_m2 = [100, 50]")
    Traceback (most recent call last):
    ...
    birs_core.protocol.errors.WeightsError: weights file: area.thresholds_m2: thresholds must be strictly increasing, got [100.0, 50.0]
    """
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise WeightsError(f"{source}: not valid TOML: {exc}", "") from exc
    except (ValueError, RecursionError) as exc:  # an integer of thousands of digits, arrays nested too deep
        reason = "too deeply nested" if isinstance(exc, RecursionError) else str(exc).split(";")[0]
        raise WeightsError(f"{source}: not a usable weights file: {reason}", "") from None
    try:
        return config_from_tables(document)
    except WeightsError as exc:
        raise WeightsError(f"{source}: {exc}", exc.field) from None


def load_weights(path: Path) -> WeightsConfig:
    """Read and check the weights file at ``path``."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise WeightsError(f"{path}: cannot read the weights file: {exc.strerror or exc}", "") from exc
    except UnicodeDecodeError as exc:
        raise WeightsError(f"{path}: the weights file is not UTF-8 text", "") from exc
    return parse_weights(text, str(path))


def _format(value: float | tuple[float, ...]) -> str:
    def one(v: float) -> str:
        return repr(float(v)) if math.isfinite(v) else str(v)

    if isinstance(value, tuple):
        return "[" + ", ".join(one(v) for v in value) + "]"
    return one(value)


def dump_weights(config: WeightsConfig) -> str:
    """The weights file of ``config``, commented, that :func:`parse_weights` reads back equal."""
    lines = [
        "# BIRS site weights (Karimi et al., Semantic Navigation Using Building Information on",
        "# Construction Sites): W_V = w_m + w_a + w_s + w_h per space, W_E = w_d per hyperedge,",
        "# path weight W = sum of W_V over every space (start and end included) + sum of W_E.",
        f"# Values are finite, >= 0 and at most {MAX_WEIGHT:g}; thresholds increase; a value equal to",
        "# a threshold falls in the band above it. A missing key keeps its default.",
    ]
    for table, keys in TABLES.items():
        lines += ["", f"# {_COMMENTS[table]}", f"[{table}]"]
        lines += [f"{key} = {_format(getattr(config, f'{table}_{key}'))}" for key in keys]
    return "\n".join(lines) + "\n"


def default_weights_text() -> str:
    """The paper's weights file, as shipped in the package."""
    return resources.files("birs_core.topology").joinpath("default_weights.toml").read_text(encoding="utf-8")
