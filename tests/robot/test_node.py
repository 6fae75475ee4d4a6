"""A real ``birs robot`` process, talked to only through the documented keys (docs/protocol.md).

One robot (``t-node``, port 17447, six times real time) serves the whole module; the tests run
in file order and each leaves it idle or stopped. The kill-and-restart test has its own process.
"""

from __future__ import annotations

import datetime as dt
import json
import math
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import zenoh

from birs_core.mapping.grid import FREE
from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from tests.robot.harness import (
    Inbox,
    Presence,
    RobotProcess,
    client_session,
    put,
    query,
    running_robot,
)

PORT = 17447
RESTART_PORT = 17448
RID = "t-node"  # not the default id: other suites on this machine run robots called jackal
START = "CORRIDOR CENTRAL"

pytestmark = pytest.mark.timeout(300)


class Robot:
    """The module's robot and the client's inboxes on its publications."""

    def __init__(self, session: zenoh.Session, process: RobotProcess, presence: Presence) -> None:
        self.session = session
        self.process = process
        self.presence = presence
        self.poses = Inbox(session, keys.pose(RID), msg.Pose)
        self.status = Inbox(session, keys.status(RID), msg.Status)
        self.events = Inbox(session, keys.events(RID), msg.Event)
        self.paths = Inbox(session, keys.path(RID), msg.PathMessage)
        self.scans = Inbox(session, keys.scan(RID), msg.Scan)

    def event(self, since: int, command_id: str, kind: str, timeout: float = 20.0) -> dict[str, Any]:
        return self.events.wait_for(lambda e: e["id"] == command_id and e["kind"] == kind, timeout, since)

    def wait_state(self, state: str, since: int, timeout: float = 60.0) -> dict[str, Any]:
        return self.status.wait_for(lambda s: s["state"] == state, timeout, since)


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Robot]:
    site = tmp_path_factory.mktemp("robot") / "site.json"
    with client_session(PORT) as session:
        presence = Presence(session)
        with running_robot(session, presence, RID, PORT, site, "--start", START) as process:
            yield Robot(session, process, presence)


def _ok(reply: zenoh.Reply, kind: type[Any]) -> Any:
    assert reply.ok is not None, reply.err.payload.to_string() if reply.err else "no reply"
    return msg.decode(reply.ok.payload.to_bytes(), kind)


def _err(reply: zenoh.Reply) -> msg.ErrorReply:
    assert reply.err is not None, "expected an error reply"
    return msg.decode(reply.err.payload.to_bytes(), msg.ErrorReply)


def test_building_query_lists_rooms_with_node_attributes_doors_passages_storeys(robot: Robot) -> None:
    building = _ok(query(robot.session, keys.building(RID)), msg.BuildingReply)
    assert building["robot_id"] == RID
    names = {r["display_name"] for r in building["rooms"]}
    assert {"CORRIDOR OUEST", "CORRIDOR EST", "LABORATOIRE 102", "ARCHIVES 105"} <= names
    assert len(building["rooms"]) == 13  # 11 on the ground storey, 2 on the first
    assert len(building["doors"]) == 11
    assert len(building["passages"]) == 4
    assert {v["name"] for v in building["vertical_connections"]} == {"Ascenseur A", "Rampe R"}
    vitre = next(r for r in building["rooms"] if r["display_name"] == "CORRIDOR VITRE")
    assert vitre["has_glass"] is True
    assert vitre["weight_terms"]["w_m"] == 12.0
    reunion = next(r for r in building["rooms"] if r["display_name"] == "SALLE DE REUNION 106")
    assert reunion["last_scan_date"] == "2026-12-01"
    assert [s["name"] for s in building["storeys"]] == ["Rez-de-chaussée", "1er étage"]


def test_map_query_returns_the_storey_grid_as_png(robot: Robot) -> None:
    building = _ok(query(robot.session, keys.building(RID)), msg.BuildingReply)
    storey = building["storeys"][0]
    reply = _ok(query(robot.session, keys.map_(RID, storey["global_id"])), msg.MapReply)
    png = msg.png_from_map(reply)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    from io import BytesIO

    from PIL import Image

    image = Image.open(BytesIO(png))
    assert image.size == (reply["width"], reply["height"])
    assert reply["resolution"] == pytest.approx(0.05)
    # the centre of CORRIDOR EST (34, 12) m is free space: grey 254
    col = int((34.0 - reply["origin"][0]) / reply["resolution"])
    row = reply["height"] - 1 - int((12.0 - reply["origin"][1]) / reply["resolution"])
    assert image.getpixel((col, row)) == 254
    assert FREE == 0


def test_map_query_for_an_unknown_storey_is_an_error_reply(robot: Robot) -> None:
    error = _err(query(robot.session, keys.map_(RID, "nope")))
    assert "nope" in error["error"]
    assert error["field"] == "storey"


def test_plan_query_answers_as_birs_plan_json(robot: Robot) -> None:
    plan = _ok(
        query(robot.session, keys.plan(RID), {"v": 1, "from": "corridor ouest", "to": "CORRIDOR EST"}),
        msg.PlanReply,
    )
    assert plan["rooms"] == ["CORRIDOR OUEST", "CORRIDOR CENTRAL", "CORRIDOR EST"]
    assert plan["total_weight"] == 40.0
    assert plan["alternatives"][0]["total_weight"] == 48.0


@pytest.mark.parametrize(
    ("payload", "field"),
    [
        (b'{"v": 1, "from": "CORRIDOR OUEST"}', "to"),
        (b'{"v": 1, "from": "NOWHERE", "to": "CORRIDOR EST"}', "from"),
        (
            b'{"v": 1, "from": "CORRIDOR OUEST", "to": "CORRIDOR EST", "weights": {"hazard": {"active": -5}}}',
            "weights.hazard.active",
        ),
        (b"not json", ""),
        (None, ""),
    ],
)
def test_bad_plan_query_gets_an_error_reply_naming_the_field(
    robot: Robot, payload: bytes | None, field: str
) -> None:
    error = _err(query(robot.session, keys.plan(RID), payload))
    assert error["field"] == field
    assert error["error"]


def test_goal_drives_to_the_room_publishing_poses_status_and_path(robot: Robot) -> None:
    p0, s0, e0 = len(robot.poses), len(robot.status), len(robot.events)
    put(robot.session, RID, "goal", {"v": 1, "id": "g1", "to": "BUREAU 101"})
    ack = robot.event(e0, "g1", "ack")
    assert "CORRIDOR CENTRAL → BUREAU 101" in ack["message"]
    path = robot.paths.wait_for(lambda p: p["goal_id"] == "g1", 20.0)
    assert path["plan"]["rooms"] == ["CORRIDOR CENTRAL", "BUREAU 101"]
    assert len(path["legs"]) == len(path["plan"]["waypoints"]) - 1
    robot.wait_state("moving", s0)
    arrived = robot.event(e0, "g1", "arrived", timeout=90.0)
    assert arrived["room"] == "BUREAU 101"
    final = robot.wait_state("arrived", s0)
    assert final["current_room"] == "BUREAU 101"
    assert final["goal"] == "BUREAU 101"
    poses = robot.poses.items[p0:]
    duration = poses[-1][0] - poses[0][0]
    assert (len(poses) - 1) / duration >= 20.0  # wall-clock rate [Hz]
    last = poses[-1][1]
    assert math.hypot(last["truth"]["x"] - 6.5, last["truth"]["y"] - 17.0) < 0.5
    assert last["room"] == "BUREAU 101"
    states = [s["state"] for s in robot.status.messages[s0:]]
    assert states.index("moving") < states.index("arrived")
    scans = robot.scans.messages
    assert scans and all(len(s["points"]) > 10 for s in scans[-3:])
    # a data-collection mission: the rooms it stayed in are dated, saved before the event
    scanned = robot.event(e0, "g1", "scanned")
    assert "BUREAU 101" in scanned["message"]
    saved = json.loads(robot.process.site.read_text(encoding="utf-8"))["spaces"]
    dated = {
        entry["name"] for entry in saved.values() if entry["last_scan_date"] == dt.date.today().isoformat()
    }
    assert {"CORRIDOR CENTRAL", "BUREAU 101"} <= dated


def test_stop_mid_mission_halts_the_robot(robot: Robot) -> None:
    s0, e0 = len(robot.status), len(robot.events)
    put(robot.session, RID, "goal", {"v": 1, "id": "g2", "to": "CORRIDOR EST"})
    robot.wait_state("moving", s0)
    robot.poses.wait_for(lambda p: p["room"] == "CORRIDOR CENTRAL", 60.0, len(robot.poses))
    put(robot.session, RID, "stop", {"v": 1, "id": "s1"})
    ack = robot.event(e0, "s1", "ack")
    robot.wait_state("stopped", s0)
    # the robot brakes (4 m/s² from at most 2 m/s) and then stays where it is
    since = len(robot.poses)
    robot.poses.wait_for(lambda p: True, 5.0, since + 40)
    later = robot.poses.messages[since + 20 :]
    xs = [p["truth"]["x"] for p in later]
    ys = [p["truth"]["y"] for p in later]
    assert max(xs) - min(xs) < 1e-6 and max(ys) - min(ys) < 1e-6
    assert ack["command"] == "stop"


def test_bad_messages_get_error_events_and_the_mission_keeps_going(robot: Robot) -> None:
    s0, e0 = len(robot.status), len(robot.events)
    put(robot.session, RID, "goal", {"v": 1, "id": "g3", "to": "SALLE 103"})
    robot.wait_state("moving", s0)
    put(robot.session, RID, "goal", b"{oops")
    put(robot.session, RID, "goal", {"v": 1, "id": "bad-room", "to": "CHAMBRE 999"})
    put(robot.session, RID, "weights", {"v": 1, "id": "bad-w", "weights": {"area": {"weights": [1, 2]}}})
    put(robot.session, RID, "initialpose", {"v": 1, "id": "bad-p", "x": 1.0})
    put(robot.session, RID, "site", {"v": 1, "id": "bad-s", "room": "BUREAU 101", "hazard": "yes"})
    robot.session.put(keys.cmd_any(RID).replace("*", "dance"), b"{}")
    assert robot.event(e0, "bad-room", "error")["field"] == "to"
    assert robot.event(e0, "bad-w", "error")["field"] == "weights.area.weights"
    assert robot.event(e0, "bad-p", "error")["field"] == "y"
    assert robot.event(e0, "bad-s", "error")["field"] == "hazard"
    robot.events.wait_for(lambda e: e["kind"] == "error" and "not JSON" in e["message"], 20.0, e0)
    robot.events.wait_for(lambda e: e["kind"] == "error" and "dance" in e["message"], 20.0, e0)
    arrived = robot.event(e0, "g3", "arrived", timeout=90.0)
    assert arrived["room"] == "SALLE 103"
    kinds = [e["kind"] for e in robot.events.messages[e0:]]
    assert "stopped" not in kinds and "failed" not in kinds


def test_new_goal_while_moving_replaces_the_old_one(robot: Robot) -> None:
    s0, e0 = len(robot.status), len(robot.events)
    put(robot.session, RID, "goal", {"v": 1, "id": "g4", "to": "CORRIDOR OUEST"})
    robot.wait_state("moving", s0)
    put(robot.session, RID, "goal", {"v": 1, "id": "g5", "to": "LABORATOIRE 102"})
    ack = robot.event(e0, "g5", "ack")
    assert "replaces" in ack["message"]
    robot.event(e0, "g5", "arrived", timeout=90.0)
    assert not any(e["id"] == "g4" and e["kind"] == "arrived" for e in robot.events.messages[e0:])
    assert robot.status.messages[-1]["goal"] == "LABORATOIRE 102"


def test_site_command_is_persisted_before_it_is_acknowledged(robot: Robot) -> None:
    e0 = len(robot.events)
    put(
        robot.session,
        RID,
        "site",
        {"v": 1, "id": "h1", "room": "CORRIDOR CENTRAL", "hazard": True, "hazard_description": "Ponçage"},
    )
    robot.event(e0, "h1", "ack")
    document = json.loads(robot.process.site.read_text(encoding="utf-8"))
    entry = next(iter(document["spaces"].values()))
    assert entry["hazard"] is True and entry["hazard_description"] == "Ponçage"
    plan = _ok(
        query(robot.session, keys.plan(RID), {"v": 1, "from": "CORRIDOR OUEST", "to": "CORRIDOR EST"}),
        msg.PlanReply,
    )
    assert plan["rooms"] == ["CORRIDOR OUEST", "CORRIDOR VITRE", "CORRIDOR EST"]
    put(robot.session, RID, "site", {"v": 1, "id": "h2", "room": "CORRIDOR CENTRAL", "hazard": False})
    robot.event(e0, "h2", "ack")


def test_weights_command_replaces_the_weights_in_force(robot: Robot) -> None:
    e0 = len(robot.events)
    put(robot.session, RID, "weights", {"v": 1, "id": "w1", "weights": {"material": {"glass": 4}}})
    robot.event(e0, "w1", "ack")
    weights = _ok(query(robot.session, keys.weights(RID)), msg.WeightsReply)
    assert weights["weights"]["material"]["glass"] == 4.0
    assert weights["weights"]["hazard"]["active"] == 500.0
    put(robot.session, RID, "weights", {"v": 1, "id": "w2", "weights": {}})
    robot.event(e0, "w2", "ack")


def test_initial_pose_moves_the_estimate(robot: Robot) -> None:
    e0 = len(robot.events)
    last = robot.poses.messages[-1]
    x, y = last["truth"]["x"], last["truth"]["y"]
    put(
        robot.session,
        RID,
        "initialpose",
        {"v": 1, "id": "p1", "x": x, "y": y, "yaw": last["truth"]["yaw"], "std": [0.05, 0.05, 0.02]},
    )
    robot.event(e0, "p1", "ack")
    pose = robot.poses.wait_for(lambda p: True, 5.0, len(robot.poses))
    assert math.hypot(pose["estimate"]["x"] - x, pose["estimate"]["y"] - y) < 0.5


def test_sigterm_shuts_down_cleanly_and_flushes_the_site_status(robot: Robot) -> None:
    e0 = len(robot.events)  # a change, so that there is a site file (none is written without one)
    put(robot.session, RID, "site", {"v": 1, "id": "h3", "room": "CORRIDOR CENTRAL", "hazard": False})
    robot.event(e0, "h3", "ack")
    robot.process.signal(signal.SIGTERM)
    assert robot.process.wait(20.0) == 0
    robot.presence.wait(RID, "gone", 20.0)
    document = json.loads(robot.process.site.read_text(encoding="utf-8"))
    assert document["v"] == 1
    assert all(entry["hazard"] is False for entry in document["spaces"].values())


def test_killed_robot_vanishes_and_returns_when_restarted(tmp_path: Path) -> None:
    with client_session(RESTART_PORT) as session:
        presence = Presence(session)
        with running_robot(session, presence, "t-phoenix", RESTART_PORT, tmp_path / "site.json") as process:
            process.signal(signal.SIGKILL)
            process.wait(10.0)
            presence.wait("t-phoenix", "gone", 30.0)
        with running_robot(session, presence, "t-phoenix", RESTART_PORT, tmp_path / "site.json"):
            presence.wait("t-phoenix", "alive", 30.0)
            building = _ok(query(session, keys.building("t-phoenix")), msg.BuildingReply)
            assert building["robot_id"] == "t-phoenix"
