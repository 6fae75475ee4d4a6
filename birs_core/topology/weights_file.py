"""The weights file: TOML, one table per term, checked against :class:`WeightsConfig` field by field.

Its schema is the config itself: table ``area`` key ``weights`` is the field ``area_weights``. A
missing key keeps the paper's default; an unknown table or key, a wrong type, a negative or
non-finite value, or thresholds that do not increase is refused with a message naming the field
(``area.thresholds_m2``), because a typo silently ignored would plan through a hazard.
``default_weights.toml`` beside this module is the paper's file; it is what
:func:`dump_weights` writes for the defaults, and a test keeps the two identical.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import fields
from importlib import resources
from pathlib import Path
from typing import Any

from birs_core.topology.errors import WeightsError
from birs_core.topology.weights import WeightsConfig

_DEFAULTS = WeightsConfig()

__all__ = ["default_weights_text", "dump_weights", "load_weights", "parse_weights"]

_COMMENTS = {
    "material": "w_m: the bounding walls' material",
    "area": "w_a: the floor area [m²], one weight per band",
    "scan": "w_s: days since the last scan [d]; stale rooms are cheaper, so missions collect data",
    "hazard": "w_h: an active construction activity in the space",
    "hyperedge": "w_d: crossing a door (push into the leaf's swing side, pull out of it), a passage, a ramp or lift",
    "warning": "warn when the optimal path is heavier than this (it warns on any hazard anyway)",
}


def _tables() -> dict[str, list[str]]:
    """Table name → its keys, in the order of the config's fields."""
    tables: dict[str, list[str]] = {}
    for f in fields(WeightsConfig):
        table, _, key = f.name.partition("_")
        tables.setdefault(table, []).append(key)
    return tables


def parse_weights(text: str, source: str = "weights file") -> WeightsConfig:
    """The configuration a weights file's text describes; ``source`` prefixes every error.

    >>> parse_weights("[hazard]\\nactive = 1000").hazard_active
    1000.0
    >>> parse_weights("[area]\\nthresholds_m2 = [100, 50]")
    Traceback (most recent call last):
    ...
    birs_core.topology.errors.WeightsError: weights file: area.thresholds_m2: thresholds must be strictly increasing, got [100.0, 50.0]
    """
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise WeightsError(f"{source}: not valid TOML: {exc}", "") from exc
    tables = _tables()
    values: dict[str, Any] = {}
    for table, body in document.items():
        if table not in tables:
            raise WeightsError(
                f"{source}: unknown table [{table}]; expected one of {', '.join(tables)}", table
            )
        if not isinstance(body, dict):
            raise WeightsError(f"{source}: {table} must be a table [{table}], got {body!r}", table)
        for key, value in body.items():
            where = f"{table}.{key}"
            if key not in tables[table]:
                raise WeightsError(
                    f"{source}: unknown field {where}; [{table}] has {', '.join(tables[table])}", where
                )
            name = f"{table}_{key}"
            plural = isinstance(getattr(_DEFAULTS, name), tuple)
            values[name] = _number_or_list(value, where, source, plural=plural)
    try:
        return WeightsConfig(**values)
    except WeightsError as exc:
        raise WeightsError(f"{source}: {exc}", exc.field) from None


def _number_or_list(value: object, where: str, source: str, *, plural: bool) -> float | tuple[float, ...]:
    """A TOML number as float, or an array of numbers as a tuple of floats."""

    def number(v: object) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise WeightsError(f"{source}: {where}: expected a number, got {v!r}", where)
        return float(v)

    if plural:
        if not isinstance(value, list):
            raise WeightsError(f"{source}: {where}: expected an array of numbers, got {value!r}", where)
        return tuple(number(v) for v in value)
    return number(value)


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
        "# Values are finite and >= 0; thresholds increase; a value equal to a threshold falls in",
        "# the band above it. A missing key keeps its default.",
    ]
    for table, keys in _tables().items():
        lines += ["", f"# {_COMMENTS[table]}", f"[{table}]"]
        lines += [f"{key} = {_format(getattr(config, f'{table}_{key}'))}" for key in keys]
    return "\n".join(lines) + "\n"


def default_weights_text() -> str:
    """The paper's weights file, as shipped in the package."""
    return resources.files("birs_core.topology").joinpath("default_weights.toml").read_text(encoding="utf-8")
