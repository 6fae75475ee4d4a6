"""Tiny IFC models written in the test, for what the shared models cannot show."""

from __future__ import annotations

import ifcopenshell
import ifcopenshell.api
import numpy as np


def tiny_model(
    version: str = "IFC4", unit: str | None = None, space_bodies: tuple[bool, ...] = (True, True)
) -> ifcopenshell.file:
    """One storey, one 4 m wall along x, and 3 m × 3 m spaces at x = 0, 4, ... [m].

    ``unit``: None for metres, an SI prefix ("MILLI") or "foot". ``ifcopenshell.api`` takes
    SI values and writes them in the project unit, so the file holds e.g. millimetres.
    ``space_bodies[i]`` False leaves space i without a representation.
    """
    ifc = ifcopenshell.api.run("project.create_file", version=version)
    project = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcProject", name="Tiny")
    if unit == "foot":
        length = ifcopenshell.api.run("unit.add_conversion_based_unit", ifc, name="foot")
    else:
        length = ifcopenshell.api.run("unit.add_si_unit", ifc, unit_type="LENGTHUNIT", prefix=unit)
    ifcopenshell.api.run("unit.assign_unit", ifc, units=[length])
    model = ifcopenshell.api.run("context.add_context", ifc, context_type="Model")
    body = ifcopenshell.api.run(
        "context.add_context",
        ifc,
        context_type="Model",
        context_identifier="Body",
        target_view="MODEL_VIEW",
        parent=model,
    )
    site = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcSite", name="Site")
    building = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcBuilding", name="Tiny")
    storey = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcBuildingStorey", name="Ground")
    ifcopenshell.api.run("aggregate.assign_object", ifc, relating_object=project, products=[site])
    ifcopenshell.api.run("aggregate.assign_object", ifc, relating_object=site, products=[building])
    ifcopenshell.api.run("aggregate.assign_object", ifc, relating_object=building, products=[storey])
    wall = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcWall", name="W")
    ifcopenshell.api.run("geometry.edit_object_placement", ifc, product=wall, matrix=np.eye(4))
    rep = ifcopenshell.api.run(
        "geometry.add_wall_representation", ifc, context=body, length=4.0, height=3.0, thickness=0.2
    )
    ifcopenshell.api.run("geometry.assign_representation", ifc, product=wall, representation=rep)
    ifcopenshell.api.run("spatial.assign_container", ifc, relating_structure=storey, products=[wall])
    for i, with_body in enumerate(space_bodies):
        add_space(ifc, f"S{i}", (4.0 * i, 0.2) if with_body else None)
    return ifc


def body_context(ifc: ifcopenshell.file) -> ifcopenshell.entity_instance:
    """The model's ``Body`` representation context, where bodies are drawn."""
    return next(c for c in ifc.by_type("IfcGeometricRepresentationSubContext") if c.ContextIdentifier == "Body")


def add_space(
    ifc: ifcopenshell.file, name: str, origin: tuple[float, float] | None, size: tuple[float, float] = (3.0, 3.0)
) -> ifcopenshell.entity_instance:
    """An IfcSpace of the model's first storey, ``size`` (x, y) [m] from its corner ``origin``, 3 m
    high; ``origin`` None leaves it without a representation."""
    storey = ifc.by_type("IfcBuildingStorey")[0]
    space = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcSpace", name=name)
    ifcopenshell.api.run("aggregate.assign_object", ifc, relating_object=storey, products=[space])
    if origin is None:
        return space
    matrix = np.eye(4)
    matrix[:3, 3] = (origin[0], origin[1], 0.0)
    ifcopenshell.api.run("geometry.edit_object_placement", ifc, product=space, matrix=matrix)
    sx, sy = size
    rep = ifcopenshell.api.run(
        "geometry.add_slab_representation",
        ifc,
        context=body_context(ifc),
        depth=3.0,
        polyline=[(0.0, 0.0), (sx, 0.0), (sx, sy), (0.0, sy)],
    )
    ifcopenshell.api.run("geometry.assign_representation", ifc, product=space, representation=rep)
    return space
