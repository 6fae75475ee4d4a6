"""The site weights as they travel: :class:`WeightsConfig`, its tables, and the one codec for them.

Every weight and threshold of Karimi et al., §III is a field ``<table>_<key>`` of
:class:`WeightsConfig`; the weights file (TOML), the ``weights`` object of the protocol (JSON)
and the dashboard's editor all lay them out as the same tables (``{"area": {"weights": [2, 8,
12]}}``, :data:`WeightsJson`) and read them through :func:`config_from_tables`, so a rule holds
in all three at once. This module is pure Python: the dashboard uses it without loading the
planner (``topology.weights`` computes the weights of a map and re-exports the config).

Every value is finite and >= 0, and every cost (what a room or a door adds to a path, all but
the thresholds and the warning level) is at most :data:`MAX_WEIGHT`: a path's weight is a sum
over its rooms and doors, and bounded terms keep any sum far from overflowing (with 1e308 every
plan would fail with a misleading "does not reach").

>>> config_from_tables({"hazard": {"active": 1000}}).hazard_active
1000.0
>>> weights_json(WeightsConfig())["area"]["weights"]
[2.0, 8.0, 12.0]
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, fields
from numbers import Real
from typing import Any

from birs_core.protocol.errors import MessageError, WeightsError

__all__ = [
    "MAX_WEIGHT",
    "SUMMED",
    "TABLES",
    "WeightsConfig",
    "WeightsJson",
    "config_from_tables",
    "field_path",
    "is_plural",
    "weights_config",
    "weights_json",
    "weights_problems",
]

MAX_WEIGHT = 1e9
"""The largest cost a room or door term may have. A path of a million rooms then weighs at most
5e15: no overflow, and integer weights still add up exactly in float64 (up to 2**53 ≈ 9e15)."""

WeightsJson = dict[str, dict[str, float | list[float]]]
"""The weights as the weights file lays them out: ``{"area": {"weights": [2, 8, 12]}, ...}``.

A table or key left out keeps the paper's default.
"""


@dataclass(frozen=True, slots=True)
class WeightsConfig:
    """Every weight and threshold, named ``<table>_<key>`` after its place in the weights file."""

    material_glass: float = 12.0  # w_m when any bounding wall is glass: invisible to the lidar
    material_other: float = 4.0  # w_m otherwise
    area_thresholds_m2: tuple[float, ...] = (50.0, 100.0)  # band edges of the floor area [m²]
    area_weights: tuple[float, ...] = (2.0, 8.0, 12.0)  # w_a per band, one more than thresholds
    scan_thresholds_days: tuple[float, ...] = (7.0, 14.0)  # band edges of the scan age [d]
    scan_weights: tuple[float, ...] = (10.0, 6.0, 0.0)  # w_s per band: fresh rooms cost more
    scan_never: float = 0.0  # w_s of a space never scanned: as stale as can be
    hazard_active: float = 500.0  # w_h of a space with an active construction activity
    hyperedge_push: float = 2.0  # w_d to push a door: enter the side its leaf swings into
    hyperedge_pull: float = 6.0  # w_d to pull a door
    hyperedge_neutral: float = 4.0  # w_d of a door with no push/pull side (not in the paper)
    hyperedge_passage: float = 0.0  # w_d of an open passage: nothing to open
    hyperedge_vertical: float = 0.0  # w_d of a passable ramp or lift (not in the paper)
    warning_max_path_weight: float = 500.0  # a path heavier than this warns, as a hazard does

    def __post_init__(self) -> None:
        """Refuse the first of :func:`weights_problems`, then make every value a float."""
        problems = weights_problems({f.name: getattr(self, f.name) for f in fields(self)})
        if problems:
            name, message = next(iter(problems.items()))
            raise WeightsError(message, field_path(name))
        for f in fields(self):
            value = getattr(self, f.name)
            # numpy scalars and ints become floats, so configs compare and print alike
            normal = tuple(float(v) for v in value) if isinstance(f.default, tuple) else float(value)
            object.__setattr__(self, f.name, normal)


SUMMED = frozenset(
    (
        "material_glass", "material_other", "area_weights", "scan_weights", "scan_never", "hazard_active",
        "hyperedge_push", "hyperedge_pull", "hyperedge_neutral", "hyperedge_passage", "hyperedge_vertical",
    )
)  # fmt: skip
"""The fields whose values add up along a path (bounded by :data:`MAX_WEIGHT`); thresholds and
the warning level are only compared."""


_BANDS = (("area_thresholds_m2", "area_weights"), ("scan_thresholds_days", "scan_weights"))
"""Each band table's thresholds and its weights, one more than the thresholds."""


def weights_problems(values: Mapping[str, object], unknown: Collection[str] = ()) -> dict[str, str]:
    """Every reason a :class:`WeightsConfig` of ``values`` is refused, by field name, field order first.

    ``values`` maps field names to values; one left out keeps its default. A field in ``unknown``
    (a box of the dashboard that does not parse) is checked neither alone nor against its band
    partner, so that its default does not stand in for what was typed. The config raises the
    first reason; the dashboard's editor shows them all at once, each beside its own box.

    >>> for name, why in weights_problems({"hazard_active": -1, "area_thresholds_m2": (100, 50),
    ...                                    "scan_weights": (1,)}).items():
    ...     print(name, "|", why)
    hazard_active | hazard.active: every value must be a finite number >= 0, got -1
    area_thresholds_m2 | area.thresholds_m2: thresholds must be strictly increasing, got [100.0, 50.0]
    scan_weights | scan.weights: needs 3 values, one per band of scan.thresholds_days, got 1
    """
    problems: dict[str, str] = {}
    for f in fields(WeightsConfig):
        if f.name not in unknown:
            problem = _value_problem(f.name, values.get(f.name, f.default), isinstance(f.default, tuple))
            if problem is not None:
                problems[f.name] = problem
    defaults = {f.name: f.default for f in fields(WeightsConfig)}
    for thresholds_name, weights_name in _BANDS:
        if {thresholds_name, weights_name} & (set(problems) | set(unknown)):
            continue  # a value that is not numbers, or not known, cannot be compared
        thresholds = _checked_numbers(values.get(thresholds_name, defaults[thresholds_name]))
        weights = _checked_numbers(values.get(weights_name, defaults[weights_name]))
        if any(b <= a for a, b in itertools.pairwise(thresholds)):
            problems[thresholds_name] = (
                f"{field_path(thresholds_name)}: thresholds must be strictly increasing, got {list(thresholds)}"
            )
        if len(weights) != len(thresholds) + 1:
            problems[weights_name] = (
                f"{field_path(weights_name)}: needs {len(thresholds) + 1} values, one per band "
                f"of {field_path(thresholds_name)}, got {len(weights)}"
            )
    return problems


def _checked_numbers(value: object) -> tuple[float, ...]:
    """A list of numbers :func:`_value_problem` has passed, as floats."""
    assert isinstance(value, tuple | list)
    return tuple(float(v) for v in value)


def _value_problem(name: str, value: object, plural: bool) -> str | None:
    """Why field ``name`` cannot hold ``value`` alone (a number, or a list of them), or None."""
    where = field_path(name)
    if plural != isinstance(value, tuple | list):
        return f"{where}: expected {'a list of numbers' if plural else 'a number'}, got {value!r}"
    for v in tuple(value) if isinstance(value, tuple | list) else (value,):
        # bool is an int, numpy's bool is no Real: both refused
        if isinstance(v, bool) or not isinstance(v, Real) or not math.isfinite(v) or v < 0:
            return f"{where}: every value must be a finite number >= 0, got {v!r}"
        if name in SUMMED and float(v) > MAX_WEIGHT:
            return (
                f"{where}: {float(v):g} is too large: every value must be at most {MAX_WEIGHT:g}, "
                "so that adding up the weights along a path cannot overflow"
            )
    return None


def field_path(name: str) -> str:
    """The weights-file path of a :class:`WeightsConfig` field.

    >>> field_path("area_thresholds_m2")
    'area.thresholds_m2'
    """
    table, _, key = name.partition("_")
    return f"{table}.{key}"


def is_plural(name: str) -> bool:
    """Whether field ``name`` holds a list of numbers (thresholds, band weights) rather than one.

    >>> is_plural("area_weights"), is_plural("hazard_active")
    (True, False)
    """
    return isinstance(getattr(_DEFAULTS, name), tuple)


_DEFAULTS = WeightsConfig()


def _tables() -> dict[str, tuple[str, ...]]:
    tables: dict[str, list[str]] = {}
    for f in fields(WeightsConfig):
        table, _, key = f.name.partition("_")
        tables.setdefault(table, []).append(key)
    return {table: tuple(keys) for table, keys in tables.items()}


TABLES: dict[str, tuple[str, ...]] = _tables()
"""Table name → its keys, in the order of the config's fields (the weights file's order)."""


def _number(v: object, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise WeightsError(f"{where}: expected a number, got {v!r}", where)
    try:
        return float(v)
    except OverflowError:  # an integer beyond float's range
        raise WeightsError(f"{where}: {str(v)[:20]}... is too large a number", where) from None


def config_from_tables(document: object) -> WeightsConfig:
    """The configuration a weights document describes (missing tables and keys: the defaults).

    The one reader of the weights file, the protocol's ``weights`` and the dashboard's editor.
    Raises :class:`WeightsError` whose ``field`` is the dotted path (``area.thresholds_m2``) and
    whose message starts with it.

    >>> config_from_tables({"area": {"thresholds_m2": [100, 50]}})
    Traceback (most recent call last):
    ...
    birs_core.protocol.errors.WeightsError: area.thresholds_m2: thresholds must be strictly increasing, got [100.0, 50.0]
    >>> config_from_tables({"material": {"glass": 1e308}}).material_glass
    Traceback (most recent call last):
    ...
    birs_core.protocol.errors.WeightsError: material.glass: 1e+308 is too large: every value must be at most 1e+09, so that adding up the weights along a path cannot overflow
    """
    if not isinstance(document, Mapping):
        raise WeightsError(f"expected tables of weights, got {type(document).__name__}", "")
    values: dict[str, Any] = {}
    for table, body in document.items():
        if table not in TABLES:
            raise WeightsError(f"unknown table [{table}]; expected one of {', '.join(TABLES)}", str(table))
        if not isinstance(body, Mapping):
            raise WeightsError(f"{table} must be a table [{table}], got {body!r}", table)
        for key, value in body.items():
            where = f"{table}.{key}"
            if key not in TABLES[table]:
                raise WeightsError(f"unknown field {where}; [{table}] has {', '.join(TABLES[table])}", where)
            name = f"{table}_{key}"
            if is_plural(name):
                if not isinstance(value, list | tuple):
                    raise WeightsError(f"{where}: expected an array of numbers, got {value!r}", where)
                values[name] = tuple(_number(v, where) for v in value)
            else:
                values[name] = _number(value, where)
    return WeightsConfig(**values)


def weights_json(config: WeightsConfig) -> WeightsJson:
    """Every weight of ``config`` laid out as the weights file's tables.

    >>> weights_json(WeightsConfig())["hazard"]
    {'active': 500.0}
    """
    out: WeightsJson = {}
    for f in fields(config):
        table, _, key = f.name.partition("_")
        value = getattr(config, f.name)
        out.setdefault(table, {})[key] = (
            [float(v) for v in value] if isinstance(value, tuple) else float(value)
        )
    return out


def weights_config(
    document: Mapping[str, Mapping[str, float | list[float]]], where: str = "weights"
) -> WeightsConfig:
    """:func:`config_from_tables` for a message: :class:`MessageError` with ``field`` under ``where``.

    >>> weights_config({"hazard": {"active": 1000}}).hazard_active
    1000.0
    >>> weights_config({"area": {"thresholds_m2": [100, 50]}})
    Traceback (most recent call last):
    ...
    birs_core.protocol.errors.MessageError: weights.area.thresholds_m2: thresholds must be strictly increasing, got [100.0, 50.0]
    """
    try:
        return config_from_tables(document)
    except WeightsError as exc:
        field = f"{where}.{exc.field}" if exc.field else where
        message = str(exc).removeprefix(f"{exc.field}: ")
        raise MessageError(f"{field}: {message}", field) from exc
