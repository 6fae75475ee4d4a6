"""Issue 25 item 5 in a real browser: the page says when the robot process is not running.

A process suspended by its pid (SIGSTOP) keeps its TCP connection and its liveliness token until
Zenoh's lease runs out (10 s); the page must say "disconnected" well before, from the silence
alone, and come back with the robot's next status. A process killed and started again is seen
going and coming back without a reload.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from birs_gui.state import DISCONNECTED
from tests.gui.page import choose_destination, shot, wait_state
from tests.gui.processes import TIMEOUT_MS, RobotProcess

pytestmark = [pytest.mark.slow, pytest.mark.timeout(240)]

ZENOH_LEASE_MS = 10_000  # Zenoh's default lease: how long a silent peer keeps its token [ms]
SILENCE_BOUND_MS = ZENOH_LEASE_MS - 2_000  # the page must tell before the lease could [ms]


@pytest.fixture(scope="module")
def page(open_dashboard: Callable[..., Any]) -> Any:
    return open_dashboard()


def wait_disconnected(page: Any, timeout_ms: int) -> None:
    page.wait_for_function(
        "text => document.querySelector('.birs-connection-offline')?.innerText === text",
        arg=DISCONNECTED,
        timeout=timeout_ms,
    )


def test_a_suspended_robot_is_disconnected_before_zenohs_lease_and_online_again_when_it_resumes(
    page: Any, robot: RobotProcess, tmp_path: Path
) -> None:
    assert robot.process is not None
    pid = robot.process.pid
    os.killpg(pid, signal.SIGSTOP)
    try:
        wait_disconnected(page, SILENCE_BOUND_MS)
        # the status line is its own widget, so its message may reach the page just after the badge's
        page.wait_for_function(
            "text => document.querySelector('.birs-status')?.innerText.includes(text)",
            arg=DISCONNECTED,
            timeout=TIMEOUT_MS,
        )
        choose_destination(page, "CORRIDOR EST")
        page.locator("button.birs-move").click()
        hint = page.locator(".birs-needs-robot")
        hint.wait_for(state="visible", timeout=TIMEOUT_MS)
        assert hint.inner_text() == f"Move Robot needs the robot: {DISCONNECTED}."
        shot(page, tmp_path, "suspended")
    finally:
        os.killpg(pid, signal.SIGCONT)
    page.wait_for_selector(".birs-connection-online", timeout=TIMEOUT_MS)
    # the hint goes with the same update (each widget's value is its own message to the page)
    page.locator(".birs-needs-robot").wait_for(state="detached", timeout=TIMEOUT_MS)


def test_a_robot_stopped_by_pid_is_disconnected_and_online_again_once_started(
    page: Any, robot: RobotProcess, tmp_path: Path
) -> None:
    page.evaluate("() => { window.birsSamePage = true; }")
    robot.stop()  # SIGTERM to its pid, as Ctrl-C on the demo does
    wait_disconnected(page, SILENCE_BOUND_MS)
    shot(page, tmp_path, "stopped")
    robot.start()
    page.wait_for_selector(".birs-connection-online", timeout=60_000)
    assert page.evaluate("() => window.birsSamePage === true")
    wait_state(page, "idle")
