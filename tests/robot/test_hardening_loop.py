"""A control cycle that fails never stops a mission silently (issue 11, item 1), in process.

No command can make a cycle fail once the door checks them, so the fault is injected where
faults come from, the drive: the simulated Jackal behind a drive whose ``read`` raises while
armed (what a ROS 2 drive does when its node dies), registered in ``DRIVES`` for this test. The
service runs its real loop thread on the sample building; its publications go to a sink that
keeps them.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

from birs_core.navigation.drive import Readings
from birs_core.navigation.simulation import SimulatedRobot
from birs_core.protocol import messages as msg
from birs_core.robot import drives
from birs_core.robot.config import RobotConfig
from birs_core.robot.drives import DriveSite, OpenedDrive, Pace
from birs_core.robot.service import MissionService
from tests.conftest import sample_path

pytestmark = pytest.mark.timeout(300)


class FaultyJackal(SimulatedRobot):
    """The simulated Jackal, whose readings fail while ``broken`` is set."""

    broken = threading.Event()

    def read(self) -> Readings:
        if self.broken.is_set():
            raise RuntimeError("lidar driver gone")
        return super().read()


def _faulty_drive(site: DriveSite) -> OpenedDrive:
    cfg = site.config
    robot = FaultyJackal(site.grid, site.start_pose, site.rng, config=cfg.simulation)
    return OpenedDrive(robot, Pace(cfg.dt / cfg.speed, True), cfg.simulation.navigator, robot.odom.pose.copy(), lambda: None)


class Kept:
    """A sink keeping every publication."""

    def __init__(self) -> None:
        self.items: list[tuple[str, dict[str, Any]]] = []
        self._cond = threading.Condition()

    def publish(self, name: str, message: Mapping[str, object]) -> None:
        with self._cond:
            self.items.append((name, dict(message)))
            self._cond.notify_all()

    def wait(self, name: str, predicate: Any, timeout: float = 60.0) -> dict[str, Any]:
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for n, m in self.items:
                    if n == name and predicate(m):
                        return m
                left = deadline - time.monotonic()
                assert left > 0, f"no {name} within {timeout} s: {self.items[-5:]}"
                self._cond.wait(left)


def test_a_failing_control_cycle_fails_the_mission_naming_its_goal_and_the_loop_goes_on(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(drives.DRIVES, "faulty", _faulty_drive)
    FaultyJackal.broken.clear()
    config = RobotConfig(
        model=sample_path(), site=tmp_path / "site.json", speed=4.0, start_room="CORRIDOR CENTRAL", drive="faulty"
    )
    service = MissionService(config)
    kept = Kept()
    service.attach(kept)
    service.start()
    try:
        goal: msg.GoalCommand = {"v": 1, "id": "doomed", "to": "SALLE 103"}
        service.goal(goal)
        kept.wait("status", lambda s: s["state"] == "moving")
        FaultyJackal.broken.set()
        error = kept.wait("events", lambda e: e["kind"] == "error")
        assert error["id"] == "doomed" and error["command"] == "goal"
        assert "lidar driver gone" in error["message"] and "failed" in error["message"]
        FaultyJackal.broken.clear()
        failed = kept.wait("events", lambda e: e["kind"] == "failed")
        assert failed["id"] == "doomed"
        kept.wait("status", lambda s: s["state"] == "failed" and s["goal_id"] == "doomed")
        errors = [m for n, m in kept.items if n == "events" and m["kind"] == "error"]
        assert all(e["id"] == "doomed" for e in errors)
        kept.wait("pose", lambda p: p["t"] > failed["t"] + 1.0)  # the loop goes on stepping and publishing
        kinds = [m["kind"] for n, m in kept.items if n == "events"]
        assert "stopped" not in kinds
    finally:
        service.close()


def _flood(service: MissionService, send: Any, count: int, seconds: float) -> tuple[float, float]:
    """``count`` commands spread over ``seconds`` of wall time: (simulated, wall) time they took [s]."""
    t0, wall0 = service.time, time.monotonic()
    for i in range(count):
        send(i)
        time.sleep(max(wall0 + (i + 1) * seconds / count - time.monotonic(), 0.0))
    return service.time - t0, time.monotonic() - wall0


@pytest.mark.parametrize(("kind", "count"), [("stop", 2000), ("goal", 1000)])
def test_a_flood_of_commands_never_advances_the_simulated_clock(tmp_path: Path, kind: str, count: int) -> None:
    config = RobotConfig(model=sample_path(), site=tmp_path / "site.json", start_room="CORRIDOR CENTRAL")
    service = MissionService(config)  # real time: the loop waits between its cycles
    kept = Kept()
    service.attach(kept)
    service.start()
    rooms = ("BUREAU 101", "SALLE 103")
    try:
        kept.wait("pose", lambda p: True)
        if kind == "stop":
            sim, wall = _flood(service, lambda i: service.stop({"v": 1, "id": i}), count, 1.0)
        else:
            sim, wall = _flood(service, lambda i: service.goal({"v": 1, "id": i, "to": rooms[i % 2]}), count, 1.0)
        assert sim <= 1.5 * wall + 0.5, f"{count} {kind}s: the simulated clock ran {sim:.1f} s in {wall:.1f} s"
        after = service.time
        kept.wait("pose", lambda p: p["t"] > after, timeout=3.0)  # no blackout after the flood
        # the last command may have come just after a cycle drained the queue: the next one answers it
        kept.wait("events", lambda m: m["command"] == kind and m["id"] == count - 1, timeout=5.0)
        # every command answered (acknowledged, or refused with a reason), once each and in order
        answers = [
            m for n, m in kept.items if n == "events" and m["command"] == kind and m["kind"] in ("ack", "error")
        ]
        assert [a["id"] for a in answers] == list(range(count)), [a["message"] for a in answers if a["kind"] == "error"][:3]
    finally:
        service.close()
