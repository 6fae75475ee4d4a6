"""Processes the dashboard tests start and stop by pid: the robot, Voila; free ports to put them on."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
NOTEBOOK = REPO / "notebooks" / "dashboard.ipynb"
CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
TIMEOUT_MS = 30_000  # how long a browser test waits for the page to show something [ms]


def free_port() -> int:
    """A TCP port nobody listens on at the moment, on 127.0.0.1."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def wait_for_port(port: int, timeout: float, process: subprocess.Popen[bytes]) -> None:
    """Until something accepts connections on 127.0.0.1:``port``; fails if ``process`` dies first."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            pytest.fail(f"{process.args} exited with code {process.returncode} before listening on {port}")
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=0.5):
            return
        time.sleep(0.2)
    pytest.fail(f"nothing listens on 127.0.0.1:{port} after {timeout} s")


def stop(process: subprocess.Popen[bytes], sig: int = signal.SIGTERM, timeout: float = 15.0) -> None:
    """Signal the process group of ``process`` (its own) and wait; SIGKILL if it lingers."""
    if process.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, sig)
        try:
            process.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()


class RobotProcess:
    """``birs robot`` on the sample building, listening on one port; killed and restarted at will."""

    def __init__(self, folder: Path, speed: float = 2.0, extra: tuple[str, ...] = ()) -> None:
        self.extra = extra  # more ``birs robot`` options (--start ROOM, --lift-delay S)
        self.port = free_port()
        self.endpoint = f"tcp/127.0.0.1:{self.port}"
        self.folder = folder
        self.speed = speed
        self.process: subprocess.Popen[bytes] | None = None
        self.starts = 0

    def start(self) -> None:
        """Start the robot and wait until it listens."""
        self.starts += 1
        argv = [sys.executable, "-m", "birs_core", "robot", "--listen", self.endpoint,
                "--site", str(self.folder / "site.json"), "--speed", str(self.speed), *self.extra]  # fmt: skip
        with (self.folder / f"robot-{self.starts}.log").open("wb") as log:
            self.process = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                            start_new_session=True)  # fmt: skip
        wait_for_port(self.port, 60.0, self.process)

    def kill(self) -> None:
        """SIGKILL: the robot vanishes without undeclaring anything."""
        assert self.process is not None
        stop(self.process, signal.SIGKILL)

    def stop(self) -> None:
        """SIGTERM: a clean stop."""
        if self.process is not None:
            stop(self.process)


@contextlib.contextmanager
def robot_process(folder: Path, speed: float = 2.0, extra: tuple[str, ...] = ()) -> Iterator[RobotProcess]:
    """A started :class:`RobotProcess` (see there for the arguments), stopped on the way out."""
    process = RobotProcess(folder, speed, extra)
    try:
        process.start()
        yield process
    finally:
        process.stop()
