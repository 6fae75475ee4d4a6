"""Real rclpy over real DDS for the tests: a random ROS domain on loopback, and a peer node to talk to BIRS.

Every test module takes its own random ``ROS_DOMAIN_ID`` and limits discovery to this machine
(``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``; ``ROS_LOCALHOST_ONLY=1`` for older ROS 2), so no
multicast leaves it and suites running side by side do not meet. :class:`Peer` is a node on its
own rclpy context that publishes and records messages, as a robot's driver stack or an RViz would.
:class:`SimProcess` is one ``birs ros2-sim`` process.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from rclpy.qos import QoSProfile

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from birs_core.robot.ros2_session import RosSession
from tests.conftest import sample_path
from tests.robot.harness import START_TIMEOUT, Presence, RobotProcess, client_session, running_robot
from tests.robot.harness import Inbox as ZenohInbox


def random_domain() -> int:
    """A ROS domain id nobody else on the machine is likely to use (1..100; Fast DDS allows up to 232)."""
    return random.SystemRandom().randint(1, 100)


def ros_env(domain: int) -> dict[str, str]:
    """The environment of a ROS 2 process on ``domain``, discovering on this machine only."""
    return {
        **os.environ,
        "ROS_DOMAIN_ID": str(domain),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
        "ROS_LOCALHOST_ONLY": "1",
        "PYTHONUNBUFFERED": "1",
    }


@contextmanager
def in_domain(domain: int) -> Iterator[None]:
    """This process's rclpy contexts opened inside the block join ``domain``, on this machine only."""
    keys = ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOCALHOST_ONLY")
    saved = {k: os.environ.get(k) for k in keys}
    env = ros_env(domain)
    os.environ.update({k: env[k] for k in keys})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class Inbox:
    """Messages received on one topic, with their wall-clock arrival times [s]."""

    def __init__(self) -> None:
        self.items: list[tuple[float, Any]] = []
        self._cond = threading.Condition()

    def __call__(self, message: Any) -> None:
        with self._cond:
            self.items.append((time.monotonic(), message))
            self._cond.notify_all()

    def wait_for(self, predicate: Callable[[Any], bool], timeout: float, since: int = 0) -> Any:
        """The first message from index ``since`` satisfying ``predicate``; AssertionError after ``timeout``."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for _, m in self.items[since:]:
                    if predicate(m):
                        return m
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(
                        f"no matching message within {timeout} s ({len(self.items)} received)"
                    )
                self._cond.wait(left)

    def __len__(self) -> int:
        with self._cond:
            return len(self.items)

    def snapshot(self) -> list[tuple[float, Any]]:
        with self._cond:
            return list(self.items)


class Peer:
    """A test node on its own context: publishers and recording subscriptions by topic."""

    def __init__(self, name: str) -> None:
        self.session = RosSession(name)
        self.node = self.session.node
        self.inboxes: dict[str, Inbox] = {}
        self.pubs: dict[str, Any] = {}

    def listen(self, kind: type[Any], topic: str, qos: QoSProfile | int = 10) -> Inbox:
        inbox = Inbox()
        self.inboxes[topic] = inbox
        self.node.create_subscription(kind, topic, inbox, qos)
        return inbox

    def publisher(self, kind: type[Any], topic: str, qos: QoSProfile | int = 10) -> Any:
        pub = self.node.create_publisher(kind, topic, qos)
        self.pubs[topic] = pub
        return pub

    def wait_matched(self, topic: str, timeout: float = 20.0) -> None:
        """Until the publisher on ``topic`` has a subscriber (discovery done)."""
        deadline = time.monotonic() + timeout
        while self.pubs[topic].get_subscription_count() < 1:
            if time.monotonic() > deadline:
                raise AssertionError(f"nobody subscribed to {topic} within {timeout} s")
            time.sleep(0.02)

    def close(self) -> None:
        self.session.close()


class SimProcess:
    """One ``birs ros2-sim`` on the sample building, in its own ROS domain, started and stopped by pid."""

    def __init__(self, domain: int, start: str, log: Path, *extra: str) -> None:
        self.args = [
            sys.executable,
            "-m",
            "birs_core",
            "ros2-sim",
            str(sample_path()),
            "--start",
            start,
            *extra,
        ]
        self.env = ros_env(domain)
        self.log = log
        self.proc: subprocess.Popen[bytes] | None = None

    def start(self) -> None:
        with self.log.open("ab") as log:
            self.proc = subprocess.Popen(self.args, stdout=subprocess.DEVNULL, stderr=log, env=self.env)

    def kill(self) -> None:
        """SIGKILL by pid: the simulator vanishes mid-stream."""
        if self.proc is not None and self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGKILL)
            self.proc.wait(10.0)

    def stop(self) -> None:
        if self.proc is None or self.proc.poll() is not None:
            return
        os.kill(self.proc.pid, signal.SIGTERM)
        try:
            self.proc.wait(15.0)
        except subprocess.TimeoutExpired:
            self.kill()


def until(condition: Callable[[], Any], timeout: float, what: str) -> Any:
    """Poll ``condition`` until it is truthy; AssertionError naming ``what`` after ``timeout``."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"{what}: not within {timeout} s")
        time.sleep(0.01)


@dataclass(frozen=True)
class Ros2Robot:
    """``birs robot --drive ros2`` up on a ``birs ros2-sim``, and a Zenoh client of it."""

    session: Any  # zenoh.Session
    process: RobotProcess
    status: ZenohInbox
    events: ZenohInbox


@contextmanager
def robot_on_sim(
    sim: SimProcess, truth: Inbox, port: int, site: Path, robot_id: str, start: str, *extra_args: str
) -> Iterator[Ros2Robot]:
    """Start ``sim``, wait until ``truth`` (its ``/birs/truth``) is heard, then the robot on it with
    the ROS 2 drive from room ``start`` (and ``extra_args``); both stopped after, by process id."""
    sim.start()
    try:
        truth.wait_for(lambda m: True, START_TIMEOUT)  # the simulator is up
        with client_session(port) as session:
            presence = Presence(session)
            status = ZenohInbox(session, keys.status(robot_id), msg.Status)
            events = ZenohInbox(session, keys.events(robot_id), msg.Event)
            extra = ("--drive", "ros2", "--start", start, *extra_args)
            with running_robot(session, presence, robot_id, port, site, *extra) as process:
                yield Ros2Robot(session, process, status, events)
    finally:
        sim.stop()


def put_goal_once_driven(
    session: Any, events: ZenohInbox, robot_id: str, body: dict[str, Any], timeout: float = 30.0
) -> dict[str, Any]:
    """Put the goal ``body`` on ``session`` and return its acknowledgement (or error) from ``events``,
    putting it again while it is refused because the robot's ROS 2 node has not yet discovered the
    simulator's ``/cmd_vel`` subscriber (discovery of each endpoint takes its own time: hearing
    ``/scan`` does not mean that). Only for a robot whose ROS 2 drive publishes ``/cmd_vel``."""
    from tests.robot.harness import put

    deadline = time.monotonic() + timeout
    while True:
        since = len(events)
        put(session, robot_id, "goal", body)
        answer = events.wait_for(lambda e: e["id"] == body["id"] and e["kind"] in ("ack", "error"), timeout, since)
        undiscovered = "discovered yet" in answer["message"] or "nobody subscribes" in answer["message"]
        if answer["kind"] == "ack" or not undiscovered or time.monotonic() > deadline:
            return dict(answer)
        time.sleep(0.5)
