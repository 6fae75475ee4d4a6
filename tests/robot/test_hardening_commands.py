"""Hostile commands to a real ``birs robot`` process (issue 11, items 1 and 5).

One robot (``t-hard``, a free loopback port, six times real time) serves the module; the tests
run in file order and each leaves it stopped or arrived.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
import zenoh

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from tests.robot.harness import (
    Inbox,
    Presence,
    RobotProcess,
    ServedRobot,
    put,
    query,
    served_robot,
)

RID = "t-hard"
START = "CORRIDOR CENTRAL"
SPEED = 6.0  # the harness's simulated time over wall time
MAX_EVENT = 2000  # bytes of an encoded event or status at most, whatever a client sent

pytestmark = pytest.mark.timeout(600)


class Robot(ServedRobot):
    """The module's robot, with the client's inbox on its scans and the size of what it says."""

    def __init__(self, session: zenoh.Session, process: RobotProcess, presence: Presence) -> None:
        super().__init__(session, process, presence)
        self.scans = Inbox(session, keys.scan(RID), msg.Scan)
        self.sizes: list[int] = []  # encoded size of every status and event
        self._subs = [session.declare_subscriber(k, self._size) for k in (keys.status(RID), keys.events(RID))]

    def _size(self, sample: zenoh.Sample) -> None:
        self.sizes.append(len(sample.payload))

    def rss(self) -> int:
        """The process's resident memory [bytes]."""
        assert self.process.proc is not None
        for line in Path(f"/proc/{self.process.proc.pid}/status").read_text(encoding="ascii").splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
        raise AssertionError("no VmRSS")


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Robot]:
    with served_robot(Robot, tmp_path_factory.mktemp("hard"), RID, "--start", START) as robot:
        yield robot


def _raw(robot: Robot, command: str, text: str) -> None:
    """Send ``text`` as it is (JSON with NaN or Infinity, which msg.encode would refuse)."""
    robot.session.put(keys.cmd(RID, command), text.encode("utf-8"))


# -- item 1: initialpose at the door, failures named ---------------------------------------------


def test_initialpose_non_finite_or_outside_the_building_is_refused_naming_the_field(robot: Robot) -> None:
    s0, e0, n0 = len(robot.status), len(robot.events), len(robot.scans)
    put(robot.session, RID, "goal", {"v": 1, "id": "ip-goal", "to": "SALLE 103"})
    robot.wait_state("moving", s0)
    bad = {
        "ip-nan": ('"x": NaN, "y": 17.0, "yaw": 0.0', "x"),
        "ip-inf": ('"x": 5.0, "y": 17.0, "yaw": -Infinity', "yaw"),
        "ip-far": ('"x": 1e308, "y": 17.0, "yaw": 0.0', "x"),
        "ip-out": ('"x": 5.0, "y": -1e4, "yaw": 0.0', "y"),
        "ip-std": ('"x": 5.0, "y": 17.0, "yaw": 0.0, "std": [1e300, 0.1, 0.1]', "std.0"),
        "ip-neg": ('"x": 5.0, "y": 17.0, "yaw": 0.0, "std": [0.1, 0.1, -0.1]', "std.2"),
        "ip-yaw": ('"x": 5.0, "y": 17.0, "yaw": 0.0, "std": [0.1, 0.1, 100.0]', "std.2"),
    }
    for command_id, (body, _) in bad.items():
        _raw(robot, "initialpose", f'{{"v": 1, "id": "{command_id}", {body}}}')
    for command_id, (_, field) in bad.items():
        error = robot.event(e0, command_id, "error")
        assert error["command"] == "initialpose"
        assert error["field"] == field, error
    arrived = robot.event(e0, "ip-goal", "arrived", timeout=120.0)
    assert arrived["room"] == "SALLE 103"
    mine = [e for e in robot.events.messages[e0:] if e["id"] in bad]
    assert all(e["kind"] == "error" for e in mine)  # none acknowledged
    kinds = [e["kind"] for e in robot.events.messages[e0:]]
    assert "stopped" not in kinds and "failed" not in kinds
    assert all(e["command"] is not None for e in robot.events.messages[e0:] if e["kind"] == "error")
    robot.scans.wait_for(lambda s: True, 10.0, len(robot.scans))  # the scans go on
    assert len(robot.scans) > n0


# -- item 5: caps, and no echo -------------------------------------------------------------------


def test_oversized_values_are_refused_with_a_short_error_and_never_echoed(robot: Robot) -> None:
    e0, k0 = len(robot.events), len(robot.sizes)
    huge = "B" * 10_000_000
    put(robot.session, RID, "goal", {"v": 1, "id": "big-to", "to": huge})
    put(robot.session, RID, "goal", {"v": 1, "id": huge, "to": "BUREAU 101"})
    put(robot.session, RID, "goal", {"v": 1, "id": "x" * 1000, "to": "BUREAU 101"})
    put(robot.session, RID, "goal", {"v": 1, "id": "long-to", "to": "B" * 20_000})
    put(robot.session, RID, "site", {"v": 1, "id": "long-date", "room": START, "last_scan_date": "9" * 20_000})
    put(robot.session, RID, "goal", {"v": 1, "id": "after", "to": "BUREAU 101"})
    robot.event(e0, "after", "ack")
    assert robot.event(e0, "long-to", "error")["field"] == "to"
    assert robot.event(e0, "long-date", "error")["field"] == "last_scan_date"
    refused = robot.events.wait_for(lambda e: e["kind"] == "error" and "payload" in e["message"], 30.0, e0)
    assert refused["command"] == "goal"
    robot.events.wait_for(lambda e: e["kind"] == "error" and e["field"] == "id", 30.0, e0)
    robot.event(e0, "after", "arrived", timeout=120.0)
    assert max(robot.sizes[k0:]) < MAX_EVENT
    # never echoed: no event carries a refused id (a late record or comparison of an earlier
    # mission, appended once its bag closes, may carry that mission's own id)
    echoed = [e for e in robot.events.messages[e0:] if e["id"] in (huge, "x" * 1000)]
    assert echoed == [], [(e["kind"], e["message"][:200]) for e in echoed]


def test_twenty_ten_megabyte_goals_keep_memory_bounded_and_every_answer(robot: Robot) -> None:
    e0 = len(robot.events)
    before = robot.rss()
    for i in range(20):
        payload = msg.encode({"v": 1, "id": f"mb-{i}", "to": "C" * 10_000_000})
        robot.session.put(keys.cmd(RID, "goal"), payload, congestion_control=zenoh.CongestionControl.BLOCK)
    put(robot.session, RID, "stop", {"v": 1, "id": "mb-stop"})
    robot.event(e0, "mb-stop", "ack", timeout=60.0)
    refused = [e for e in robot.events.messages[e0:] if e["kind"] == "error" and "payload" in e["message"]]
    assert len(refused) == 20
    assert robot.rss() - before < 150 * 1024 * 1024


def test_oversized_plan_queries_get_short_error_replies(robot: Robot) -> None:
    for payload in (
        {"v": 1, "from": START, "to": "D" * 100_000},  # beyond the payload cap
        {"v": 1, "from": START, "to": "D" * 50_000},  # within it, beyond a room name's
        {"v": 1, "from": START, "to": ["D" * 1000] * 50},  # a wrong type, quoted by the schema
    ):
        reply = query(robot.session, keys.plan(RID), payload)
        assert reply.err is not None
        assert len(reply.err.payload) < MAX_EVENT
        assert msg.decode(reply.err.payload.to_bytes(), msg.ErrorReply)["error"]


# -- issue 24: nesting, keys naming no command ---------------------------------------------------


def _errors_since(robot: Robot, e0: int) -> int:
    return sum(e["kind"] == "error" for e in robot.events.messages[e0:])


def test_commands_and_queries_nested_thousands_deep_get_the_documented_one_line_error(robot: Robot) -> None:
    e0 = len(robot.events)
    payloads = ("[" * 20_000 + "]" * 20_000, '{"a":' * 10_000 + "1" + "}" * 10_000)  # within 64 KiB
    for command in keys.COMMANDS:
        for payload in payloads:
            _raw(robot, command, payload)
    expected = [
        (c, f"{c.replace('_', ' ')} command: nested deeper than 16 levels") for c in keys.COMMANDS for _ in payloads
    ]
    robot.events.wait_for(lambda e: _errors_since(robot, e0) >= len(expected), 30.0, e0)
    errors = [e for e in robot.events.messages[e0:] if e["kind"] == "error"]
    # a stop is checked before the commands received with it (docs/protocol.md, "Floods"): any order
    assert sorted((e["command"], e["message"]) for e in errors) == sorted(expected)
    for key, title in ((keys.plan(RID), "plan query"), (keys.tour(RID), "tour query"),
                       (keys.missions(RID), "missions query"), (keys.deviations(RID), "deviations query")):  # fmt: skip
        for payload in payloads:
            reply = query(robot.session, key, payload.encode("utf-8"))
            assert reply.err is not None
            error = msg.decode(reply.err.payload.to_bytes(), msg.ErrorReply)
            assert error["error"] == f"{title}: nested deeper than 16 levels"


def test_a_put_on_a_key_under_cmd_naming_no_command_gets_an_error_event(robot: Robot) -> None:
    e0 = len(robot.events)
    cmd = keys.cmd(RID, "goal").rsplit("/", 1)[0]  # birs/<id>/cmd
    goal = {"v": 1, "id": "under", "to": "BUREAU 101"}
    for key in (f"{cmd}/goal/extra", f"{cmd}/stop/now/please", cmd, f"{cmd}/dance"):
        robot.session.put(key, msg.encode(goal))
    put(robot.session, RID, "goal", {"v": 1, "id": "under-after", "to": "BUREAU 101"})  # answered in order
    robot.event(e0, "under-after", "ack")
    errors = [e for e in robot.events.messages[e0:] if e["kind"] == "error"]
    assert [(e["command"], e["id"]) for e in errors] == [(None, None)] * 4
    assert "unknown command 'goal/extra'" in errors[0]["message"]
    assert "unknown command 'stop/now/please'" in errors[1]["message"]
    assert f"'{cmd}' names no command" in errors[2]["message"]
    assert "unknown command 'dance'" in errors[3]["message"]
    assert all("commands: goal, stop" in e["message"] for e in errors)
    assert not any(e["kind"] == "ack" and e["id"] == "under" for e in robot.events.messages[e0:])
    put(robot.session, RID, "stop", {"v": 1, "id": "under-stop"})
    robot.event(e0, "under-stop", "ack")
