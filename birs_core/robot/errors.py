"""Errors of the robot process."""

from __future__ import annotations

from birs_core.errors import BirsError
from birs_core.excerpt import EXCERPT_CHARS as EXCERPT
from birs_core.excerpt import excerpt
from birs_core.excerpt import shorten as clip  # an event or a reply never grows with its input

__all__ = ["EXCERPT", "CommandError", "RobotConfigError", "RobotError", "clip", "excerpt"]


class RobotError(BirsError):
    """Root of the errors of ``birs_core.robot``."""


class RobotConfigError(RobotError):
    """The robot's configuration is refused (a rate, an endpoint, a Zenoh config file)."""


class CommandError(RobotError):
    """A command or query the robot cannot carry out; ``field`` names the payload field at fault."""

    def __init__(self, message: str, field: str = "") -> None:
        super().__init__(message)
        self.field = field
