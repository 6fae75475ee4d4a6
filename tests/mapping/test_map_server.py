"""map_server files: what nav2 reads, read back cell for cell."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from birs_core.bim.model import Building
from birs_core.mapping.errors import MapFileError
from birs_core.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from birs_core.mapping.map_server import read_map, write_map, write_preview
from birs_core.mapping.rasterize import rasterize_storey
from tests.conftest import sample_building
from tests.mapping.buildings import GROUND


@pytest.fixture(scope="module")
def grid(building: Building) -> OccupancyGrid:
    return rasterize_storey(building, GROUND)


def test_the_yaml_has_map_servers_keys_and_the_grids_origin(grid: OccupancyGrid, tmp_path: Path) -> None:
    path = write_map(grid, tmp_path, "ground")
    doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert path == tmp_path / "ground.yaml"
    assert doc["image"] == "ground.pgm" and doc["mode"] == "trinary" and doc["negate"] == 0
    assert doc["resolution"] == grid.resolution
    assert doc["origin"] == [grid.origin[0], grid.origin[1], 0.0]
    assert 0 <= doc["free_thresh"] < doc["occupied_thresh"] <= 1
    assert doc["birs_storey"] == GROUND and (tmp_path / doc["birs_glass"]).exists()


def test_the_pgm_is_binary_8_bit_north_row_first(grid: OccupancyGrid, tmp_path: Path) -> None:
    write_map(grid, tmp_path, "ground")
    h, w = grid.shape
    assert (tmp_path / "ground.pgm").read_bytes().startswith(f"P5\n{w} {h}\n255\n".encode())
    with Image.open(tmp_path / "ground.pgm") as image:
        assert image.size == (w, h) and image.mode == "L"
        pixels = np.asarray(image)
    north = grid.cells[-1]
    assert np.array_equal(pixels[0] == 254, north == FREE)
    assert np.array_equal(pixels[::-1] == 0, grid.cells == OCCUPIED)
    assert np.array_equal(pixels[::-1] == 205, grid.cells == UNKNOWN)


def test_a_written_map_reads_back_cell_for_cell(grid: OccupancyGrid, tmp_path: Path) -> None:
    back = read_map(write_map(grid, tmp_path, "ground"))
    assert np.array_equal(back.cells, grid.cells) and np.array_equal(back.glass, grid.glass)
    assert back.glass.any()
    assert back.origin == grid.origin and back.resolution == grid.resolution
    assert (back.storey, back.storey_name) == (grid.storey, grid.storey_name)


def test_the_glass_layer_is_a_map_of_its_own(grid: OccupancyGrid, tmp_path: Path) -> None:
    write_map(grid, tmp_path, "ground")
    glass = read_map(tmp_path / "ground_glass.yaml")
    assert np.array_equal(glass.cells == OCCUPIED, grid.glass)
    assert glass.storey == "ground_glass"


def test_the_sample_buildings_map_reads_back_with_its_size_and_origin(tmp_path: Path) -> None:
    building = sample_building()
    grid = rasterize_storey(building, building.storeys[0].global_id)
    path = write_map(grid, tmp_path, "rdc")
    with Image.open(tmp_path / "rdc.pgm") as image:
        assert image.size == grid.shape[::-1]
    back = read_map(path)
    assert back.origin == grid.origin and np.array_equal(back.cells, grid.cells)


def write_yaml(tmp_path: Path, pixels: list[list[int]], text: str) -> Path:
    Image.fromarray(np.asarray(pixels, dtype=np.uint8)).save(tmp_path / "m.pgm")
    path = tmp_path / "m.yaml"
    path.write_text(text, encoding="utf-8")
    return path


NAV2 = "image: m.pgm\nmode: {mode}\nresolution: 0.1\norigin: [-2.0, 3.5, 0]\nnegate: {negate}\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"


def test_a_nav2_map_is_read_by_nav2s_rules(tmp_path: Path) -> None:
    path = write_yaml(tmp_path, [[0, 254, 205], [128, 100, 255]], NAV2.format(mode="trinary", negate=0))
    grid = read_map(path)
    # South row first. occ = 1 - v/255: 128 and 100 fall between the thresholds; map_saver's
    # unknown 205 (occ 0.196) is below nav2's free_thresh 0.25, so nav2 reads it as free too.
    assert grid.cells.tolist() == [[UNKNOWN, UNKNOWN, FREE], [OCCUPIED, FREE, FREE]]
    assert grid.origin == (-2.0, 3.5) and grid.resolution == 0.1
    assert not grid.glass.any() and grid.storey == "m"


def test_negate_swaps_black_and_white(tmp_path: Path) -> None:
    grid = read_map(write_yaml(tmp_path, [[0, 255]], NAV2.format(mode="trinary", negate=1)))
    assert grid.cells.tolist() == [[FREE, OCCUPIED]]


def test_scale_mode_keeps_intermediate_occupancy(tmp_path: Path) -> None:
    grid = read_map(write_yaml(tmp_path, [[0, 255, 140]], NAV2.format(mode="scale", negate=0)))
    assert grid.cells.tolist() == [[OCCUPIED, FREE, 50]]


def test_raw_mode_reads_values_as_occupancy(tmp_path: Path) -> None:
    grid = read_map(write_yaml(tmp_path, [[0, 42, 100, 200]], NAV2.format(mode="raw", negate=0)))
    assert grid.cells.tolist() == [[0, 42, 100, UNKNOWN]]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("just a string", "mapping"),
        ("image: m.pgm\nresolution: 0.1\n", "missing"),
        (NAV2.format(mode="fancy", negate=0), "mode"),
        (NAV2.format(mode="trinary", negate=0).replace("[-2.0, 3.5, 0]", "[1, 2]"), "origin"),
        (NAV2.format(mode="trinary", negate=0).replace("[-2.0, 3.5, 0]", "[1, 2, 0.5]"), "rotated"),
        (NAV2.format(mode="trinary", negate=0).replace("resolution: 0.1", "resolution: -1"), "resolution"),
        (NAV2.format(mode="trinary", negate=0).replace("m.pgm", "missing.pgm"), "image"),
        ("image: [unclosed", "YAML"),
    ],
)
def test_a_bad_map_yaml_is_a_map_file_error(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(MapFileError, match=message):
        read_map(write_yaml(tmp_path, [[0]], text))


def test_a_missing_yaml_is_a_map_file_error(tmp_path: Path) -> None:
    with pytest.raises(MapFileError):
        read_map(tmp_path / "nothing.yaml")


@pytest.mark.parametrize("stem", ["", "a/b", "..", "."])
def test_a_stem_must_be_a_plain_file_name(grid: OccupancyGrid, tmp_path: Path, stem: str) -> None:
    with pytest.raises(MapFileError):
        write_map(grid, tmp_path, stem)
    with pytest.raises(MapFileError):
        write_preview(b"", tmp_path, stem)


def test_writing_into_a_file_is_a_map_file_error(grid: OccupancyGrid, tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    with pytest.raises(MapFileError):
        write_map(grid, tmp_path / "file", "ground")
