"""Bad input gets one clear error, or a warning naming the element, never a traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import ifcopenshell
import ifcopenshell.api
import numpy as np
import pytest

from birs_core.bim.errors import IfcImportError
from birs_core.bim.ifc_io import read_building
from tests.conftest import shared_model

SMALLHOUSE = "smallhouse_revit2016.ifc"


def _variant(tmp_path: Path, name: str, data: bytes) -> Path:
    path = tmp_path / name
    path.write_bytes(data)
    return path


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(IfcImportError, match="no such file"):
        read_building(tmp_path / "nowhere.ifc")


def test_a_file_that_is_not_ifc(tmp_path: Path) -> None:
    with pytest.raises(IfcImportError, match="not an IFC file"):
        read_building(_variant(tmp_path, "notes.ifc", b"Meeting notes, not a building\n"))


def test_truncated_file(tmp_path: Path) -> None:
    data = shared_model(SMALLHOUSE).read_bytes()
    with pytest.raises(IfcImportError, match="truncated or corrupt"):
        read_building(_variant(tmp_path, "cut.ifc", data[: len(data) // 3]))


def test_unsupported_schema(tmp_path: Path) -> None:
    data = (
        shared_model(SMALLHOUSE)
        .read_bytes()
        .replace(b"FILE_SCHEMA(('IFC2X3'))", b"FILE_SCHEMA(('IFC2X2_FINAL'))")
    )
    with pytest.raises(IfcImportError, match="IFC2X2_FINAL is not supported"):
        read_building(_variant(tmp_path, "old.ifc", data))


def _tiny_model(with_geometry: bool) -> ifcopenshell.file:
    """A storey with one wall and two spaces, one of them with no body when asked."""
    ifc = ifcopenshell.api.run("project.create_file", version="IFC4")
    project = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcProject", name="Tiny")
    ifcopenshell.api.run("unit.assign_unit", ifc)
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
    for i, geometric in enumerate((True, with_geometry)):
        space = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcSpace", name=f"S{i}")
        ifcopenshell.api.run("aggregate.assign_object", ifc, relating_object=storey, products=[space])
        if geometric:
            matrix = np.eye(4)
            matrix[:3, 3] = (4.0 * i, 0.2, 0.0)
            ifcopenshell.api.run("geometry.edit_object_placement", ifc, product=space, matrix=matrix)
            rep = ifcopenshell.api.run(
                "geometry.add_slab_representation",
                ifc,
                context=body,
                depth=3.0,
                polyline=[(0.0, 0.0), (3.0, 0.0), (3.0, 3.0), (0.0, 3.0)],
            )
            ifcopenshell.api.run("geometry.assign_representation", ifc, product=space, representation=rep)
    return ifc


def test_a_model_with_no_spaces(tmp_path: Path) -> None:
    ifc = _tiny_model(with_geometry=True)
    for space in ifc.by_type("IfcSpace"):
        ifc.remove(space)
    path = tmp_path / "nospace.ifc"
    ifc.write(str(path))
    with pytest.raises(IfcImportError, match="no IfcSpace"):
        read_building(path)


def test_a_space_without_geometry_is_a_warning_and_the_rest_is_read(tmp_path: Path) -> None:
    ifc = _tiny_model(with_geometry=False)
    path = tmp_path / "partial.ifc"
    ifc.write(str(path))
    missing = next(s for s in ifc.by_type("IfcSpace") if s.Representation is None)
    building = read_building(path)
    assert [s.name for s in building.spaces] == ["S0"]
    assert building.spaces[0].area_m2 == pytest.approx(9.0)
    assert any(missing.GlobalId in w and "no usable geometry" in w for w in building.warnings)


def test_the_command_line_prints_one_line_and_exits_non_zero(tmp_path: Path) -> None:
    bad = _variant(tmp_path, "bad.ifc", b"not an ifc file")
    result = subprocess.run(
        [sys.executable, "-m", "birs_core", "extract", str(bad)], capture_output=True, text=True, check=False
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert result.stderr.strip().splitlines() == [
        f"birs: error: {bad}: not an IFC file (an IFC-SPF file starts with ISO-10303-21)"
    ]
