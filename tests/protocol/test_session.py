"""The Zenoh session configuration shared by the robot, the CLI and the dashboard.

These build configurations only (no session opens, no socket binds); what a robot really
listens on and scouts is checked in a network namespace (tests/robot/test_secure_exposure.py).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import zenoh

from birs_core.cli import main as birs
from birs_core.protocol.session import SessionConfigError, session_config
from birs_core.protocol.site_network import init_site
from birs_gui.config import DashboardConfig, session_zenoh_config

LOOPBACK = ["tcp/127.0.0.1:7447"]


def _get(conf: zenoh.Config, key: str) -> object:
    return json.loads(conf.get_json(key))


def _file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "zenoh.json5"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_file_that_sets_only_access_control_keeps_every_safe_default(tmp_path: Path) -> None:
    acl = _file(tmp_path, '{ access_control: { enabled: true, default_permission: "deny" } }')
    conf = session_config(acl, default_listen=LOOPBACK)
    assert _get(conf, "mode") == "peer"
    assert _get(conf, "scouting/multicast/enabled") is False
    assert _get(conf, "scouting/gossip/enabled") is False
    assert _get(conf, "listen/endpoints") == LOOPBACK
    assert _get(conf, "connect/endpoints") == []
    assert _get(conf, "access_control/enabled") is True  # what the file sets holds


def test_what_a_file_sets_explicitly_holds(tmp_path: Path) -> None:
    file = _file(
        tmp_path,
        '{ mode: "client", connect: { endpoints: ["tcp/127.0.0.1:7448"] }, scouting: { gossip: { enabled: true } } }',
    )
    # insecure: gossip scouting is refused otherwise (test_gossip_scouting_...)
    conf = session_config(file, default_listen=LOOPBACK, default_connect=["tcp/127.0.0.1:1"], insecure=True)
    assert _get(conf, "mode") == "client"
    assert _get(conf, "connect/endpoints") == ["tcp/127.0.0.1:7448"]
    assert _get(conf, "listen/endpoints") == []  # a client listens nowhere
    assert _get(conf, "scouting/gossip/enabled") is True


def test_per_mode_endpoints_of_a_file_are_resolved_for_its_mode(tmp_path: Path) -> None:
    file = _file(
        tmp_path, '{ listen: { endpoints: { peer: ["tcp/127.0.0.1:7460"], router: ["tcp/[::]:7447"] } } }'
    )
    assert _get(session_config(file, default_listen=LOOPBACK), "listen/endpoints") == ["tcp/127.0.0.1:7460"]


def test_listen_and_connect_given_replace_the_files_endpoints(tmp_path: Path) -> None:
    file = _file(
        tmp_path,
        '{ listen: { endpoints: ["tcp/127.0.0.1:7461"] }, connect: { endpoints: ["tcp/127.0.0.1:7462"] } }',
    )
    conf = session_config(file, listen=["tcp/127.0.0.1:7463"], connect=["tcp/127.0.0.1:7464"])
    assert _get(conf, "listen/endpoints") == ["tcp/127.0.0.1:7463"]
    assert _get(conf, "connect/endpoints") == ["tcp/127.0.0.1:7464"]


@pytest.mark.parametrize(
    "endpoint",
    ["tcp/0.0.0.0:7447", "tcp/[::]:7447", "udp/192.168.1.20:7447", "tcp/robot.site:7447", "tls/0.0.0.0:7447"],
)
def test_an_unauthenticated_listener_beyond_loopback_is_refused_unless_insecure(endpoint: str) -> None:
    with pytest.raises(SessionConfigError, match=r"birs secure init.*--insecure") as refused:
        session_config(listen=[endpoint])
    assert endpoint in str(refused.value) and "\n" not in str(refused.value)
    assert _get(session_config(listen=[endpoint], insecure=True), "listen/endpoints") == [endpoint]


def test_the_refusal_names_no_flag_where_the_caller_has_none() -> None:
    with pytest.raises(SessionConfigError) as refused:
        session_config(listen=["tcp/0.0.0.0:7447"], insecure_flag=None)
    assert "--insecure" not in str(refused.value) and "birs secure init" in str(refused.value)


def test_tls_without_mutual_authentication_is_refused_beyond_loopback(tmp_path: Path) -> None:
    site = init_site(tmp_path / "site")
    robot = json.loads("".join(line for line in site.config_path("birs-robot").read_text().splitlines(True)
                               if not line.startswith("//")))  # fmt: skip
    robot["transport"]["link"]["tls"]["enable_mtls"] = False
    one_way = _file(tmp_path, json.dumps(robot))
    with pytest.raises(SessionConfigError, match=r"tls/0\.0\.0\.0:7447 without authentication"):
        session_config(one_way)


def test_birs_secure_inits_robot_config_is_accepted_as_it_is(tmp_path: Path) -> None:
    site = init_site(tmp_path / "site", ["robot.site"])
    conf = session_config(site.config_path("birs-robot"), default_listen=LOOPBACK)
    assert _get(conf, "listen/endpoints") == ["tls/0.0.0.0:7447"]
    assert _get(conf, "transport/link/tls/enable_mtls") is True
    person = session_config(site.config_path("supervisor"), default_connect=LOOPBACK)
    assert _get(person, "connect/endpoints") == ["tls/robot.site:7447"]
    assert _get(person, "listen/endpoints") == []


def test_multicast_scouting_turned_on_by_a_file_is_refused_unless_insecure(tmp_path: Path) -> None:
    file = _file(tmp_path, "{ scouting: { multicast: { enabled: true } } }")
    with pytest.raises(SessionConfigError, match="multicast scouting"):
        session_config(file)
    assert _get(session_config(file, insecure=True), "scouting/multicast/enabled") is True


def test_gossip_scouting_turned_on_by_a_file_is_refused_in_one_line_unless_insecure(tmp_path: Path) -> None:
    file = _file(tmp_path, "{ scouting: { gossip: { enabled: true } } }")
    with pytest.raises(SessionConfigError, match="refusing gossip scouting") as refused:
        session_config(file)
    assert "set scouting/gossip/enabled to false" in str(refused.value) and "--insecure" in str(refused.value)
    assert "\n" not in str(refused.value)
    assert _get(session_config(file, insecure=True), "scouting/gossip/enabled") is True


@pytest.mark.parametrize("command", ["robot", "dashboard"])
def test_the_cli_refuses_a_zenoh_file_turning_gossip_scouting_on_in_one_line(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    gossip = _file(tmp_path, "{ scouting: { gossip: { enabled: true } } }")
    assert birs([command, "--zenoh-config", str(gossip)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("birs: error: refusing gossip scouting") and err.count("\n") == 1


@pytest.mark.parametrize(
    "text", ["{ mode: ", '{ mode: "ruler" }', '{ listen: { endpoints: "tcp" } }', "{ no_such_setting: 1 }"]
)
def test_a_broken_file_is_one_line_naming_it(tmp_path: Path, text: str) -> None:
    file = _file(tmp_path, text)
    with pytest.raises(SessionConfigError, match="Zenoh configuration refused") as refused:
        session_config(file)
    assert str(file) in str(refused.value) and "\n" not in str(refused.value)


def test_a_missing_file_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(SessionConfigError, match="no such Zenoh configuration file"):
        session_config(tmp_path / "nope.json5")


def test_the_dashboard_connects_to_its_robot_without_listening_or_scouting(tmp_path: Path) -> None:
    conf = session_zenoh_config(DashboardConfig(connect="tcp/127.0.0.1:7470", reconnect_period_s=0.25))
    assert _get(conf, "connect/endpoints") == ["tcp/127.0.0.1:7470"]
    assert _get(conf, "listen/endpoints") == []
    assert _get(conf, "scouting/multicast/enabled") is False
    assert _get(conf, "connect/retry") == {
        "period_init_ms": 250,
        "period_max_ms": 250,
        "period_increase_factor": 1.0,
    }
    acl = _file(tmp_path, "{ access_control: { enabled: false } }")  # partial: the defaults hold
    conf = session_zenoh_config(DashboardConfig(connect="tcp/127.0.0.1:7471", zenoh_config=acl))
    assert _get(conf, "connect/endpoints") == ["tcp/127.0.0.1:7471"]
    assert _get(conf, "scouting/multicast/enabled") is False


@pytest.mark.parametrize("command", ["robot", "dashboard", "demo"])
def test_the_cli_refuses_an_unsafe_zenoh_file_in_one_line_before_starting(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    exposed = _file(tmp_path, '{ listen: { endpoints: ["tcp/0.0.0.0:7447"] } }')
    assert birs([command, "--zenoh-config", str(exposed)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("birs: error: refusing to listen on tcp/0.0.0.0:7447") and err.count("\n") == 1
