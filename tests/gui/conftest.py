"""Fixtures of the dashboard tests: a real robot process and a real Voila server on free ports, and the page.

Both processes are started as subprocesses and stopped by pid; the robot writes its site status
to the test's temporary folder, never beside the sample building. A module replaces ``robot``
for another one (the ROS 2 drive, another start room) and ``page`` for another window; Voila and
the page then join its robot.
"""

from __future__ import annotations

import os
import subprocess
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from birs_core.cli.dashboard import voila_command, voila_environment
from tests.gui.processes import (
    CHROMIUM,
    CHROMIUM_ARGS,
    NOTEBOOK,
    TIMEOUT_MS,
    RobotProcess,
    free_port,
    robot_process,
    stop,
    wait_for_port,
)

LOGS: list[Path] = []
"""The logs of the dashboard, Voila and robot processes running now (a folder: every ``*.log`` in it)."""
LOG_TAIL_BYTES = 6000


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> Iterator[None]:
    """A failed browser test carries the tails of the logs of the processes behind its page."""
    report = yield
    if report.failed and call.when == "call":
        for path in LOGS:
            for log in sorted(path.glob("*.log")) if path.is_dir() else [path]:
                if log.is_file():
                    with log.open("rb") as handle:
                        handle.seek(max(0, log.stat().st_size - LOG_TAIL_BYTES))
                        tail = handle.read().decode("utf-8", "replace")
                    report.sections.append((f"log {log}", tail))
    return report


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RobotProcess]:
    """A real robot process on the sample building."""
    with robot_process(tmp_path_factory.mktemp("robot")) as process:
        yield process


@pytest.fixture(scope="module")
def voila_process(
    robot: RobotProcess, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[tuple[str, subprocess.Popen[bytes]]]:
    """A Voila server as ``birs dashboard`` runs it, joined to ``robot``; yields its URL and process."""
    port = free_port()
    folder = tmp_path_factory.mktemp("voila")
    env = voila_environment({**os.environ, "BIRS_ZENOH_CONNECT": robot.endpoint, "BIRS_ROBOT_ID": "jackal",
                             "BIRS_DASHBOARD_LOG": str(folder / "dashboard.log")})  # fmt: skip
    argv = voila_command(NOTEBOOK, port)
    with (folder / "voila.log").open("wb") as log:
        process = subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                   start_new_session=True)  # fmt: skip
    logs = [folder / "dashboard.log", folder / "voila.log", robot.folder]
    LOGS.extend(logs)
    try:
        wait_for_port(port, 60.0, process)
        yield f"http://127.0.0.1:{port}/", process
    finally:
        stop(process)
        for path in logs:
            LOGS.remove(path)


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


@pytest.fixture(scope="module")
def open_dashboard(browser: Any, voila: str) -> Iterator[Callable[..., Any]]:
    """``open_dashboard(height=1000, record_requests=False)``: a new page on the dashboard, 1500 px wide.

    It returns once the robot is online and the map drawn; with ``record_requests`` the page's
    ``requests`` lists every URL it asked for (websockets too). The module's end closes them all.
    """
    contexts: list[Any] = []

    def open_page(height: int = 1000, *, record_requests: bool = False) -> Any:
        context = browser.new_context(viewport={"width": 1500, "height": height})
        contexts.append(context)
        page = context.new_page()
        if record_requests:
            page.requests = []
            page.on("request", lambda request: page.requests.append(request.url))
            page.on("websocket", lambda socket: page.requests.append(socket.url))
        page.goto(voila)
        page.wait_for_selector(".birs-connection-online", timeout=60_000)
        page.wait_for_selector(".birs-map img.leaflet-image-layer", timeout=TIMEOUT_MS)
        return page

    yield open_page
    for context in contexts:
        context.close()


@pytest.fixture(scope="module")
def page(open_dashboard: Callable[..., Any]) -> Any:
    """The dashboard, opened once for the module, with the robot online and the map drawn."""
    return open_dashboard()
