"""The site status and its file alone (robot/site_keeper.py): the save retried with backoff, a burst saved once."""

from __future__ import annotations

import datetime as dt
from pathlib import Path
from typing import Any

import pytest

from birs_core.bim import site_file
from birs_core.bim.errors import SiteStatusError
from birs_core.robot import site_keeper
from birs_core.robot.commands import RoomNames
from birs_core.robot.site_keeper import SAVE_RETRY, SiteKeeper
from tests.conftest import sample_building

DAY = dt.date(2026, 12, 15)


class Events:
    """What the keeper announced: (kind, message, about) in order."""

    def __init__(self) -> None:
        self.said: list[tuple[str, str, dict[str, Any]]] = []

    def __call__(self, kind: str, message: str, **about: Any) -> None:
        self.said.append((kind, message, about))

    def kinds(self) -> list[str]:
        return [kind for kind, _, _ in self.said]


def _keeper(tmp_path: Path, events: Events, now: list[float]) -> SiteKeeper:
    building = sample_building()
    return SiteKeeper(
        building,
        tmp_path / "site.json",
        tmp_path / "weights.toml",
        weights_given=False,
        today=lambda: DAY,
        clock=lambda: now[0],
        record_scans=True,
        announce=events,
        resolve=RoomNames(building).resolve,
    )


def test_scan_dates_a_write_refused_are_kept_and_retried_with_doubling_waits(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    events, now = Events(), [100.0]
    keeper = _keeper(tmp_path, events, now)
    office = RoomNames(sample_building()).resolve("BUREAU 104", "room")
    real = site_file.save_site_status
    failing = [3]  # the first three writes fail

    def flaky(*args: Any, **kwargs: Any) -> None:
        if failing[0]:
            failing[0] -= 1
            raise SiteStatusError("site.json: disk full")
        real(*args, **kwargs)

    monkeypatch.setattr(site_keeper, "save_site_status", flaky)
    keeper.record_scans("g1", [office.global_id], "BUREAU 104")
    assert events.kinds() == ["error"] and "retried" in events.said[0][1]
    assert keeper.site.status[office.global_id].last_scan_date is None  # not planned with before it is saved
    attempts = []
    for t in (100.5, 101.0, 102.5, 103.0, 106.0, 107.0):
        now[0] = t
        before = failing[0]
        keeper.retry_save("BUREAU 104")
        attempts.append(before != failing[0] or keeper.site.status[office.global_id].last_scan_date is not None)
    # due at 101 (1 s), then 2 s later (103), then 4 s later (107): the write succeeds there
    assert attempts == [False, True, False, True, False, True]
    assert SAVE_RETRY[0] == 1.0
    assert events.kinds() == ["error", "scanned"] and "on a retry" in events.said[1][1]
    assert keeper.site.status[office.global_id].last_scan_date == DAY
    assert (tmp_path / "site.json").is_file()


def test_a_burst_of_site_edits_is_saved_once_and_each_edit_answered(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    events, now = Events(), [0.0]
    keeper = _keeper(tmp_path, events, now)
    saves: list[object] = []
    real = site_file.save_site_status

    def counted(*args: Any, **kwargs: Any) -> None:
        saves.append(args)
        real(*args, **kwargs)

    monkeypatch.setattr(site_keeper, "save_site_status", counted)
    keeper.set_site_many([
        {"v": 1, "id": "a", "room": "BUREAU 104", "hazard": True},
        {"v": 1, "id": "b", "room": "CUISINE", "hazard": True},
        {"v": 1, "id": "c", "room": "BUREAU 101", "last_scan_date": "2026-12-01"},
    ])  # fmt: skip
    assert len(saves) == 1
    assert [(kind, about["command_id"]) for kind, _, about in events.said] == [("error", "b"), ("ack", "a"), ("ack", "c")]
    names = RoomNames(sample_building())
    assert keeper.site.status[names.resolve("BUREAU 104", "room").global_id].hazard
    assert keeper.site.status[names.resolve("BUREAU 101", "room").global_id].last_scan_date == dt.date(2026, 12, 1)
