"""The generated sample building against docs/sample-building.md, read back with ifcopenshell."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import ifcopenshell
import ifcopenshell.geom
import ifcopenshell.util.element
import ifcopenshell.util.placement
import ifcopenshell.validate
import numpy as np
import numpy.typing as npt
import pytest
from shapely.geometry import Point, box

from birs_core.bim import sample
from birs_core.bim.sample import SAMPLE_FILE_NAME, default_sample_path, write_sample_building
from birs_core.cli import sample as sample_cli
from birs_core.errors import BirsError

FloatArray = npt.NDArray[np.float64]

# The doc's space table: Name -> (LongName, x min, x max, y min, y max, area m² as printed).
DOC_SPACES: dict[str, tuple[str, float, float, float, float, float]] = {
    "C01": ("CORRIDOR OUEST", 0.15, 2.925, 0.15, 23.85, 65.8),
    "C02": ("CORRIDOR CENTRAL", 2.925, 28.075, 10.075, 12.925, 71.7),
    "C03": ("CORRIDOR VITRE", 2.925, 28.075, 21.075, 23.85, 69.8),
    "C04": ("CORRIDOR EST", 28.075, 39.85, 0.15, 23.85, 279.1),
    "101": ("BUREAU 101", 3.075, 9.925, 13.075, 20.925, 53.8),
    "102": ("LABORATOIRE 102", 10.075, 19.925, 13.075, 20.925, 77.3),
    "103": ("SALLE 103", 20.075, 27.925, 13.075, 20.925, 61.6),
    "104": ("BUREAU 104", 3.075, 7.925, 4.075, 9.925, 28.4),
    "105": ("ARCHIVES 105", 3.075, 7.925, 0.15, 3.925, 18.3),
    "106": ("SALLE DE REUNION 106", 8.075, 18.925, 0.15, 9.925, 106.1),
    "107": ("ATELIER 107", 19.075, 27.925, 0.15, 9.925, 86.5),
    "C11": ("COULOIR ETAGE", 28.15, 39.85, 12.075, 23.85, 137.8),  # the first storey
    "201": ("BUREAU 201", 28.15, 39.85, 0.15, 11.925, 137.8),
}
GROUND, UPPER = "Rez-de-chaussée", "1er étage"
DOC_STOREYS = {GROUND: 0.0, UPPER: 3.0}  # name -> elevation [m]
UPPER_NAMES = {"C11", "201", "D-201"}  # spaces and doors of the first storey; the rest is on the ground

# The doc's door table: name -> (centre, the other side, swings into); None is the outside.
DOC_DOORS: dict[str, tuple[tuple[float, float], str | None, str]] = {
    "D-ENTREE": ((0.0, 5.0), None, "CORRIDOR OUEST"),
    "D-101": ((6.5, 13.0), "CORRIDOR CENTRAL", "BUREAU 101"),
    "D-102a": ((15.0, 13.0), "CORRIDOR CENTRAL", "LABORATOIRE 102"),
    "D-102b": ((15.0, 21.0), "LABORATOIRE 102", "CORRIDOR VITRE"),
    "D-103": ((24.0, 13.0), "SALLE 103", "CORRIDOR CENTRAL"),
    "D-104": ((5.5, 10.0), "CORRIDOR CENTRAL", "BUREAU 104"),
    "D-105": ((5.5, 4.0), "BUREAU 104", "ARCHIVES 105"),
    "D-106": ((13.5, 10.0), "CORRIDOR CENTRAL", "SALLE DE REUNION 106"),
    "D-107a": ((23.5, 10.0), "CORRIDOR CENTRAL", "ATELIER 107"),
    "D-107b": ((28.0, 5.0), "ATELIER 107", "CORRIDOR EST"),
    "D-201": ((34.0, 12.0), "COULOIR ETAGE", "BUREAU 201"),
}

DOC_PASSAGES = (
    ("CORRIDOR OUEST", "CORRIDOR CENTRAL"),
    ("CORRIDOR CENTRAL", "CORRIDOR EST"),
    ("CORRIDOR OUEST", "CORRIDOR VITRE"),
    ("CORRIDOR VITRE", "CORRIDOR EST"),
)

MM = 1e-3  # [m]
GEOMETRY_CLASSES = ("IfcSpace", "IfcWall", "IfcPlate", "IfcMember", "IfcDoor")


def _floor(name: str) -> float:
    """The floor height of a space or door of the doc, by Name [m]."""
    return DOC_STOREYS[UPPER if name in UPPER_NAMES else GROUND]


def _storey_of(model: ifcopenshell.file, name: str) -> ifcopenshell.entity_instance:
    """The IfcBuildingStorey named ``name``."""
    (storey,) = [s for s in model.by_type("IfcBuildingStorey") if s.Name == name]
    return storey


def _footprint(long_name: str) -> Any:
    _, x0, x1, y0, y1, _ = next(v for v in DOC_SPACES.values() if v[0] == long_name)
    return box(x0, y0, x1, y1)


def _world_mesh(
    settings: ifcopenshell.geom.settings, element: ifcopenshell.entity_instance
) -> tuple[FloatArray, Any]:
    shape: Any = ifcopenshell.geom.create_shape(settings, element)
    verts = np.frombuffer(shape.geometry.verts_buffer, "d").reshape(-1, 3)
    faces = np.frombuffer(shape.geometry.faces_buffer, "i").reshape(-1, 3)
    return verts, faces


def _volume(verts: FloatArray, faces: Any) -> float:
    """Enclosed volume of a closed triangle mesh (divergence theorem) [m³]."""
    a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
    return float(abs(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) / 6.0)


def _geom_settings(subtract_openings: bool) -> ifcopenshell.geom.settings:
    settings = ifcopenshell.geom.settings()  # type: ignore[no-untyped-call]
    settings.set("use-world-coords", True)
    settings.set("disable-opening-subtractions", not subtract_openings)
    return settings


@pytest.fixture(scope="session")
def sample_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_sample_building(tmp_path_factory.mktemp("sample") / "sample.ifc")


@pytest.fixture(scope="session")
def model(sample_path: Path) -> ifcopenshell.file:
    return ifcopenshell.open(str(sample_path))


@pytest.fixture(scope="session")
def meshes(model: ifcopenshell.file) -> dict[tuple[bool, str], tuple[FloatArray, Any]]:
    """World meshes of every element with geometry, with and without opening subtraction."""
    out: dict[tuple[bool, str], tuple[FloatArray, Any]] = {}
    for subtract in (False, True):
        settings = _geom_settings(subtract)
        for ifc_class in GEOMETRY_CLASSES:
            for element in model.by_type(ifc_class):
                out[subtract, element.GlobalId] = _world_mesh(settings, element)
    return out


def _material(element: ifcopenshell.entity_instance) -> Any:
    """The material, material set or set usage of an element (None when it has none)."""
    return ifcopenshell.util.element.get_material(element)


def _ifc_class(element: Any) -> str:
    return str(element.is_a())


def _spaces_by_long_name(model: ifcopenshell.file) -> dict[str, ifcopenshell.entity_instance]:
    return {s.LongName: s for s in model.by_type("IfcSpace")}


def _doors(model: ifcopenshell.file) -> Iterator[tuple[ifcopenshell.entity_instance, FloatArray]]:
    for door in model.by_type("IfcDoor"):
        yield door, ifcopenshell.util.placement.get_local_placement(door.ObjectPlacement)


def test_file_passes_schema_and_express_rule_validation(sample_path: Path) -> None:
    logger = ifcopenshell.validate.json_logger()  # type: ignore[no-untyped-call]
    with warnings.catch_warnings():
        # ifcopenshell 0.9's rule executor reads its rule module with open(...).read()
        warnings.simplefilter("ignore", ResourceWarning)
        ifcopenshell.validate.validate(str(sample_path), logger, express_rules=True)
    assert logger.statements == []


def test_file_is_ifc4_in_metres(model: ifcopenshell.file) -> None:
    import ifcopenshell.util.unit

    assert model.schema == "IFC4"
    assert ifcopenshell.util.unit.calculate_unit_scale(model) == 1.0


def test_building_has_the_docs_element_counts(model: ifcopenshell.file) -> None:
    assert len(model.by_type("IfcBuildingStorey")) == 2
    assert len(model.by_type("IfcSpace")) == 13
    assert len(model.by_type("IfcDoor")) == 11
    assert len(model.by_type("IfcOpeningElement")) == 11
    assert len(model.by_type("IfcTransportElement")) == len(model.by_type("IfcRamp")) == 1
    assert len(model.by_type("IfcCurtainWall")) == 1
    parts = ifcopenshell.util.element.get_decomposition(model.by_type("IfcCurtainWall")[0])
    assert {_ifc_class(p) for p in parts} == {"IfcPlate", "IfcMember"}
    assert len(model.by_type("IfcPlate")) + len(model.by_type("IfcMember")) == len(parts)


def test_the_storeys_are_rez_de_chaussee_at_zero_and_1er_etage_at_three(model: ifcopenshell.file) -> None:
    assert {s.Name: s.Elevation for s in model.by_type("IfcBuildingStorey")} == DOC_STOREYS
    for name, elevation in DOC_STOREYS.items():
        placement = _storey_of(model, name).ObjectPlacement
        assert ifcopenshell.util.placement.get_local_placement(placement)[2, 3] == elevation


def test_spaces_carry_the_docs_names_and_long_names(model: ifcopenshell.file) -> None:
    got = {s.Name: s.LongName for s in model.by_type("IfcSpace")}
    assert got == {name: row[0] for name, row in DOC_SPACES.items()}


def test_spaces_are_aggregated_under_their_storey(model: ifcopenshell.file) -> None:
    for space in model.by_type("IfcSpace"):
        storey = _storey_of(model, UPPER if space.Name in UPPER_NAMES else GROUND)
        assert ifcopenshell.util.element.get_aggregate(space) == storey


def test_walls_doors_and_curtain_wall_are_contained_in_their_storey(model: ifcopenshell.file) -> None:
    for ifc_class in ("IfcWall", "IfcDoor", "IfcCurtainWall"):
        for element in model.by_type(ifc_class):
            upper = element.Name in UPPER_NAMES or "étage" in element.Name
            storey = _storey_of(model, UPPER if upper else GROUND)
            assert ifcopenshell.util.element.get_container(element) == storey, element.Name


def test_the_lift_and_the_ramp_rise_from_corridor_est_to_the_first_storey(model: ifcopenshell.file) -> None:
    settings = _geom_settings(True)
    (lift,) = model.by_type("IfcTransportElement")
    (ramp,) = model.by_type("IfcRamp")
    assert (lift.Name, lift.PredefinedType, ramp.Name) == ("Ascenseur A", "ELEVATOR", "Rampe R")
    east = _footprint("CORRIDOR EST")
    for element, upper in ((lift, "COULOIR ETAGE"), (ramp, "BUREAU 201")):
        assert ifcopenshell.util.element.get_container(element) == _storey_of(model, GROUND)
        verts, _ = _world_mesh(settings, element)
        plan = box(*verts[:, :2].min(axis=0), *verts[:, :2].max(axis=0))
        assert east.contains(plan) and _footprint(upper).contains(plan), element.Name
        assert verts[:, 2].min() == pytest.approx(0.0, abs=MM)
        assert verts[:, 2].max() >= DOC_STOREYS[UPPER]


@pytest.mark.parametrize("subtract_openings", [False, True], ids=["whole", "with-openings"])
def test_every_element_with_a_body_triangulates(
    meshes: dict[tuple[bool, str], tuple[FloatArray, Any]], model: ifcopenshell.file, subtract_openings: bool
) -> None:
    for ifc_class in GEOMETRY_CLASSES:
        for element in model.by_type(ifc_class):
            verts, faces = meshes[subtract_openings, element.GlobalId]
            assert len(faces) >= 12, element
            assert _volume(verts, faces) > 0.0, element


def test_space_bodies_fill_the_docs_footprints_in_world_coordinates(
    meshes: dict[tuple[bool, str], tuple[FloatArray, Any]], model: ifcopenshell.file
) -> None:
    for space in model.by_type("IfcSpace"):
        _, x0, x1, y0, y1, _ = DOC_SPACES[space.Name]
        verts, _ = meshes[True, space.GlobalId]
        np.testing.assert_allclose(verts[:, :2].min(axis=0), (x0, y0), atol=MM)
        np.testing.assert_allclose(verts[:, :2].max(axis=0), (x1, y1), atol=MM)
        assert verts[:, 2].min() == pytest.approx(_floor(space.Name), abs=MM)
        assert verts[:, 2].max() == pytest.approx(_floor(space.Name) + 3.0, abs=MM)


def test_net_floor_area_is_the_footprint_area(model: ifcopenshell.file) -> None:
    for space in model.by_type("IfcSpace"):
        _, x0, x1, y0, y1, printed = DOC_SPACES[space.Name]
        qto = ifcopenshell.util.element.get_pset(space, "Qto_SpaceBaseQuantities")
        assert qto["NetFloorArea"] == pytest.approx((x1 - x0) * (y1 - y0), abs=1e-9)
        assert qto["NetFloorArea"] == pytest.approx(printed, abs=0.05)


def test_only_salle_106_carries_a_site_status_scanned_on_1_december(model: ifcopenshell.file) -> None:
    owners = [
        s.LongName
        for s in model.by_type("IfcSpace")
        if ifcopenshell.util.element.get_pset(s, "BIRS_SiteStatus")
    ]
    assert owners == ["SALLE DE REUNION 106"]
    pset = model.by_id(
        ifcopenshell.util.element.get_pset(_spaces_by_long_name(model)[owners[0]], "BIRS_SiteStatus")["id"]
    )
    values = {p.Name: p.NominalValue for p in pset.HasProperties}
    assert set(values) == {"LastScanDate", "ConstructionActivity"}
    assert values["LastScanDate"].is_a("IfcDate")
    assert values["LastScanDate"].wrappedValue == "2026-12-01"
    assert values["ConstructionActivity"].is_a("IfcText")
    assert values["ConstructionActivity"].wrappedValue == ""


def test_walls_carry_layer_sets_matching_their_body_thickness(
    meshes: dict[tuple[bool, str], tuple[FloatArray, Any]], model: ifcopenshell.file
) -> None:
    expected = {"Béton": 0.30, "Plaque de plâtre BA13": 0.15}
    for wall in model.by_type("IfcWall"):
        usage = _material(wall)
        assert usage.is_a("IfcMaterialLayerSetUsage")
        (layer,) = usage.ForLayerSet.MaterialLayers
        assert layer.LayerThickness == pytest.approx(expected[layer.Material.Name])
        verts, _ = meshes[False, wall.GlobalId]
        extent = verts[:, :2].max(axis=0) - verts[:, :2].min(axis=0)
        assert extent.min() == pytest.approx(layer.LayerThickness, abs=MM)
        assert verts[:, 2].max() - verts[:, 2].min() == pytest.approx(3.0, abs=MM)


def test_curtain_wall_parts_are_glass_plates_and_aluminium_members_along_the_north_facade(
    meshes: dict[tuple[bool, str], tuple[FloatArray, Any]], model: ifcopenshell.file
) -> None:
    (curtain,) = model.by_type("IfcCurtainWall")
    assert curtain.Representation is None
    parts = ifcopenshell.util.element.get_decomposition(curtain)
    materials: dict[str, set[str]] = {}
    for part in parts:
        materials.setdefault(_ifc_class(part), set()).add(_material(part).Name)
    assert materials == {"IfcPlate": {"Verre"}, "IfcMember": {"Aluminium"}}
    verts = np.vstack([meshes[True, p.GlobalId][0] for p in parts])
    np.testing.assert_allclose(verts.min(axis=0), (3.0, 23.85, 0.0), atol=MM)
    np.testing.assert_allclose(verts.max(axis=0), (28.0, 24.15, 3.0), atol=MM)


def test_doors_are_single_swing_with_the_docs_sizes(model: ifcopenshell.file) -> None:
    assert {d.Name for d in model.by_type("IfcDoor")} == set(DOC_DOORS)
    for door in model.by_type("IfcDoor"):
        assert door.OperationType in {"SINGLE_SWING_LEFT", "SINGLE_SWING_RIGHT"}
        assert door.OverallWidth == pytest.approx(1.00 if door.Name == "D-ENTREE" else 0.90)
        assert door.OverallHeight == pytest.approx(2.10)


def test_door_bodies_have_a_lining_and_a_panel_of_the_door_size(
    meshes: dict[tuple[bool, str], tuple[FloatArray, Any]], model: ifcopenshell.file
) -> None:
    for door, matrix in _doors(model):
        (body,) = [r for r in door.Representation.Representations if r.RepresentationIdentifier == "Body"]
        assert len(body.Items) >= 2, door.Name  # lining and panel at least
        verts, _ = meshes[True, door.GlobalId]
        along = (verts[:, :2] - matrix[:2, 3]) @ matrix[:2, 0]
        assert along.max() - along.min() == pytest.approx(door.OverallWidth, abs=MM)
        assert verts[:, 2].max() == pytest.approx(_floor(door.Name) + door.OverallHeight, abs=MM)


def test_door_openings_sit_at_the_docs_door_centres(model: ifcopenshell.file) -> None:
    for door, matrix in _doors(model):
        wall = door.FillsVoids[0].RelatingOpeningElement.VoidsElements[0].RelatingBuildingElement
        thickness = _material(wall).ForLayerSet.TotalThickness
        centre = matrix[:2, 3] + matrix[:2, 0] * door.OverallWidth / 2 + matrix[:2, 1] * thickness / 2
        np.testing.assert_allclose(centre, DOC_DOORS[door.Name][0], atol=MM)


def test_each_door_fills_an_opening_that_voids_a_wall(model: ifcopenshell.file) -> None:
    for door in model.by_type("IfcDoor"):
        (fills,) = door.FillsVoids
        opening = fills.RelatingOpeningElement
        assert opening.is_a("IfcOpeningElement")
        (voids,) = opening.VoidsElements
        assert voids.RelatingBuildingElement.is_a("IfcWall")


def test_openings_remove_the_door_volumes_from_their_walls(
    meshes: dict[tuple[bool, str], tuple[FloatArray, Any]], model: ifcopenshell.file
) -> None:
    for wall in model.by_type("IfcWall"):
        thickness = _material(wall).ForLayerSet.TotalThickness
        doors = [rel.RelatedOpeningElement.HasFillings[0].RelatedBuildingElement for rel in wall.HasOpenings]
        removed = sum(d.OverallWidth * d.OverallHeight * thickness for d in doors)
        whole = _volume(*meshes[False, wall.GlobalId])
        cut = _volume(*meshes[True, wall.GlobalId])
        assert whole - cut == pytest.approx(removed, abs=1e-6), wall.Name


@pytest.mark.parametrize("door_name", sorted(DOC_DOORS))
def test_door_placement_y_axis_points_into_the_swings_into_space(
    model: ifcopenshell.file, door_name: str
) -> None:
    centre, other, swings_into = DOC_DOORS[door_name]
    ((_, matrix),) = [(d, m) for d, m in _doors(model) if d.Name == door_name]
    y_axis = matrix[:2, 1]
    assert np.linalg.norm(y_axis) == pytest.approx(1.0)
    ahead = Point(np.asarray(centre) + 0.5 * y_axis)
    behind = Point(np.asarray(centre) - 0.5 * y_axis)
    assert _footprint(swings_into).contains(ahead)
    if other is None:
        assert not any(_footprint(row[0]).contains(behind) for row in DOC_SPACES.values())
    else:
        assert _footprint(other).contains(behind)


def _wall_boxes(
    meshes: dict[tuple[bool, str], tuple[FloatArray, Any]], model: ifcopenshell.file, floor: float = 0.0
) -> list[Any]:
    """Plan boxes of the walls and curtain-wall parts standing on ``floor`` [m]."""
    boxes = []
    for ifc_class in ("IfcWall", "IfcPlate", "IfcMember"):
        for element in model.by_type(ifc_class):
            verts, _ = meshes[False, element.GlobalId]
            if floor - MM <= verts[:, 2].min() < floor + 3.0 - MM:
                boxes.append(box(*verts[:, :2].min(axis=0), *verts[:, :2].max(axis=0)))
    return boxes


@pytest.mark.parametrize(("a", "b"), DOC_PASSAGES)
def test_passages_are_shared_open_edges_with_no_wall(
    meshes: dict[tuple[bool, str], tuple[FloatArray, Any]], model: ifcopenshell.file, a: str, b: str
) -> None:
    edge = _footprint(a).intersection(_footprint(b))
    assert 2.77 <= edge.length <= 2.86
    middle = edge.interpolate(0.5, normalized=True)
    assert not any(wall.buffer(-1e-6).contains(middle) for wall in _wall_boxes(meshes, model))


def test_spaces_do_not_overlap_walls(
    meshes: dict[tuple[bool, str], tuple[FloatArray, Any]], model: ifcopenshell.file
) -> None:
    for name, (_, x0, x1, y0, y1, _) in DOC_SPACES.items():
        walls = _wall_boxes(meshes, model, _floor(name))
        room = box(x0, y0, x1, y1)
        assert all(room.intersection(w).area < 1e-9 for w in walls), name


def test_two_writes_give_identical_bytes_and_global_ids(sample_path: Path, tmp_path: Path) -> None:
    again = write_sample_building(tmp_path / "again.ifc")
    assert again.read_bytes() == sample_path.read_bytes()
    first = sorted(e.GlobalId for e in ifcopenshell.open(str(sample_path)).by_type("IfcRoot"))
    second = sorted(e.GlobalId for e in ifcopenshell.open(str(again)).by_type("IfcRoot"))
    assert first == second
    assert len(set(first)) == len(first)


def test_another_process_writes_the_same_bytes(sample_path: Path, tmp_path: Path) -> None:
    # Set order inside ifcopenshell.api follows memory addresses: only a fresh process shows it.
    out = tmp_path / "other.ifc"
    code = "import sys; from pathlib import Path; from birs_core.bim.sample import write_sample_building as w; w(Path(sys.argv[1]))"
    subprocess.run([sys.executable, "-c", code, str(out)], check=True)
    assert out.read_bytes() == sample_path.read_bytes()


def test_space_global_ids_follow_from_their_names(model: ifcopenshell.file) -> None:
    for space in model.by_type("IfcSpace"):
        assert space.GlobalId == sample.sample_global_id(f"space/{space.Name}")


def test_default_sample_path_is_created_once_then_reused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    cache = tmp_path / "cache"
    monkeypatch.setenv("BIRS_CACHE_DIR", str(cache))
    path = default_sample_path()
    assert path == cache / SAMPLE_FILE_NAME
    assert ifcopenshell.open(str(path)).by_type("IfcSpace")
    path.write_bytes(b"kept")  # a regeneration would overwrite this
    assert default_sample_path() == path
    assert path.read_bytes() == b"kept"
    assert sorted(p.name for p in cache.iterdir()) == [SAMPLE_FILE_NAME]


def test_default_sample_path_falls_back_to_the_home_cache(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("BIRS_CACHE_DIR", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert default_sample_path() == tmp_path / ".cache" / "birs" / SAMPLE_FILE_NAME
    assert (tmp_path / ".cache" / "birs" / SAMPLE_FILE_NAME).is_file()


def test_a_failed_write_leaves_the_old_file_and_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "out.ifc"
    target.write_bytes(b"old")

    class Broken:
        def write(self, path: str, format: str) -> None:
            Path(path).write_bytes(b"half")
            raise OSError(28, "No space left on device")

    monkeypatch.setattr(sample, "build_sample_model", Broken)
    with pytest.raises(OSError, match="No space left"):
        write_sample_building(target)
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.ifc"]


def _cli(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="birs")
    sample_cli.register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    code: int = args.func(args)
    return code


def test_cli_writes_the_named_file_and_prints_its_path(
    sample_path: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sub" / "OUT.ifc"
    assert _cli(["sample", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    assert out.read_bytes() == sample_path.read_bytes()


def test_cli_without_argument_prints_the_cached_sample(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("BIRS_CACHE_DIR", str(tmp_path))
    assert _cli(["sample"]) == 0
    printed = Path(capsys.readouterr().out.strip())
    assert printed == tmp_path / SAMPLE_FILE_NAME
    assert printed.is_file()


def test_cli_reports_an_unwritable_target_as_a_birs_error(tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    with pytest.raises(BirsError, match="cannot write the sample building"):
        _cli(["sample", str(blocker / "OUT.ifc")])


def test_the_written_file_is_readable_by_others_as_umask_allows(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        path = write_sample_building(tmp_path / "perm.ifc")
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o644
