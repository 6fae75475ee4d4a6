"""Each mission compared with the model once its bag is closed (robot/mission_compare.py): on a world
equal to the model nothing differs; a mission without scans is not compared; a bag that cannot be
read is one error event; the query names why it cannot answer."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from birs_core.bim.model import Building
from birs_core.robot.errors import CommandError
from birs_core.robot.mission_bag import BagConfig
from birs_core.robot.mission_compare import Comparer, deviations_words
from birs_core.robot.mission_record import missions_path
from tests.conftest import sample_building
from tests.robot.test_mission_bag import drive


def test_a_world_equal_to_the_model_is_compared_and_nothing_differs(tmp_path: Path) -> None:
    record, kept, missions = drive(tmp_path, "CORRIDOR CENTRAL")
    (compared,) = [e for e in kept.events if e["kind"] == "compared"]
    assert "nothing differs from the model in the" in compared["message"], compared["message"]
    assert record.mission_id in compared["message"]
    assert record.bag is not None
    folder = missions.parent / record.bag.path
    assert (folder / "report.json").is_file() and (folder / "deviations.bcf").is_file()


def test_a_mission_without_a_bag_is_not_compared_and_the_query_says_so(tmp_path: Path) -> None:
    record, kept, missions = drive(tmp_path, "CORRIDOR CENTRAL", BagConfig(max_mb=0.0))
    assert record.bag is None
    assert not [e for e in kept.events if e["kind"] in ("compared", "error")]
    comparer = Comparer(_building(), missions, _Said())
    with pytest.raises(CommandError, match="recorded no scans"):
        comparer.reply({"v": 1, "mission": record.mission_id})
    with pytest.raises(CommandError, match="unknown mission 'nope'"):
        comparer.reply({"v": 1, "mission": "nope"})
    with pytest.raises(CommandError, match="no mission has been compared"):
        comparer.reply(None)


def test_a_bag_that_cannot_be_read_is_one_error_event_and_not_compared_yet(tmp_path: Path) -> None:
    record, _, missions = drive(tmp_path, "CORRIDOR CENTRAL")
    assert record.bag is not None
    folder = missions.parent / record.bag.path
    (folder / "report.json").unlink()
    mcap = folder / f"{record.mission_id}.mcap"
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    said = _Said()
    comparer = Comparer(_building(), missions_path(tmp_path / "sample.site.json"), said)
    comparer.submit(record)
    comparer.close()
    ((kind, message),) = said.events
    assert kind == "error" and "could not be compared with the model" in message and "\n" not in message
    with pytest.raises(CommandError, match="not compared with the model yet"):
        comparer.reply({"v": 1, "mission": record.mission_id})


def test_what_differs_is_said_room_by_room_in_plain_words() -> None:
    document: dict[str, Any] = {
        "rooms": [
            {"room": "SALLE 103", "unexpected": [{}, {}], "missing": []},
            {"room": "HALL", "unexpected": [], "missing": []},
            {
                "room": "BUREAU 101",
                "unexpected": [],
                "missing": [{"wall_name": "Cloison x=20", "length_m": 3.44}],
            },
        ]
    }
    assert (
        deviations_words(document)
        == "SALLE 103: 2 unexpected objects; BUREAU 101: wall Cloison x=20 missing over 3.4 m"
    )
    nothing = {"rooms": [{"room": r, "unexpected": [], "missing": []} for r in "ABCD"]}
    assert deviations_words(nothing) == "nothing differs from the model in the 4 rooms scanned"


class _Said:
    def __init__(self) -> None:
        self.events: list[tuple[str, str]] = []

    def __call__(self, kind: str, message: str, **about: Any) -> None:
        self.events.append((kind, message))


def _building() -> Building:
    return sample_building()


def test_a_mission_stopped_before_its_first_scan_is_quietly_not_compared(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Its bag is sound but holds no scan: nothing sensed to compare, and nothing wrong (no error event)."""
    from birs_core.inspection.errors import NoScans
    from birs_core.robot import bag_scans

    record, _, _ = drive(tmp_path, "CORRIDOR CENTRAL")

    def no_scans(*_: object) -> None:
        raise NoScans("the mission's bag holds no scans with a pose in a room")

    monkeypatch.setattr(bag_scans, "scans_from_bag", no_scans)
    said = _Said()
    comparer = Comparer(_building(), missions_path(tmp_path / "sample.site.json"), said)
    comparer.submit(record)
    comparer.close()
    assert said.events == []
