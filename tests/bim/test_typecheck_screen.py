"""The text screen of the type check passes only values the exact check passes, and finds every wrong one."""

from __future__ import annotations

from pathlib import Path

import ifcopenshell
import pytest

from birs_core.bim.errors import IfcImportError
from birs_core.bim.spf import open_spf
from birs_core.bim.spf_screen import suspects
from birs_core.bim.typecheck import check_types
from tests.conftest import SHARED_MODELS, shared_model

SMALLHOUSE = "smallhouse_revit2016.ifc"


def _damaged(tmp_path: Path, original: bytes, damaged: bytes) -> tuple[Path, bytes]:
    data = shared_model(SMALLHOUSE).read_bytes()
    assert original in data
    path = tmp_path / "damaged.ifc"
    path.write_bytes(data.replace(original, damaged))
    return path, path.read_bytes()


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_the_screen_passes_every_instance_of_a_sound_shared_model(name: str) -> None:
    path = shared_model(name)
    ifc = ifcopenshell.open(str(path))
    assert suspects(ifc, path.read_bytes()) == []
    check_types(ifc, path)  # and the exact check agrees: nothing wrong


@pytest.mark.parametrize(
    ("original", "damaged", "instance"),
    [
        (
            b"#2179= IFCMAPPEDITEM(#2049,#1631);",
            b"#2179= IFCMAPPEDITEM(#1954,#1631);",
            2179,
        ),  # wrong reference
        (b"'309482',2134.,915.);", b"'309482',2134.,'abc');", 2094),  # a string for a length
        (b"'309482',2134.,915.);", b"'309482',2134.,.T.);", 2094),  # a boolean for a length
        (b"'309482',2134.,915.);", b"'309482',2134.,(915.));", 2094),  # a list for one value
        (b"'309482',2134.,915.);", b"'309482',2134.,#41);", 2094),  # a reference for a length
        (  # a typed value the select does not hold
            b"#268= IFCPROPERTYSINGLEVALUE('Category',$,IFCLABEL('Rooms'),$);",
            b"#268= IFCPROPERTYSINGLEVALUE('Category',$,IFCGLOBALLYUNIQUEID('Rooms'),$);",
            268,
        ),
    ],
)
def test_the_screen_names_the_instance_holding_a_wrong_value(
    tmp_path: Path, original: bytes, damaged: bytes, instance: int
) -> None:
    path, data = _damaged(tmp_path, original, damaged)
    ifc = ifcopenshell.open(str(path))
    assert suspects(ifc, data) == [instance]
    with pytest.raises(IfcImportError, match=f"#{instance} "):
        open_spf(path)


def test_a_typed_value_outside_its_select_is_refused_naming_it(tmp_path: Path) -> None:
    path, _ = _damaged(tmp_path, b"IFCLABEL('Rooms')", b"IFCGLOBALLYUNIQUEID('Rooms')")
    with pytest.raises(IfcImportError) as caught:
        open_spf(path)
    assert str(caught.value) == (
        f"{path}: #268 (IfcPropertySingleValue) has IfcGloballyUniqueId as its NominalValue, "
        "which must be an IfcValue: the file is corrupt"
    )


def test_text_the_screen_cannot_follow_is_checked_value_by_value(tmp_path: Path) -> None:
    # a comment among the instances: the screen gives up, the exact check still finds the wrong value
    path, data = _damaged(
        tmp_path, b"#2179= IFCMAPPEDITEM(#2049,#1631);", b"/* x */ #2179= IFCMAPPEDITEM(#1954,#1631);"
    )
    ifc = ifcopenshell.open(str(path))
    assert suspects(ifc, data) is None
    with pytest.raises(IfcImportError, match="#2179 "):
        open_spf(path)


def test_whitespace_inside_a_statement_sends_it_to_the_exact_check(tmp_path: Path) -> None:
    path, data = _damaged(
        tmp_path, b"#2179= IFCMAPPEDITEM(#2049,#1631);", b"#2179= IFCMAPPEDITEM( #2049,#1631);"
    )
    ifc = ifcopenshell.open(str(path))
    assert suspects(ifc, data) == [2179]
    open_spf(path)  # the value is right: read exactly, it passes


@pytest.mark.parametrize("keyword", [b"ENDSEC;", b"DATA;", b"ENDSEC; DATA;"])
def test_section_keywords_inside_a_string_neither_end_the_data_section_nor_start_one(
    tmp_path: Path, keyword: bytes
) -> None:
    # the section ends at its first ENDSEC only when that one lies outside strings
    path, data = _damaged(tmp_path, b"IFCLABEL('Rooms')", b"IFCLABEL('" + keyword + b"')")
    ifc = ifcopenshell.open(str(path))
    assert suspects(ifc, data) == []  # screened to the end: every statement read and passed
    statement = b"#268= IFCPROPERTYSINGLEVALUE('Category',$,IFCLABEL('Rooms'),$);"
    wrong = b"#268= IFCPROPERTYSINGLEVALUE('" + keyword + b"',$,IFCGLOBALLYUNIQUEID('Rooms'),$);"
    path, data = _damaged(tmp_path, statement, wrong)
    assert suspects(ifcopenshell.open(str(path)), data) == [268]  # and a wrong value beside it is found
