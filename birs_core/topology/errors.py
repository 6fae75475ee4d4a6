"""Errors of the topology stage: the hypergraph and the planner (``WeightsError`` is the protocol's)."""

from __future__ import annotations

from birs_core.errors import BirsError
from birs_core.protocol.errors import WeightsError

__all__ = ["HypergraphError", "NoPathError", "TopologyError", "UnknownNodeError", "WeightsError"]


class TopologyError(BirsError):
    """Root of the errors of ``birs_core.topology``."""


class HypergraphError(TopologyError):
    """A hyperarc is malformed: no tail, no head, a repeated node or an index out of range."""


class UnknownNodeError(TopologyError):
    """The planner was given a GlobalId that is no node of the hypergraph."""


class NoPathError(TopologyError):
    """The destination cannot be reached from the start.

    ``disconnected`` holds the display names of the part of the building the destination lies in
    and the start does not reach, so the supervisor sees which rooms are cut off.
    """

    def __init__(self, message: str, start: str, goal: str, disconnected: tuple[str, ...]) -> None:
        super().__init__(message)
        self.start = start  # GlobalId
        self.goal = goal  # GlobalId
        self.disconnected = disconnected  # display names, the goal's part
