"""What the browser tests do on the dashboard's page, as a supervisor would: choose, generate, move, wait.

Shared by ``test_browser*.py`` (their fixtures are ``tests/gui/conftest.py``'s); each helper waits
for the page to show what it did, at most :data:`~tests.gui.processes.TIMEOUT_MS`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from tests.gui.processes import TIMEOUT_MS

__all__ = [
    "PATH_LINE",
    "ROBOT_ARROW",
    "TIMEOUT_MS",
    "WAYPOINT",
    "arrow",
    "choose_destination",
    "click_room_on_map",
    "generate",
    "move_robot",
    "page_messages",
    "path_weight",
    "save_hazard",
    "shot",
    "wait_arrow_moved",
    "wait_room_chosen",
    "wait_state",
]

ROBOT_ARROW = 'path[stroke="#000080"]'  # MapStyle.estimate
PATH_LINE = 'path[stroke="#1f77b4"]'  # MapStyle.path
WAYPOINT = 'path[fill="#ffd700"]'  # MapStyle.waypoint


def shot(page: Any, folder: Path, name: str) -> None:
    """A screenshot of the whole page, ``<folder>/<name>.png``."""
    page.screenshot(path=str(folder / f"{name}.png"), full_page=True)


def wait_room_chosen(page: Any, name: str) -> None:
    """Until the room panel shows ``name``."""
    page.wait_for_function(
        "name => document.querySelector('.birs-room-title')?.textContent === name",
        arg=name,
        timeout=TIMEOUT_MS,
    )


def choose_destination(page: Any, name: str) -> None:
    """Type ``name`` in Go to and press Enter, until the room panel shows it."""
    field = page.locator(".birs-destination input")
    field.fill(name)
    field.press("Enter")
    wait_room_chosen(page, name)


def generate(page: Any) -> str:
    """Click Generate path; the rooms of path 1 as the summary lists them."""
    before = page.evaluate("() => document.querySelector('.birs-path-1')?.dataset.plan ?? ''")
    page.locator("button.birs-generate").click()
    try:
        page.wait_for_function(
            "before => { const p = document.querySelector('.birs-path-1');"
            " return (p && p.dataset.plan !== before) || document.querySelector('.birs-plan-error') !== null; }",
            arg=before,
            timeout=TIMEOUT_MS,
        )
    except Exception as exc:  # Playwright's TimeoutError: say what the page shows instead
        pytest.fail(f"no path after Generate path ({exc}); the page says: {page_messages(page)}")
    error = page.locator(".birs-plan-error")
    if error.count():
        pytest.fail(f"Generate path failed: {error.inner_text()}; the page says: {page_messages(page)}")
    return str(page.locator(".birs-path-1 .birs-path-rooms").inner_text())


def page_messages(page: Any) -> str:
    """The status line and its messages, the summary and the header as the page shows them now."""
    parts = [
        ".birs-connection-online, .birs-connection-offline",
        ".birs-status",
        ".birs-messages",
        ".birs-summary",
    ]
    return " | ".join(
        page.evaluate("s => [...document.querySelectorAll(s)].map(e => e.innerText).join(' / ')", selector)
        for selector in parts
    )


def click_room_on_map(page: Any, name: str) -> None:
    """Click the room's name on the map (its full name is the label's hover title)."""
    label = page.locator(f'.birs-room-label[title="{name}"]').first
    label.wait_for(state="visible", timeout=TIMEOUT_MS)
    label.click()
    wait_room_chosen(page, name)


def save_hazard(page: Any, on: bool) -> None:
    """Tick or untick the hazard box, save, and wait for the robot's acknowledgement."""
    box = page.locator(".birs-hazard-toggle input")
    if box.is_checked() != on:
        box.click()
        # the box no longer holds the room's status: "saved" goes, so the next one is this save's
        page.wait_for_function("() => !document.querySelector('.birs-site-saved')", timeout=TIMEOUT_MS)
    page.locator("button.birs-site-save").click()
    page.wait_for_selector(".birs-site-saved", timeout=TIMEOUT_MS)


def path_weight(page: Any) -> float:
    """The cost of the planned route as the summary shows it ("cost 40")."""
    text = str(page.locator(".birs-path-1 .birs-path-weight").inner_text())
    return float(text.removeprefix("cost "))


def arrow(page: Any) -> str:
    """Where the robot's arrow is drawn on the map (its path's ``d``)."""
    return str(page.locator(ROBOT_ARROW).get_attribute("d"))


def wait_arrow_moved(page: Any, start: str) -> None:
    """Until the robot's arrow on the map is no longer where it was (``start``, from :func:`arrow`)."""
    page.wait_for_function(
        f"d => document.querySelector('{ROBOT_ARROW}').getAttribute('d') !== d", arg=start, timeout=TIMEOUT_MS
    )


def wait_state(page: Any, state: str, timeout_ms: int = TIMEOUT_MS) -> None:
    """Until the status shows the robot's ``state`` (``moving``, ``arrived``…)."""
    page.wait_for_selector(f".birs-state-{state}", timeout=timeout_ms)


def move_robot(page: Any, destination: str) -> str:
    """Choose ``destination`` and press Move Robot, until the robot moves; where its arrow was before."""
    choose_destination(page, destination)
    start = arrow(page)
    page.locator("button.birs-move").click()
    wait_state(page, "moving")
    wait_arrow_moved(page, start)
    return start
