"""Errors of the robot process."""

from __future__ import annotations

from birs_core.errors import BirsError

__all__ = ["EXCERPT", "CommandError", "RobotConfigError", "RobotError", "clip", "excerpt"]

EXCERPT = 60  # characters of a client's value an error message quotes at most


class RobotError(BirsError):
    """Root of the errors of ``birs_core.robot``."""


class RobotConfigError(RobotError):
    """The robot's configuration is refused (a rate, an endpoint, a Zenoh config file)."""


class CommandError(RobotError):
    """A command or query the robot cannot carry out; ``field`` names the payload field at fault."""

    def __init__(self, message: str, field: str = "") -> None:
        super().__init__(message)
        self.field = field


def excerpt(value: object, limit: int = EXCERPT) -> str:
    """``repr(value)`` cut to about ``limit`` characters: an error names a bad value, never echoes a huge one.

    >>> excerpt("x" * 10_000_000, 8)
    "'xxxxxxxx'… (10000000 characters)"
    >>> excerpt("BUREAU 101")
    "'BUREAU 101'"
    """
    if isinstance(value, str) and len(value) > limit:
        return f"{value[:limit]!r}… ({len(value)} characters)"
    return clip(repr(value), limit)

def clip(text: str, limit: int) -> str:
    """``text`` cut to ``limit`` characters, saying so: an event or a reply never grows with its input.

    >>> clip("a" * 50, 10)
    'aaaaaaaaa…'
    """
    return text if len(text) <= limit else text[: limit - 1] + "…"
