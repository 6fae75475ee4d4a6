"""The robot's inputs: ``cmd/site`` checks a scan date as ``birs site set`` does, the temporary
files of a robot killed mid-write are gone when it starts again, and hostile commands (NaN, a
10 MB room name) are refused at the door by an error event naming the field, quoting no more
than an excerpt."""

from __future__ import annotations

import datetime as dt
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import zenoh

from birs_core.atomic import temporary_name
from birs_core.bim.model import SpaceStatus
from birs_core.bim.site_file import save_site_status
from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from tests.conftest import sample_building
from tests.gui.processes import free_port
from tests.robot.harness import Inbox, Presence, client_session, put, running_robot

RID = "t-site-inputs"

pytestmark = pytest.mark.timeout(300)


class Robot:
    """A robot started on a site file with an orphan temporary file beside it."""

    def __init__(self, session: zenoh.Session, site: Path, saved: bytes, orphan: Path) -> None:
        self.session, self.site, self.saved, self.orphan = session, site, saved, orphan
        self.events = Inbox(session, keys.events(RID), msg.Event)

    def answer(self, command_id: str) -> dict[str, Any]:
        return self.events.wait_for(lambda e: e["id"] == command_id, 30.0)


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Robot]:
    folder = tmp_path_factory.mktemp("site-command")
    site = folder / "site.json"
    save_site_status(site, {_room().global_id: SpaceStatus(dt.date(2026, 12, 1))})
    orphan = folder / temporary_name(site, "0123456789abcdef")  # what a kill -9 mid-write leaves
    orphan.write_text('{"v": 1, "spa', encoding="utf-8")
    port = free_port()
    with client_session(port) as session:
        presence = Presence(session)
        client = Robot(session, site, site.read_bytes(), orphan)
        with running_robot(session, presence, RID, port, site):
            yield client


def _room() -> Any:
    return next(s for s in sample_building().spaces if s.display_name == "BUREAU 101")


def test_starting_removes_the_orphan_temporary_file_of_the_site_file(robot: Robot) -> None:
    assert not robot.orphan.exists()
    assert robot.site.exists()


def test_cmd_site_refuses_a_future_scan_date_as_birs_site_set_does(robot: Robot) -> None:
    tomorrow = (dt.date.today() + dt.timedelta(days=1)).isoformat()
    before = robot.site.read_bytes()
    put(
        robot.session, RID, "site", {"v": 1, "id": "future", "room": "BUREAU 101", "last_scan_date": tomorrow}
    )
    error = robot.answer("future")
    assert (error["kind"], error["command"], error["field"]) == ("error", "site", "last_scan_date")
    assert f"{tomorrow} is in the future" in error["message"]
    assert robot.site.read_bytes() == before
    today = dt.date.today().isoformat()
    put(robot.session, RID, "site", {"v": 1, "id": "today", "room": "BUREAU 101", "last_scan_date": today})
    assert robot.answer("today")["kind"] == "ack"
    document = json.loads(robot.site.read_text(encoding="utf-8"))
    assert document["spaces"][_room().global_id]["last_scan_date"] == today


@pytest.mark.parametrize(
    ("command", "command_id", "payload", "field"),
    [
        ("initialpose", "nan", b'{"v": 1, "id": "nan", "x": NaN, "y": 1, "yaw": 0}', "x"),
        (
            "initialpose",
            "std",
            b'{"v": 1, "id": "std", "x": 1, "y": 1, "yaw": 0, "std": [1e300, 1, 1]}',
            "std.0",
        ),
        # a 10 MB payload is refused unread, so its error cannot carry its id: test_hardening_commands.py
    ],
)
def test_hostile_commands_are_refused_naming_the_field_in_a_short_message(
    robot: Robot, command: str, command_id: str, payload: bytes, field: str
) -> None:
    put(robot.session, RID, command, payload)
    error = robot.answer(command_id)
    assert (error["kind"], error["command"], error["field"]) == ("error", command, field)
    assert len(error["message"]) < 300
