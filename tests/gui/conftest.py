"""Fixtures of the dashboard tests: a real robot process and a real Voila server on free ports.

Both are started as subprocesses and stopped by pid; the robot writes its site status to the
test's temporary folder, never beside the sample building.
"""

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

    def __init__(self, folder: Path, speed: float = 2.0) -> None:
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
                "--site", str(self.folder / "site.json"), "--speed", str(self.speed)]  # fmt: skip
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


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RobotProcess]:
    """A real robot process on the sample building."""
    process = RobotProcess(tmp_path_factory.mktemp("robot"))
    process.start()
    yield process
    process.stop()


@pytest.fixture(scope="module")
def voila(robot: RobotProcess, tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """A Voila server serving the dashboard notebook, joined to ``robot``; yields its URL."""
    port = free_port()
    folder = tmp_path_factory.mktemp("voila")
    env = {**os.environ, "BIRS_ZENOH_CONNECT": robot.endpoint, "BIRS_ROBOT_ID": "jackal"}
    argv = [sys.executable, "-m", "voila", str(NOTEBOOK), f"--port={port}", "--no-browser",
            "--Voila.ip=127.0.0.1", "--show_tracebacks=True"]  # fmt: skip
    with (folder / "voila.log").open("wb") as log:
        process = subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                   start_new_session=True)  # fmt: skip
    wait_for_port(port, 60.0, process)
    yield f"http://127.0.0.1:{port}/"
    stop(process)


@pytest.fixture(scope="module")
def browser() -> Iterator[object]:
    """Debian's headless Chromium driven by Playwright."""
    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is not installed (apt-get install chromium)")
    playwright_api = pytest.importorskip("playwright.sync_api")
    with playwright_api.sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()
