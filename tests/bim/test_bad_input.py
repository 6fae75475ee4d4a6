"""Bad input gets one clear error, or a warning naming the element, never a traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from birs_core.bim.errors import IfcImportError
from birs_core.bim.ifc_io import read_building
from tests.bim.tiny_ifc import tiny_model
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


def test_a_model_with_no_spaces(tmp_path: Path) -> None:
    ifc = tiny_model()
    for space in ifc.by_type("IfcSpace"):
        ifc.remove(space)
    path = tmp_path / "nospace.ifc"
    ifc.write(str(path))
    with pytest.raises(IfcImportError, match="no IfcSpace"):
        read_building(path)


def test_a_space_without_geometry_is_a_warning_and_the_rest_is_read(tmp_path: Path) -> None:
    ifc = tiny_model(space_bodies=(True, False))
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
