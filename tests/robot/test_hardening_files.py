"""The robot's files under faults (issue 11, items 2, 8 and 9): a real ``birs robot`` process each.

The site file that cannot be written is made by a real failure: the file replaced by a directory
(``os.replace`` onto a directory fails for root too, where a read-only folder would not).
"""

from __future__ import annotations

import datetime as dt
import json
import signal
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
import zenoh

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from birs_core.topology.weights_file import default_weights_text, load_weights
from tests.conftest import sample_path
from tests.gui.processes import free_port
from tests.robot.harness import (
    Inbox,
    Presence,
    client_session,
    endpoint,
    put,
    query,
    running_robot,
)

START = "CORRIDOR CENTRAL"

pytestmark = pytest.mark.timeout(600)


class Client:
    """A session on one robot and its inboxes."""

    def __init__(self, session: zenoh.Session, rid: str) -> None:
        self.session = session
        self.rid = rid
        self.presence = Presence(session)
        self.poses = Inbox(session, keys.pose(rid), msg.Pose)
        self.status = Inbox(session, keys.status(rid), msg.Status)
        self.events = Inbox(session, keys.events(rid), msg.Event)

    def event(self, since: int, command_id: object, kind: str, timeout: float = 30.0) -> dict[str, Any]:
        return self.events.wait_for(lambda e: e["id"] == command_id and e["kind"] == kind, timeout, since)


@contextmanager
def client(rid: str, port: int) -> Iterator[Client]:
    with client_session(port) as session:
        yield Client(session, rid)


def _today_dated(site: Path) -> set[str]:
    saved = json.loads(site.read_text(encoding="utf-8"))["spaces"]
    return {e["name"] for e in saved.values() if e["last_scan_date"] == dt.date.today().isoformat()}


# -- item 2: a bad --site, a site file that cannot be written --------------------------------------


@pytest.mark.parametrize(
    ("make", "says"),
    [
        (lambda d: d, "is a directory"),
        (lambda d: d / "missing" / "site.json", "does not exist"),
    ],
    ids=["directory", "missing-folder"],
)
def test_a_site_path_the_robot_cannot_write_is_refused_at_start_in_one_line(
    tmp_path: Path, make: Any, says: str
) -> None:
    site = make(tmp_path)
    args = [sys.executable, "-m", "birs_core", "robot", str(sample_path()), "--robot-id", "t-badsite"]
    args += ["--listen", endpoint(free_port()), "--site", str(site)]
    done = subprocess.run(args, capture_output=True, timeout=120, check=False, text=True)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and says in lines[0], done.stderr
    assert "Traceback" not in done.stderr


def test_a_site_file_that_cannot_be_written_at_a_missions_end_is_one_error_and_retried(tmp_path: Path) -> None:
    rid, port, site = "t-rosite", free_port(), tmp_path / "site.json"
    with client(rid, port) as c, running_robot(c.session, c.presence, rid, port, site, "--start", START):
        s0, e0 = len(c.status), len(c.events)
        put(c.session, rid, "goal", {"v": 1, "id": "ro-g", "to": "BUREAU 101"})
        c.status.wait_for(lambda s: s["state"] == "moving", 60.0, s0)
        if site.exists():
            site.unlink()
        site.mkdir()  # every write of the site file fails from now on
        c.event(e0, "ro-g", "arrived", timeout=120.0)
        error = c.event(e0, "ro-g", "error")
        assert error["command"] == "goal" and "site file" in error["message"]
        s1 = len(c.status)
        c.status.wait_for(lambda s: True, 20.0, s1 + 3)  # statuses go on being published
        assert all(s["state"] == "arrived" for s in c.status.messages[s1:])
        events = c.events.messages[e0:]
        assert [e["kind"] for e in events].count("arrived") == 1
        assert [e["kind"] for e in events].count("error") == 1
        assert "scanned" not in [e["kind"] for e in events]  # nothing announced as saved
        site.rmdir()  # the disk is writable again: a retry saves the dates
        saved = c.events.wait_for(lambda e: e["kind"] == "scanned", 90.0, e0)
        assert "BUREAU 101" in saved["message"]
        assert {"CORRIDOR CENTRAL", "BUREAU 101"} <= _today_dated(site)
        assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []
        kinds = [e["kind"] for e in c.events.messages[e0:]]
        assert kinds.count("error") == 1 and kinds.count("arrived") == 1


# -- item 9: SIGTERM during a mission dates the rooms passed ---------------------------------------


def test_sigterm_during_a_mission_dates_the_rooms_passed_as_a_stop_does(tmp_path: Path) -> None:
    rid, port, site = "t-term", free_port(), tmp_path / "site.json"
    with client(rid, port) as c, running_robot(c.session, c.presence, rid, port, site, "--start", START) as robot:
        s0, e0 = len(c.status), len(c.events)
        put(c.session, rid, "goal", {"v": 1, "id": "term-g", "to": "CORRIDOR EST"})
        c.status.wait_for(lambda s: s["state"] == "moving", 60.0, s0)
        c.poses.wait_for(lambda p: p["room"] not in (None, START), 120.0, len(c.poses))  # START passed
        robot.signal(signal.SIGTERM)
        assert robot.wait(30.0) == 0
        assert START in _today_dated(site)
        stopped = c.event(e0, "term-g", "stopped")
        assert stopped["room"] is not None
        c.event(e0, "term-g", "scanned")


# -- item 8: cmd/weights saved before its ack, restored at start ----------------------------------


def test_weights_command_is_saved_before_its_ack_and_restored_after_a_restart(tmp_path: Path) -> None:
    rid, port, site = "t-weights", free_port(), tmp_path / "site.json"
    beside = tmp_path / "site.weights.toml"
    with client(rid, port) as c:
        with running_robot(c.session, c.presence, rid, port, site, "--start", START):
            e0 = len(c.events)
            put(c.session, rid, "weights", {"v": 1, "id": "w-1", "weights": {"hazard": {"active": 1234.0}}})
            ack = c.event(e0, "w-1", "ack")
            assert beside.name in ack["message"]
            assert load_weights(beside).hazard_active == 1234.0  # on disk when acknowledged
        c.presence.wait(rid, "gone", 30.0)
        custom = tmp_path / "custom.toml"
        custom.write_text(default_weights_text(), encoding="utf-8")
        with running_robot(c.session, c.presence, rid, port, site, "--start", START):
            reply = query(c.session, keys.weights(rid))
            assert reply.ok is not None
            weights = msg.decode(reply.ok.payload.to_bytes(), msg.WeightsReply)["weights"]
            assert weights["hazard"]["active"] == 1234.0  # restored from the file beside the site file
        c.presence.wait(rid, "gone", 30.0)
        with running_robot(c.session, c.presence, rid, port, site, "--start", START, "--weights", str(custom)):
            e0 = len(c.events)
            put(c.session, rid, "weights", {"v": 1, "id": "w-2", "weights": {"material": {"glass": 7.0}}})
            c.event(e0, "w-2", "ack")
            assert load_weights(custom).material_glass == 7.0  # --weights names the file it writes
            assert load_weights(beside).hazard_active == 1234.0  # the other one is left alone


def test_weights_command_that_cannot_be_saved_is_refused_and_changes_nothing(tmp_path: Path) -> None:
    rid, port, site = "t-weights-ro", free_port(), tmp_path / "site.json"
    (tmp_path / "site.weights.toml").mkdir()  # cannot be written; not read at start (not a file)
    with client(rid, port) as c, running_robot(c.session, c.presence, rid, port, site, "--start", START):
        e0 = len(c.events)
        put(c.session, rid, "weights", {"v": 1, "id": "w-ro", "weights": {"hazard": {"active": 77.0}}})
        error = c.event(e0, "w-ro", "error")
        assert error["command"] == "weights" and error["field"] == "weights"
        reply = query(c.session, keys.weights(rid))
        assert reply.ok is not None
        weights = msg.decode(reply.ok.payload.to_bytes(), msg.WeightsReply)["weights"]
        assert weights["hazard"]["active"] != 77.0


