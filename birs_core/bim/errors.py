"""Errors of the building-model stage."""

from birs_core.errors import BirsError


class IfcImportError(BirsError):
    """The IFC file cannot be read into a building model (missing, not IFC, corrupt, no spaces)."""


class XmlDatabaseError(BirsError):
    """The BIRS XML database is malformed or does not match its schema."""


class SiteStatusError(BirsError):
    """The site-status file is malformed, or names a space the building does not have."""
