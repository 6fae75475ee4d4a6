"""The BIRS XML database: exact round trips, the shipped XSD, and refusals that name the line."""

from __future__ import annotations

import dataclasses
import datetime as dt
import os
import re
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from lxml import etree
from shapely.geometry import MultiPolygon, Polygon

from birs_core.bim.errors import XmlDatabaseError
from birs_core.bim.model import (
    OUTSIDE,
    BoundsMethod,
    Building,
    DirectionSource,
    Door,
    Passage,
    PassageKind,
    Space,
    SpaceStatus,
    Storey,
    VerticalConnection,
    Wall,
)
from birs_core.bim.xml_db import (
    XML_DB_VERSION,
    export_building,
    import_building,
    read_building_xml,
    schema,
    write_building,
)
from tests.conftest import SHARED_MODELS, sample_building, shared_building

REPO = Path(__file__).resolve().parents[2]

HOLED = Polygon(
    [(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)], [[(1.0, 1.0), (1.0, 2.0), (2.0, 2.0), (2.0, 1.0)]]
)
# coordinates whose decimal forms are long: repr must carry every bit
AWKWARD = Polygon([(0.1 + 0.2, 1 / 3), (1e-300, 2.0), (123456789.12345679, 5e-324), (0.1 + 0.2, 1 / 3)])
L_SHAPE = Polygon([(5.0, 0.0), (7.0, 0.0), (7.0, 1.0), (6.0, 1.0), (6.0, 2.0), (5.0, 2.0)])
MIXED_DIMS = MultiPolygon([L_SHAPE, Polygon([(10.0, 10.0, 1.5), (11.0, 10.0, 1.5), (11.0, 11.0, 1.5)])])


def tiny_building() -> Building:
    """Two storeys, spaces with a hole and without a footprint, every optional both ways."""
    corridor = Space(
        global_id="2O2Fr$t4X7Zf8NOew3FLOH",
        name="C01",
        long_name="Коридор",
        display_name="Коридор",
        storey="S0",
        footprint=HOLED,
        center=(0.5, 0.5),
        area_m2=11.0,
        stored_area_m2=None,
        floor_z=-0.0,
        walls=("W1", "W2"),
        bounds_method=BoundsMethod.BOUNDARIES,
    )
    reunion = Space(
        global_id="0xScRe$Reunion0000000a",
        name="106",
        long_name="",  # present but empty: not the same as None
        display_name="Salle de Réunion 106",
        storey=None,
        footprint=AWKWARD,
        center=(0.1, 0.2),
        area_m2=0.30000000000000004,
        stored_area_m2=12.5,
        floor_z=3.0,
        walls=(),
        bounds_method=BoundsMethod.GEOMETRY,
        top_z=9.000000000000002,  # spans storeys: a lift shaft
    )
    vestibule = dataclasses.replace(  # a separate piece of Réunion's floor (mapping.drivable)
        reunion,
        global_id="0xScRe$Reunion0000000a#2",
        name="106 (2 of 2)",
        display_name="Salle de Réunion 106 (2 of 2)",
        piece_of="0xScRe$Reunion0000000a",
    )
    nowhere = Space(
        "NOFOOT", "", None, "NOFOOT", "S1", Polygon(), (0.0, 0.0), 0.0, None, 0.0, (), BoundsMethod.NONE
    )
    walls = (
        Wall("W1", "IfcWallStandardCase", "Mur", "S0", ("Béton", ""), False, HOLED, 0.0, 3.0),
        Wall("W2", "IfcCurtainWall", "", None, (), True, MIXED_DIMS, -1e-9, float("inf")),
    )
    door = Door(
        global_id="D1",
        name='Porte <&> "d\'entrée"',
        storey="S0",
        center=(1.0, 2.0),
        width=0.9,
        depth=0.2,
        axis=(0.7071067811865476, 0.7071067811865475),
        normal=(-0.7071067811865475, 0.7071067811865476),
        connects=("2O2Fr$t4X7Zf8NOew3FLOH", OUTSIDE),
        swings_into=None,
        operation_type="NOTDEFINED",
        direction_source=DirectionSource.UNKNOWN,
    )
    door2 = dataclasses.replace(
        door,
        global_id="D2",
        swings_into="0xScRe$Reunion0000000a",
        direction_source=DirectionSource.OPERATION_TYPE,
        connects=("2O2Fr$t4X7Zf8NOew3FLOH", "0xScRe$Reunion0000000a", "NOFOOT"),
        floor_z=-0.1,
    )
    return Building(
        name="Bâtiment d'essai",
        schema="IFC4",
        source="/site/essai.ifc",
        storeys=(Storey("S0", "Rez-de-chaussée", 0.0), Storey("S1", "Étage 1", 3.0000000000000004)),
        spaces=(corridor, reunion, nowhere, vestibule),
        walls=walls,
        doors=(door, door2),
        passages=(
            Passage(("0xScRe$Reunion0000000a", "2O2Fr$t4X7Zf8NOew3FLOH"), None, (2.0, 2.5), 2.85),
            Passage(
                ("0xScRe$Reunion0000000a", "2O2Fr$t4X7Zf8NOew3FLOH"),
                "S0",
                (4.1, 2.5),
                1.2,
                PassageKind.OPENING,
                "0pEnInG$Arch0000000001",
                "Arcade",
                (0.0, -1.0),
                0.2,
            ),
        ),
        verticals=(
            VerticalConnection("V1", "IfcStair", "Escalier", ("S0", "S1"), ("NOFOOT",), (9.0, 9.0), False),
            VerticalConnection(
                "V2",
                "IfcTransportElement",
                "Ascenseur A",
                ("S0", "S1"),
                ("2O2Fr$t4X7Zf8NOew3FLOH", "NOFOOT"),
                (1.0, 1.5),
                True,
                shaft="0xScRe$Reunion0000000a",
                doors=("D2", "D1"),
            ),
            VerticalConnection(  # a lift modelled as one space per storey (issue 22, class 6)
                "V3",
                "IfcSpace",
                "Lift",
                ("S0", "S1"),
                ("2O2Fr$t4X7Zf8NOew3FLOH", "NOFOOT"),
                (3.0, 3.0),
                True,
                shaft="0xScRe$Reunion0000000a",
                doors=("D1",),
                cabins=("0xScRe$Reunion0000000a", "NOFOOT"),
            ),
        ),
        site_status=(
            ("0xScRe$Reunion0000000a", SpaceStatus(dt.date(2026, 12, 1), False, "")),
            ("2O2Fr$t4X7Zf8NOew3FLOH", SpaceStatus(None, True, "Ponçage\tdes sols\r\n2e passe")),
        ),
        warnings=("door D1: geometry failed", "", "  leading and trailing blanks  \n"),
    )


def test_round_trip_is_exact_for_every_field() -> None:
    building = tiny_building()
    again = import_building(export_building(building))
    for field in dataclasses.fields(Building):
        assert getattr(again, field.name) == getattr(building, field.name), field.name
    assert again == building


def test_round_trip_keeps_types_the_model_declares() -> None:
    again = import_building(export_building(tiny_building()))
    assert isinstance(again.spaces, tuple)
    assert isinstance(again.spaces[0].walls, tuple)
    assert type(again.spaces[0].bounds_method) is BoundsMethod
    assert type(again.doors[0].direction_source) is DirectionSource
    assert isinstance(again.walls[1].footprint, MultiPolygon)
    assert isinstance(again.site_status[0][1].last_scan_date, dt.date)


def test_none_and_empty_string_are_different_attributes() -> None:
    root = etree.fromstring(export_building(tiny_building()))
    corridor, reunion, *_ = root.find("spaces").findall("space")
    assert corridor.get("long_name") == "Коридор"
    assert reunion.get("long_name") == ""
    assert "stored_area_m2" not in corridor.attrib
    assert "storey" not in reunion.attrib


def test_floats_are_written_with_repr() -> None:
    root = etree.fromstring(export_building(tiny_building()))
    reunion = root.find("spaces").findall("space")[1]
    assert reunion.get("area_m2") == repr(0.30000000000000004)
    exterior = reunion.find("footprint/polygon/exterior").text.split()
    assert exterior[:4] == [repr(0.1 + 0.2), repr(1 / 3), "1e-300", "2.0"]
    assert root.find("walls").findall("wall")[1].get("z_max") == "INF"


def test_holes_multipolygons_and_3d_parts_survive() -> None:
    again = import_building(export_building(tiny_building()))
    assert len(again.spaces[0].footprint.interiors) == 1
    assert again.spaces[2].footprint.is_empty
    parts = list(again.walls[1].footprint.geoms)
    assert [p.has_z for p in parts] == [False, True]


def test_export_validates_against_the_shipped_xsd() -> None:
    document = etree.fromstring(export_building(tiny_building()))
    assert schema().validate(document), schema().error_log
    assert document.get("version") == str(XML_DB_VERSION)


def _xsd_enumeration(type_name: str) -> set[str]:
    xsd = etree.parse(str(REPO / "birs_core" / "bim" / "birs.xsd"))
    ns = {"xs": "http://www.w3.org/2001/XMLSchema"}
    return set(xsd.xpath(f"//xs:simpleType[@name='{type_name}']//xs:enumeration/@value", namespaces=ns))


@pytest.mark.parametrize("enum", [BoundsMethod, DirectionSource, PassageKind])
def test_xsd_enumerations_match_the_model_enums(
    enum: type[BoundsMethod] | type[DirectionSource] | type[PassageKind],
) -> None:
    assert _xsd_enumeration(enum.__name__) == {member.value for member in enum}


def test_every_model_field_has_an_xsd_attribute_or_element() -> None:
    xsd = (REPO / "birs_core" / "bim" / "birs.xsd").read_text(encoding="utf-8")
    renamed = {"walls": "bounding_walls", "site_status": "site_status", "warnings": "warnings"}
    for record in (Storey, Space, Wall, Door, Passage, VerticalConnection, SpaceStatus, Building):
        for field in dataclasses.fields(record):
            name = renamed.get(field.name, field.name) if record is Space else field.name
            assert f'name="{name}"' in xsd, f"{record.__name__}.{field.name}"


# every character XML 1.0 can hold: no surrogates, no C0 controls but tab, newline, return
XML_TEXT = st.text(
    alphabet=st.characters(exclude_categories=["Cs"], exclude_characters="\ufffe\uffff"),
    max_size=30,
).filter(lambda s: not re.search("[\x00-\x08\x0b\x0c\x0e-\x1f]", s))


@given(
    name=XML_TEXT,
    elevation=st.floats(allow_nan=False),
    warnings=st.lists(XML_TEXT, max_size=4),
    description=XML_TEXT,
)
def test_any_xml_text_and_any_float_round_trip(
    name: str, elevation: float, warnings: list[str], description: str
) -> None:
    building = Building(
        name=name,
        schema="IFC2X3",
        source=name,
        storeys=(Storey(name, name, elevation),),
        spaces=(),
        walls=(),
        doors=(),
        passages=(),
        verticals=(),
        site_status=((name, SpaceStatus(dt.date(1, 1, 1), True, description)),),
        warnings=tuple(warnings),
    )
    assert import_building(export_building(building)) == building


def test_a_control_character_is_refused_on_export_naming_the_field() -> None:
    building = dataclasses.replace(tiny_building(), storeys=(Storey("S0", "bad\x01name", 0.0),))
    with pytest.raises(XmlDatabaseError, match=r"storey 'S0'\.name.*U\+0001"):
        export_building(building)


def test_duplicate_global_ids_are_refused_on_export() -> None:
    b = tiny_building()
    with pytest.raises(XmlDatabaseError, match="unique_space"):
        export_building(dataclasses.replace(b, spaces=(b.spaces[0], b.spaces[0])))


def test_a_footprint_that_is_not_a_polygon_is_refused() -> None:
    b = tiny_building()
    bad = dataclasses.replace(b.walls[0], footprint=HOLED.boundary)
    with pytest.raises(XmlDatabaseError, match="neither Polygon nor MultiPolygon"):
        export_building(dataclasses.replace(b, walls=(bad,)))


def _tampered(old: str, new: str) -> bytes:
    text = export_building(tiny_building()).decode("utf-8")
    assert old in text, old
    return text.replace(old, new, 1).encode("utf-8")


def test_a_vertical_without_doors_from_an_earlier_database_reads_with_none() -> None:
    again = import_building(_tampered("<doors/>", ""))
    assert again.verticals[0].doors == ()
    assert again == tiny_building()


def test_a_passage_from_an_earlier_database_reads_as_a_shared_edge() -> None:
    again = import_building(_tampered(' kind="edge"', ""))
    assert again.passages[0].kind is PassageKind.EDGE
    assert again == tiny_building()


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('area_m2="11.0"', 'area_m2="eleven"', r"line \d+: .*area_m2.*'eleven'"),
        ('area_m2="11.0"', "", r"line \d+: .*area_m2.*required"),
        ('bounds_method="boundaries"', 'bounds_method="walls"', r"line \d+: .*bounds_method"),
        ('last_scan_date="2026-12-01"', 'last_scan_date="2026-13-01"', r"line \d+: .*last_scan_date"),
        ('last_scan_date="2026-12-01"', 'last_scan_date="2026-12-01Z"', r"line \d+: .*last_scan_date"),
        ('is_glass="false"', 'is_glass="no"', r"line \d+: .*is_glass"),
        ('global_id="NOFOOT"', 'global_id="2O2Fr$t4X7Zf8NOew3FLOH"', r"line \d+: .*unique_space"),
        ("<passages>", "<passages><lift/>", r"line \d+: .*'lift'"),
        ("<warnings>", "<warnings><warning><b>bold</b></warning>", r"line \d+: .*warning"),
        ('kind="Polygon"', 'kind="Circle"', r"line \d+: .*kind"),
        ('dim="3"', 'dim="4"', r"line \d+: .*dim"),
    ],
)
def test_schema_violations_name_the_line(old: str, new: str, message: str) -> None:
    with pytest.raises(XmlDatabaseError, match=message):
        import_building(_tampered(old, new))


def test_an_odd_number_of_coordinates_names_the_ring() -> None:
    data = _tampered("<exterior>0.0 0.0 4.0", "<exterior>0.0 4.0")
    with pytest.raises(XmlDatabaseError, match=r"line \d+ <exterior>: 9 numbers are not whole 2-D vertices"):
        import_building(data)


def test_a_ring_too_short_for_a_polygon_names_the_polygon() -> None:
    data = _tampered("<exterior>0.0 0.0 4.0 0.0 4.0 3.0 0.0 3.0 0.0 0.0", "<exterior>0.0 0.0 4.0 0.0")
    with pytest.raises(XmlDatabaseError, match=r"line \d+ <polygon>: not a polygon"):
        import_building(data)


def test_a_space_with_a_multipolygon_footprint_is_refused() -> None:
    with pytest.raises(XmlDatabaseError, match="must be a Polygon"):
        import_building(_tampered('<footprint kind="Polygon">', '<footprint kind="MultiPolygon">'))


def test_a_polygon_footprint_with_two_polygons_is_refused() -> None:
    text = export_building(tiny_building()).decode("utf-8")
    start = text.index("<polygon>")
    end = text.index("</polygon>", start) + len("</polygon>")
    data = (text[:end] + text[start:end] + text[end:]).encode("utf-8")
    with pytest.raises(XmlDatabaseError, match="a Polygon footprint with 2 polygons"):
        import_building(data)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b"<building version='1'", "not well-formed XML"),
        (b"<house version='1'/>", "not a BIRS XML database"),
        (b"<building version='2'/>", "version '2' is not supported"),
        (b"<building/>", "version None is not supported"),
        (b"", "not well-formed XML"),
    ],
)
def test_documents_that_are_not_databases_are_refused(data: bytes, message: str) -> None:
    with pytest.raises(XmlDatabaseError, match=message):
        import_building(data)


def test_a_doctype_with_an_external_entity_is_refused() -> None:
    text = export_building(tiny_building()).decode("utf-8")
    evil = text.replace(
        "<building ", '<!DOCTYPE building [<!ENTITY x SYSTEM "file:///etc/passwd">]>\n<building ', 1
    ).replace("<storeys>", "<storeys>&x;", 1)
    with pytest.raises(XmlDatabaseError):
        import_building(evil.encode("utf-8"))


def test_comments_written_by_hand_are_ignored() -> None:
    data = _tampered("<spaces>", "<spaces><!-- checked on site 12/12 -->")
    assert import_building(data) == tiny_building()


def test_write_then_read_gives_the_same_building(tmp_path: Path) -> None:
    path = tmp_path / "essai.xml"
    write_building(tiny_building(), path)
    assert read_building_xml(path) == tiny_building()
    assert path.read_bytes() == export_building(tiny_building())


def test_reading_a_missing_file_names_it(tmp_path: Path) -> None:
    with pytest.raises(XmlDatabaseError, match=r"missing\.xml: cannot read"):
        read_building_xml(tmp_path / "missing.xml")


def test_errors_of_a_bad_file_name_the_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.xml"
    path.write_bytes(_tampered('area_m2="11.0"', 'area_m2="x"'))
    with pytest.raises(XmlDatabaseError, match=r"bad\.xml: does not match birs\.xsd: line \d+"):
        read_building_xml(path)


def test_a_failed_write_leaves_the_old_database(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "essai.xml"
    old = Building("ancien", "IFC4", "", (), (), (), (), (), ())
    write_building(old, path)
    before = path.read_bytes()

    def crash(src: object, dst: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", crash)
    with pytest.raises(XmlDatabaseError, match="No space left on device"):
        write_building(tiny_building(), path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["essai.xml"], "the temporary file is removed"


def test_the_sample_building_round_trips_with_its_site_status() -> None:
    building = sample_building()
    assert building.site_status, "the sample carries BIRS_SiteStatus on SALLE DE REUNION 106"
    assert import_building(export_building(building)) == building


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_every_shared_model_round_trips_exactly(name: str) -> None:
    building = shared_building(name)
    assert import_building(export_building(building)) == building


def test_the_documented_example_is_a_valid_database() -> None:
    doc = (REPO / "docs" / "xml-database.md").read_text(encoding="utf-8")
    example = doc.split("```xml\n", 1)[1].split("```", 1)[0]
    building = import_building(example.encode("utf-8"))
    assert [s.display_name for s in building.spaces] == ["CORRIDOR OUEST", "SALLE DE REUNION 106"]
    assert building.spaces[1].stored_area_m2 is None
    assert len(building.spaces[1].footprint.interiors) == 1
    assert export_building(building).decode("utf-8") == example
