"""Errors of the robot protocol: key expressions and messages that BIRS cannot use."""

from __future__ import annotations

from birs_core.errors import BirsError

__all__ = ["InvalidKeyError", "MessageError", "ProtocolError", "WeightsError"]


class ProtocolError(BirsError):
    """Root of the errors of ``birs_core.protocol``."""


class InvalidKeyError(ProtocolError):
    """A robot id or key expression that BIRS cannot use."""


class MessageError(ProtocolError):
    """A payload that is not UTF-8 JSON or breaks its message's schema.

    ``field`` is the dotted path of the offending field (``estimate.cov``, ``weights.area.weights``),
    ``""`` for the message as a whole; the robot echoes it in its error replies and events.
    """

    def __init__(self, message: str, field: str = "") -> None:
        super().__init__(message)
        self.field = field


class WeightsError(ProtocolError):
    """A weights file or configuration is refused; ``field`` names the offending entry (``area.weights``).

    Raised by :mod:`birs_core.protocol.weights`, the one reader of weights, and re-exported by
    ``birs_core.topology.errors`` for the planner's callers.
    """

    def __init__(self, message: str, field: str) -> None:
        super().__init__(message)
        self.field = field
