"""Errors of the dashboard: a configuration it cannot use, a robot that does not answer."""

from __future__ import annotations

from birs_core.errors import BirsError

__all__ = ["DashboardConfigError", "GuiError", "RobotUnreachable"]


class GuiError(BirsError):
    """Root of the errors of ``birs_gui``."""


class DashboardConfigError(GuiError):
    """A dashboard setting (environment variable, Zenoh configuration file) that cannot be used."""


class RobotUnreachable(GuiError):
    """The Zenoh session could not be opened, or the robot did not answer a query in time."""
