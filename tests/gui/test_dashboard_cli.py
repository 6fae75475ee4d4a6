"""``birs demo`` and ``birs dashboard``: both processes up on 127.0.0.1, both gone after Ctrl-C."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from birs_core.cli import build_parser
from birs_core.cli.dashboard import dashboard_environment, voila_command
from birs_core.cli.demo import robot_command
from tests.gui.processes import free_port, stop, wait_for_port

pytestmark = [pytest.mark.slow, pytest.mark.timeout(180)]


def children(pid: int) -> list[int]:
    """Every descendant of ``pid`` (from /proc)."""
    found: list[int] = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
            if ppid == pid:
                found += [int(entry.name), *children(int(entry.name))]
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_both_commands_are_registered_with_their_options() -> None:
    parser = build_parser()
    args = parser.parse_args(["demo", "model.ifc", "--port", "9000", "--robot-id", "r2"])
    assert (str(args.model), args.port, args.robot_id) == ("model.ifc", 9000, "r2")
    args = parser.parse_args(["dashboard", "--port", "9001", "--zenoh-config", "z.json5"])
    assert (args.port, str(args.zenoh_config)) == (9001, "z.json5")
    with pytest.raises(SystemExit):
        parser.parse_args(["demo", "--robot-id", "bad/id"])
    with pytest.raises(SystemExit):
        parser.parse_args(["dashboard", "--port", "70000"])


def test_voila_is_bound_to_localhost_and_told_where_the_robot_is() -> None:
    argv = voila_command(Path("nb.ipynb"), 8999)
    assert "--Voila.ip=127.0.0.1" in argv and "--port=8999" in argv and "--no-browser" in argv
    env = dashboard_environment({"BIRS_ROBOT_ID": "old", "PATH": "/bin"}, connect="tcp/127.0.0.1:1",
                                zenoh_config=None, robot_id=None)  # fmt: skip
    assert env == {"PATH": "/bin", "BIRS_ZENOH_CONNECT": "tcp/127.0.0.1:1"}
    assert robot_command("b.ifc", "r", "tcp/127.0.0.1:2")[3:] == ["robot", "b.ifc", "--robot-id", "r", "--listen",
                                                                  "tcp/127.0.0.1:2"]  # fmt: skip


def test_a_missing_zenoh_config_is_one_line_and_exit_code_2(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "birs_core", "dashboard", "--zenoh-config", str(tmp_path / "none.json5")],
        capture_output=True, text=True, timeout=60, check=False,
    )  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.strip().endswith("none.json5: no such Zenoh configuration file")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_demo_serves_the_dashboard_and_stops_robot_and_voila_on_ctrl_c(tmp_path: Path, sig: int) -> None:
    port, zenoh_port = free_port(), free_port()
    log = tmp_path / "demo.log"
    argv = [
        sys.executable,
        "-m",
        "birs_core",
        "demo",
        "--port",
        str(port),
        "--endpoint",
        f"tcp/127.0.0.1:{zenoh_port}",
    ]
    with log.open("wb") as out:
        demo = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True, cwd=tmp_path)  # fmt: skip
    try:
        wait_for_port(port, 60.0, demo)
        assert f"BIRS dashboard: http://127.0.0.1:{port}/" in log.read_text()
        wait_for_port(zenoh_port, 60.0, demo)
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/voila/static/voila.js", timeout=30) as response:
            assert response.status == 200
        spawned = children(demo.pid)
        assert len(spawned) >= 2
        os.kill(demo.pid, sig)
        assert demo.wait(40) == 0
        deadline = time.monotonic() + 10
        while any(alive(p) for p in spawned) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not [p for p in spawned if alive(p)]
    finally:
        stop(demo)
