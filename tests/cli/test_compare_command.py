"""``birs compare``: the files it writes, and each bad input one line on stderr with exit code 2."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import pytest

from birs_core.cli import main
from birs_core.cli.compare import scans_folder
from birs_core.inspection.scans import save_scans
from tests.conftest import sample_path
from tests.inspection.worlds import REMOVED, mission


@pytest.fixture
def model(tmp_path: Path) -> Path:
    """The sample building copied where its scans folder may be written."""
    path = tmp_path / "sample.ifc"
    shutil.copyfile(sample_path(), path)
    return path


def test_compare_writes_the_report_a_picture_per_storey_and_the_bcf(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log, _ = mission(as_built=True)
    folder = scans_folder(model)
    folder.mkdir()
    save_scans(log, folder / f"{log.mission}.npz")
    out = tmp_path / "out"
    assert main(["compare", str(model), "--mission", log.mission, "-o", str(out)]) == 0
    document = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert document["mission"] == "as-built"
    assert [m["wall_name"] for r in document["rooms"] for m in r["missing"]] == [REMOVED]
    assert (out / "deviations.bcf").stat().st_size > 0
    assert [p.name for p in out.glob("*.png")] == ["Rez-de-chaussée.png"]
    printed = capsys.readouterr().out
    assert "Unexpected object" in printed and f"Wall {REMOVED} missing over" in printed
    assert "2 deviation(s)" in printed
    # without --mission: the last scans written
    assert main(["compare", str(model), "-o", str(tmp_path / "again")]) == 0


def _one_line_error(capsys: pytest.CaptureFixture[str], code: int, words: str) -> None:
    captured = capsys.readouterr()
    assert code == 2
    assert captured.err.count("\n") == 1 and captured.err.startswith("birs: error: ")
    assert words in captured.err
    assert "Traceback" not in captured.err


def test_an_unknown_mission_is_one_line(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["compare", str(model), "--mission", "nope", "-o", str(tmp_path / "o")])
    _one_line_error(capsys, code, "no scans for mission 'nope'")
    code = main(["compare", str(model), "--mission", "../../etc/passwd", "-o", str(tmp_path / "o")])
    _one_line_error(capsys, code, "is not a mission id")
    code = main(["compare", str(model), "-o", str(tmp_path / "o")])
    _one_line_error(capsys, code, "no mission's scans")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("content", [b"", b"PK\x03\x04garbage", b"\x00" * 100])
def test_a_damaged_scans_file_is_one_line(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes
) -> None:
    bad = tmp_path / "bad.npz"
    bad.write_bytes(content)
    code = main(["compare", str(model), "--scans", str(bad), "-o", str(tmp_path / "o")])
    _one_line_error(capsys, code, "bad.npz")
    code = main(["compare", str(model), "--scans", str(tmp_path / "none.npz"), "-o", str(tmp_path / "o")])
    _one_line_error(capsys, code, "cannot read the scans")
    assert not (tmp_path / "o").exists()


def test_scans_of_another_model_are_one_line(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log, _ = mission(as_built=False)
    path = tmp_path / "other.npz"
    save_scans(dataclasses.replace(log, model="ffffffffffffffff"), path)
    code = main(["compare", str(model), "--scans", str(path), "-o", str(tmp_path / "o")])
    _one_line_error(capsys, code, "another model")


def test_a_bad_tolerance_is_one_line(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exited:
        main(["compare", str(model), "--tolerance", "nan"])
    _one_line_error(capsys, int(str(exited.value.code)), "tolerance")


def test_an_output_folder_that_cannot_be_made_is_one_line(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log, _ = mission(as_built=False)
    scans = tmp_path / "plain.npz"
    save_scans(log, scans)
    blocker = tmp_path / "a-file"
    blocker.write_text("in the way", encoding="utf-8")
    code = main(["compare", str(model), "--scans", str(scans), "-o", str(blocker)])
    _one_line_error(capsys, code, "cannot create the folder")
