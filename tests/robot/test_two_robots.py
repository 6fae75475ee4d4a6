"""Two robots with different ids side by side on one machine, one client session, no crosstalk."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from tests.robot.harness import Inbox, Presence, client_session, put, query, running_robot

PORTS = (17457, 17458)
IDS = ("t-left", "t-right")

pytestmark = pytest.mark.timeout(300)


def test_two_robots_answer_and_move_only_for_their_own_id(tmp_path: Path) -> None:
    with client_session(*PORTS) as session:
        presence = Presence(session)
        with (
            running_robot(
                session, presence, IDS[0], PORTS[0], tmp_path / "left.json", "--start", "BUREAU 101"
            ),
            running_robot(
                session, presence, IDS[1], PORTS[1], tmp_path / "right.json", "--start", "CORRIDOR EST"
            ),
        ):
            for rid, room in zip(IDS, ("BUREAU 101", "CORRIDOR EST"), strict=True):
                reply = query(session, keys.building(rid))
                assert reply.ok is not None
                assert msg.decode(reply.ok.payload.to_bytes(), msg.BuildingReply)["robot_id"] == rid
                status = Inbox(session, keys.status(rid), msg.Status).wait_for(lambda s: True, 10.0)
                assert status["current_room"] == room
            poses = {rid: Inbox(session, keys.pose(rid), msg.Pose) for rid in IDS}
            events = {rid: Inbox(session, keys.events(rid), msg.Event) for rid in IDS}
            right0 = poses[IDS[1]].wait_for(lambda p: True, 10.0)
            put(session, IDS[0], "goal", {"v": 1, "id": "left-1", "to": "LABORATOIRE 102"})
            events[IDS[0]].wait_for(lambda e: e["id"] == "left-1" and e["kind"] == "arrived", 90.0)
            assert not events[IDS[1]].messages  # the right robot heard nothing
            moved = [
                math.hypot(p["truth"]["x"] - right0["truth"]["x"], p["truth"]["y"] - right0["truth"]["y"])
                for p in poses[IDS[1]].messages
            ]
            assert max(moved) < 1e-9
            left = poses[IDS[0]].messages
            assert left[-1]["room"] == "LABORATOIRE 102"
