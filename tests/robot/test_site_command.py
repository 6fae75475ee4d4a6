"""The robot's inputs: ``cmd/site`` checks a scan date as ``birs site set`` does, the temporary
files of a robot killed mid-write (of the site file and of the weights file) are gone when it
starts again, and hostile commands (NaN, a 10 MB room name) are refused at the door by an error
event naming the field, quoting no more than an excerpt."""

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
from birs_core.robot.service import saved_weights, weights_path_beside
from birs_core.topology.weights import WeightsConfig
from birs_core.topology.weights_file import dump_weights
from tests.conftest import sample_building
from tests.gui.processes import free_port
from tests.robot.harness import Inbox, Presence, client_session, put, running_robot

RID = "t-site-inputs"

pytestmark = pytest.mark.timeout(300)


class Robot:
    """A robot started on a site file with an orphan temporary file beside it, and one of its weights file."""

    def __init__(self, session: zenoh.Session, site: Path, saved: bytes, orphans: tuple[Path, Path]) -> None:
        self.session, self.site, self.saved = session, site, saved
        self.orphan, self.weights_orphan = orphans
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
    # a first cmd/weights killed mid-write: an orphan and no weights file
    weights_orphan = folder / temporary_name(weights_path_beside(site), "fedcba9876543210")
    weights_orphan.write_text("[area]\nweig", encoding="utf-8")
    port = free_port()
    with client_session(port) as session:
        presence = Presence(session)
        client = Robot(session, site, site.read_bytes(), (orphan, weights_orphan))
        with running_robot(session, presence, RID, port, site):
            yield client


def _room() -> Any:
    return next(s for s in sample_building().spaces if s.display_name == "BUREAU 101")


def test_starting_removes_the_orphan_temporary_file_of_the_site_file(robot: Robot) -> None:
    assert not robot.orphan.exists()
    assert robot.site.exists()


def test_starting_removes_the_orphan_temporary_file_of_a_first_weights_write(robot: Robot) -> None:
    assert not robot.weights_orphan.exists()
    assert not weights_path_beside(robot.site).exists()  # nothing was saved: the paper's weights


def test_saved_weights_removes_only_the_orphans_of_its_file_and_reads_it(tmp_path: Path) -> None:
    weights = tmp_path / "model.weights.toml"
    weights.write_text(dump_weights(WeightsConfig(material_glass=7.0)), encoding="utf-8")
    orphan = tmp_path / temporary_name(weights, "0123456789abcdef")  # .model.weights.toml.<hex>.tmp.toml
    orphan.write_text("[area]\nweig", encoding="utf-8")
    stranger = tmp_path / temporary_name(tmp_path / "other.weights.toml", "0123456789abcdef")
    stranger.write_text("", encoding="utf-8")
    assert saved_weights(weights, given=False) == WeightsConfig(material_glass=7.0)
    assert not orphan.exists() and stranger.exists() and weights.exists()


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
