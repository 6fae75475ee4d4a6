"""Hostile commands to a real ``birs robot`` process (issue 11, items 1, 4, 5 and 9).

One robot (``t-hard``, a free loopback port, six times real time) serves the module; the tests
run in file order and each leaves it stopped or arrived. Rates are measured from the messages'
own ``t`` stamps and arrival times with generous bounds: they catch a clock that jumps or a
blackout of seconds, not a slow machine.
"""

from __future__ import annotations

import itertools
import json
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import zenoh

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from tests.gui.processes import free_port
from tests.robot.harness import Inbox, Presence, RobotProcess, client_session, put, running_robot

RID = "t-hard"
START = "CORRIDOR CENTRAL"
SPEED = 6.0  # the harness's simulated time over wall time
SPACING = 0.0002  # the stop leaves this long after the goal: far inside one control cycle [s]
OWN_WEIGHTS = {"hazard": {"active": 500.0}}  # a goal's own weights: its plan weighs the map first
MAX_EVENT = 2000  # bytes of an encoded event or status at most, whatever a client sent

pytestmark = pytest.mark.timeout(600)


class Robot:
    """The module's robot, its port and the client's inboxes on its publications."""

    def __init__(self, session: zenoh.Session, process: RobotProcess, port: int) -> None:
        self.session = session
        self.process = process
        self.port = port
        self.poses = Inbox(session, keys.pose(RID), msg.Pose)
        self.status = Inbox(session, keys.status(RID), msg.Status)
        self.events = Inbox(session, keys.events(RID), msg.Event)
        self.scans = Inbox(session, keys.scan(RID), msg.Scan)
        self.sizes: list[int] = []  # encoded size of every status and event
        self._subs = [session.declare_subscriber(k, self._size) for k in (keys.status(RID), keys.events(RID))]

    def _size(self, sample: zenoh.Sample) -> None:
        self.sizes.append(len(sample.payload))

    def event(self, since: int, command_id: object, kind: str, timeout: float = 30.0) -> dict[str, Any]:
        return self.events.wait_for(lambda e: e["id"] == command_id and e["kind"] == kind, timeout, since)

    def wait_state(self, state: str, since: int, timeout: float = 90.0) -> dict[str, Any]:
        return self.status.wait_for(lambda s: s["state"] == state, timeout, since)

    def rss(self) -> int:
        """The process's resident memory [bytes]."""
        assert self.process.proc is not None
        for line in Path(f"/proc/{self.process.proc.pid}/status").read_text(encoding="ascii").splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
        raise AssertionError("no VmRSS")


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Robot]:
    site = tmp_path_factory.mktemp("hard") / "site.json"
    port = free_port()
    with client_session(port) as session:
        presence = Presence(session)
        with running_robot(session, presence, RID, port, site, "--start", START) as process:
            yield Robot(session, process, port)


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
    assert all(e["id"] in (None, "big-to", "long-to", "long-date", "after") for e in robot.events.messages[e0:])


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


# -- item 4: floods never move the clock -----------------------------------------------------------


def _window(inbox: Inbox, since: int) -> list[tuple[float, dict[str, Any]]]:
    return list(inbox.items[since:])


def _check_rates(robot: Robot, p0: int, s0: int, wall0: float) -> None:
    """Pose and status arrive without gaps and the simulated clock keeps pace with the wall clock."""
    robot.poses.wait_for(lambda p: True, 10.0, len(robot.poses) + 25)  # a second more of poses
    poses, statuses = _window(robot.poses, p0), _window(robot.status, s0)
    assert len(poses) > 10 and len(statuses) >= 2
    wall = poses[-1][0] - wall0
    sim = poses[-1][1]["t"] - poses[0][1]["t"]
    assert sim <= 1.5 * SPEED * wall + 1.0, f"simulated clock ran {sim:.1f} s in {wall:.1f} s of wall time"
    steps = [b[1]["t"] - a[1]["t"] for a, b in itertools.pairwise(poses)]
    assert max(steps) < 2.0 * SPEED, f"the simulated clock jumped {max(steps):.1f} s between two poses"
    gaps = [b[0] - a[0] for a, b in itertools.pairwise(poses)]
    assert max(gaps) < 3.0, f"no pose for {max(gaps):.1f} s"
    status_gaps = [b[0] - a[0] for a, b in itertools.pairwise(statuses)]
    assert max(status_gaps) < 5.0, f"no status for {max(status_gaps):.1f} s"
    rate = (len(poses) - 1) / (poses[-1][0] - poses[0][0])
    assert 3.0 < rate < 80.0, f"poses at {rate:.0f} Hz"


def test_a_flood_of_2000_stops_in_a_second_leaves_time_pose_and_status_at_their_rates(robot: Robot) -> None:
    p0, s0, e0 = len(robot.poses), len(robot.status), len(robot.events)
    wall0 = time.monotonic()
    for i in range(2000):
        put(robot.session, RID, "stop", {"v": 1, "id": f"f{i}"})
        if i % 200 == 199:
            time.sleep(max(wall0 + (i + 1) / 2000 - time.monotonic(), 0.0))
    robot.events.wait_for(lambda e: e["command"] == "stop" and e["kind"] == "ack", 30.0, e0)
    _check_rates(robot, p0, s0, wall0)


def test_a_flood_of_1000_goals_in_a_second_leaves_time_pose_and_status_at_their_rates(robot: Robot) -> None:
    p0, s0, e0 = len(robot.poses), len(robot.status), len(robot.events)
    wall0 = time.monotonic()
    rooms = ("BUREAU 101", "SALLE 103")
    for i in range(1000):
        put(robot.session, RID, "goal", {"v": 1, "id": f"fg{i}", "to": rooms[i % 2]})
        if i % 100 == 99:
            time.sleep(max(wall0 + (i + 1) / 1000 - time.monotonic(), 0.0))
    put(robot.session, RID, "stop", {"v": 1, "id": "fg-stop"})
    robot.event(e0, "fg-stop", "ack", timeout=60.0)
    _check_rates(robot, p0, s0, wall0)
    assert robot.wait_state("stopped", s0)["goal_id"] is not None


# -- item 9: arrival order across clients ----------------------------------------------------------


def _status_after(robot: Robot, t: float, since: int) -> dict[str, Any]:
    """The first status of a cycle after the one at ``t`` (the commands of that cycle applied)."""
    return robot.status.wait_for(lambda s: s["t"] > t, 30.0, since)


def _connected(robot: Robot, session: zenoh.Session, name: str) -> None:
    """Until a command from ``session`` reaches the robot (a new session's routes take a moment)."""
    for k in range(20):
        e0 = len(robot.events)
        put(session, RID, "stop", {"v": 1, "id": f"{name}-{k}"})
        try:
            robot.event(e0, f"{name}-{k}", "ack", timeout=2.0)
            return
        except AssertionError:
            continue
    raise AssertionError(f"the {name} session's commands never reached the robot")


def test_a_goal_then_a_stop_from_another_client_always_ends_stopped(robot: Robot) -> None:
    s0, e0 = len(robot.status), len(robot.events)
    put(robot.session, RID, "goal", {"v": 1, "id": "race-0", "to": "BUREAU 101"})
    robot.wait_state("moving", s0)
    put(robot.session, RID, "stop", {"v": 1, "id": "race-stop-0"})
    robot.event(e0, "race-stop-0", "ack")
    ends: list[str] = []
    # two supervisors' sessions, subscribed to nothing (the module's session listens to the robot)
    with client_session(robot.port) as one, client_session(robot.port) as other:
        _connected(robot, one, "one")
        _connected(robot, other, "other")
        for i in range(1, 31):
            e0, s0 = len(robot.events), len(robot.status)
            put(robot.session, RID, "goal", {"v": 1, "id": f"race-go-{i}", "to": "CORRIDOR EST"})
            robot.wait_state("moving", s0)  # the race is run while the robot drives (the loop busy)
            target = ("SALLE 103", "BUREAU 101")[i % 2]
            goal = {"v": 1, "id": f"race-{i}", "to": target, "weights": OWN_WEIGHTS}  # weighed for this goal
            one.put(keys.cmd(RID, "goal"), msg.encode(goal), express=True)
            time.sleep(SPACING)
            other.put(keys.cmd(RID, "stop"), msg.encode({"v": 1, "id": f"race-stop-{i}"}), express=True)
            ack = robot.event(e0, f"race-{i}", "ack")
            t_stop = robot.event(e0, f"race-stop-{i}", "ack")["t"]
            final = _status_after(robot, max(ack["t"], t_stop), s0)
            seq = [(e["t"], e["id"], e["kind"], e["message"][:30]) for e in robot.events.messages[e0:]]
            ends.append(final["state"] + ("" if final["state"] == "stopped" else f" {final['t']} {seq}"))
    assert ends == ["stopped"] * 30, json.dumps(ends)
