"""A real ``birs robot`` process and a separate Zenoh session to talk to it, on loopback TCP only.

Each test module passes its own port (17447 and up), or :func:`served_robot` takes a free one.
The process is started and stopped by its pid; readiness is its liveliness token, awaited with a
timeout, never a blind sleep.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

import zenoh

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from tests.conftest import sample_path
from tests.gui.processes import free_port

START_TIMEOUT = 90.0  # a cold process reads the model and loads its compiled kernels [s]


def endpoint(port: int) -> str:
    """The loopback TCP endpoint of ``port``."""
    return f"tcp/127.0.0.1:{port}"


@contextmanager
def client_session(*ports: int) -> Iterator[zenoh.Session]:
    """A peer session that connects to the robots on ``ports`` and listens nowhere."""
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("connect/endpoints", json.dumps([endpoint(p) for p in ports]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    with zenoh.open(conf) as session:
        yield session


class Inbox:
    """Every message received on one key, decoded, with its wall-clock arrival time [s]."""

    def __init__(self, session: zenoh.Session, key: str, kind: type[Any]) -> None:
        self.kind = kind
        self.items: list[tuple[float, dict[str, Any]]] = []
        self._cond = threading.Condition()
        self._sub = session.declare_subscriber(key, self._on)

    def _on(self, sample: zenoh.Sample) -> None:
        message = msg.decode(sample.payload.to_bytes(), self.kind)
        with self._cond:
            self.items.append((time.monotonic(), message))
            self._cond.notify_all()

    @property
    def messages(self) -> list[dict[str, Any]]:
        with self._cond:
            return [m for _, m in self.items]

    def wait_for(
        self, predicate: Callable[[dict[str, Any]], bool], timeout: float, since: int = 0
    ) -> dict[str, Any]:
        """The first message from index ``since`` on satisfying ``predicate``; AssertionError after ``timeout``."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for _, m in self.items[since:]:
                    if predicate(m):
                        return m
                left = deadline - time.monotonic()
                if left <= 0:
                    tail = [m for _, m in self.items[-5:]]
                    raise AssertionError(f"no matching message within {timeout} s; last ones: {tail}")
                self._cond.wait(left)

    def __len__(self) -> int:
        with self._cond:
            return len(self.items)


class Presence:
    """Liveliness of the robots: the latest sample kind per robot id."""

    def __init__(self, session: zenoh.Session) -> None:
        self.state: dict[str, str] = {}
        self._cond = threading.Condition()
        self._sub = session.liveliness().declare_subscriber(keys.ALIVE_ANY, self._on, history=True)

    def _on(self, sample: zenoh.Sample) -> None:
        with self._cond:
            alive = sample.kind == zenoh.SampleKind.PUT
            self.state[keys.robot_id_of(str(sample.key_expr))] = "alive" if alive else "gone"
            self._cond.notify_all()

    def wait(self, robot_id: str, state: str, timeout: float) -> None:
        """Block until ``robot_id`` is ``alive`` or ``gone``."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while self.state.get(robot_id, "gone") != state:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(f"robot {robot_id} not {state} within {timeout} s")
                self._cond.wait(left)


class RobotProcess:
    """One ``birs robot`` subprocess on the sample building."""

    def __init__(self, robot_id: str, port: int, site: Path, *extra: str, speed: float = 6.0) -> None:
        self.robot_id = robot_id
        self.port = port
        self.site = site
        self.args = [
            sys.executable,
            "-m",
            "birs_core",
            "robot",
            str(sample_path()),
            "--robot-id",
            robot_id,
            "--listen",
            endpoint(port),
            "--site",
            str(site),
            "--speed",
            str(speed),
            *extra,
        ]
        self.proc: subprocess.Popen[bytes] | None = None
        self.log = site.parent / f"{robot_id}.log"  # the process's stderr
        self.starts = 0

    def start(self) -> None:
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        self.starts += 1
        with self.log.open("ab") as log:  # the child keeps its own copy of the descriptor
            self.proc = subprocess.Popen(self.args, stdout=subprocess.DEVNULL, stderr=log, env=env)

    def signal(self, signum: int) -> None:
        assert self.proc is not None
        os.kill(self.proc.pid, signum)

    def wait(self, timeout: float = 20.0) -> int:
        assert self.proc is not None
        return self.proc.wait(timeout)

    def stop(self) -> None:
        """SIGTERM, then SIGKILL if it lingers; by pid only."""
        if self.proc is None or self.proc.poll() is not None:
            return
        self.signal(signal.SIGTERM)
        try:
            self.proc.wait(15.0)
        except subprocess.TimeoutExpired:
            self.signal(signal.SIGKILL)
            self.proc.wait(5.0)

    def stderr(self) -> str:
        """What the process wrote on stderr so far."""
        return self.log.read_text(encoding="utf-8", errors="replace") if self.log.exists() else ""


@contextmanager
def running_robot(
    session: zenoh.Session, presence: Presence, robot_id: str, port: int, site: Path, *extra: str
) -> Iterator[RobotProcess]:
    """A started robot, alive on ``session``; stopped on exit."""
    robot = RobotProcess(robot_id, port, site, *extra)
    robot.start()
    try:
        try:
            presence.wait(robot_id, "alive", START_TIMEOUT)
        except AssertionError:
            robot.stop()
            raise AssertionError(f"robot {robot_id} did not come up: {robot.stderr()}") from None
        yield robot
    finally:
        robot.stop()


class ServedRobot:
    """A module's robot as its tests see it: the client's session, the process and its port, the
    inboxes on its pose, status and events. A module subclasses it for more inboxes or helpers."""

    def __init__(self, session: zenoh.Session, process: RobotProcess, presence: Presence) -> None:
        self.session = session
        self.process = process
        self.presence = presence
        self.robot_id = process.robot_id
        self.port = process.port
        self.poses = Inbox(session, keys.pose(self.robot_id), msg.Pose)
        self.status = Inbox(session, keys.status(self.robot_id), msg.Status)
        self.events = Inbox(session, keys.events(self.robot_id), msg.Event)

    def event(self, since: int, command_id: object, kind: str, timeout: float = 30.0) -> dict[str, Any]:
        """The event of ``kind`` answering the command ``command_id``, from index ``since`` on."""
        return self.events.wait_for(lambda e: e["id"] == command_id and e["kind"] == kind, timeout, since)

    def wait_state(self, state: str, since: int, timeout: float = 90.0) -> dict[str, Any]:
        """The first status in ``state`` from index ``since`` on."""
        return self.status.wait_for(lambda s: s["state"] == state, timeout, since)


R = TypeVar("R", bound=ServedRobot)


@contextmanager
def served_robot(kind: type[R], folder: Path, robot_id: str, *extra: str) -> Iterator[R]:
    """A robot on a free loopback port, its site file in ``folder``, alive, seen as ``kind``; stopped on exit."""
    port = free_port()
    with client_session(port) as session:
        presence = Presence(session)
        with running_robot(session, presence, robot_id, port, folder / "site.json", *extra) as process:
            yield kind(session, process, presence)


def query(session: zenoh.Session, key: str, payload: dict[str, Any] | bytes | None = None) -> zenoh.Reply:
    """The one reply to a query (an ok or an err reply)."""
    data = payload if isinstance(payload, bytes | None) else msg.encode(payload)
    replies = list(session.get(key, payload=data, timeout=15.0))
    assert len(replies) == 1, f"{len(replies)} replies to {key}"
    return replies[0]


def building_reply(session: zenoh.Session, robot_id: str) -> msg.BuildingReply:
    """The robot's building reply: its rooms, doors and storeys as it serves them."""
    reply = query(session, keys.building(robot_id))
    assert reply.ok is not None
    return msg.decode(reply.ok.payload.to_bytes(), msg.BuildingReply)


def room_centre(session: zenoh.Session, robot_id: str, name: str) -> tuple[float, float]:
    """The centre of room ``name`` (its display name) as the robot's building reply gives it [m]."""
    room = next(r for r in building_reply(session, robot_id)["rooms"] if r["display_name"] == name)
    return float(room["center"][0]), float(room["center"][1])


def put(session: zenoh.Session, robot_id: str, command: str, payload: dict[str, Any] | bytes) -> None:
    """Send a command."""
    data = payload if isinstance(payload, bytes) else msg.encode(payload)
    session.put(keys.cmd(robot_id, command), data)
