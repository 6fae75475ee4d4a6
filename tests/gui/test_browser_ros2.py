"""Move Robot in a real browser with the ROS 2 drive: the dashboard works the same whichever drive.

The module's robot is ``birs robot --drive ros2`` driving ``birs ros2-sim`` over real DDS on a
random ROS domain (loopback only); Voila, Chromium and the page are the fixtures of
``tests/gui/conftest.py``, with this module's ``robot`` in place of the simulated one. Processes
are started and stopped by pid.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from geometry_msgs.msg import PoseStamped
from rclpy.qos import qos_profile_sensor_data

from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from tests.gui.page import arrow, move_robot, shot, wait_state
from tests.gui.processes import free_port, stop, wait_for_port
from tests.robot.harness import Inbox, client_session
from tests.robot.ros2_harness import Peer, in_domain, random_domain, ros_env

pytestmark = [pytest.mark.slow, pytest.mark.timeout(420)]

START = "CORRIDOR CENTRAL"


class Ros2Robot:
    """``birs ros2-sim`` and ``birs robot --drive ros2`` on one ROS domain; ``endpoint`` is the robot's Zenoh."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.domain = random_domain()
        self.port = free_port()
        self.endpoint = f"tcp/127.0.0.1:{self.port}"
        self.processes: list[subprocess.Popen[bytes]] = []

    def _spawn(self, args: list[str], log: str) -> subprocess.Popen[bytes]:
        with (self.folder / log).open("wb") as out:
            process = subprocess.Popen([sys.executable, "-m", "birs_core", *args], stdout=out, stderr=subprocess.STDOUT,
                                       stdin=subprocess.DEVNULL, env=ros_env(self.domain), start_new_session=True)  # fmt: skip
        self.processes.append(process)
        return process

    def start(self) -> None:
        with in_domain(self.domain):
            watcher = Peer("birs_test_browser_watch")
        try:
            truth = watcher.listen(PoseStamped, "/birs/truth", qos_profile_sensor_data)
            self._spawn(["ros2-sim", "--start", START], "sim.log")
            truth.wait_for(lambda m: True, 90.0)
        finally:
            watcher.close()
        robot = self._spawn(["robot", "--drive", "ros2", "--start", START, "--listen", self.endpoint,
                             "--site", str(self.folder / "site.json")], "robot.log")  # fmt: skip
        wait_for_port(self.port, 90.0, robot)
        with client_session(self.port) as session:  # until the robot hears its drive: its clock runs
            Inbox(session, keys.status("jackal"), msg.Status).wait_for(lambda s: s["t"] > 0.0, 90.0)

    def stop(self) -> None:
        for process in reversed(self.processes):
            stop(process)


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Ros2Robot]:
    """Replaces the conftest's simulated robot for this module's dashboard."""
    pair = Ros2Robot(tmp_path_factory.mktemp("ros2-robot"))
    try:
        pair.start()
        yield pair
    finally:
        pair.stop()


def test_move_robot_works_with_the_ros2_drive(page: Any, tmp_path: Path) -> None:
    start = move_robot(page, "CORRIDOR EST")
    shot(page, tmp_path, "moving-ros2")
    wait_state(page, "arrived", 240_000)
    assert "in CORRIDOR EST" in page.locator(".birs-status").inner_text()
    assert arrow(page) != start
    shot(page, tmp_path, "arrived-ros2")
