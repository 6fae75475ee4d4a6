"""What a robot exposes to the network: scouting and listeners, each in a network namespace of its own.

In the namespace loopback is the only interface (multicast on, so that scouting would work if
it were on): a robot given a Zenoh file that sets only access control must still not scout and
must listen on loopback only; a plain listener beyond loopback is refused unless ``--insecure``.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.conftest import sample_path
from tests.robot.netns import NetworkNamespace, unavailable

pytestmark = pytest.mark.skipif(bool(reason := unavailable()), reason=reason or "")

START_TIMEOUT = 120.0  # a cold robot reads the model and compiles its kernels under load [s]

# A scout that also opens a session of its own with multicast scouting on: finding itself proves
# multicast works in the namespace, so not finding the robot means the robot does not answer.
_SCOUT = """
import json, sys, threading, time, zenoh
conf = zenoh.Config()
conf.insert_json5("scouting/multicast/enabled", "true")
conf.insert_json5("listen/endpoints", '["tcp/127.0.0.1:17000"]')
with zenoh.open(conf) as own:
    found, seen = set(), threading.Event()
    def hello(h):
        found.add(str(h.zid))
        if str(h.zid) == str(own.info.zid()):
            seen.set()
    scout = zenoh.scout(hello, what="peer|router")
    seen.wait(float(sys.argv[1]))
    time.sleep(2.0)  # hellos from anyone else answer the same scout message
    scout.stop()
    print(json.dumps({"self": str(own.info.zid()), "found": sorted(found)}))
"""


@pytest.fixture
def netns() -> Iterator[NetworkNamespace]:
    with NetworkNamespace() as ns:
        yield ns


def _robot(netns: NetworkNamespace, folder: Path, *args: str) -> Any:
    log = folder / "robot.log"
    process = netns.start(
        [
            sys.executable,
            "-m",
            "birs_core",
            "robot",
            str(sample_path()),
            "--site",
            str(folder / "site.json"),
            *args,
        ],
        log,
    )
    deadline = time.monotonic() + START_TIMEOUT
    while time.monotonic() < deadline:
        text = log.read_text(errors="replace") if log.exists() else ""
        if "serving birs/" in text:
            return process
        if process.poll() is not None:
            pytest.fail(f"the robot exited with {process.returncode}: {text}")
        time.sleep(0.2)
    pytest.fail(f"the robot did not serve within {START_TIMEOUT} s: {log.read_text(errors='replace')}")


def test_a_file_that_sets_only_access_control_keeps_scouting_off_and_loopback_only(
    netns: NetworkNamespace, tmp_path: Path
) -> None:
    acl_only = tmp_path / "acl.json5"
    acl_only.write_text(
        '{ access_control: { enabled: true, default_permission: "allow", rules: [], subjects: [], policies: [] } }',
        encoding="utf-8",
    )
    _robot(netns, tmp_path, "--zenoh-config", str(acl_only))
    assert netns.listeners("tcp") == ["127.0.0.1:7447"]
    assert not any(address.endswith(":7446") for address in netns.listeners("udp"))
    done = netns.python("-c", _SCOUT, "30")
    assert done.returncode == 0, done.stderr
    scouted = json.loads(done.stdout)
    assert scouted["found"] == [scouted["self"]]  # multicast works here, and only the scout answers it


def test_a_plain_listener_beyond_loopback_is_refused_with_how_to_secure_it(
    netns: NetworkNamespace, tmp_path: Path
) -> None:
    done = netns.python(
        "-m", "birs_core", "robot", str(sample_path()), "--site", str(tmp_path / "s.json"),
        "--listen", "tcp/0.0.0.0:7447",
    )  # fmt: skip
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert "tcp/0.0.0.0:7447" in lines[0] and "birs secure init" in lines[0] and "--insecure" in lines[0]
    assert netns.listeners("tcp") == []


def test_a_file_that_turns_multicast_scouting_on_is_refused(netns: NetworkNamespace, tmp_path: Path) -> None:
    scouting = tmp_path / "scouting.json5"
    scouting.write_text("{ scouting: { multicast: { enabled: true } } }", encoding="utf-8")
    done = netns.python("-m", "birs_core", "robot", "--zenoh-config", str(scouting))
    assert done.returncode == 2
    assert "multicast scouting" in done.stderr and len(done.stderr.strip().splitlines()) == 1
    assert netns.listeners("udp") == []


def test_insecure_lets_a_robot_listen_beyond_loopback_without_authentication(
    netns: NetworkNamespace, tmp_path: Path
) -> None:
    _robot(netns, tmp_path, "--listen", "tcp/0.0.0.0:7447", "--insecure")
    assert netns.listeners("tcp") == ["0.0.0.0:7447"]
