"""Argument types for argparse (a number checked on the way in), and the simulation options the commands share.

Every type turns a bad value into one line of ``argparse.ArgumentTypeError``, so the command
exits with code 2 and one ``birs: error:`` line (``cli.OneLineParser``) rather than a traceback.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

__all__ = [
    "SimulationDefaults",
    "add_simulation_arguments",
    "checked",
    "parse_finite",
    "parse_lift_delay",
    "parse_speed_factor",
    "parse_speed_or_max",
    "parse_whole",
]

T = TypeVar("T", int, float)


def checked(text: str, convert: Callable[[str], T], accept: Callable[[T], bool], error: str) -> T:
    """``convert(text)`` when it parses and ``accept`` holds, else ``ArgumentTypeError("'text' <error>")``.

    >>> checked("3", int, lambda v: v >= 1, "is not a whole number >= 1")
    3
    >>> checked("x", float, math.isfinite, "is not a finite number")
    Traceback (most recent call last):
    argparse.ArgumentTypeError: 'x' is not a finite number
    """
    try:
        value = convert(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} {error}") from None
    if not accept(value):
        raise argparse.ArgumentTypeError(f"{text!r} {error}")
    return value


def parse_whole(text: str, minimum: int) -> int:
    """A whole number >= ``minimum``.

    >>> parse_whole("0", 0)
    0
    """
    return checked(text, int, lambda v: v >= minimum, f"is not a whole number >= {minimum}")


def parse_finite(text: str) -> float:
    """A finite number.

    >>> parse_finite("0.12")
    0.12
    """
    return checked(text, float, math.isfinite, "is not a finite number")


def parse_speed_factor(text: str) -> float:
    """A finite speed factor > 0 (simulated time over wall time).

    >>> parse_speed_factor("4")
    4.0
    """
    return checked(text, float, lambda v: 0.0 < v < math.inf, "is not a speed factor > 0")


def parse_speed_or_max(text: str) -> float | None:
    """``max`` (as fast as possible: None) or a factor over real time > 0.

    >>> parse_speed_or_max("max"), parse_speed_or_max("2.5")
    (None, 2.5)
    """
    if text.strip().lower() == "max":
        return None
    return checked(text, float, lambda v: v > 0.0, "is neither 'max' nor a factor > 0")


def parse_lift_delay(text: str) -> float:
    """A number of seconds >= 0.

    >>> parse_lift_delay("2.5")
    2.5
    """
    return checked(text, float, lambda v: math.isfinite(v) and v >= 0.0, "is not a number of seconds >= 0")


@dataclass(frozen=True, slots=True)
class SimulationDefaults:
    """What one command's ``--seed``, ``--speed`` and ``--lift-delay`` default to and say.

    The three are declared once, by :func:`add_simulation_arguments`; each command that drives
    the simulated Jackal (``birs simulate``, ``birs robot``, ``birs ros2-sim``) gives its own
    defaults and help here.
    """

    seed: int
    seed_help: str
    speed: float | None  # None: as fast as possible (``max``)
    parse_speed: Callable[[str], float | None]
    speed_metavar: str
    speed_help: str
    lift_delay: float | None  # [s]; None: no ride happens by itself
    lift_delay_help: str
    seed_metavar: str | None = None


def add_simulation_arguments(parser: argparse.ArgumentParser, defaults: SimulationDefaults) -> None:
    """``--seed``, ``--speed`` and ``--lift-delay`` of the simulated Jackal, with one command's ``defaults``."""
    d = defaults
    parser.add_argument("--seed", type=int, default=d.seed, metavar=d.seed_metavar, help=d.seed_help)
    parser.add_argument("--speed", type=d.parse_speed, default=d.speed, metavar=d.speed_metavar, help=d.speed_help)
    parser.add_argument(
        "--lift-delay", type=parse_lift_delay, default=d.lift_delay, metavar="SECONDS", help=d.lift_delay_help
    )
