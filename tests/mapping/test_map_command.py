"""``birs map``: files per storey, the grid size and the time on stdout."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from PIL import Image

from birs_core.cli import main
from tests.conftest import sample_path


def test_birs_map_writes_the_map_the_glass_layer_and_the_preview(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["map", str(sample_path()), "-o", str(tmp_path), "--resolution", "0.1"])
    out = capsys.readouterr().out
    assert code == 0
    stem = "Rez-de-chaussée"
    names = {p.name for p in tmp_path.iterdir()}
    suffixes = (".yaml", ".pgm", "_glass.yaml", "_glass.pgm", ".png")
    assert names == {f"{storey}{suffix}" for storey in (stem, "1er_étage") for suffix in suffixes}
    doc = yaml.safe_load((tmp_path / f"{stem}.yaml").read_text(encoding="utf-8"))
    with Image.open(tmp_path / f"{stem}.pgm") as image:
        w, h = image.size
    assert doc["resolution"] == 0.1
    assert f"{w} x {h} cells" in out and "rasterised in" in out and "total" in out


def test_birs_map_of_an_unknown_storey_fails_with_the_storeys_named(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["map", str(sample_path()), "--storey", "Attic", "-o", str(tmp_path)])
    assert code == 2
    assert "Rez-de-chaussée" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_birs_map_rejects_an_inverted_band(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["map", str(sample_path()), "--band", "1.8", "0.1", "-o", str(tmp_path)]) == 2
    assert "band" in capsys.readouterr().err
