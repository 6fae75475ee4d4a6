"""A mission across storeys in the browser: the dashboard waits with the robot at the lift.

Debian's Chromium, a real Voila server and a real robot process that starts in CORRIDOR EST of
the two-storey sample building. Move Robot to COULOIR ETAGE drives it to Ascenseur A; the page
shows ``waiting_lift`` and a **Robot is on 1er étage** button; pressing it sends
``cmd/lift_done`` and the map follows the robot to the first storey, where it arrives.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.gui.page import TIMEOUT_MS, choose_destination, shot, wait_state
from tests.gui.processes import RobotProcess, robot_process

pytestmark = [pytest.mark.slow, pytest.mark.timeout(300)]

LIFT_BUTTON = "button.birs-lift-done"


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RobotProcess]:
    """The robot, starting beside the lift and the ramp (overrides tests/gui/conftest.py's)."""
    with robot_process(tmp_path_factory.mktemp("robot"), speed=4.0, extra=("--start", "CORRIDOR EST")) as process:
        yield process


SHOWN = "document.querySelector('.birs-storey select').value"  # the label (its text has non-breaking spaces)


def storey_shown(page: Any) -> str:
    """The storey selector's chosen name."""
    return str(page.evaluate(f"() => {SHOWN}"))


def test_the_lift_button_takes_the_mission_to_the_first_storey_and_the_map_follows(
    page: Any, tmp_path: Path
) -> None:
    assert storey_shown(page) == "Rez-de-chaussée"
    assert page.locator(LIFT_BUTTON).count() == 0 or not page.locator(LIFT_BUTTON).is_visible()
    choose_destination(page, "COULOIR ETAGE")
    page.locator("button.birs-move").click()
    wait_state(page, "waiting_lift", 120_000)
    button = page.locator(LIFT_BUTTON)
    button.wait_for(state="visible", timeout=TIMEOUT_MS)
    assert button.inner_text() == "Robot is on 1er étage"
    assert page.locator(".birs-lift-text").inner_text() == "take the robot to 1er étage by lift Ascenseur A"
    assert "take the robot to 1er étage by lift Ascenseur A" in page.locator(".birs-status").inner_text()
    shot(page, tmp_path, "waiting-lift")

    button.click()
    page.wait_for_function(f"() => ({SHOWN}) === '1er étage'", timeout=TIMEOUT_MS)
    page.locator('.birs-room-label[title="COULOIR ETAGE"]').first.wait_for(state="visible", timeout=TIMEOUT_MS)
    assert page.locator('.birs-room-label[title="CORRIDOR OUEST"]').count() == 0
    wait_state(page, "arrived", 120_000)
    assert "in COULOIR ETAGE" in page.locator(".birs-status").inner_text()
    assert not button.is_visible()
    assert storey_shown(page) == "1er étage"
    shot(page, tmp_path, "arrived-upstairs")
