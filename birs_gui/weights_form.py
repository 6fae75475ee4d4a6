"""The weight editor's logic without widgets: every weight and threshold as text, checked as typed.

Each :class:`~birs_core.protocol.weights.WeightsConfig` field is one text box: a number
(``12``) or a comma-separated list (``50, 100``), labelled in words (:mod:`birs_gui.words`). A
box is refused when it does not parse or the config refuses its value (thresholds that do not
increase, one weight too few, a value too large to add up), every refused box at once with the
error on the box it names, so the supervisor never sends the robot a file it rejects. On the
wire the weights travel through the protocol's one codec (``protocol.weights.weights_json`` and
``config_from_tables``), the same that reads the weights file.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields

from birs_core.protocol.errors import WeightsError
from birs_core.protocol.weights import WeightsConfig, field_path, is_plural, weights_problems
from birs_gui.words import WEIGHTS, WeightWords

__all__ = [
    "FIELDS",
    "FieldSpec",
    "FormResult",
    "default_texts",
    "format_value",
    "parse_value",
    "texts_of",
    "validate",
]


@dataclass(frozen=True, slots=True)
class FieldSpec:
    """One box of the editor."""

    name: str  # the WeightsConfig field, ``area_weights``
    path: str  # its place in the weights file, ``area.weights``
    plural: bool  # a list of numbers rather than one
    words: WeightWords  # its label, unit and help in words


FIELDS: tuple[FieldSpec, ...] = tuple(
    FieldSpec(f.name, field_path(f.name), is_plural(f.name), WEIGHTS[f.name]) for f in fields(WeightsConfig)
)
"""Every weight and threshold, in the weights file's order."""


def format_value(value: float | tuple[float, ...]) -> str:
    """A value as the editor shows it.

    >>> format_value((50.0, 100.0))
    '50, 100'
    >>> format_value(12.5)
    '12.5'
    """
    if isinstance(value, tuple):
        return ", ".join(f"{v:g}" for v in value)
    return f"{value:g}"


def parse_value(text: str, spec: FieldSpec) -> float | tuple[float, ...]:
    """The value of one box; :class:`WeightsError` naming the field when it is not numbers >= 0.

    >>> parse_value("2, 8,12", FIELDS[3])
    (2.0, 8.0, 12.0)
    >>> parse_value("-1", FIELDS[0])
    Traceback (most recent call last):
    ...
    birs_core.protocol.errors.WeightsError: material.glass: -1 is not a finite number >= 0
    """
    parts = [p.strip() for p in text.split(",")] if spec.plural else [text.strip()]
    if spec.plural and parts == [""]:
        raise WeightsError(f"{spec.path}: needs at least one number", spec.path)
    numbers: list[float] = []
    for part in parts:
        try:
            number = float(part)
        except ValueError:
            raise WeightsError(f"{spec.path}: {part!r} is not a number", spec.path) from None
        if not math.isfinite(number) or number < 0:
            raise WeightsError(f"{spec.path}: {part} is not a finite number >= 0", spec.path)
        numbers.append(number)
    return tuple(numbers) if spec.plural else numbers[0]


@dataclass(frozen=True, slots=True)
class FormResult:
    """What the editor's boxes amount to: a config, or the errors by field name."""

    config: WeightsConfig | None  # None while any box is refused
    errors: dict[str, str]  # field name → message; empty when ``config`` is set


def validate(texts: Mapping[str, str]) -> FormResult:
    """Check every box, alone and against the others, and give every reason at once; a box left
    out keeps the paper's default.

    The config's own check (:func:`~birs_core.protocol.weights.weights_problems`) decides, so
    the editor refuses exactly what the robot would; a box that does not parse is left out of
    the comparisons it takes part in (its band's thresholds and weights).

    >>> validate({"area_thresholds_m2": "100, 50"}).errors
    {'area_thresholds_m2': 'area.thresholds_m2: thresholds must be strictly increasing, got [100.0, 50.0]'}
    >>> sorted(validate({"material_glass": "x", "scan_weights": "1, 2"}).errors)
    ['material_glass', 'scan_weights']
    >>> validate({"hazard_active": "1000"}).config.hazard_active
    1000.0
    """
    values: dict[str, float | tuple[float, ...]] = {}
    errors: dict[str, str] = {}
    for spec in FIELDS:
        if spec.name not in texts:
            continue
        try:
            values[spec.name] = parse_value(texts[spec.name], spec)
        except WeightsError as exc:
            errors[spec.name] = str(exc)
    errors.update(weights_problems(values, unknown=errors.keys()))
    if errors:
        return FormResult(None, {spec.name: errors[spec.name] for spec in FIELDS if spec.name in errors})
    return FormResult(WeightsConfig(**values), {})  # type: ignore[arg-type]


def texts_of(config: WeightsConfig) -> dict[str, str]:
    """Every box's text for ``config``."""
    return {spec.name: format_value(getattr(config, spec.name)) for spec in FIELDS}


def default_texts() -> dict[str, str]:
    """Every box's text for the paper's defaults."""
    return texts_of(WeightsConfig())
