"""Issue 13 in a real browser: the route chosen is the route driven, no dead end after a Stop in a
doorway, a scan round of three rooms, and the mission records.

Debian's Chromium, a real Voila server and a real robot process (the fixtures of
``tests/gui/conftest.py``); one page serves the module and the tests run in file order, each
leaving the robot at rest. Beside the page, a Zenoh session of the test's own listens to the
robot's publications (what the robot says it drives) and stops it in a doorway.
"""

from __future__ import annotations

import datetime as dt
import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from birs_gui.state import capitalised
from tests.gui.page import TIMEOUT_MS, choose_destination, generate, shot, wait_state
from tests.gui.processes import RobotProcess
from tests.robot.doorway import stop_in_doorway
from tests.robot.harness import Inbox, client_session, put

pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]

RID = "jackal"  # the dashboard fixtures' robot
MISSION_LINE = 'path[stroke="#8c564b"]'  # MapStyle.mission


class Robot:
    """The test's own view of the robot: its path, pose and event publications."""

    def __init__(self, process: RobotProcess, session: Any) -> None:
        self.process = process
        self.session = session
        self.paths = Inbox(session, keys.path(RID), msg.PathMessage)
        self.poses = Inbox(session, keys.pose(RID), msg.Pose)
        self.events = Inbox(session, keys.events(RID), msg.Event)


@pytest.fixture(scope="module")
def watcher(robot: RobotProcess) -> Iterator[Robot]:
    with client_session(robot.port) as session:
        yield Robot(robot, session)


@pytest.fixture(scope="module")
def page(open_dashboard: Callable[..., Any], watcher: Robot) -> Any:
    """The dashboard, opened once (taller, for the records), after the watcher listens."""
    return open_dashboard(height=1300)


def driving(page: Any, rooms: str) -> None:
    """Until the dashboard shows the robot's own route as ``rooms``."""
    page.wait_for_function(
        "rooms => document.querySelector('.birs-driving-rooms')?.textContent === rooms",
        arg=rooms,
        timeout=TIMEOUT_MS,
    )


def test_choosing_route_2_then_move_robot_drives_route_2(page: Any, watcher: Robot, tmp_path: Path) -> None:
    choose_destination(page, "CORRIDOR EST")
    assert generate(page) == "CORRIDOR OUEST → CORRIDOR CENTRAL → CORRIDOR EST"
    route_2 = str(page.locator(".birs-path-2 .birs-path-rooms").inner_text())
    assert route_2 == "CORRIDOR OUEST → CORRIDOR VITRE → CORRIDOR EST"
    page.locator(".birs-route-choice button", has_text="route 2").click()
    page.wait_for_selector(".birs-path-2.birs-path-chosen", timeout=TIMEOUT_MS)
    assert page.locator(".birs-path-1.birs-path-chosen").count() == 0
    shot(page, tmp_path, "route-2-chosen")
    p0 = len(watcher.paths)
    page.locator("button.birs-move").click()
    driven = watcher.paths.wait_for(lambda p: True, 30.0, p0)
    assert " → ".join(driven["plan"]["rooms"]) == route_2  # the robot's own path message names them
    assert driven["plan_id"]
    driving(page, route_2)
    wait_state(page, "arrived", 180_000)
    assert "in CORRIDOR EST" in page.locator(".birs-status").inner_text()
    rooms = [p["room"] for p in watcher.poses.messages]
    assert "CORRIDOR VITRE" in rooms
    shot(page, tmp_path, "route-2-driven")


def test_stopped_in_a_doorway_generate_path_and_move_robot_move_it_again(
    page: Any, watcher: Robot, tmp_path: Path
) -> None:
    sides = ("ATELIER 107", "CORRIDOR EST")  # the robot stands in CORRIDOR EST
    rests = stop_in_doorway(watcher.session, RID, watcher.poses, watcher.events, "D-107b", sides, "door")
    assert rests[-1]["room"] is None, [r["room"] for r in rests]
    wait_state(page, "stopped")
    choose_destination(page, "SALLE 103")
    rooms = generate(page)
    assert rooms.split(" → ")[0] in sides and rooms.endswith("SALLE 103")
    assert "not known" not in page.locator(".birs-summary").inner_text()
    shot(page, tmp_path, "planned-from-the-doorway")
    page.locator("button.birs-move").click()
    wait_state(page, "moving")
    wait_state(page, "arrived", 180_000)
    assert "in SALLE 103" in page.locator(".birs-status").inner_text()


def test_a_scan_round_of_three_rooms_is_ordered_driven_dated_and_recorded(
    page: Any, watcher: Robot, robot: RobotProcess, tmp_path: Path
) -> None:
    rooms = ["BUREAU 104", "BUREAU 101", "LABORATOIRE 102"]
    old = (dt.date.today() - dt.timedelta(days=30)).isoformat()  # so that the round's dating shows
    e0 = len(watcher.events)
    for i, room in enumerate(rooms):
        put(watcher.session, RID, "site", {"v": 1, "id": f"old{i}", "room": room, "last_scan_date": old})
        watcher.events.wait_for(lambda e, i=i: e["id"] == f"old{i}" and e["kind"] == "ack", 30.0, e0)
    page.locator(".birs-tour-rooms select").select_option(label=rooms)
    page.locator("button.birs-tour-preview").click()  # the order first, on the map, not driven
    marks = page.locator(".birs-tour-mark")
    marks.nth(2).wait_for(state="attached", timeout=TIMEOUT_MS)
    shown = [marks.nth(i).get_attribute("title") for i in range(3)]
    assert sorted(shown) == sorted(rooms)
    assert page.locator(".birs-state-moving").count() == 0
    page.locator("button.birs-tour-go").click()
    page.wait_for_function(
        "() => document.querySelector('.birs-tour-order')?.textContent.includes('room 1 of 3')", timeout=TIMEOUT_MS
    )
    page.wait_for_function(
        "() => document.querySelectorAll('.birs-tour-order li').length === 3", timeout=TIMEOUT_MS
    )
    order = [str(t) for t in page.locator(".birs-tour-order li").all_inner_texts()]
    assert order == shown  # the round driven is the round shown
    assert [marks.nth(i).get_attribute("title") for i in range(3)] == order  # numbered on the map
    shot(page, tmp_path, "round-ordered")
    line = f"scan round of 3 rooms ({', '.join(order)}): done"
    page.wait_for_function(
        "line => [...document.querySelectorAll('.birs-mission-list li')].some(li => li.textContent.includes(line))",
        arg=line,
        timeout=400_000,
    )
    arrived = [e["room"] for e in watcher.events.messages if e["kind"] == "arrived"]
    assert arrived[-3:] == order  # driven in that order
    today = dt.date.today().isoformat()
    saved = json.loads((robot.folder / "site.json").read_text(encoding="utf-8"))["spaces"]
    assert {e["name"] for e in saved.values() if e["last_scan_date"] == today} >= set(rooms)
    # the record drawn on the map: its planned rooms, centre to centre
    draw = page.locator(".birs-mission-draw select")
    draw.select_option(index=draw.locator("option").count() - 1)  # the newest record
    page.wait_for_function(
        "sel => (document.querySelector(sel)?.getAttribute('d') ?? '').length > 10",
        arg=MISSION_LINE,
        timeout=TIMEOUT_MS,
    )
    shot(page, tmp_path, "round-recorded")


def drive_round_in_page(page: Any, watcher: Robot, rooms: list[str]) -> tuple[list[str], str]:
    """Pick ``rooms`` for a round and press Go; once the robot says the round ended and the page
    shows it, the order the page lists and the page's status line."""
    e0 = len(watcher.events)
    page.locator(".birs-tour-rooms select").select_option(label=rooms)
    page.locator("button.birs-tour-go").click()
    ack = watcher.events.wait_for(lambda e: e["kind"] == "ack" and e["command"] == "tour", 30.0, e0)
    end = watcher.events.wait_for(
        lambda e: e["id"] == ack["id"] and e["message"].startswith("round "), 300.0, e0
    )
    page.wait_for_function(
        "text => document.querySelector('.birs-status')?.textContent.includes(text)",
        arg=capitalised(end["message"]),  # the page says it as a sentence
        timeout=TIMEOUT_MS,
    )
    listed = [str(t) for t in page.locator(".birs-tour-order li").all_inner_texts()]
    return listed, str(page.locator(".birs-status").inner_text())


def test_a_round_from_a_doorway_scans_every_room_it_names_even_the_one_beside_the_robot(
    page: Any, watcher: Robot, tmp_path: Path
) -> None:
    """Issue 26 in the page: stopped in BUREAU 101's doorway, a round of BUREAU 101 and LABORATOIRE 102
    scans both, whichever side the robot is taken to stand on."""
    e0 = len(watcher.events)
    put(watcher.session, RID, "goal", {"v": 1, "id": "to101", "to": "BUREAU 101"})
    watcher.events.wait_for(lambda e: e["id"] == "to101" and e["kind"] == "arrived", 180.0, e0)
    sides = ("CORRIDOR CENTRAL", "BUREAU 101")
    rests = stop_in_doorway(watcher.session, RID, watcher.poses, watcher.events, "D-101", sides, "rd")
    assert rests[-1]["room"] is None, [r["room"] for r in rests]
    wait_state(page, "stopped")
    rooms = ["BUREAU 101", "LABORATOIRE 102"]
    listed, status = drive_round_in_page(page, watcher, rooms)
    assert sorted(name.removesuffix(" (here)") for name in listed) == sorted(rooms)
    assert "Round done: 2 rooms scanned in " in status, status
    assert all(room in status for room in rooms), status
    shot(page, tmp_path, "round-from-a-doorway")


def test_a_round_from_inside_one_of_its_rooms_lists_that_room_first_as_here(
    page: Any, watcher: Robot, tmp_path: Path
) -> None:
    here = watcher.poses.messages[-1]["room"]  # where the round from the doorway ended
    other = "SALLE 103"
    listed, status = drive_round_in_page(page, watcher, [other, here])
    assert listed == [f"{here} (here)", other]
    assert "Round done: 2 rooms scanned in " in status and f"({here}, {other})" in status, status
    shot(page, tmp_path, "round-from-inside")
