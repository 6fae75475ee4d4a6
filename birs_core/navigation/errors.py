"""Errors of the low-level navigation stack (planning and localisation).

The planner's failures mirror Nav2's ``planner_exceptions.hpp`` (``StartOccupied``,
``GoalOccupied``, ``NoValidPathCouldBeFound``) so that a mission executor can tell a bad request
from a blocked building.
"""

from birs_core.errors import BirsError


class NavigationError(BirsError):
    """Root of every navigation error."""


class StartOccupied(NavigationError):
    """The start of a plan lies in a lethal or unknown cell, or outside the costmap."""


class GoalOccupied(NavigationError):
    """The goal of a plan lies in a lethal or unknown cell, or outside the costmap."""


class NoPathFound(NavigationError):
    """Start and goal are both free but no traversable path joins them."""


class LocalisationError(NavigationError):
    """The particle filter cannot be set up or has lost every particle's weight."""
