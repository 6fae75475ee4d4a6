"""Argument types for argparse (a number checked on the way in), and the simulation options ``birs robot`` and ``birs simulate`` share.

Every type turns a bad value into one line of ``argparse.ArgumentTypeError``, so the command
exits with code 2 and one ``birs: error:`` line (``cli.OneLineParser``) rather than a traceback.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import TypeVar

__all__ = [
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


def add_simulation_arguments(parser: argparse.ArgumentParser, *, headless: bool) -> None:
    """``--seed``, ``--speed`` and ``--lift-delay`` of the simulated Jackal.

    ``headless`` (``birs simulate``): the speed may be ``max`` (the default) and a ride takes
    5 s; otherwise (``birs robot``, which serves a supervisor) the speed is a factor, 1 by
    default, and a ride waits for ``cmd/lift_done`` unless ``--lift-delay`` is given (the
    defaults of :class:`birs_core.robot.config.RobotConfig`).
    """
    if headless:
        parser.add_argument(
            "--seed", type=int, default=0, metavar="N", help="random seed (default: %(default)s)"
        )
        parser.add_argument(
            "--speed",
            type=parse_speed_or_max,
            default=None,
            metavar="FACTOR|max",
            help="times real time (default: max)",
        )
        parser.add_argument(
            "--lift-delay",
            type=parse_lift_delay,
            default=5.0,
            metavar="SECONDS",
            help="simulated time a lift or ramp ride between storeys takes (default: %(default)s)",
        )
        return
    # imported here: robot.config pulls in the navigation stage (0.6 s), which commands that only check numbers skip
    from birs_core.robot.config import RobotConfig

    defaults = RobotConfig()
    parser.add_argument("--seed", type=int, default=defaults.seed, help="noise seed (default: %(default)s)")
    parser.add_argument(
        "--speed",
        type=parse_speed_factor,
        default=defaults.speed,
        metavar="FACTOR",
        help="simulated time over wall time (default: %(default)s)",
    )
    parser.add_argument(
        "--lift-delay",
        type=parse_lift_delay,
        default=defaults.lift_delay,
        metavar="SECONDS",
        help="sim drive: carry the robot to the next storey by itself after this much simulated "
        "time at a lift or ramp (default: wait for cmd/lift_done)",
    )
