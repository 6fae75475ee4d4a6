"""Benchmark: the Voila dashboard in Chromium — page open to rendered map, and pose updates drawn.

Two figures, each against a baseline measured in the same run:

- **map rendered**: from ``page.goto`` to the occupancy grid's image overlay and the room names on
  the map, in a fresh browser context (cold cache) and after a reload (warm cache). Baseline: a
  bare Voila page holding only an empty ``ipyleaflet`` map in the same CRS, served the same way
  (pre-heated kernel): what Voila and Leaflet cost before BIRS draws anything. Goal: <= 3 s. The
  cold figure is the median of ``--cold-loads`` first pages, each on a fresh pre-heated kernel,
  the bare page's just before it: one load swings by a second with the machine (1.75-3.85 s
  for BIRS and 1.75-3.24 s for the bare page over seven single-load runs on one quiet machine).
- **pose updates on screen**: changes of the robot arrow's SVG path per second while the robot
  runs a mission (a ``MutationObserver`` counts them in the page). Baseline: the pose messages per
  second the robot publishes, received over the same window by a Zenoh subscriber in this
  process. Goal: >= 5 Hz on screen.

It also writes the README's screenshot of the dashboard mid-mission.

    python bench/dashboard.py [--window 6] [--destination "CORRIDOR EST"] [--cold-loads 5]
                              [--screenshot docs/dashboard-mid-mission.png | --no-screenshot]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import zenoh
from playwright.sync_api import Page, sync_playwright

from birs_core.cli.dashboard import voila_command, voila_environment
from birs_core.protocol import keys

REPO = Path(__file__).resolve().parents[1]
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]  # fmt: skip
ARROW = 'path[stroke="#000080"]'  # MapStyle.estimate
BARE_MAP = (
    "import ipyleaflet\nipyleaflet.Map(crs=ipyleaflet.projections.Simple, layers=(), center=(12, 20), zoom=3)"
)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def wait_for_port(port: int, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=0.5):
            return
        time.sleep(0.2)
    raise SystemExit(f"nothing listens on 127.0.0.1:{port}")


@contextlib.contextmanager
def process(argv: list[str], env: dict[str, str], port: int, log: Path) -> Iterator[subprocess.Popen[bytes]]:
    """A child in its own process group, up once ``port`` listens, stopped by pid with SIGTERM."""
    with log.open("wb") as out:
        child = subprocess.Popen(argv, env=env, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                 start_new_session=True)  # fmt: skip
    try:
        wait_for_port(port)
        yield child
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(child.pid, signal.SIGTERM)
        try:
            child.wait(15)
        except subprocess.TimeoutExpired:
            os.killpg(child.pid, signal.SIGKILL)
            child.wait()


def open_time(page: Page, url: str, selector: str) -> float:
    """Seconds from navigation to ``selector`` being visible [s]."""
    start = time.perf_counter()
    page.goto(url)
    page.wait_for_selector(selector, timeout=60_000)
    return time.perf_counter() - start


def wait_drawn(path: Path, timeout: float = 120.0) -> None:
    """Until the pre-heated page has the robot's map (``BIRS_PAGE_READY_FILE``)."""
    deadline = time.monotonic() + timeout
    while not path.exists():
        if time.monotonic() > deadline:
            raise SystemExit(f"the dashboard page did not draw the map in {timeout:g} s")
        time.sleep(0.1)


def count_pose_updates(page: Page, window: float) -> int:
    """Changes of the robot arrow's ``d`` attribute during ``window`` seconds."""
    page.evaluate(
        """arrow => { window.birsPoseChanges = 0;
            new MutationObserver(() => { window.birsPoseChanges += 1; })
              .observe(document.querySelector(arrow), {attributes: true, attributeFilter: ['d']}); }""",
        ARROW,
    )
    time.sleep(window)
    changes: int = page.evaluate("() => window.birsPoseChanges")
    return changes


def main(window: float, destination: str, screenshot: Path | None, cold_loads: int) -> None:
    folder = Path(tempfile.mkdtemp(prefix="birs-bench-dashboard-"))
    zenoh_port, voila_port, bare_port = free_port(), free_port(), free_port()
    endpoint = f"tcp/127.0.0.1:{zenoh_port}"
    bare = folder / "bare.ipynb"
    bare.write_text(json.dumps({
        "cells": [{"cell_type": "code", "execution_count": None, "id": "bare", "metadata": {}, "outputs": [],
                   "source": BARE_MAP}],
        "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}},
        "nbformat": 4, "nbformat_minor": 5}), encoding="utf-8")  # fmt: skip
    drawn_file = folder / "page-ready"  # the pre-heated page touches it once it holds the map (birs demo waits)
    env = voila_environment({**os.environ, "BIRS_ZENOH_CONNECT": endpoint, "BIRS_ROBOT_ID": "jackal",
                             "BIRS_PAGE_READY_FILE": str(drawn_file)})  # fmt: skip
    robot_argv = [sys.executable, "-m", "birs_core", "robot", "--listen", endpoint,
                  "--site", str(folder / "site.json")]  # fmt: skip
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("scouting/multicast/enabled", "false")
    published = [0]

    with (
        process(robot_argv, env, zenoh_port, folder / "robot.log"),
        process(voila_command(REPO / "notebooks" / "dashboard.ipynb", voila_port), env, voila_port,
                folder / "voila.log"),
        process(voila_command(bare, bare_port), env, bare_port, folder / "bare.log"),
        zenoh.open(conf) as session,
        sync_playwright() as p,
    ):  # fmt: skip
        session.declare_subscriber(keys.pose("jackal"), lambda _: published.__setitem__(0, published[0] + 1))
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=CHROMIUM_ARGS)
        colds: list[float] = []
        cold_bares: list[float] = []
        for i in range(cold_loads):  # each in a fresh context (no cache), on a fresh pre-heated kernel
            time.sleep(8.0)  # the bare pool refills its pre-heated kernel and runs its notebook
            wait_drawn(drawn_file)  # and BIRS's holds the map: when birs demo prints the URL
            drawn_file.unlink()  # the next pre-heated page touches it again
            bare_context = browser.new_context()
            cold_bares.append(
                open_time(bare_context.new_page(), f"http://127.0.0.1:{bare_port}/", ".leaflet-container")
            )
            context = browser.new_context(viewport={"width": 1500, "height": 1000})
            page = context.new_page()
            colds.append(
                open_time(page, f"http://127.0.0.1:{voila_port}/", ".birs-map img.leaflet-image-layer")
            )
            page.wait_for_selector(".birs-room-label", timeout=60_000)
            if i < cold_loads - 1:
                context.close()
            bare_context.close()
        cold, cold_bare = statistics.median(colds), statistics.median(cold_bares)
        time.sleep(6.0)  # the pool refills its pre-heated kernel
        bare_page = browser.new_context().new_page()
        open_time(bare_page, f"http://127.0.0.1:{bare_port}/", ".leaflet-container")
        time.sleep(6.0)
        start = time.perf_counter()
        bare_page.reload()
        bare_page.wait_for_selector(".leaflet-container", timeout=60_000)
        warm_bare = time.perf_counter() - start
        start = time.perf_counter()
        page.reload()
        page.wait_for_selector(".birs-map img.leaflet-image-layer", timeout=60_000)
        page.wait_for_selector(".birs-room-label", timeout=60_000)
        warm = time.perf_counter() - start

        page.wait_for_selector(".birs-connection-online", timeout=60_000)
        field = page.locator(".birs-destination input")
        field.fill(destination)
        field.press("Enter")
        time.sleep(0.5)
        page.locator("button.birs-move").click()
        page.wait_for_selector(".birs-state-moving", timeout=60_000)
        before = published[0]
        drawn = count_pose_updates(page, window)
        received = published[0] - before
        state = page.locator(".birs-status").inner_text()
        if screenshot is not None:
            page.screenshot(path=str(screenshot))
        page.locator("button.birs-stop").click()
        browser.close()

    rows = [
        (f"map rendered, cold, median of {cold_loads} [s]", cold, "bare ipyleaflet page, cold", cold_bare, "<= 3"),
        ("map rendered, warm cache [s]", warm, "bare ipyleaflet page, warm", warm_bare, "<= 3"),
        ("pose updates drawn [Hz]", drawn / window, "poses published [Hz]", received / window, ">= 5"),
    ]
    print(f"{'measure':32} {'BIRS':>8}   {'baseline':30} {'value':>8} {'ratio':>6}  goal")
    for name, value, base_name, base, goal in rows:
        print(f"{name:32} {value:8.2f}   {base_name:30} {base:8.2f} {value / base:6.2f}  {goal}")
    print(
        f"cold loads [s]: BIRS {' '.join(f'{c:.2f}' for c in colds)}; bare {' '.join(f'{c:.2f}' for c in cold_bares)}"
    )
    print(f"status at the end of the window: {state}")
    if screenshot is not None:
        print(f"screenshot: {screenshot}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--window", type=float, default=6.0, help="pose counting window [s]")
    parser.add_argument("--destination", default="CORRIDOR EST")
    parser.add_argument("--screenshot", type=Path, default=REPO / "docs" / "dashboard-mid-mission.png")
    parser.add_argument("--no-screenshot", action="store_true")
    parser.add_argument("--cold-loads", type=int, default=5, help="first pages timed, each on a fresh kernel")
    args = parser.parse_args()
    main(
        args.window,
        args.destination,
        None if args.no_screenshot else args.screenshot,
        max(args.cold_loads, 1),
    )
