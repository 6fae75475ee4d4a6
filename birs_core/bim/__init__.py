"""The building model read from IFC: spaces, walls, doors, passages, storeys, site status."""
