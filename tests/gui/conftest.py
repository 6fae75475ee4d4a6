"""Fixtures of the dashboard tests: a real robot process and a real Voila server on free ports.

Both are started as subprocesses and stopped by pid; the robot writes its site status to the
test's temporary folder, never beside the sample building.
"""

from __future__ import annotations

import os
import subprocess
from collections.abc import Iterator

import pytest

from birs_core.cli.dashboard import voila_command, voila_environment
from tests.gui.processes import (
    CHROMIUM,
    CHROMIUM_ARGS,
    NOTEBOOK,
    RobotProcess,
    free_port,
    stop,
    wait_for_port,
)


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RobotProcess]:
    """A real robot process on the sample building."""
    process = RobotProcess(tmp_path_factory.mktemp("robot"))
    process.start()
    yield process
    process.stop()


@pytest.fixture(scope="module")
def voila_process(
    robot: RobotProcess, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[tuple[str, subprocess.Popen[bytes]]]:
    """A Voila server as ``birs dashboard`` runs it, joined to ``robot``; yields its URL and process."""
    port = free_port()
    folder = tmp_path_factory.mktemp("voila")
    env = voila_environment({**os.environ, "BIRS_ZENOH_CONNECT": robot.endpoint, "BIRS_ROBOT_ID": "jackal"})
    argv = voila_command(NOTEBOOK, port)
    with (folder / "voila.log").open("wb") as log:
        process = subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                   start_new_session=True)  # fmt: skip
    wait_for_port(port, 60.0, process)
    yield f"http://127.0.0.1:{port}/", process
    stop(process)


@pytest.fixture(scope="module")
def voila(voila_process: tuple[str, subprocess.Popen[bytes]]) -> str:
    """The URL of the Voila server."""
    return voila_process[0]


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
