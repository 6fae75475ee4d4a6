"""The dashboard in a real browser: Debian's Chromium, a real Voila server and a real robot process.

One page serves the whole module, as one supervisor would use it; each test leaves the robot
and the page as it found them (no hazard, default weights, robot stopped). Screenshots go to
each test's temporary folder.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from birs_core.cli.dashboard import CULL_AFTER_S, CULL_EVERY_S
from tests.gui.page import (
    PATH_LINE,
    ROBOT_ARROW,
    WAYPOINT,
    arrow,
    choose_destination,
    click_room_on_map,
    generate,
    move_robot,
    path_weight,
    save_hazard,
    shot,
    wait_room_chosen,
    wait_state,
)
from tests.gui.processes import TIMEOUT_MS, RobotProcess

pytestmark = [pytest.mark.slow, pytest.mark.timeout(240)]


@pytest.fixture(scope="module")
def page(open_dashboard: Callable[..., Any]) -> Any:
    """The dashboard, opened once, recording the URLs it asks for (no tile server, no host beyond loopback)."""
    return open_dashboard(record_requests=True)


def test_page_renders_the_grid_and_rooms_without_web_tiles(page: Any, tmp_path: Path) -> None:
    overlay = page.locator(".birs-map img.leaflet-image-layer")
    assert overlay.get_attribute("src").startswith("data:image/png;base64,")
    box = overlay.bounding_box()
    assert box is not None and box["width"] > 300 and box["height"] > 150
    labels = [page.locator(".birs-room-label").nth(i).get_attribute("title") for i in range(11)]
    assert page.locator(".birs-room-label").count() == 11
    assert {"CORRIDOR OUEST", "CORRIDOR EST", "CORRIDOR VITRE", "ARCHIVES 105"} <= set(labels)
    assert page.locator(".leaflet-tile").count() == 0
    assert page.locator(".leaflet-tile-pane img").count() == 0
    tiles = [u for u in page.requests if "tile" in u or "openstreetmap" in u or "{z}" in u]
    assert tiles == []
    assert page.locator(ROBOT_ARROW).count() == 1
    shot(page, tmp_path, "map")


def test_the_loading_line_is_in_words(page: Any) -> None:
    """Issue 25 item 8: Voila said only "Executing 1 of 1" while the page was drawn (the line is
    gone once drawn, so its words are checked in the page's source and in the handler in force)."""
    assert "Opening the BIRS dashboard: the building and the robot" in page.content()
    handler = page.evaluate("() => String(window.voila_process)")
    assert "update_loading_text(cellIndex, cellCount, words)" in handler


def test_generate_path_to_corridor_est_lists_the_rooms_and_draws_the_path(page: Any, tmp_path: Path) -> None:
    choose_destination(page, "CORRIDOR EST")
    assert generate(page) == "CORRIDOR OUEST → CORRIDOR CENTRAL → CORRIDOR EST"
    assert "cost 40" in page.locator(".birs-path-1").inner_text()
    assert page.locator(PATH_LINE).count() == 1
    assert page.locator(WAYPOINT).count() == 5  # 3 room centres, 2 passages
    assert page.locator(".birs-path-2").count() == 1  # an alternative beside it
    assert not page.locator(".birs-warning").is_visible()
    shot(page, tmp_path, "path")


def test_hazard_on_the_central_corridor_routes_along_the_curtain_wall(page: Any, tmp_path: Path) -> None:
    choose_destination(page, "CORRIDOR EST")
    click_room_on_map(page, "CORRIDOR CENTRAL")
    save_hazard(page, True)
    page.wait_for_selector(".birs-room-label.birs-room-hazard", timeout=TIMEOUT_MS)
    try:
        assert generate(page) == "CORRIDOR OUEST → CORRIDOR VITRE → CORRIDOR EST"
        assert "cost 48" in page.locator(".birs-path-1").inner_text()
        assert not page.locator(".birs-warning").is_visible()
        shot(page, tmp_path, "curtain-wall")
    finally:
        click_room_on_map(page, "CORRIDOR CENTRAL")
        save_hazard(page, False)


def test_a_destination_behind_a_hazard_shows_the_warning_banner(page: Any, tmp_path: Path) -> None:
    click_room_on_map(page, "BUREAU 104")
    save_hazard(page, True)
    try:
        choose_destination(page, "ARCHIVES 105")
        rooms = generate(page)
        assert rooms.endswith("BUREAU 104 → ARCHIVES 105")
        banner = page.locator(".birs-warning")
        banner.wait_for(state="visible", timeout=TIMEOUT_MS)
        assert page.locator(".birs-warning-rooms").inner_text() == "BUREAU 104"
        assert page.locator("button.birs-go-anyway").is_visible()
        shot(page, tmp_path, "warning")
        page.locator("button.birs-pick-another").click()
        banner.wait_for(state="hidden", timeout=TIMEOUT_MS)
        # the banner and the field are two widget messages: the field may be cleared just after
        page.wait_for_function(
            "() => document.querySelector('.birs-destination input')?.value === ''", timeout=TIMEOUT_MS
        )
    finally:
        click_room_on_map(page, "BUREAU 104")
        save_hazard(page, False)


def test_move_robot_moves_the_marker_until_the_status_says_arrived(page: Any, tmp_path: Path) -> None:
    start = move_robot(page, "BUREAU 104")
    assert (
        "leg 1 of" in page.locator(".birs-status").inner_text()
        or "leg" in page.locator(".birs-status").inner_text()
    )
    shot(page, tmp_path, "moving")
    wait_state(page, "arrived", 120_000)
    assert "in BUREAU 104" in page.locator(".birs-status").inner_text()
    assert arrow(page) != start
    shot(page, tmp_path, "arrived")


def test_stop_halts_the_robot(page: Any, tmp_path: Path) -> None:
    choose_destination(page, "CORRIDOR EST")
    page.locator("button.birs-move").click()
    wait_state(page, "moving")
    time.sleep(1.5)
    page.locator("button.birs-stop").click()
    wait_state(page, "stopped")
    time.sleep(0.5)  # the last poses in flight
    halted = arrow(page)
    time.sleep(1.5)
    assert arrow(page) == halted
    shot(page, tmp_path, "stopped")


def test_a_bad_weight_is_refused_in_the_editor_and_a_good_one_changes_the_path(
    page: Any, tmp_path: Path
) -> None:
    glass = page.locator(".birs-weight-material-glass input")
    save = page.locator("button.birs-weights-save")
    for bad in ("-3", "abc", ""):
        glass.fill(bad)
        page.wait_for_selector(".birs-weight-material-glass.birs-weight-invalid", timeout=TIMEOUT_MS)
        assert save.is_disabled()
        assert "is not" in page.locator(".birs-weight-reason-material-glass").inner_text()  # under its box
    shot(page, tmp_path, "refused")
    page.locator(".birs-weight-area-thresholds_m2 input").fill("100, 50")
    glass.fill("12")
    page.wait_for_selector(".birs-weight-area-thresholds_m2.birs-weight-invalid", timeout=TIMEOUT_MS)
    assert "strictly increasing" in page.locator(".birs-weight-reason-area-thresholds_m2").inner_text()
    assert "in red" in page.locator(".birs-weight-errors").inner_text()  # beside Save: only how many
    page.locator("button.birs-weights-reset").click()
    page.wait_for_function("() => !document.querySelector('.birs-weight-invalid')", timeout=TIMEOUT_MS)
    assert not save.is_disabled()
    # rooms of ordinary walls dearer: the same trip weighs more once the robot has the new weights
    choose_destination(page, "CORRIDOR EST")
    generate(page)
    before = path_weight(page)
    page.locator(".birs-weight-material-other input").fill("10")
    save.click()
    page.wait_for_selector(".birs-weights-saved", timeout=TIMEOUT_MS)
    try:
        generate(page)
        assert path_weight(page) > before
    finally:
        page.locator("button.birs-weights-reset").click()
        # the boxes no longer hold the weights in force: "saved" goes, so the next one is this save's
        page.wait_for_function("() => !document.querySelector('.birs-weights-saved')", timeout=TIMEOUT_MS)
        save.click()
        page.wait_for_selector(".birs-weights-saved", timeout=TIMEOUT_MS)
        generate(page)
        assert path_weight(page) == before


def test_the_weights_panel_and_the_legend_are_in_words(page: Any, tmp_path: Path) -> None:
    panel = str(page.locator(".birs-right").inner_text())
    for words in ("Room has a glass wall", "Door opens towards the robot (pull)", "Not scanned for 1–2 weeks",
                  "Construction activity in the room (hazard)", "[m²]", "[days]"):  # fmt: skip
        assert words in panel
    for key in ("hyperedge.push", "scan.never", "warning.max_path_weight", "material.glass"):
        assert key not in panel
    legend = page.locator(".birs-legend")
    assert "planned route" in legend.inner_text() and "robot" in legend.inner_text()
    assert "ground truth" not in legend.inner_text() and "A* legs" not in legend.inner_text()
    assert not page.locator(".birs-truth-toggle").is_visible()
    expert = page.locator(".birs-expert input")
    expert.click()
    try:
        page.wait_for_function(
            "() => document.querySelector('.birs-legend').innerText.includes('A* legs')", timeout=TIMEOUT_MS
        )
        assert "ground truth" in legend.inner_text()
        assert page.locator(".birs-truth-toggle").is_visible()
        shot(page, tmp_path, "expert")
    finally:
        expert.click()
    page.wait_for_function(
        "() => !document.querySelector('.birs-legend').innerText.includes('A* legs')", timeout=TIMEOUT_MS
    )
    choose_destination(page, "CORRIDOR EST")
    generate(page)
    title = page.locator(".birs-path-1").get_attribute("title")
    weight = page.locator(".birs-path-1").get_attribute("data-weight")
    assert title is not None and title.startswith(f"the planned route, the cheapest: cost {weight} = ")
    assert " for room sizes" in title  # the sum in words
    assert "w_m" not in page.locator(".birs-summary").inner_text()


def test_go_to_finds_a_lower_case_name_and_offers_the_candidates_of_an_ambiguous_one(
    page: Any, tmp_path: Path
) -> None:
    field = page.locator(".birs-destination input")
    field.fill("corridor est")
    wait_room_chosen(page, "CORRIDOR EST")
    page.wait_for_function(
        "() => document.querySelector('.birs-destination input').value === 'CORRIDOR EST'", timeout=TIMEOUT_MS
    )
    field.fill("corridor")
    page.wait_for_selector(".birs-destination-partial", timeout=TIMEOUT_MS)
    candidates = page.locator("button.birs-candidate")
    assert sorted(candidates.all_inner_texts()) == ["CORRIDOR CENTRAL", "CORRIDOR EST", "CORRIDOR OUEST",
                                                    "CORRIDOR VITRE"]  # fmt: skip
    assert field.input_value() == "corridor"  # what was typed stays
    shot(page, tmp_path, "candidates")
    page.locator("button.birs-candidate", has_text="CORRIDOR VITRE").click()
    wait_room_chosen(page, "CORRIDOR VITRE")
    assert page.locator("button.birs-candidate").count() == 0
    field.fill("cuisine")
    page.wait_for_selector(".birs-destination-none", timeout=TIMEOUT_MS)
    assert "No room matches “cuisine”" in page.locator(".birs-destination-hint").inner_text()
    page.locator("button.birs-generate").click()
    page.wait_for_selector(".birs-plan-error", timeout=TIMEOUT_MS)
    assert "choose a destination first" in page.locator(".birs-plan-error").inner_text()


def test_no_request_leaves_the_machine(page: Any) -> None:
    assert page.requests, "the page made no request at all"
    local = ("http://127.0.0.1:", "ws://127.0.0.1:", "data:", "blob:")
    assert [u for u in page.requests if not u.startswith(local)] == []
    assert any(u.startswith("ws://127.0.0.1:") for u in page.requests)  # the kernel's websocket was seen


def kernels(voila_pid: int) -> set[int]:
    """The kernel processes of a Voila server (its children running ipykernel)."""
    found = set()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            command = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == voila_pid and b"ipykernel" in command:
            found.add(int(entry.name))
    return found


def test_a_closed_pages_kernel_is_shut_down_within_the_cull_timeout(
    browser: Any, voila_process: tuple[str, Any], page: Any
) -> None:
    url, process = voila_process
    deadline = time.monotonic() + 60
    while len(kernels(process.pid)) < 2 and time.monotonic() < deadline:  # the module's page + the pool
        time.sleep(0.5)
    before = kernels(process.pid)
    context = browser.new_context(viewport={"width": 1200, "height": 900})
    second = context.new_page()
    second.goto(url)
    second.wait_for_selector(".birs-connection-online", timeout=60_000)
    while len(kernels(process.pid)) <= len(before) and time.monotonic() < deadline + 60:  # the pool refills
        time.sleep(0.5)
    opened = kernels(process.pid)
    assert len(opened) == len(before) + 1
    context.close()
    closed_at = time.monotonic()
    limit = CULL_AFTER_S + 2 * CULL_EVERY_S + 15  # the timeout, the check interval, the kernel's shutdown
    while len(kernels(process.pid)) > len(before) and time.monotonic() - closed_at < limit:
        time.sleep(1.0)
    after = kernels(process.pid)
    assert len(after) == len(before), (
        f"{len(after)} kernels {time.monotonic() - closed_at:.0f} s after closing"
    )
    assert page.locator(".birs-connection-online").count() == 1  # the open page keeps its kernel
    assert after <= opened


def test_killing_the_robot_shows_offline_and_a_restart_comes_back_without_reload(
    page: Any, robot: RobotProcess, tmp_path: Path
) -> None:
    page.evaluate("() => { window.birsSamePage = true; }")
    robot.kill()
    page.wait_for_selector(".birs-connection-offline", timeout=TIMEOUT_MS)
    page.wait_for_selector(".birs-state-offline", timeout=TIMEOUT_MS)
    assert "disconnected" in page.locator(".birs-status").inner_text()
    shot(page, tmp_path, "offline")
    robot.start()
    page.wait_for_selector(".birs-connection-online", timeout=60_000)
    assert page.evaluate("() => window.birsSamePage === true")
    page.wait_for_selector(".birs-map img.leaflet-image-layer", timeout=TIMEOUT_MS)
    wait_state(page, "idle")  # the new robot's first status: it starts again in CORRIDOR OUEST
    assert "in CORRIDOR OUEST" in page.locator(".birs-status").inner_text()
    choose_destination(page, "CORRIDOR EST")
    assert generate(page).startswith("CORRIDOR OUEST")
    shot(page, tmp_path, "back")
