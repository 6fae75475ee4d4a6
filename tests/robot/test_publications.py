"""The publications alone (robot/publications.py): their rates, and an event's message cut to its cap."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from birs_core.navigation.navigator import StepResult
from birs_core.robot.config import RobotConfig
from birs_core.robot.publications import MAX_MESSAGE, Publisher, event_message


class Sink:
    def __init__(self) -> None:
        self.names: list[str] = []

    def publish(self, name: str, message: Mapping[str, object]) -> None:
        self.names.append(name)


def _step(x: float, *, hits: bool = False) -> StepResult:
    pose = np.array([x, 0.0, 0.0])
    return StepResult(
        t=0.0, truth=pose, estimate=pose, covariance=np.eye(3), hits=np.ones((200, 2)) if hits else None,
        emergency_stop=False, v=0.0, w=0.0,
    )  # fmt: skip


def test_a_pose_every_pose_period_and_at_once_when_a_mission_first_moves() -> None:
    sink, now = Sink(), [0.0]
    publisher = Publisher(RobotConfig(pose_rate=25.0), 0.01, lambda: now[0], np.zeros(3))  # 4 cycles a pose
    publisher.attach(sink)
    for cycle in range(1, 9):
        publisher.step(_step(0.0), None, "g", changed=False, cycle=cycle)
    assert sink.names == ["pose", "pose"]  # cycles 4 and 8
    publisher.mission_started(replaced=False)
    publisher.step(_step(0.0), None, "g", changed=False, cycle=9)
    assert len(sink.names) == 2  # not moved yet
    publisher.step(_step(0.5), None, "g", changed=False, cycle=10)
    assert len(sink.names) == 3  # the first motion, off the period
    publisher.step(_step(1.0), None, "g", changed=False, cycle=11)
    assert len(sink.names) == 3


def test_scans_keep_their_wall_clock_rate_and_a_status_goes_out_on_a_change_or_a_period() -> None:
    sink, now = Sink(), [0.0]
    publisher = Publisher(RobotConfig(scan_rate=10.0, status_period=1.0), 0.01, lambda: now[0], np.zeros(3))
    publisher.attach(sink)
    for t in (0.0, 0.05, 0.1, 0.12, 0.2):
        now[0] = t
        publisher.step(_step(0.0, hits=True), None, "g", changed=False, cycle=1)
    assert sink.names.count("scan") == 3  # at 0.0, 0.1 and 0.2 s
    assert publisher.status_due(("idle",), force=False)
    assert not publisher.status_due(("idle",), force=False)
    assert publisher.status_due(("moving",), force=False)
    assert publisher.status_due(("moving",), force=True)
    now[0] = 1.5
    assert publisher.status_due(("moving",), force=False)
    publisher.detach_all()
    publisher.publish("status", {})
    assert sink.names.count("status") == 0


def test_an_event_message_is_cut_to_its_cap_and_names_what_it_is_about() -> None:
    event = event_message(1.23456, "error", "x" * 5000, command_id="c1", field="to")
    assert len(event["message"]) <= MAX_MESSAGE and event["message"].endswith("…")
    assert (event["t"], event["id"], event["command"], event["field"], event["room"]) == (1.2346, "c1", None, "to", None)
