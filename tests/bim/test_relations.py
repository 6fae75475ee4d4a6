"""Relations read once per file answer as ifcopenshell's helpers do, element by element.

Checked on every element of every shared model (iteration order included where the helper
returns a set), and on tiny models whose elements sit in two relations of one kind, where the
answer depends on the order of an inverse attribute and the helper is asked instead.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import ifcopenshell
import ifcopenshell.api
import ifcopenshell.api.owner.settings
import ifcopenshell.util.element as ifc_element
import ifcopenshell.util.placement as ifc_placement
import numpy as np
import pytest

from birs_core.bim.elements import axis2placement, placement_matrix, storey_id, text
from birs_core.bim.ifc_io import read_building
from birs_core.bim.relations import Relations
from birs_core.bim.site_pset import PSET_NAME
from tests.bim.tiny_ifc import tiny_model
from tests.conftest import SHARED_MODELS, shared_model

Entity = ifcopenshell.entity_instance


def helper_material_names(element: Entity) -> tuple[str, ...]:
    """What ``elements.material_names`` returned before: ifcopenshell's get_materials, then the type's."""

    def names(source: Entity) -> list[str]:
        found: list[str] = []
        for material in ifc_element.get_materials(source, should_inherit=True) or ():
            name = text(getattr(material, "Name", None))
            if name and name not in found:
                found.append(name)
        return found

    out = names(element)
    element_type = ifc_element.get_type(element)
    if element_type is not None:
        out += [n for n in names(element_type) if n not in out]
    return tuple(out)


def same(a: Entity | None, b: Entity | None) -> bool:
    return (a is None and b is None) or (a is not None and b is not None and a.id() == b.id())


def first_relating(element: Entity, inverse: str, attribute: str) -> Entity | None:
    for rel in getattr(element, inverse, None) or ():
        found: Entity = getattr(rel, attribute)
        return found
    return None


def assert_same_answers(ifc: ifcopenshell.file, relations: Relations) -> None:
    """Every question ifc_io asks, for every object and type of ``ifc``, against the helpers."""
    objects = ifc.by_type("IfcObjectDefinition")
    for element in objects:
        label = f"#{element.id()} {element.is_a()}"
        assert same(relations.type_of(element), ifc_element.get_type(element)), label
        assert relations.material_names(element) == helper_material_names(element), label
        assert list(relations.decomposition(element)) == list(ifc_element.get_decomposition(element)), label
        assert same(relations.aggregate(element), ifc_element.get_aggregate(element)), label
        assert same(relations.whole(element), first_relating(element, "Decomposes", "RelatingObject")), label
        assert same(
            relations.opening_filled(element), first_relating(element, "FillsVoids", "RelatingOpeningElement")
        ), label
        assert relations.has_openings(element) == bool(getattr(element, "HasOpenings", None)), label
        for ifc_class in (
            "IfcProduct",
            "IfcWall",
            "IfcDoor",
            "IfcSpace",
            "IfcTypeObject",
            "IfcBuildingStorey",
        ):
            assert relations.is_a(element, ifc_class) == element.is_a(ifc_class), label


def assert_same_property_sets(ifc: ifcopenshell.file, relations: Relations, elements: list[Entity]) -> None:
    for element in elements:
        label = f"#{element.id()} {element.is_a()}"
        names = [*ifc_element.get_psets(element), "Pset_DoorCommon", PSET_NAME, "NoSuchSet"]
        for name in names:
            assert relations.pset(element, name) == ifc_element.get_pset(element, name), (label, name)
            assert relations.pset(element, name, psets_only=True) == ifc_element.get_pset(
                element, name, psets_only=True
            ), (label, name)
            whole: Any = ifc_element.get_pset(element, name)
            for prop in [*(whole or {}), "IsExternal", "NoSuchProperty"][:6]:
                assert relations.pset(element, name, prop) == ifc_element.get_pset(element, name, prop), (
                    label,
                    name,
                    prop,
                )
        assert relations.quantity_sets(element) == ifc_element.get_psets(element, qtos_only=True), label


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_relations_answer_as_ifcopenshell_on_every_element_of_the_shared_models(name: str) -> None:
    ifc = ifcopenshell.open(str(shared_model(name)))
    relations = Relations(ifc)
    assert_same_answers(ifc, relations)
    index = (
        relations.storey_index()
    )  # storey_of follows a filling to its host; no shared model has one uncontained
    for element in ifc.by_type("IfcProduct"):
        assert index.get(element.id()) == storey_id(element), f"#{element.id()}"
    asked = [*ifc.by_type("IfcDoor"), *ifc.by_type("IfcSpace"), *ifc.by_type("IfcWindow")[:20]]
    assert_same_property_sets(ifc, relations, asked)


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_placements_are_ifcopenshells_bit_for_bit_on_the_shared_models(name: str) -> None:
    ifc = ifcopenshell.open(str(shared_model(name)))
    for placement in [*ifc.by_type("IfcAxis2Placement3D"), *ifc.by_type("IfcAxis2Placement2D")]:
        ours, theirs = axis2placement(placement), ifc_placement.get_axis2placement(placement)
        assert ours.tobytes() == theirs.tobytes() and ours.strides == theirs.strides, placement
    known: dict[int, Any] = {}
    for product in ifc.by_type("IfcProduct"):
        if product.ObjectPlacement is None or not product.ObjectPlacement.is_a("IfcLocalPlacement"):
            continue
        theirs = ifc_placement.get_local_placement(product.ObjectPlacement)
        assert placement_matrix(product, 1.0, known).tobytes() == theirs.tobytes(), product


def _ambiguous(version: str) -> ifcopenshell.file:
    """A tiny model whose wall has two types, two materials, two property sets of one name and
    two openings, and a curtain wall whose plate is nested as well as aggregated."""
    ifc = tiny_model(version)
    run = ifcopenshell.api.run
    wall = ifc.by_type("IfcWall")[0]
    storey = ifc.by_type("IfcBuildingStorey")[0]
    types = [run("root.create_entity", ifc, ifc_class="IfcWallType", name=f"T{i}") for i in range(2)]
    for wall_type in types:
        ifc.createIfcRelDefinesByType(ifcopenshell.guid.new(), None, None, None, [wall], wall_type)
    for i in range(2):
        material = run("material.add_material", ifc, name=f"M{i}")
        ifc.createIfcRelAssociatesMaterial(ifcopenshell.guid.new(), None, None, None, [wall], material)
    run(
        "material.assign_material",
        ifc,
        products=[types[1]],
        material=run("material.add_material", ifc, name="MT"),
    )
    for value in (True, False):
        pset = run("pset.add_pset", ifc, product=wall, name="Pset_WallCommon")
        run("pset.edit_pset", ifc, pset=pset, properties={"IsExternal": value})
    for _ in range(2):
        opening = run("root.create_entity", ifc, ifc_class="IfcOpeningElement")
        run("feature.add_feature", ifc, feature=opening, element=wall)
        door = run("root.create_entity", ifc, ifc_class="IfcDoor")
        run("feature.add_filling", ifc, opening=opening, element=door)
    curtain = run("root.create_entity", ifc, ifc_class="IfcCurtainWall", name="CW")
    run("spatial.assign_container", ifc, relating_structure=storey, products=[curtain])
    plates = [run("root.create_entity", ifc, ifc_class="IfcPlate", name=f"P{i}") for i in range(3)]
    run("aggregate.assign_object", ifc, relating_object=curtain, products=plates)
    ifc.createIfcRelNests(ifcopenshell.guid.new(), None, None, None, curtain, plates[:1])
    return ifc


def _owner(ifc: ifcopenshell.file) -> Entity:
    """The authoring user IFC2X3's owner histories need (ifcopenshell.api asks the caller for one)."""
    found = ifc.by_type("IfcPersonAndOrganization")
    if found:
        return found[0]
    person = ifc.createIfcPerson(None, "Tester", None, None, None, None, None, None)
    return ifc.createIfcPersonAndOrganization(person, ifc.createIfcOrganization(None, "BIRS tests"))


def _application(ifc: ifcopenshell.file) -> Entity:
    found = ifc.by_type("IfcApplication")
    if found:
        return found[0]
    return ifc.createIfcApplication(_owner(ifc).TheOrganization, "0", "BIRS tests", "BIRS")


@pytest.mark.parametrize("version", ["IFC4", "IFC2X3"])
def test_an_element_in_two_relations_of_one_kind_gets_the_helpers_answer(
    version: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(ifcopenshell.api.owner.settings, "get_user", _owner)
    monkeypatch.setattr(ifcopenshell.api.owner.settings, "get_application", _application)
    ifc = _ambiguous(version)
    relations = Relations(ifc)
    assert_same_answers(ifc, relations)
    assert_same_property_sets(ifc, relations, [*ifc.by_type("IfcWall"), *ifc.by_type("IfcDoor")])
    wall = ifc.by_type("IfcWall")[0]
    assert set(relations.material_names(wall)) >= {"M0"} or set(relations.material_names(wall)) >= {"M1"}
    assert len(relations.decomposition(ifc.by_type("IfcCurtainWall")[0])) == 3


def test_a_degenerate_placement_is_ifcopenshells_to_read() -> None:
    ifc = tiny_model("IFC4")
    origin = ifc.createIfcCartesianPoint((1.0, 2.0, 3.0))
    rotated = ifc.createIfcAxis2Placement3D(
        origin, ifc.createIfcDirection((0.0, 0.6, 0.8)), ifc.createIfcDirection((1.0, 1e-3, 0.0))
    )
    flat = ifc.createIfcAxis2Placement2D(
        ifc.createIfcCartesianPoint((4.0, 5.0)), ifc.createIfcDirection((0.6, 0.8))
    )
    for placement in (rotated, flat):
        assert axis2placement(placement).tobytes() == ifc_placement.get_axis2placement(placement).tobytes()
    parallel = ifc.createIfcAxis2Placement3D(
        origin, ifc.createIfcDirection((0.0, 0.0, 1.0)), ifc.createIfcDirection((0.0, 0.0, 2.0))
    )
    with np.errstate(invalid="ignore"):  # numpy's NaNs, whatever ifcopenshell makes of them
        theirs = ifc_placement.get_axis2placement(parallel)
        ours = axis2placement(parallel)
    assert np.array_equal(ours, theirs, equal_nan=True)


@pytest.mark.parametrize("version", ["IFC4", "IFC2X3"])
def test_a_wall_of_a_single_material_layer_is_read_with_that_material(
    version: str, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """IfcMaterialSelect allows one IfcMaterialLayer; ifcopenshell's get_materials asserts on it."""
    monkeypatch.setattr(ifcopenshell.api.owner.settings, "get_user", _owner)
    monkeypatch.setattr(ifcopenshell.api.owner.settings, "get_application", _application)
    ifc = tiny_model(version)
    wall = ifc.by_type("IfcWall")[0]
    concrete = ifcopenshell.api.run("material.add_material", ifc, name="Beton")
    layer = ifc.createIfcMaterialLayer(concrete, 0.2, None)
    ifc.createIfcRelAssociatesMaterial(ifcopenshell.guid.new(), None, None, None, [wall], layer)
    assert Relations(ifc).material_names(wall) == ("Beton",)
    path = tmp_path / "layer.ifc"
    ifc.write(str(path))
    walls = read_building(path).walls
    assert [w.materials for w in walls if w.global_id == wall.GlobalId] == [("Beton",)]
