"""Errors of the metric-map stage."""

from birs_core.errors import BirsError


class MappingError(BirsError):
    """Root of every metric-map error."""


class MapConfigError(MappingError):
    """A ``GridConfig``, ``CostmapConfig`` or ``PreviewConfig`` value is out of range."""


class StoreyNotFoundError(MappingError):
    """The building has no storey with that GlobalId or name."""


class EmptyStoreyError(MappingError):
    """The storey has neither spaces nor walls in the height band: there is nothing to map."""


class GridTooLargeError(MappingError):
    """The storey's extent at this resolution exceeds the configured cell budget."""


class MapFileError(MappingError):
    """A map_server YAML or its image cannot be written, read, or does not make sense."""
