"""Site status: merging IFC and site file, room lookup, the site file, IFC write-back, ``birs site``."""

from __future__ import annotations

import datetime as dt
import json
import os
import shutil
from pathlib import Path

import ifcopenshell
import ifcopenshell.util.element
import pytest
from shapely.geometry import box

from birs_core.atomic import write_atomically
from birs_core.bim.errors import AmbiguousSpaceError, SiteStatusError, UnknownSpaceError
from birs_core.bim.ifc_io import read_building
from birs_core.bim.ifc_writeback import write_back
from birs_core.bim.model import BoundsMethod, Building, Space, SpaceStatus, Storey
from birs_core.bim.rooms import normalize_name, resolve_space
from birs_core.bim.site_file import (
    default_site_path,
    load_site_status,
    save_site_status,
)
from birs_core.bim.site_pset import PSET_NAME, status_from_properties
from birs_core.bim.site_status import (
    check_space_ids,
    effective_status,
    scan_age_days,
    with_hazard,
    with_scan,
    without_hazard,
)
from birs_core.bim.xml_db import write_building
from birs_core.cli import main
from tests.conftest import sample_path, shared_model

DAY = dt.date(2026, 12, 1)
SMALLHOUSE_ROOMS = ("1Y9nGTxX90dwWkO9TbXfa9", "1Y9nGTxX90dwWkO9TbXfaA", "1Y9nGTxX90dwWkO9TbXfaF")


def _space(gid: str, name: str, long_name: str | None, storey: str = "S0") -> Space:
    display = long_name or name or gid
    return Space(
        gid,
        name,
        long_name,
        display,
        storey,
        box(0, 0, 1, 1),
        (0.5, 0.5),
        1.0,
        None,
        0.0,
        (),
        BoundsMethod.NONE,
    )


def site_building() -> Building:
    """Rooms in three languages, two sharing a LongName on different storeys, one IFC status."""
    spaces = (
        _space("GID_KORIDOR", "K1", "Коридор"),
        _space("GID_REUNION", "106", "Salle de Réunion"),
        _space("GID_ROOM_A", "1", "Room"),
        _space("GID_ROOM_B", "2", "Room", storey="S1"),
        _space("gid_room_b", "3", None, storey="S1"),  # differs from the one above only in case
        _space("GID_BARE", "Büro", None),
    )
    return Building(
        name="Chantier",
        schema="IFC4",
        source="chantier.ifc",
        storeys=(Storey("S0", "RDC", 0.0), Storey("S1", "R+1", 3.0)),
        spaces=spaces,
        walls=(),
        doors=(),
        passages=(),
        verticals=(),
        site_status=(("GID_REUNION", SpaceStatus(DAY, True, "Peinture")),),
    )


# ------------------------------------------------------------------ effective status, helpers


def test_every_space_gets_a_status_ifc_first_then_the_file() -> None:
    building = site_building()
    overrides = {"GID_ROOM_A": SpaceStatus(dt.date(2026, 12, 12))}
    status = effective_status(building, overrides)
    assert list(status) == [s.global_id for s in building.spaces]
    assert status["GID_REUNION"] == SpaceStatus(DAY, True, "Peinture")
    assert status["GID_ROOM_A"] == SpaceStatus(dt.date(2026, 12, 12))
    assert status["GID_KORIDOR"] == SpaceStatus()


def test_the_site_file_overrides_the_ifc_status() -> None:
    status = effective_status(site_building(), {"GID_REUNION": SpaceStatus(DAY, False, "")})
    assert status["GID_REUNION"].hazard is False


def test_unknown_ids_are_listed_all_at_once() -> None:
    with pytest.raises(SiteStatusError, match=r"2 site-status entries .*: NOPE1, NOPE2"):
        effective_status(
            site_building(), {"NOPE2": SpaceStatus(), "GID_BARE": SpaceStatus(), "NOPE1": SpaceStatus()}
        )


def test_check_space_ids_accepts_known_ids() -> None:
    check_space_ids(site_building(), ["GID_BARE", "GID_ROOM_A"])


def test_helpers_return_new_mappings_and_keep_the_other_fields() -> None:
    original = {"A": SpaceStatus(DAY, False, "")}
    hazardous = with_hazard(original, "A", "Soudure")
    assert original == {"A": SpaceStatus(DAY, False, "")}
    assert hazardous["A"] == SpaceStatus(DAY, True, "Soudure")
    rescanned = with_scan(hazardous, "A", dt.date(2026, 12, 13))
    assert rescanned["A"] == SpaceStatus(dt.date(2026, 12, 13), True, "Soudure")
    assert without_hazard(rescanned, "A")["A"] == SpaceStatus(dt.date(2026, 12, 13), False, "")
    assert with_scan({}, "B", DAY) == {"B": SpaceStatus(DAY)}


def test_scan_age_counts_days_and_is_none_when_never_scanned() -> None:
    assert scan_age_days(SpaceStatus(DAY), dt.date(2026, 12, 31)) == 30
    assert scan_age_days(SpaceStatus(), dt.date(2026, 12, 31)) is None


@pytest.mark.parametrize(
    ("properties", "expected"),
    [
        ({"LastScanDate": "2026-12-01", "ConstructionActivity": ""}, SpaceStatus(DAY, False, "")),
        ({"ConstructionActivity": "Ponçage"}, SpaceStatus(None, True, "Ponçage")),
        ({"ConstructionActivity": "Ponçage", "HazardActive": False}, SpaceStatus(None, False, "Ponçage")),
        ({"HazardActive": True}, SpaceStatus(None, True, "")),
        ({"LastScanDate": "le 1er décembre"}, SpaceStatus()),
        ({"LastScanDate": "2026-12-01T08:30:00"}, SpaceStatus(DAY)),
    ],
)
def test_pset_values_are_read_with_fallbacks(properties: dict[str, object], expected: SpaceStatus) -> None:
    assert status_from_properties(properties) == expected


# ------------------------------------------------------------------------------ room lookup


@pytest.mark.parametrize(
    ("query", "gid"),
    [
        ("Коридор", "GID_KORIDOR"),
        ("коридор", "GID_KORIDOR"),
        ("  KORIDOR  ".replace("KORIDOR", "КОРИДОР"), "GID_KORIDOR"),
        ("k1", "GID_KORIDOR"),
        ("salle de réunion", "GID_REUNION"),
        ("SALLE  DE RÉUNION", "GID_REUNION"),
        ("salle de reunion", "GID_REUNION"),  # accents may be left out
        ("106", "GID_REUNION"),
        ("büro", "GID_BARE"),
        ("GID_REUNION", "GID_REUNION"),
        ("gid_reunion", "GID_REUNION"),
        ("GID_ROOM_B", "GID_ROOM_B"),  # exact GlobalId wins over its case-folded twin
        ("gid_room_b", "gid_room_b"),
    ],
)
def test_rooms_are_found_by_any_of_their_names(query: str, gid: str) -> None:
    assert resolve_space(site_building(), query).global_id == gid


def test_a_name_shared_by_two_rooms_is_ambiguous_and_lists_both() -> None:
    with pytest.raises(AmbiguousSpaceError) as caught:
        resolve_space(site_building(), "room")
    assert caught.value.candidates == ("GID_ROOM_A", "GID_ROOM_B")
    assert "[GID_ROOM_A]" in str(caught.value)
    assert "on R+1" in str(caught.value)


def test_an_unknown_room_suggests_near_names() -> None:
    with pytest.raises(UnknownSpaceError) as caught:
        resolve_space(site_building(), "Salle de Reunoin")
    assert caught.value.candidates == ("GID_REUNION",)
    assert "did you mean" in str(caught.value)


def test_a_partial_name_suggests_the_rooms_containing_it() -> None:
    with pytest.raises(UnknownSpaceError) as caught:
        resolve_space(site_building(), "salle")
    assert caught.value.candidates == ("GID_REUNION",)


def test_an_empty_query_matches_nothing() -> None:
    with pytest.raises(UnknownSpaceError):
        resolve_space(site_building(), "   ")


def test_normalize_name_folds_unicode_forms() -> None:
    assert normalize_name("Re\u0301union") == normalize_name("RÉUNION")


# -------------------------------------------------------------------------------- site file


def test_the_site_file_sits_beside_the_model() -> None:
    assert default_site_path(Path("/chantier/tour.ifc")) == Path("/chantier/tour.site.json")
    assert default_site_path(Path("tour.xml")) == Path("tour.site.json")


def test_a_missing_site_file_is_empty(tmp_path: Path) -> None:
    assert load_site_status(tmp_path / "nothing.site.json") == {}


def test_save_then_load_gives_the_same_statuses(tmp_path: Path) -> None:
    path = tmp_path / "a.site.json"
    status = {"GID_KORIDOR": SpaceStatus(None, True, "Ponçage « sols »"), "GID_REUNION": SpaceStatus(DAY)}
    save_site_status(path, status, names={"GID_KORIDOR": "Коридор"})
    assert load_site_status(path) == status


def test_the_site_file_layout_is_keyed_by_global_id(tmp_path: Path) -> None:
    path = tmp_path / "a.site.json"
    save_site_status(
        path, {"GID_KORIDOR": SpaceStatus(DAY, True, "Soudure")}, names={"GID_KORIDOR": "Коридор"}
    )
    text = path.read_text(encoding="utf-8")
    assert "Коридор" in text, "names are written as text, not escaped"
    assert json.loads(text) == {
        "v": 1,
        "spaces": {
            "GID_KORIDOR": {
                "name": "Коридор",
                "last_scan_date": "2026-12-01",
                "hazard": True,
                "hazard_description": "Soudure",
            }
        },
    }


def test_missing_fields_take_their_defaults(tmp_path: Path) -> None:
    path = tmp_path / "a.site.json"
    path.write_text('{"v": 1, "spaces": {"A": {}, "B": {"last_scan_date": null}}}', encoding="utf-8")
    assert load_site_status(path) == {"A": SpaceStatus(), "B": SpaceStatus()}


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("{not json", r"not valid JSON: .* line 1 column 2"),
        ("[]", "expected a JSON object at the top, found an array"),
        ('{"spaces": {}}', r"field 'v' must be 1, found None"),
        ('{"v": 2, "spaces": {}}', r"field 'v' must be 1, found 2"),
        ('{"v": true, "spaces": {}}', r"field 'v' must be 1, found True"),
        ('{"v": 1, "rooms": {}}', r"unknown top-level field\(s\) 'rooms'"),
        ('{"v": 1, "spaces": []}', "field 'spaces' must be an object, found an array"),
        ('{"v": 1, "spaces": {"A": 3}}', r"spaces\['A'\]: expected an object, found a number \(3\)"),
        ('{"v": 1, "spaces": {"A": {"hazzard": true}}}', r"spaces\['A'\]: unknown field\(s\) 'hazzard'"),
        ('{"v": 1, "spaces": {"A": {"hazard": "yes"}}}', r"spaces\['A'\]\.hazard: expected true or false"),
        ('{"v": 1, "spaces": {"A": {"hazard": 1}}}', r"spaces\['A'\]\.hazard: expected true or false"),
        ('{"v": 1, "spaces": {"A": {"last_scan_date": "2026-13-01"}}}', r"\.last_scan_date: '2026-13-01'"),
        ('{"v": 1, "spaces": {"A": {"last_scan_date": "01/12/2026"}}}', r"\.last_scan_date: '01/12/2026'"),
        ('{"v": 1, "spaces": {"A": {"last_scan_date": "20261201"}}}', r"\.last_scan_date: '20261201'"),
        ('{"v": 1, "spaces": {"A": {"last_scan_date": 20261201}}}', r"\.last_scan_date: expected"),
        ('{"v": 1, "spaces": {"A": {"hazard_description": 5}}}', r"\.hazard_description: expected a string"),
        ('{"v": 1, "spaces": {"A": {"name": null}}}', r"\.name: expected a string, found null"),
    ],
)
def test_a_malformed_site_file_is_an_error_naming_the_field(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.site.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SiteStatusError, match=message) as caught:
        load_site_status(path)
    assert str(caught.value).startswith(str(path))


def test_a_site_file_that_is_not_utf8_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "bad.site.json"
    path.write_bytes(b'{"v": 1, "spaces": {"\xe9": {}}}')
    with pytest.raises(SiteStatusError, match="not UTF-8"):
        load_site_status(path)


@pytest.mark.parametrize("failing", ["replace", "fsync"])
def test_a_failed_save_leaves_the_old_site_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failing: str
) -> None:
    path = tmp_path / "a.site.json"
    save_site_status(path, {"A": SpaceStatus(DAY)})
    before = path.read_bytes()

    def crash(*args: object) -> None:
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(os, failing, crash)
    with pytest.raises(SiteStatusError, match="cannot write the site file: Input/output error"):
        save_site_status(path, {"A": SpaceStatus(None, True, "Démolition")})
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert load_site_status(path) == {"A": SpaceStatus(DAY)}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.site.json"]


def test_an_atomic_write_keeps_the_old_file_permissions(tmp_path: Path) -> None:
    path = tmp_path / "a.site.json"
    path.write_bytes(b"old")
    path.chmod(0o640)
    write_atomically(path, b"new")
    assert path.read_bytes() == b"new"
    assert path.stat().st_mode & 0o777 == 0o640


# --------------------------------------------------------------------------- IFC write-back


def _smallhouse(tmp_path: Path) -> Path:
    path = tmp_path / "smallhouse.ifc"
    shutil.copyfile(shared_model("smallhouse_revit2016.ifc"), path)
    path.chmod(0o644)
    return path


def _birs_psets(model: ifcopenshell.file) -> dict[str, list[ifcopenshell.entity_instance]]:
    found: dict[str, list[ifcopenshell.entity_instance]] = {}
    for rel in model.by_type("IfcRelDefinesByProperties"):
        pset = rel.RelatingPropertyDefinition
        if pset.is_a("IfcPropertySet") and pset.Name == PSET_NAME:
            for obj in rel.RelatedObjects:
                found.setdefault(obj.GlobalId, []).append(pset)
    return found


def test_write_back_adds_the_pset_readable_with_get_psets(tmp_path: Path) -> None:
    ifc = _smallhouse(tmp_path)
    out = tmp_path / "out.ifc"
    status = {SMALLHOUSE_ROOMS[0]: SpaceStatus(DAY, True, "Ponçage"), SMALLHOUSE_ROOMS[1]: SpaceStatus()}
    assert write_back(ifc, status, out) == out
    model = ifcopenshell.open(str(out))
    first = ifcopenshell.util.element.get_psets(model.by_guid(SMALLHOUSE_ROOMS[0]))[PSET_NAME]
    assert {k: v for k, v in first.items() if k != "id"} == {
        "LastScanDate": "2026-12-01",
        "ConstructionActivity": "Ponçage",
        "HazardActive": True,
    }
    second = ifcopenshell.util.element.get_psets(model.by_guid(SMALLHOUSE_ROOMS[1]))[PSET_NAME]
    assert "LastScanDate" not in second, "never scanned: no date property"
    assert PSET_NAME not in ifcopenshell.util.element.get_psets(model.by_guid(SMALLHOUSE_ROOMS[2]))
    assert ifc.read_bytes() == shared_model("smallhouse_revit2016.ifc").read_bytes(), "the input is untouched"


def test_write_back_uses_the_ifc_types_of_each_schema(tmp_path: Path) -> None:
    out = tmp_path / "out.ifc"
    write_back(_smallhouse(tmp_path), {SMALLHOUSE_ROOMS[0]: SpaceStatus(DAY, True, "x")}, out)
    model = ifcopenshell.open(str(out))
    (pset,) = _birs_psets(model)[SMALLHOUSE_ROOMS[0]]
    types = {p.Name: p.NominalValue.is_a() for p in pset.HasProperties}
    assert types == {
        "LastScanDate": "IfcLabel",
        "ConstructionActivity": "IfcText",
        "HazardActive": "IfcBoolean",
    }


def test_write_back_twice_edits_the_set_instead_of_adding_one(tmp_path: Path) -> None:
    ifc = _smallhouse(tmp_path)
    status = {gid: SpaceStatus(DAY, True, "Soudure") for gid in SMALLHOUSE_ROOMS}
    write_back(ifc, status)
    once = ifcopenshell.open(str(ifc))
    count = len(list(once))
    write_back(ifc, status)
    twice = ifcopenshell.open(str(ifc))
    assert len(list(twice)) == count
    assert {gid: len(p) for gid, p in _birs_psets(twice).items()} == dict.fromkeys(SMALLHOUSE_ROOMS, 1)
    changed = {SMALLHOUSE_ROOMS[0]: SpaceStatus(dt.date(2026, 12, 13), False, "")}
    write_back(ifc, changed)
    thrice = ifcopenshell.open(str(ifc))
    assert len(_birs_psets(thrice)[SMALLHOUSE_ROOMS[0]]) == 1
    props = ifcopenshell.util.element.get_psets(thrice.by_guid(SMALLHOUSE_ROOMS[0]))[PSET_NAME]
    assert (props["LastScanDate"], props["ConstructionActivity"], props["HazardActive"]) == (
        "2026-12-13",
        "",
        False,
    )


def test_write_back_refuses_unknown_spaces_and_writes_nothing(tmp_path: Path) -> None:
    ifc = _smallhouse(tmp_path)
    before = ifc.read_bytes()
    with pytest.raises(SiteStatusError, match="no IfcSpace with GlobalId NOT_A_ROOM"):
        write_back(ifc, {"NOT_A_ROOM": SpaceStatus(), SMALLHOUSE_ROOMS[0]: SpaceStatus()})
    assert ifc.read_bytes() == before


def test_write_back_is_read_back_by_the_ifc_reader(tmp_path: Path) -> None:
    """The sample (IFC4) already carries a set on SALLE DE REUNION 106: it is edited, typed IfcDate."""
    ifc = tmp_path / "sample.ifc"
    shutil.copyfile(sample_path(), ifc)
    building = read_building(ifc)
    reunion = resolve_space(building, "SALLE DE REUNION 106").global_id
    corridor = resolve_space(building, "CORRIDOR CENTRAL").global_id
    status = {
        reunion: SpaceStatus(dt.date(2026, 12, 12), True, "Chape"),
        corridor: SpaceStatus(DAY, True, ""),
    }
    write_back(ifc, status)
    model = ifcopenshell.open(str(ifc))
    psets = _birs_psets(model)
    assert len(psets[reunion]) == 1
    date_type = {p.Name: p.NominalValue.is_a() for p in psets[reunion][0].HasProperties}["LastScanDate"]
    assert date_type == "IfcDate"
    again = read_building(ifc)
    assert dict(again.site_status)[reunion] == status[reunion]
    assert dict(again.site_status)[corridor] == status[corridor]


# ------------------------------------------------------------------------------ birs site


@pytest.fixture
def xml_model(tmp_path: Path) -> Path:
    path = tmp_path / "chantier.xml"
    write_building(site_building(), path)
    return path


def test_cli_show_lists_every_room_with_its_status(
    xml_model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["site", "show", str(xml_model)]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0].split() == ["room", "name", "storey", "last", "scan", "age", "[d]", "hazard"]
    reunion = next(line for line in lines if line.startswith("Salle de Réunion"))
    age = (dt.date.today() - DAY).days
    assert reunion.split()[-4:] == ["RDC", "2026-12-01", str(age), "Peinture"]
    assert next(line for line in lines if line.startswith("Коридор")).split()[-1] == "never"
    assert "6 rooms, 1 with a hazard" in out


def test_cli_set_records_a_hazard_and_a_scan_in_the_site_file(
    xml_model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert (
        main(["site", "set", str(xml_model), "коридор", "--hazard", " Ponçage ", "--scanned", "2026-12-02"])
        == 0
    )
    site = xml_model.with_name("chantier.site.json")
    assert load_site_status(site) == {"GID_KORIDOR": SpaceStatus(dt.date(2026, 12, 2), True, "Ponçage")}
    assert json.loads(site.read_text(encoding="utf-8"))["spaces"]["GID_KORIDOR"]["name"] == "Коридор"
    assert "hazard: Ponçage" in capsys.readouterr().out
    assert main(["site", "set", str(xml_model), "K1", "--clear-hazard", "--scanned", "today"]) == 0
    assert load_site_status(site) == {"GID_KORIDOR": SpaceStatus(dt.date.today(), False, "")}


def test_cli_set_keeps_what_the_ifc_says_of_the_room(xml_model: Path) -> None:
    assert main(["site", "set", str(xml_model), "106", "--clear-hazard"]) == 0
    status = load_site_status(xml_model.with_name("chantier.site.json"))
    assert status == {"GID_REUNION": SpaceStatus(DAY, False, "")}, "the IFC's scan date is kept"


def test_cli_set_with_an_explicit_site_file(xml_model: Path, tmp_path: Path) -> None:
    site = tmp_path / "elsewhere.json"
    assert main(["site", "set", str(xml_model), "büro", "--scanned", "2026-11-30", "--site", str(site)]) == 0
    assert load_site_status(site) == {"GID_BARE": SpaceStatus(dt.date(2026, 11, 30))}
    assert not xml_model.with_name("chantier.site.json").exists()


def test_cli_set_an_ambiguous_room_lists_the_candidates(
    xml_model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["site", "set", str(xml_model), "Room", "--clear-hazard"]) == 2
    err = capsys.readouterr().err
    assert "ambiguous" in err
    assert "[GID_ROOM_A]" in err
    assert "[GID_ROOM_B]" in err
    assert not xml_model.with_name("chantier.site.json").exists()


def test_cli_set_needs_something_to_set(xml_model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["site", "set", str(xml_model), "K1"]) == 2
    assert "nothing to set" in capsys.readouterr().err


@pytest.mark.parametrize(
    "extra",
    [
        ["--scanned", "2999-01-01"],
        ["--scanned", "hier"],
        ["--hazard", "  "],
        ["--hazard", "x", "--clear-hazard"],
    ],
)
def test_cli_set_rejects_bad_options(xml_model: Path, extra: list[str]) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["site", "set", str(xml_model), "K1", *extra])
    assert caught.value.code == 2


def test_cli_write_back_writes_the_site_file_into_the_ifc(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ifc = _smallhouse(tmp_path)
    save_site_status(default_site_path(ifc), {SMALLHOUSE_ROOMS[2]: SpaceStatus(DAY, True, "Coffrage")})
    out = tmp_path / "out.ifc"
    assert main(["site", "write-back", str(ifc), "-o", str(out)]) == 0
    assert "1 room(s)" in capsys.readouterr().out
    model = ifcopenshell.open(str(out))
    props = ifcopenshell.util.element.get_psets(model.by_guid(SMALLHOUSE_ROOMS[2]))[PSET_NAME]
    assert props["ConstructionActivity"] == "Coffrage"


def test_cli_write_back_refuses_an_xml_model(xml_model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["site", "write-back", str(xml_model)]) == 2
    assert "needs the IFC model" in capsys.readouterr().err
