"""Errors of the robot protocol: key expressions and messages that BIRS cannot use."""

from __future__ import annotations

from birs_core.errors import BirsError

__all__ = ["InvalidKeyError", "MessageError", "ProtocolError"]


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
