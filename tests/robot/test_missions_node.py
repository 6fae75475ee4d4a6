"""Issue 13 on a real ``birs robot`` process: chosen plans, planning from a doorway, scan rounds, records.

One robot (``t-missions``, on a free loopback port, twice real time, starting in CORRIDOR OUEST)
serves the module; the tests run in file order, each leaving it idle or stopped. Talked to only
through the documented keys (docs/protocol.md), its records read back through ``birs/<id>/missions``
and from the file.
"""

from __future__ import annotations

import datetime as dt
import json
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import zenoh

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from birs_core.robot.mission_record import missions_path, read_missions
from tests.robot.doorway import stop_in_doorway
from tests.robot.harness import Inbox, Presence, RobotProcess, ServedRobot, put, query, served_robot

RID = "t-missions"
START = "CORRIDOR OUEST"

pytestmark = pytest.mark.timeout(400)


class Robot(ServedRobot):
    """The module's robot, with the client's inbox on its paths, and its plan and missions queries."""

    def __init__(self, session: zenoh.Session, process: RobotProcess, presence: Presence) -> None:
        super().__init__(session, process, presence)
        self.paths = Inbox(session, keys.path(RID), msg.PathMessage)

    def plan(self, to: str, **extra: Any) -> dict[str, Any]:
        reply = query(self.session, keys.plan(RID), {"v": 1, "to": to, **extra})
        assert reply.ok is not None, reply.err.payload.to_string() if reply.err else "no reply"
        return msg.decode(reply.ok.payload.to_bytes(), msg.PlanReply)  # type: ignore[return-value]

    def missions(self, last: int = 5) -> list[dict[str, Any]]:
        reply = query(self.session, keys.missions(RID), {"v": 1, "last": last})
        assert reply.ok is not None, reply.err.payload.to_string() if reply.err else "no reply"
        return msg.decode(reply.ok.payload.to_bytes(), msg.MissionsReply)["missions"]


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Robot]:
    extra = ("--start", START, "--speed", "2")
    with served_robot(Robot, tmp_path_factory.mktemp("missions"), RID, *extra) as robot:
        yield robot


def test_plan_reply_gives_every_path_an_id_and_goal_with_path_2_drives_path_2(robot: Robot) -> None:
    plan = robot.plan("CORRIDOR EST")  # no "from": the robot plans from where it stands
    assert plan["rooms"] == ["CORRIDOR OUEST", "CORRIDOR CENTRAL", "CORRIDOR EST"]
    second = plan["alternatives"][0]
    assert second["rooms"] == ["CORRIDOR OUEST", "CORRIDOR VITRE", "CORRIDOR EST"]
    ids = [plan["plan_id"], *(a["plan_id"] for a in plan["alternatives"])]
    assert len(set(ids)) == len(ids)
    e0 = len(robot.events)
    put(robot.session, RID, "goal",
        {"v": 1, "id": "c2", "to": "CORRIDOR EST", "plan_id": second["plan_id"], "requested_by": "tests"})  # fmt: skip
    ack = robot.event(e0, "c2", "ack")
    assert "via CORRIDOR OUEST → CORRIDOR VITRE → CORRIDOR EST" in ack["message"]
    path = robot.paths.wait_for(lambda p: p["goal_id"] == "c2", 30.0)
    assert path["plan_id"] == second["plan_id"]
    assert path["plan"]["rooms"] == second["rooms"]
    robot.event(e0, "c2", "arrived", timeout=180.0)
    robot.event(e0, "c2", "recorded")  # the record is written, then announced
    record = robot.missions(1)[-1]
    assert (record["kind"], record["outcome"], record["plan_id"]) == ("goal", "arrived", second["plan_id"])
    assert record["requested_by"] == "tests" and record["command_id"] == "c2"
    assert [r["name"] for r in record["planned_rooms"]] == second["rooms"]
    assert "CORRIDOR VITRE" in [s["room"]["name"] for s in record["stays"]]
    assert "CORRIDOR CENTRAL" not in [s["room"]["name"] for s in record["stays"]]


def test_an_unknown_plan_id_is_refused_naming_the_field(robot: Robot) -> None:
    e0 = len(robot.events)
    put(robot.session, RID, "goal", {"v": 1, "id": "u1", "to": "BUREAU 101", "plan_id": "nope-1-1"})
    error = robot.event(e0, "u1", "error")
    assert error["field"] == "plan_id"
    assert "unknown or expired" in error["message"]


def test_a_plan_made_from_another_room_is_refused_and_a_new_one_offered(robot: Robot) -> None:
    old = robot.plan("BUREAU 101", **{"from": "CORRIDOR OUEST"})  # the robot stands in CORRIDOR EST
    e0 = len(robot.events)
    put(robot.session, RID, "goal", {"v": 1, "id": "s1", "to": "BUREAU 101", "plan_id": old["plan_id"]})
    error = robot.event(e0, "s1", "error")
    assert error["field"] == "plan_id"
    assert "starts in CORRIDOR OUEST, the robot stands in CORRIDOR EST" in error["message"]
    match = re.search(r"the new plan (\S+) goes (.+); choose it", error["message"])
    assert match is not None
    assert match.group(2).startswith("CORRIDOR EST → ") and match.group(2).endswith("BUREAU 101")
    put(robot.session, RID, "goal", {"v": 1, "id": "s2", "to": "BUREAU 101", "plan_id": match.group(1)})
    robot.event(e0, "s2", "ack")
    path = robot.paths.wait_for(lambda p: p["goal_id"] == "s2", 30.0)
    assert path["plan_id"] == match.group(1)
    robot.event(e0, "s2", "arrived", timeout=180.0)


def test_stopped_in_a_doorway_the_robot_plans_from_its_pose_and_moves_again(robot: Robot) -> None:
    sides = ("CORRIDOR CENTRAL", "BUREAU 101")  # the robot stands in BUREAU 101
    rests = stop_in_doorway(robot.session, RID, robot.poses, robot.events, "D-101", sides, "d")
    assert rests[-1]["room"] is None, [(r["room"], r["truth"]) for r in rests]  # in the doorway: in no room
    e0 = len(robot.events)
    plan = robot.plan("SALLE 103")
    assert plan["rooms"][0] in sides  # a room on either side of the door
    put(robot.session, RID, "goal", {"v": 1, "id": "d9", "to": "SALLE 103", "plan_id": plan["plan_id"]})
    robot.event(e0, "d9", "ack")
    robot.event(e0, "d9", "arrived", timeout=180.0)
    stopped = next(r for r in reversed(robot.missions(12)) if r["command_id"] == f"d{len(rests) - 1}g")
    assert stopped["outcome"] == "stopped"


def test_a_scan_round_of_three_rooms_is_ordered_driven_and_dates_the_three_rooms(robot: Robot) -> None:
    rooms = ["BUREAU 104", "BUREAU 101", "LABORATOIRE 102"]  # the robot stands in SALLE 103
    old = (dt.date.today() - dt.timedelta(days=30)).isoformat()  # earlier missions dated some today
    e0 = len(robot.events)
    for i, room in enumerate(rooms):
        put(robot.session, RID, "site", {"v": 1, "id": f"old{i}", "room": room, "last_scan_date": old})
        robot.event(e0, f"old{i}", "ack")
    reply = query(robot.session, keys.tour(RID), {"v": 1, "rooms": rooms})  # the order, not driven
    assert reply.ok is not None, reply.err.payload.to_string() if reply.err else "no reply"
    preview = msg.decode(reply.ok.payload.to_bytes(), msg.TourReply)
    assert preview["start"] == "SALLE 103" and preview["method"] == "exact" and len(preview["legs"]) == 3
    e0, s0 = len(robot.events), len(robot.status)
    put(robot.session, RID, "tour", {"v": 1, "id": "t1", "rooms": rooms, "requested_by": "tests"})
    ack = robot.event(e0, "t1", "ack")
    order = ack["message"].split(": ", 1)[1].split(" → ")
    assert sorted(order) == sorted(rooms)
    assert order == preview["order"]  # the round driven is the round shown
    path = robot.paths.wait_for(lambda p: p["goal_id"] == "t1", 30.0)
    assert path["tour_order"] == order and path["tour_room"] == 1
    for i, room in enumerate(order, start=1):
        arrived = robot.events.wait_for(
            lambda e, room=room: e["id"] == "t1" and e["kind"] == "arrived" and e["room"] == room, 240.0, e0
        )
        assert arrived["room"] == room
        assert any(s.get("tour_room") == i and s.get("tour_rooms") == 3 for s in robot.status.messages[s0:])
        assert any(s["message"].startswith(f"room {i} of 3") for s in robot.status.messages[s0:])
    robot.event(e0, "t1", "recorded")
    today = dt.date.today().isoformat()
    scanned = [e for e in robot.events.messages[e0:] if e["id"] == "t1" and e["kind"] == "scanned"]
    assert set(order) <= {name for e in scanned for name in rooms if name in e["message"]}
    saved = json.loads(robot.process.site.read_text(encoding="utf-8"))["spaces"]
    assert {e["name"] for e in saved.values() if e["last_scan_date"] == today} >= set(order)
    record = robot.missions(1)[-1]
    assert (record["kind"], record["outcome"], record["command_id"]) == ("tour", "arrived", "t1")
    assert [t["name"] for t in record["targets"]] == order
    entered = iter(s["room"]["name"] for s in record["stays"])
    assert all(room in entered for room in order)  # the stays reach the rooms in that order


def scanned_in(robot: Robot, since: int, command_id: str) -> set[str]:
    """The rooms the ``scanned`` events of round ``command_id`` name, from event ``since`` on."""
    said = " ".join(e["message"] for e in robot.events.messages[since:] if e["id"] == command_id and e["kind"] == "scanned")
    return {name for name in ROOMS if re.search(rf"(: |, ){re.escape(name)}(,| \()", said)}


ROOMS = ("BUREAU 101", "LABORATOIRE 102", "SALLE 103", "BUREAU 104", "ARCHIVES 105", "CORRIDOR CENTRAL")


def drive_round(robot: Robot, command_id: str, rooms: list[str]) -> tuple[str, dict[str, Any], int]:
    """Send a round of ``rooms`` and wait for its end: the ack's text, the last event, the first event index."""
    e0 = len(robot.events)
    put(robot.session, RID, "tour", {"v": 1, "id": command_id, "rooms": rooms, "requested_by": "tests"})
    ack = robot.event(e0, command_id, "ack")["message"]
    end = robot.events.wait_for(
        lambda e: e["id"] == command_id and e["kind"] in ("arrived", "failed", "stopped")
        and e["message"].startswith("round "),
        300.0, e0,
    )  # fmt: skip
    robot.event(e0, command_id, "recorded")
    return ack, end, e0


def test_a_round_sent_from_inside_one_of_its_rooms_scans_that_room_first(robot: Robot) -> None:
    """Issue 26: the room the robot stands in is not dropped from the round: it is scanned first."""
    here = robot.status.messages[-1]["current_room"]  # where the round of three ended
    other = "BUREAU 101" if here != "BUREAU 101" else "LABORATOIRE 102"
    ack, end, e0 = drive_round(robot, "h1", [other, here])
    assert ack.startswith(f"scan round of 2 rooms (exact order): {here} (here) → {other}"), ack
    assert end["kind"] == "arrived"
    assert end["message"].startswith("round done: 2 rooms scanned in ") and end["message"].endswith(f"({here}, {other})")
    assert scanned_in(robot, e0, "h1") >= {here, other}
    assert robot.status.wait_for(lambda s: s["message"] == end["message"], 10.0)  # the status says it too
    record = robot.missions(1)[-1]
    assert [t["name"] for t in record["targets"]] == [here, other]


def test_a_round_sent_from_a_doorway_scans_every_room_it_names(robot: Robot) -> None:
    """Issue 26: stopped in a doorway (its pose in no room), the room guessed there is still scanned."""
    sides = ("CORRIDOR CENTRAL", "BUREAU 101")  # the robot stands in BUREAU 101
    rests = stop_in_doorway(robot.session, RID, robot.poses, robot.events, "D-101", sides, "r")
    assert rests[-1]["room"] is None, [(r["room"], r["truth"]) for r in rests]
    rooms = ["LABORATOIRE 102", "BUREAU 101"]
    ack, end, e0 = drive_round(robot, "h2", rooms)
    listed = ack.split(": ", 1)[1].split(" → ")
    assert sorted(name.removesuffix(" (here)") for name in listed) == sorted(rooms), ack  # every room asked for
    assert end["kind"] == "arrived" and end["message"].startswith("round done: 2 rooms scanned in "), end
    assert scanned_in(robot, e0, "h2") >= set(rooms)


def test_a_stale_round_takes_the_rooms_not_scanned_for_n_days(robot: Robot) -> None:
    e0 = len(robot.events)
    put(robot.session, RID, "tour", {"v": 1, "id": "t2", "stale_days": 0})  # every room is 0 days old or more
    ack = robot.event(e0, "t2", "ack")
    assert "scan round of 11 rooms" in ack["message"]  # the storey's 11 rooms, the robot's own first
    assert "(here)" in ack["message"]
    put(robot.session, RID, "stop", {"v": 1, "id": "t3"})
    robot.event(e0, "t3", "ack")
    stopped = robot.event(e0, "t2", "stopped")
    assert stopped["message"].startswith("round stopped: ") and "not scanned: " in stopped["message"]
    assert "(stopped by the supervisor)" in stopped["message"]
    robot.event(e0, "t2", "recorded")
    record = robot.missions(1)[-1]
    assert (record["kind"], record["outcome"]) == ("tour", "stopped")


def test_a_replaced_mission_is_recorded_as_replaced(robot: Robot) -> None:
    e0, s0 = len(robot.events), len(robot.status)
    put(robot.session, RID, "goal", {"v": 1, "id": "r1", "to": "CORRIDOR OUEST"})
    robot.status.wait_for(lambda s: s["state"] == "moving" and s["goal_id"] == "r1", 60.0, s0)
    put(robot.session, RID, "goal", {"v": 1, "id": "r2", "to": "ARCHIVES 105"})
    robot.event(e0, "r2", "ack")
    robot.event(e0, "r1", "recorded")
    records = robot.missions(5)
    assert next(r for r in reversed(records) if r["command_id"] == "r1")["outcome"] == "replaced"


def test_a_mission_under_way_at_shutdown_is_recorded_as_interrupted(robot: Robot) -> None:
    robot.process.stop()  # SIGTERM while r2 is still driving (the module's last test)
    log = read_missions(missions_path(robot.process.site))
    assert log.skipped == ()
    last = log.records[-1]
    assert (last.command_id, last.outcome.value) == ("r2", "interrupted")
    assert Path(missions_path(robot.process.site)).is_file()
