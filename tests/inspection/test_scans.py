"""ScanLog files: a round trip, and every damaged file one ScanLogError, never a traceback."""

from __future__ import annotations

import dataclasses
import io
from pathlib import Path

import numpy as np
import pytest

from birs_core.inspection.errors import ScanLogError
from birs_core.inspection.scans import ScanLog, join_scans, load_scans, save_scans
from birs_core.mapping.rasterize import rasterize_storey
from birs_core.navigation.world import make_world
from tests.conftest import sample_building
from tests.inspection.worlds import VITRE, cast_log, mission


def small_log() -> ScanLog:
    building = sample_building()
    return cast_log(
        building, make_world(rasterize_storey(building, building.storeys[0].global_id)), VITRE[:4]
    )


def test_a_scan_log_reads_back_as_written(tmp_path: Path) -> None:
    log = small_log()
    path = tmp_path / "m.npz"
    save_scans(log, path)
    back = load_scans(path)
    assert (back.mission, back.model, back.storeys, back.rooms, back.range_max) == (
        log.mission, log.model, log.storeys, log.rooms, log.range_max
    )  # fmt: skip
    for name in ("t", "pose", "covariance", "angles", "ranges", "storey_index", "room_index"):
        np.testing.assert_array_equal(getattr(back, name), getattr(log, name))


def test_a_simulated_mission_keeps_its_estimate_covariance_and_rooms_per_scan() -> None:
    log, _ = mission(as_built=False)
    assert len(log) > 100 and log.ranges.shape == (len(log), log.angles.shape[0])
    std = log.position_std()
    assert np.isfinite(std).all() and 0.0 < float(np.median(std)) < 0.3
    named = {log.rooms[i] for i in log.room_index if i >= 0}
    building = sample_building()
    assert {building.space(g).display_name for g in named} >= {"CORRIDOR CENTRAL", "LABORATOIRE 102"}


def _npz(tmp_path: Path, **changes: object) -> Path:
    log = small_log()
    path = tmp_path / "in.npz"
    save_scans(log, path)
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    for key, value in changes.items():
        if value is None:
            arrays.pop(key)
        else:
            arrays[key] = np.asarray(value)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)  # type: ignore[arg-type]
    path.write_bytes(buffer.getvalue())
    return path


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"pose": None}, "not a BIRS scans file"),
        ({"format": "other"}, "format"),
        ({"pose": np.full((4, 3), np.nan)}, "NaN"),
        ({"pose": np.zeros((3, 3))}, "shape"),
        ({"ranges": np.array(["a"] * 4)}, "numbers"),
        ({"room_index": np.array([5, 5, 5, 5])}, "outside rooms"),
        ({"covariance": -np.ones((4, 3, 3))}, "negative"),
        ({"range_max": np.inf}, "range_max"),
        ({"mission": np.arange(3)}, "mission"),
        ({"angles": np.zeros(0)}, "angles"),
        ({"mission": "two\nlines"}, "printable"),
        ({"rooms": np.array(["x" * 200])}, "printable"),
    ],
)
def test_a_damaged_scans_file_is_one_error_naming_it(
    tmp_path: Path, changes: dict[str, object], words: str
) -> None:
    path = _npz(tmp_path, **changes)
    with pytest.raises(ScanLogError, match=words) as caught:
        load_scans(path)
    assert str(path) in str(caught.value) and "\n" not in str(caught.value)


@pytest.mark.parametrize("content", [b"", b"PK\x03\x04 truncated", b"not a zip at all", b"\x93NUMPY"])
def test_a_truncated_or_foreign_file_is_one_error(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "bad.npz"
    path.write_bytes(content)
    with pytest.raises(ScanLogError, match=r"bad\.npz"):
        load_scans(path)


def test_a_truncated_scans_file_is_one_error(tmp_path: Path) -> None:
    path = tmp_path / "cut.npz"
    save_scans(small_log(), path)
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(ScanLogError, match="damaged"):
        load_scans(path)


def test_a_missing_file_and_a_folder_are_one_error(tmp_path: Path) -> None:
    with pytest.raises(ScanLogError, match="cannot read"):
        load_scans(tmp_path / "none.npz")
    with pytest.raises(ScanLogError, match="damaged"):
        load_scans(tmp_path)


def test_a_pickled_object_array_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "pickle.npz"
    log = small_log()
    save_scans(log, path)
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["rooms"] = np.array([object()], dtype=object)
    np.savez(path, **arrays)  # type: ignore[arg-type]
    with pytest.raises(ScanLogError):
        load_scans(path)


def test_a_log_built_in_memory_is_checked_too() -> None:
    log = small_log()
    with pytest.raises(ScanLogError, match="storey_index"):
        dataclasses.replace(log, storey_index=np.full(len(log), 3, np.int32))


def test_a_file_that_would_unpack_to_too_much_is_refused_unread(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from birs_core.inspection import scans

    path = tmp_path / "bomb.npz"
    save_scans(small_log(), path)
    monkeypatch.setattr(scans, "MAX_UNPACKED_BYTES", 1000)
    with pytest.raises(ScanLogError, match="would unpack to"):
        load_scans(path)


def test_legs_join_into_one_log_with_their_storeys_and_rooms_renumbered() -> None:
    log = small_log()
    a = dataclasses.replace(log, rooms=("A", "B"), room_index=np.array([0, 1, -1, 1], np.int32))
    b = dataclasses.replace(
        log, storeys=("other",), rooms=("C", "B"), room_index=np.array([0, 1, 1, -1], np.int32)
    )
    joined = join_scans([a, b])
    assert (
        len(joined) == 8 and joined.storeys == (log.storeys[0], "other") and joined.rooms == ("A", "B", "C")
    )
    assert joined.storey_index.tolist() == [0] * 4 + [1] * 4
    assert joined.room_index.tolist() == [0, 1, -1, 1, 2, 1, 1, -1]
    with pytest.raises(ScanLogError, match="differ"):
        join_scans([a, dataclasses.replace(b, mission="else")])
    with pytest.raises(ScanLogError, match="no scans"):
        join_scans([])
