"""A robot on a site network made by ``birs secure init``, its files taken as they are.

The robot listens with TLS on every interface of a network namespace of its own (loopback only,
so no packet leaves the machine); clients join the namespace and try what a supervisor, a
viewer, a revoked supervisor, a stranger and a plain-TCP client can do.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from birs_core.cli import main as birs
from tests.conftest import sample_path
from tests.robot.netns import NetworkNamespace, unavailable

pytestmark = pytest.mark.skipif(bool(reason := unavailable()), reason=reason or "")

RID = "jackal"
PROBE = Path(__file__).with_name("zenoh_probe.py")
START_TIMEOUT = 120.0  # a cold robot reads the model and compiles its kernels under load [s]
WAIT_S = 20.0  # how long a client waits for the robot, or for an answer that should come [s]
REFUSED_WAIT_S = 6.0  # how long a refused client keeps trying: any answer would come in 1 s [s]


@dataclass
class Site:
    netns: NetworkNamespace
    folder: Path  # what birs secure init wrote
    site_file: Path  # the robot's site status
    lost: Path  # the config of a supervisor revoked before the robot started (a lost laptop)

    def probe(self, config: Path, *commands: tuple[str, dict[str, Any]], wait_s: float = WAIT_S) -> Any:
        args = [str(PROBE), str(config), RID, str(wait_s)]
        for name, payload in commands:
            args += [name, json.dumps(payload)]
        done = self.netns.python(*args)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout)

    def site_bytes(self) -> bytes | None:
        return self.site_file.read_bytes() if self.site_file.exists() else None


def _wait_serving(process: Any, log: Path) -> None:
    deadline = time.monotonic() + START_TIMEOUT
    while time.monotonic() < deadline:
        text = log.read_text(errors="replace") if log.exists() else ""
        if "serving birs/" in text:
            return
        if process.poll() is not None:
            pytest.fail(f"the robot exited with {process.returncode}: {text}")
        time.sleep(0.2)
    pytest.fail(f"the robot did not serve within {START_TIMEOUT} s: {log.read_text(errors='replace')}")


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Site]:
    root = tmp_path_factory.mktemp("secure")
    folder = root / "site-net"
    assert birs(["secure", "init", str(folder), "--host", "localhost"]) == 0
    assert birs(["secure", "add", str(folder), "lost", "--role", "supervisor"]) == 0
    lost = root / "lost.json5"
    shutil.copy(folder / "lost.json5", lost)  # what the lost laptop still holds
    assert birs(["secure", "revoke", str(folder), "lost"]) == 0
    site_file = root / "site.json"
    with NetworkNamespace() as netns:
        log = root / "robot.log"
        robot = netns.start(
            [sys.executable, "-m", "birs_core", "robot", str(sample_path()), "--robot-id", RID,
             "--site", str(site_file), "--speed", "4", "--zenoh-config", str(folder / "robot.json5")],
            log,
        )  # fmt: skip
        _wait_serving(robot, log)
        yield Site(netns, folder, site_file, lost)


def _site_command(command_id: str, room: str) -> tuple[str, dict[str, Any]]:
    return "site", {"v": 1, "id": command_id, "room": room, "hazard": True, "hazard_description": command_id}


def test_the_robot_listens_with_tls_beyond_loopback_and_nothing_else(site: Site) -> None:
    assert site.netns.listeners("tcp") == ["0.0.0.0:7447"]
    assert not any(a.endswith(":7446") for a in site.netns.listeners("udp"))  # no multicast scouting


def test_a_supervisor_reaches_the_robot_over_tls_and_commands_it(site: Site) -> None:
    before = site.site_bytes()
    got = site.probe(site.folder / "supervisor.json5", _site_command("sup-site", "BUREAU 101"),
                     ("stop", {"v": 1, "id": "sup-stop"}))  # fmt: skip
    assert got["alive"] and got["building"]
    assert got["answers"] == {"sup-site": "ack", "sup-stop": "ack"}
    after = site.site_bytes()
    assert after is not None and after != before and b"sup-site" in after


def test_a_viewer_watches_and_queries_but_its_commands_have_no_effect(site: Site) -> None:
    before = site.site_bytes()
    got = site.probe(site.folder / "viewer.json5", _site_command("viewer-site", "BUREAU 104"),
                     ("stop", {"v": 1, "id": "viewer-stop"}), wait_s=REFUSED_WAIT_S)  # fmt: skip
    assert got["alive"] and got["building"]  # it subscribes (the token) and queries
    assert got["answers"] == {}
    assert site.site_bytes() == before
    # the same command from the supervisor takes effect: the viewer's was refused, not lost
    assert site.probe(site.folder / "supervisor.json5", _site_command("sup-102", "BUREAU 104"))[
        "answers"
    ] == {"sup-102": "ack"}
    assert b"sup-102" in (site.site_bytes() or b"")


def test_a_revoked_supervisor_with_a_valid_certificate_can_do_nothing(site: Site) -> None:
    before = site.site_bytes()
    got = site.probe(site.lost, _site_command("lost-site", "SALLE 103"), wait_s=REFUSED_WAIT_S)
    assert not got["alive"] and not got["building"] and got["answers"] == {}
    assert site.site_bytes() == before


_DASHBOARD = """
import json, sys, time
from pathlib import Path
from birs_gui.client import RobotClient
from birs_gui.config import DashboardConfig
from birs_gui.state import DashboardState
state = DashboardState()
with RobotClient.open(state, DashboardConfig(zenoh_config=Path(sys.argv[1]))):
    deadline = time.monotonic() + float(sys.argv[2])
    while not (state.online and state.building and state.weights) and time.monotonic() < deadline:
        time.sleep(0.1)
    print(json.dumps({"online": state.online, "robot": state.robot_id, "building": bool(state.building)}))
"""


def test_the_dashboard_follows_the_robot_with_the_supervisors_file_as_it_is(site: Site) -> None:
    done = site.netns.python("-c", _DASHBOARD, str(site.folder / "supervisor.json5"), str(WAIT_S))
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == {"online": True, "robot": RID, "building": True}


def _write(path: Path, config: dict[str, Any]) -> Path:
    path.write_text(json.dumps(config), encoding="utf-8")
    return path


def test_a_plain_tcp_client_is_refused(site: Site, tmp_path: Path) -> None:
    plain = _write(tmp_path / "plain.json5", {"connect": {"endpoints": ["tcp/127.0.0.1:7447"]}})
    got = site.probe(plain, _site_command("plain-site", "BUREAU 101"), wait_s=REFUSED_WAIT_S)
    assert got == {"alive": False, "peers": 0, "building": False, "answers": {}}


def test_a_tls_client_without_a_certificate_is_refused(site: Site, tmp_path: Path) -> None:
    ca = (site.folder / "certs" / "ca.crt").resolve()
    tls = {"root_ca_certificate": str(ca)}
    anonymous = _write(tmp_path / "anonymous.json5", {"connect": {"endpoints": ["tls/localhost:7447"]},
                                                      "transport": {"link": {"tls": tls}}})  # fmt: skip
    got = site.probe(anonymous, _site_command("anon-site", "BUREAU 101"), wait_s=REFUSED_WAIT_S)
    assert got == {"alive": False, "peers": 0, "building": False, "answers": {}}


def test_a_supervisor_of_another_site_is_refused(site: Site, tmp_path: Path) -> None:
    assert birs(["secure", "init", str(tmp_path / "other-site")]) == 0
    got = site.probe(tmp_path / "other-site" / "supervisor.json5", _site_command("other", "BUREAU 101"),
                     wait_s=REFUSED_WAIT_S)  # fmt: skip
    assert got == {"alive": False, "peers": 0, "building": False, "answers": {}}
