"""Bad input gets one clear error, or a warning naming the element, never a traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import ifcopenshell
import ifcopenshell.api
import pytest

from birs_core import cli
from birs_core.bim.errors import IfcImportError
from birs_core.bim.ifc_io import read_building
from birs_core.bim.ifc_writeback import write_back
from birs_core.bim.malformed import ifcopenshell_failures
from birs_core.bim.model import SpaceStatus
from birs_core.bim.placements import check_placements
from tests.bim.tiny_ifc import tiny_model
from tests.conftest import sample_building, sample_path, shared_building, shared_model
from tests.mapping.synthetic_ifc import PlanModel, rectangle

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


@pytest.mark.parametrize("percent", [10, 50, 90])
def test_a_truncated_file_is_refused_as_truncated(tmp_path: Path, percent: int) -> None:
    data = shared_model(SMALLHOUSE).read_bytes()
    with pytest.raises(IfcImportError, match="truncated or incomplete"):
        read_building(_variant(tmp_path, "cut.ifc", data[: len(data) * percent // 100]))


@pytest.mark.parametrize("percent", [10, 50, 90])
@pytest.mark.parametrize(
    "command",
    [
        ["extract"],
        ["map"],
        ["plan", "--from", "CORRIDOR OUEST", "--to", "BUREAU 101"],
        ["simulate", "--from", "CORRIDOR OUEST", "--to", "BUREAU 101"],
        ["robot"],
        ["site", "show"],
    ],
)
def test_every_command_refuses_a_truncated_model_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: list[str], percent: int
) -> None:
    data = sample_path().read_bytes()
    cut = _variant(tmp_path, "cut.ifc", data[: len(data) * percent // 100])
    position = 2 if command[0] == "site" else 1  # MODEL comes after the action of ``birs site``
    assert cli.main([*command[:position], str(cut), *command[position:]]) == 2
    captured = capsys.readouterr()
    assert captured.err.splitlines() == [
        f"birs: error: {cut}: the IFC file is truncated or incomplete: its {cut.stat().st_size} bytes "
        "do not end with END-ISO-10303-21; (was the copy or the export interrupted?)"
    ]
    assert not (tmp_path / "cut.site.json").exists()


def test_a_utf8_byte_order_mark_is_skipped(tmp_path: Path) -> None:
    data = shared_model(SMALLHOUSE).read_bytes()
    marked = read_building(_variant(tmp_path, "bom.ifc", b"\xef\xbb\xbf" + data))
    plain = shared_building(SMALLHOUSE)
    assert [s.global_id for s in marked.spaces] == [s.global_id for s in plain.spaces]
    assert len(marked.walls) == len(plain.walls) > 0
    assert marked.source == str(tmp_path / "bom.ifc")


def test_an_ifc4_file_whose_header_says_ifc2x3_is_refused_naming_the_mismatch(tmp_path: Path) -> None:
    data = sample_path().read_bytes()
    lying = data.replace(b"FILE_SCHEMA(('IFC4'));", b"FILE_SCHEMA(('IFC2X3'));", 1)
    assert lying != data
    with pytest.raises(IfcImportError, match=r"declares IFC2X3 but uses IFC\w+, which IFC2X3 does not have"):
        read_building(_variant(tmp_path, "lying.ifc", lying))


def test_a_reference_to_an_undefined_entity_is_refused(tmp_path: Path) -> None:
    data = shared_model(SMALLHOUSE).read_bytes()
    dangling = data.replace(b"#111= IFCLOCALPLACEMENT(#32,#110);", b"#111= IFCLOCALPLACEMENT(#32,#999999);")
    assert dangling != data
    with pytest.raises(IfcImportError, match=r"corrupt .*#999999"):
        read_building(_variant(tmp_path, "dangling.ifc", dangling))


def _cyclic_model(tmp_path: Path, length: int) -> Path:
    """The tiny model with the wall's placement relative to itself (1) or to a chain back to it."""
    ifc = tiny_model()
    wall = ifc.by_type("IfcWall")[0]
    placement = wall.ObjectPlacement
    origin = ifc.createIfcAxis2Placement3D(ifc.createIfcCartesianPoint((0.0, 0.0, 0.0)), None, None)
    chain = [placement, *(ifc.createIfcLocalPlacement(None, origin) for _ in range(length - 1))]
    for child, parent in zip(chain, [*chain[1:], chain[0]], strict=True):
        child.PlacementRelTo = parent
    path = tmp_path / f"cycle{length}.ifc"
    ifc.write(str(path))
    return path


@pytest.mark.parametrize("length", [1, 2, 5])
def test_a_placement_cycle_is_refused_before_geometry(tmp_path: Path, length: int) -> None:
    path = _cyclic_model(tmp_path, length)
    expected = (
        "relative to itself" if length == 1 else f"{length} placements are placed relative to each other"
    )
    # in a child process: were the cycle to reach ifcopenshell's geometry, it would die of SIGSEGV
    result = subprocess.run(
        [sys.executable, "-m", "birs_core", "extract", str(path)], capture_output=True, text=True, check=False
    )
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"birs: error: {path}: ")
    assert expected in lines[0]


def test_a_placement_relative_to_no_placement_is_refused(tmp_path: Path) -> None:
    data = shared_model(SMALLHOUSE).read_bytes()
    bad = data.replace(b"#111= IFCLOCALPLACEMENT(#32,#110);", b"#111= IFCLOCALPLACEMENT(#110,#110);")
    words = (
        r"#111 \(IfcLocalPlacement\) has #110 \(IfcAxis2Placement3D\) as its PlacementRelTo, which must be"
    )
    with pytest.raises(IfcImportError, match=words):
        read_building(_variant(tmp_path, "rel.ifc", bad))


@pytest.mark.parametrize(
    ("original", "damaged", "words"),
    [
        (
            b"#2179= IFCMAPPEDITEM(#2049,#1631);",
            b"#2179= IFCMAPPEDITEM(#1954,#1631);",
            "#2179 (IfcMappedItem) has #1954 (IfcCartesianPoint) as its MappingSource, which must be an IfcRepresentationMap",
        ),
        (
            b"IFCRELAGGREGATES('3Zu5Bv0LOHrPC100A6FoQQ',#41,$,$,#113,",
            b"IFCRELAGGREGATES('3Zu5Bv0LOHrPC100A6FoQQ',#41,$,$,#588,",
            "#2559 (IfcRelAggregates) has #588 (IfcArbitraryOpenProfileDef) as its RelatingObject, which must be an IfcObjectDefinition",
        ),
    ],
)
def test_a_reference_of_the_wrong_type_is_refused_before_geometry(
    tmp_path: Path, original: bytes, damaged: bytes, words: str
) -> None:
    data = shared_model(SMALLHOUSE).read_bytes()
    assert original in data
    path = _variant(tmp_path, "damaged.ifc", data.replace(original, damaged))
    # in a child process: ifcopenshell's geometry dies of SIGSEGV on such a reference
    result = subprocess.run(
        [sys.executable, "-m", "birs_core", "extract", str(path)], capture_output=True, text=True, check=False
    )
    assert result.returncode == 2, result.stderr
    assert result.stderr.splitlines() == [f"birs: error: {path}: {words}: the file is corrupt"]


def test_a_writeback_refuses_a_truncated_model(tmp_path: Path) -> None:
    data = sample_path().read_bytes()
    cut = _variant(tmp_path, "cut.ifc", data[: len(data) // 2])
    space = sample_building().spaces[0].global_id
    with pytest.raises(IfcImportError, match="truncated or incomplete"):
        write_back(cut, {space: SpaceStatus(hazard=True)})
    assert cut.read_bytes() == data[: len(data) // 2]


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


def test_check_placements_on_its_own_names_a_placement_relative_to_no_placement(tmp_path: Path) -> None:
    data = shared_model(SMALLHOUSE).read_bytes()
    path = _variant(
        tmp_path,
        "rel.ifc",
        data.replace(b"#111= IFCLOCALPLACEMENT(#32,#110);", b"#111= IFCLOCALPLACEMENT(#110,#110);"),
    )
    ifc = ifcopenshell.open(str(path))  # without the reference check open_spf makes first
    with pytest.raises(
        IfcImportError,
        match=r"#111 \(IfcLocalPlacement\) is placed relative to #110 \(IfcAxis2Placement3D\), which is no placement",
    ):
        check_placements(ifc, path)


def test_a_2d_point_placing_a_3d_axis_is_one_error_not_a_numpy_traceback(tmp_path: Path) -> None:
    data = shared_model(SMALLHOUSE).read_bytes()
    original = b"#813= IFCCARTESIANPOINT((7815.9280719318,-9080.7288747893,0.));"
    assert original in data
    flat = data.replace(original, b"#813= IFCCARTESIANPOINT((7815.9280719318,-9080.7288747893));")
    with pytest.raises(IfcImportError, match="breaks a rule of its schema that ifcopenshell relies on"):
        read_building(_variant(tmp_path, "flat.ifc", flat))


def test_an_error_in_birs_own_code_keeps_its_traceback() -> None:
    with pytest.raises(ValueError, match="a bug in BIRS"), ifcopenshell_failures("model.ifc"):
        raise ValueError("a bug in BIRS")


@pytest.mark.parametrize(
    ("value", "found"),
    [(b"#41", "#41 (IfcOwnerHistory)"), (b"'abc'", "a str ('abc')"), (b".T.", "a bool (True)")],
)
def test_a_value_of_the_wrong_type_is_refused_naming_the_attribute(
    tmp_path: Path, value: bytes, found: str
) -> None:
    data = shared_model(SMALLHOUSE).read_bytes()
    original = b"'309482',2134.,915.);"
    assert original in data
    path = _variant(tmp_path, "width.ifc", data.replace(original, b"'309482',2134.," + value + b");"))
    with pytest.raises(IfcImportError) as caught:
        read_building(path)
    assert str(caught.value) == (
        f"{path}: #2094 (IfcDoor) has {found} as its OverallWidth, which must be an "
        "IfcPositiveLengthMeasure: the file is corrupt"
    )


def _space_definition_missing(tmp_path: Path) -> tuple[Path, int]:
    """The tiny model, its spaces' hazard in BIRS_SiteStatus and one IfcRelDefinesByProperties with ``$``."""
    ifc = tiny_model()
    spaces = ifc.by_type("IfcSpace")
    for space in spaces:
        pset = ifcopenshell.api.run("pset.add_pset", ifc, product=space, name="BIRS_SiteStatus")
        ifcopenshell.api.run("pset.edit_pset", ifc, pset=pset, properties={"ConstructionActivity": "Ponçage"})
    rel = ifc.createIfcRelDefinesByProperties(ifcopenshell.guid.new(), None, None, None, spaces, None)
    path = tmp_path / "no-definition.ifc"
    ifc.write(str(path))
    return path, rel.id()


def test_a_property_relation_without_its_definition_is_skipped_with_one_warning(tmp_path: Path) -> None:
    path, rel = _space_definition_missing(tmp_path)
    building = read_building(path)
    assert [w for w in building.warnings if f"#{rel}" in w] == [
        f"#{rel} (IfcRelDefinesByProperties) skipped: its RelatingPropertyDefinition is $ (none)"
    ]  # once, though it relates both spaces
    assert [s.name for s in building.spaces] == ["S0", "S1"]
    assert [st.hazard_description for _, st in building.site_status] == ["Ponçage", "Ponçage"]


def test_a_writeback_into_a_property_relation_without_its_definition_is_one_error(tmp_path: Path) -> None:
    path, _ = _space_definition_missing(tmp_path)
    before = path.read_bytes()
    space = str(ifcopenshell.open(str(path)).by_type("IfcSpace")[0].GlobalId)
    with pytest.raises(IfcImportError, match="breaks a rule of its schema that ifcopenshell relies on"):
        write_back(path, {space: SpaceStatus(hazard=True)})
    assert path.read_bytes() == before


def _door_placed_with_a_zero_direction(tmp_path: Path, attribute: str) -> tuple[Path, str, int]:
    """Rooms A (south) and B (north) and a door between them whose placement's ``attribute`` is (0, 0, 0).

    The door runs along x on the floor, so IFC's default for either direction is the one it was
    meant to have.
    """
    m = PlanModel("Zero direction")
    t = 0.2
    m.wall("south", (-t, -t, 4 + t, 0))
    m.wall("north", (-t, 8, 4 + t, 8 + t))
    m.wall("west", (-t, 0, 0, 8))
    m.wall("east", (4, 0, 4 + t, 8))
    between = m.wall("between", (0, 3.9, 4, 4.1))
    m.space("A", rectangle(0, 0, 4, 3.9))
    m.space("B", rectangle(0, 4.1, 4, 8))
    door = m.door(between, "D1", (2.0, 4.0), 0.9, 0.2, along_x=True)
    zero = m.ifc.createIfcDirection((0.0, 0.0, 0.0))
    setattr(door.ObjectPlacement.RelativePlacement, attribute, zero)
    return m.write(tmp_path / "zero.ifc"), str(door.GlobalId), zero.id()


@pytest.mark.parametrize(("attribute", "default"), [("RefDirection", "(1, 0, 0)"), ("Axis", "(0, 0, 1)")])
def test_a_door_placed_with_a_zero_length_direction_is_kept_with_the_default_and_a_warning(
    tmp_path: Path, attribute: str, default: str
) -> None:
    path, gid, direction = _door_placed_with_a_zero_direction(tmp_path, attribute)
    building = read_building(path)  # numpy's RuntimeWarning would fail the test (-W error)
    [door] = building.doors
    assert door.global_id == gid
    names = {s.global_id: s.name for s in building.spaces}
    assert sorted(names[c] for c in door.connects) == ["A", "B"]
    assert f"door {gid} (D1): the {attribute} of its placement, #{direction} (IfcDirection), has zero length; " \
        f"read as absent, IFC's default {default}" in building.warnings
