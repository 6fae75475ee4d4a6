"""What differs from the model in a real browser (issue 23 item 4): a mission driven past a box the
model lacks ends compared; the toggle draws the box on the map, the attribute panel says how much of
the room's walls were seen, and Export BCF is a download of the BCF file.

Debian's Chromium, a real Voila server and a real robot process driving the sample building as
built with a box added in CORRIDOR CENTRAL (``--as-built``).
"""

from __future__ import annotations

import base64
import json
import zipfile
from collections.abc import Iterator
from io import BytesIO
from pathlib import Path
from typing import Any

import pytest

from tests.gui.page import TIMEOUT_MS, choose_destination, shot, wait_state
from tests.gui.processes import RobotProcess, robot_process

pytestmark = [pytest.mark.slow, pytest.mark.timeout(400)]

BOX = {"center": [12.0, 12.55], "size": [0.8, 0.5]}  # against CORRIDOR CENTRAL's north wall
UNEXPECTED = 'path[stroke="#dc1e1e"]'  # MapStyle.unexpected


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RobotProcess]:
    """The robot in the building as built (overrides tests/gui/conftest.py's)."""
    folder = tmp_path_factory.mktemp("robot")
    as_built = folder / "as-built.json"
    as_built.write_text(json.dumps({"add_boxes": [BOX]}), encoding="utf-8")
    extra = ("--start", "CORRIDOR OUEST", "--as-built", str(as_built))
    with robot_process(folder, speed=4.0, extra=extra) as process:
        yield process


def test_a_mission_past_a_box_shows_it_on_the_map_with_coverage_and_a_bcf_download(
    page: Any, tmp_path: Path
) -> None:
    toggle = page.locator(".birs-deviations-toggle input")
    assert toggle.is_disabled()
    choose_destination(page, "CORRIDOR EST")
    page.locator("button.birs-move").click()
    wait_state(page, "arrived", 180_000)
    link = page.locator("a.birs-export-bcf")
    link.wait_for(state="attached", timeout=120_000)  # the robot compared the mission, the page asked
    assert "1 unexpected object" in page.locator(".birs-deviations-note").inner_text()
    assert page.locator(UNEXPECTED).count() == 0  # drawn only when asked for
    toggle.check()
    page.wait_for_selector(UNEXPECTED, timeout=TIMEOUT_MS)
    shot(page, tmp_path, "what-differs")
    href = str(link.get_attribute("href"))
    assert href.startswith("data:application/octet-stream;base64,")
    assert zipfile.is_zipfile(BytesIO(base64.b64decode(href.split(",", 1)[1])))
    assert str(link.get_attribute("download")).endswith(".bcf")
    choose_destination(page, "CORRIDOR CENTRAL")
    table = page.locator(".birs-attributes")
    page.wait_for_function(
        "() => document.querySelector('.birs-attributes')?.textContent.includes('Walls seen on the last scan')",
        timeout=TIMEOUT_MS,
    )
    assert "%" in table.locator(".birs-coverage").inner_text()
