"""The robot's site inputs: ``cmd/site`` checks a scan date as ``birs site set`` does, and the
temporary files of a robot killed mid-write are gone when it starts again."""

from __future__ import annotations

import datetime as dt
import json
from pathlib import Path

import pytest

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


def test_cmd_site_refuses_a_future_scan_date_and_starting_removes_orphan_temporaries(tmp_path: Path) -> None:
    site = tmp_path / "site.json"
    room = next(s for s in sample_building().spaces if s.display_name == "BUREAU 101")
    save_site_status(site, {room.global_id: SpaceStatus(dt.date(2026, 12, 1))})
    saved = site.read_bytes()
    orphan = tmp_path / temporary_name(site, "0123456789abcdef")  # what a kill -9 mid-write leaves
    orphan.write_text('{"v": 1, "spa', encoding="utf-8")
    port = free_port()
    tomorrow = (dt.date.today() + dt.timedelta(days=1)).isoformat()
    with client_session(port) as session:
        presence = Presence(session)
        events = Inbox(session, keys.events(RID), msg.Event)
        with running_robot(session, presence, RID, port, site):
            assert not orphan.exists()
            put(
                session,
                RID,
                "site",
                {"v": 1, "id": "future", "room": "BUREAU 101", "last_scan_date": tomorrow},
            )
            error = events.wait_for(lambda e: e["id"] == "future", 30.0)
            assert error["kind"] == "error"
            assert error["command"] == "site"
            assert error["field"] == "last_scan_date"
            assert f"{tomorrow} is in the future" in error["message"]
            assert site.read_bytes() == saved
            today = dt.date.today().isoformat()
            put(session, RID, "site", {"v": 1, "id": "today", "room": "BUREAU 101", "last_scan_date": today})
            assert events.wait_for(lambda e: e["id"] == "today", 30.0)["kind"] == "ack"
            document = json.loads(site.read_text(encoding="utf-8"))
            assert document["spaces"][room.global_id]["last_scan_date"] == today
