"""Errors of the building-model stage."""

from birs_core.errors import BirsError


class IfcImportError(BirsError):
    """The IFC file cannot be read into a building model (missing, not IFC, corrupt, no spaces)."""


class XmlDatabaseError(BirsError):
    """The BIRS XML database is malformed or does not match its schema."""


class SiteStatusError(BirsError):
    """The site-status file is malformed, or names a space the building does not have."""


class UnknownSpaceError(BirsError):
    """No space of the building answers to the name a person typed.

    ``candidates`` holds the GlobalIds of the spaces whose names come closest, for a "did you mean".
    """

    def __init__(self, message: str, query: str, candidates: tuple[str, ...]) -> None:
        super().__init__(message)
        self.query = query
        self.candidates = candidates  # GlobalIds of the nearest spaces


class AmbiguousSpaceError(BirsError):
    """More than one space answers to the name a person typed; ``candidates`` are all of them."""

    def __init__(self, message: str, query: str, candidates: tuple[str, ...]) -> None:
        super().__init__(message)
        self.query = query
        self.candidates = candidates  # GlobalIds of every matching space


class IfcWriteBackError(BirsError):
    """The site status cannot be written into the IFC file (unreadable model, failed save)."""
