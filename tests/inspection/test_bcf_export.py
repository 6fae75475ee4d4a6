"""The report, the pictures and the BCF file of the as-built mission, read back as a BIM tool would."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import pytest
from bcf.v2.bcfxml import BcfXml
from lxml import etree
from PIL import Image

from birs_core.inspection.bcf_export import CAMERA_HEIGHT, deviations_bcf
from birs_core.inspection.compare import storey_model
from birs_core.inspection.report import crop_png, deviation_title, report_document, storey_picture
from tests.conftest import sample_building
from tests.inspection.worlds import REMOVED, mission, wall_named


@pytest.fixture(scope="module")
def bcf_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    building = sample_building()
    _, comparison = mission(as_built=True)
    storey = building.storeys[0].global_id
    picture = storey_picture(storey_model(building, storey).grid, building, comparison)
    path = tmp_path_factory.mktemp("bcf") / "deviations.bcf"
    path.write_bytes(deviations_bcf(comparison, building, {storey: picture}))
    return path


def test_the_report_has_the_issues_keys_and_is_json() -> None:
    building = sample_building()
    _, comparison = mission(as_built=True)
    document = json.loads(json.dumps(report_document(comparison, building)))
    assert document["mission"] == "as-built"
    for room in document["rooms"]:
        assert {"room", "global_id", "coverage", "unexpected", "missing"} <= set(room)
        assert all({"center", "area_m2"} <= set(u) and len(u["center"]) == 2 for u in room["unexpected"])
        assert all({"wall", "length_m"} <= set(m) for m in room["missing"])
    walls = [m["wall"] for r in document["rooms"] for m in r["missing"]]
    assert walls == [wall_named(building, REMOVED).global_id]


def test_the_titles_are_plain_words() -> None:
    _, comparison = mission(as_built=True)
    titles = [deviation_title(d, r.name) for r in comparison.rooms for d in (*r.unexpected, *r.missing)]
    assert any(t.startswith("Unexpected object ") and t.endswith(" m² in CORRIDOR CENTRAL") for t in titles)
    assert any(
        t.startswith(f"Wall {REMOVED} missing over ") and t.endswith(" m in LABORATOIRE 102") for t in titles
    )


def test_the_storey_picture_shows_the_deviations_in_red_and_a_crop_is_a_png() -> None:
    building = sample_building()
    _, comparison = mission(as_built=True)
    storey = building.storeys[0].global_id
    grid = storey_model(building, storey).grid
    picture = storey_picture(grid, building, comparison)
    image = Image.open(io.BytesIO(picture.png)).convert("RGB")
    box = next(u for r in comparison.rooms for u in r.unexpected)
    crop = Image.open(io.BytesIO(crop_png(picture, box.center, 1.0))).convert("RGB")
    assert 0 < crop.width <= image.width and crop.width == crop.height
    assert (220, 30, 30) in {crop.getpixel((x, y)) for x in range(crop.width) for y in range(crop.height)}


def test_the_bcf_opens_again_with_one_topic_per_deviation_viewpoint_and_snapshot(bcf_file: Path) -> None:
    building = sample_building()
    _, comparison = mission(as_built=True)
    count = sum(len(r.unexpected) + len(r.missing) for r in comparison.rooms)
    wall = wall_named(building, REMOVED).global_id
    with BcfXml.load(bcf_file) as bcf:  # type: ignore[union-attr]
        assert bcf.version.version_id == "2.1"
        topics = list(bcf.topics.values())
        assert len(topics) == count == 2
        for handler in topics:
            assert handler.topic.title
            views = list(handler.viewpoints.values())
            assert len(views) == 1 and views[0].snapshot
            Image.open(io.BytesIO(views[0].snapshot)).verify()
            camera = views[0].visualization_info.orthogonal_camera
            assert camera is not None and camera.camera_direction.z == -1.0
            assert camera.camera_view_point.z == pytest.approx(CAMERA_HEIGHT)
            selected = views[0].get_selected_guids() or []
            assert selected and set(selected) <= {wall, *(r.global_id for r in comparison.rooms)}
        missing = next(h for h in topics if "missing" in h.topic.title)
        assert wall in (missing.viewpoints["viewpoint.bcfv"].get_selected_guids() or [])
        assert f"IfcGuid {wall}" in missing.topic.labels


def test_the_bcf_is_structurally_a_bcf_2_1_archive(bcf_file: Path) -> None:
    with zipfile.ZipFile(bcf_file) as archive:
        names = archive.namelist()
        assert "bcf.version" in names
        version = etree.fromstring(archive.read("bcf.version"))
        assert version.get("VersionId") == "2.1"
        topics = {n.split("/")[0] for n in names if n.endswith("/markup.bcf")}
        assert len(topics) == 2
        for guid in topics:
            markup = etree.fromstring(archive.read(f"{guid}/markup.bcf"))
            assert markup.tag == "Markup" and markup.find("Topic").get("Guid") == guid
            viewpoint = markup.find("Viewpoints")
            assert viewpoint.findtext("Viewpoint") == "viewpoint.bcfv"
            assert viewpoint.findtext("Snapshot") == "snapshot.png"
            visinfo = etree.fromstring(archive.read(f"{guid}/viewpoint.bcfv"))
            assert visinfo.tag == "VisualizationInfo" and visinfo.find("OrthogonalCamera") is not None
            assert archive.read(f"{guid}/snapshot.png").startswith(b"\x89PNG")
