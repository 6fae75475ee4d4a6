"""Errors of the as-built comparison: a bad scans file, scans of another model, an unknown mission."""

from birs_core.errors import BirsError


class InspectionError(BirsError):
    """Root of every error of the comparison."""


class ScanLogError(InspectionError):
    """A scans file is missing, damaged, or holds what no scan can (NaN poses, ragged arrays)."""


class NoScans(ScanLogError):
    """A mission's bag is sound but holds no scan to compare (a mission stopped before its first)."""


class ModelMismatch(InspectionError):
    """The scans were taken in another building model than the one they are compared with."""


class MissionNotFound(InspectionError):
    """No scans are kept for the mission asked for."""
