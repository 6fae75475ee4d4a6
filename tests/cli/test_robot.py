"""``birs robot --insecure`` says in one warning line how the robot can be reached without authentication.

The model named does not exist, so each command stops at reading it, after the Zenoh
configuration was checked and before any session opens: nothing listens.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.fuzzing import run_cli

WARNING = "birs: warning: --insecure: the robot "


def _robot(tmp_path: Path, *extra: str) -> list[str]:
    """The stderr lines of ``birs robot`` on a model that does not exist, after its exit code 2."""
    missing = tmp_path / "nowhere.ifc"
    outcome = run_cli(["robot", str(missing), "--site", str(tmp_path / "s.json"), *extra])
    lines = outcome.stderr.splitlines()
    assert outcome.code == 2 and lines[-1] == f"birs: error: {missing}: no such file", outcome.stderr
    return lines[:-1]


@pytest.mark.parametrize("endpoint", ["tcp/0.0.0.0:7447", "tcp/[::]:7447", "udp/192.0.2.7:7447"])
def test_insecure_beyond_loopback_warns_in_one_line_that_anyone_can_command_the_robot(
    tmp_path: Path, endpoint: str
) -> None:
    assert _robot(tmp_path, "--listen", endpoint, "--insecure") == [
        f"{WARNING}listens on {endpoint} without authentication: anyone on that network can command "
        "the robot (docs/security.md)"
    ]


def test_insecure_on_loopback_only_exposes_nothing_and_warns_of_nothing(tmp_path: Path) -> None:
    assert _robot(tmp_path, "--insecure") == []
    assert _robot(tmp_path, "--insecure", "--listen", "tcp/127.0.0.1:7447") == []


def test_insecure_with_scouting_turned_on_by_a_file_says_so_in_the_same_line(tmp_path: Path) -> None:
    file = tmp_path / "scouting.json5"
    file.write_text("{ scouting: { multicast: { enabled: true }, gossip: { enabled: true } } }", encoding="utf-8")
    [line] = _robot(tmp_path, "--insecure", "--zenoh-config", str(file), "--listen", "tcp/0.0.0.0:7447")
    assert line.startswith(f"{WARNING}listens on tcp/0.0.0.0:7447 without authentication")
    assert "; multicast and gossip scouting on: it announces itself to the network" in line
