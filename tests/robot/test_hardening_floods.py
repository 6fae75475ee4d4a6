"""Floods and races of commands to a real ``birs robot`` process (issue 11, items 4 and 9).

One robot (``t-flood``, a free loopback port, real time: at speed 1 the loop waits between
cycles, which is when a command that woke it would add a cycle) serves the module; the tests run
in file order and each leaves it stopped. Rates are measured from the messages' own ``t`` stamps
and arrival times with generous bounds: they catch a clock that jumps or a blackout of seconds,
not a slow machine.
"""

from __future__ import annotations

import itertools
import json
import time
from collections.abc import Iterator
from typing import Any

import pytest
import zenoh

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from tests.robot.harness import Inbox, Presence, RobotProcess, ServedRobot, client_session, put, served_robot

RID = "t-flood"
START = "CORRIDOR CENTRAL"
SPEED = 1.0  # simulated time over wall time
SPACING = 0.0002  # the stop leaves this long after the goal: far inside one control cycle [s]
OWN_WEIGHTS = {"hazard": {"active": 500.0}}  # a goal's own weights: its plan weighs the map first

pytestmark = pytest.mark.timeout(600)


class Robot(ServedRobot):
    """The module's robot, with the client's inbox on its scans."""

    def __init__(self, session: zenoh.Session, process: RobotProcess, presence: Presence) -> None:
        super().__init__(session, process, presence)
        self.scans = Inbox(session, keys.scan(RID), msg.Scan)


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Robot]:
    extra = ("--start", START, "--speed", str(SPEED))
    with served_robot(Robot, tmp_path_factory.mktemp("hard"), RID, *extra) as robot:
        yield robot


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
    # from the stop on: a status of the robot stopped before the flood, naming no goal, may still
    # arrive after s0 (it leaves in the cycle of the pose the previous test waited for)
    stopped_since = len(robot.status)
    _check_rates(robot, p0, s0, wall0)
    assert robot.wait_state("stopped", stopped_since)["goal_id"] is not None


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


def test_a_goal_and_a_stop_from_two_clients_take_effect_in_the_order_the_robot_receives_them(
    robot: Robot,
) -> None:
    """The stop is sent 0.2 ms after the goal, from another session. Across two links Zenoh may
    still deliver the stop first (seen 0–4 times in 30 under load); what the robot guarantees is
    that they take effect in the order it receives them (its acks' order): the later one wins.
    Before the fix the goal, planned on Zenoh's thread, could be queued after a later stop."""
    s0, e0 = len(robot.status), len(robot.events)
    put(robot.session, RID, "goal", {"v": 1, "id": "race-0", "to": "BUREAU 101"})
    robot.wait_state("moving", s0)
    put(robot.session, RID, "stop", {"v": 1, "id": "race-stop-0"})
    robot.event(e0, "race-stop-0", "ack")
    ends: list[str] = []
    reordered = 0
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
            events = robot.events.messages[e0:]
            order = [
                e["id"] for e in events if e["kind"] == "ack" and e["id"] in (f"race-{i}", f"race-stop-{i}")
            ]
            stop_last = order[-1] == f"race-stop-{i}"
            reordered += not stop_last
            wins = "stopped" if stop_last else "moving"  # the command the robot received last
            seq = [(e["t"], e["id"], e["kind"], e["message"][:30]) for e in events]
            ends.append(
                "ok" if (final["state"] == "stopped") == stop_last else f"{final['state']} != {wins} {seq}"
            )
    print(f"the stop reached the robot before the goal {reordered} times in 30")
    assert ends == ["ok"] * 30, json.dumps(ends)


# -- issue 24 item 1: a flood of any command kind, and a stop that never waits behind it ------------

WEIGHTS = {"hazard": {"active": 600.0}}
FLOODS: dict[str, tuple[str, Any]] = {  # kind: (the command key's last chunk, the i-th payload)
    "initialpose": ("initialpose", lambda i: {"v": 1, "id": f"p{i}", "x": 14.0, "y": 12.0, "yaw": 0.0}),
    "goal": ("goal", lambda i: {"v": 1, "id": f"g{i}", "to": ("BUREAU 101", "SALLE 103")[i % 2]}),
    "tour": ("tour", lambda i: {"v": 1, "id": f"t{i}", "rooms": ["BUREAU 101", "SALLE 103", "BUREAU 104"]}),
    "weights": ("weights", lambda i: {"v": 1, "id": f"w{i}", "weights": WEIGHTS}),
    "site": ("site", lambda i: {"v": 1, "id": f"s{i}", "room": "ARCHIVES 105", "hazard": i % 2 == 0}),
    "bad site": ("site", lambda i: {"v": 1, "id": f"b{i}", "room": "NO SUCH ROOM", "hazard": True}),
    "lift_done": ("lift_done", lambda i: {"v": 1, "id": f"l{i}"}),  # not at a lift: an error each
    "not json": ("goal", lambda i: b"{not json" * 4),
    "no command": ("dance", lambda i: {"v": 1, "id": f"d{i}"}),
}
FLOOD_RATE = 1000.0  # commands per second
FLOOD_TIME = 2.0  # [s]
LONGER = {"initialpose": 6.0}  # [s]: the filter restarts piled up over seconds before (issue 24)
STOP_WITHIN = 0.5  # simulated seconds from the stop's sending to the cycle that acts on it (25 cycles)


@pytest.mark.parametrize("kind", list(FLOODS))
def test_under_a_1_khz_flood_of_any_command_poses_keep_their_rate_and_a_stop_never_waits(
    robot: Robot, kind: str
) -> None:
    """Issue 24 item 1: a flood of one command kind, valid or not, from one session; a stop sent
    mid-flood from the same session and one from a second session are each acted on at once (within
    ``STOP_WITHIN`` of simulated time, i.e. of control cycles: not wall time), and the poses and
    the status keep their rates (``_check_rates``)."""
    command, make = FLOODS[kind]
    e0 = len(robot.events)
    put(robot.session, RID, "goal", {"v": 1, "id": f"{kind}-go", "to": "CORRIDOR EST"})
    robot.event(e0, f"{kind}-go", "ack")
    p0, s0 = len(robot.poses), len(robot.status)
    wall0 = time.monotonic()
    count = int(FLOOD_RATE * LONGER.get(kind, FLOOD_TIME))
    sent: dict[str, float] = {}  # the stops' ids -> the robot's simulated time when each was sent
    with client_session(robot.port) as other:
        _connected(robot, other, f"{kind}-other")
        for i in range(count):
            payload = make(i)
            data = payload if isinstance(payload, bytes) else msg.encode(payload)
            robot.session.put(f"{keys.ROOT}/{RID}/cmd/{command}", data)  # "dance" names no command
            if i in (count // 3, 2 * count // 3):  # mid-flood: from the flooding session, then the other
                stop_id = f"{kind}-stop-{i}"
                sent[stop_id] = robot.poses.messages[-1]["t"]
                (robot.session if i == count // 3 else other).put(
                    keys.cmd(RID, "stop"), msg.encode({"v": 1, "id": stop_id})
                )
            if i % 50 == 49:
                time.sleep(max(wall0 + (i + 1) / FLOOD_RATE - time.monotonic(), 0.0))
        for stop_id, t_sent in sent.items():
            ack = robot.event(e0, stop_id, "ack", timeout=60.0)
            assert ack["t"] - t_sent <= STOP_WITHIN, f"{stop_id} acted on {ack['t'] - t_sent:.2f} s (simulated) later"
    _check_rates(robot, p0, s0, wall0)
    put(robot.session, RID, "stop", {"v": 1, "id": f"{kind}-end"})
    robot.event(e0, f"{kind}-end", "ack", timeout=60.0)


def test_a_stop_behind_5000_weights_commands_from_the_same_session_is_acted_on_at_once(robot: Robot) -> None:
    """Issue 24 item 1: 5000 weights commands as fast as one session sends them, then a stop: the
    stop waits for none of them (``STOP_WITHIN`` of simulated time), and every command is answered,
    acknowledged or refused, none silently lost."""
    e0 = len(robot.events)
    put(robot.session, RID, "goal", {"v": 1, "id": "burst-go", "to": "CORRIDOR EST"})
    robot.event(e0, "burst-go", "ack")
    count = 5000
    for i in range(count):
        robot.session.put(keys.cmd(RID, "weights"), msg.encode({"v": 1, "id": f"wb{i}", "weights": WEIGHTS}))
    t_sent = robot.poses.messages[-1]["t"]
    put(robot.session, RID, "stop", {"v": 1, "id": "burst-stop"})
    ack = robot.event(e0, "burst-stop", "ack", timeout=60.0)
    assert ack["t"] - t_sent <= STOP_WITHIN, f"the stop was acted on {ack['t'] - t_sent:.2f} s (simulated) later"
    robot.events.wait_for(lambda e: e["id"] == f"wb{count - 1}", 120.0, e0)
    answered = {e["id"] for e in robot.events.messages[e0:] if str(e["id"]).startswith("wb")}
    assert answered == {f"wb{i}" for i in range(count)}
