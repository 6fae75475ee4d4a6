"""The robot's configuration: validated defaults and the Zenoh configuration built from them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from birs_core.cli import build_parser
from birs_core.cli import main as birs
from birs_core.cli.robot import config_from_args
from birs_core.protocol.errors import InvalidKeyError
from birs_core.protocol.session import SessionConfigError
from birs_core.robot.config import DEFAULT_LISTEN, RobotConfig
from birs_core.robot.errors import RobotConfigError
from birs_core.robot.node import zenoh_config


def _json(config: RobotConfig) -> dict[str, object]:
    conf = zenoh_config(config)
    return {
        key: json.loads(conf.get_json(key)) for key in ("mode", "listen/endpoints", "connect/endpoints")
    } | {
        "multicast": json.loads(conf.get_json("scouting/multicast/enabled")),
        "gossip": json.loads(conf.get_json("scouting/gossip/enabled")),
    }


def test_default_zenoh_config_is_a_loopback_peer_without_scouting() -> None:
    assert _json(RobotConfig()) == {
        "mode": "peer",
        "listen/endpoints": list(DEFAULT_LISTEN),
        "connect/endpoints": [],
        "multicast": False,
        "gossip": False,
    }


def test_listen_and_connect_replace_the_defaults() -> None:
    got = _json(RobotConfig(listen=("tcp/127.0.0.1:17999",), connect=("tcp/10.0.0.2:7447",)))
    assert got["listen/endpoints"] == ["tcp/127.0.0.1:17999"]
    assert got["connect/endpoints"] == ["tcp/10.0.0.2:7447"]


def test_a_zenoh_config_file_sets_what_it_names_and_flags_override_its_endpoints(tmp_path: Path) -> None:
    file = tmp_path / "zenoh.json5"
    file.write_text(
        '{ mode: "client", connect: { endpoints: ["tcp/127.0.0.1:7448"] }, // a router\n'
        " scouting: { multicast: { enabled: false } } }\n",
        encoding="utf-8",
    )
    got = _json(RobotConfig(zenoh_config=file))
    assert got["mode"] == "client"
    assert got["connect/endpoints"] == ["tcp/127.0.0.1:7448"]
    assert got["listen/endpoints"] == []  # a client listens nowhere
    assert got["gossip"] is False  # unset in the file: BIRS's default, not Zenoh's
    assert _json(RobotConfig(zenoh_config=file, connect=("tcp/127.0.0.1:7449",)))["connect/endpoints"] == [
        "tcp/127.0.0.1:7449"
    ]


def test_a_file_that_sets_only_access_control_keeps_the_loopback_peer_without_scouting(
    tmp_path: Path,
) -> None:
    file = tmp_path / "acl.json5"
    file.write_text('{ access_control: { enabled: true, default_permission: "deny" } }', encoding="utf-8")
    assert _json(RobotConfig(zenoh_config=file)) == _json(RobotConfig())


def test_a_broken_zenoh_config_file_is_a_config_error(tmp_path: Path) -> None:
    file = tmp_path / "zenoh.json5"
    file.write_text("{ mode: ", encoding="utf-8")
    with pytest.raises(SessionConfigError, match="Zenoh configuration refused"):
        zenoh_config(RobotConfig(zenoh_config=file))


def test_listening_beyond_loopback_needs_authentication_or_insecure() -> None:
    with pytest.raises(SessionConfigError, match="without authentication"):
        zenoh_config(RobotConfig(listen=("tcp/0.0.0.0:7447",)))
    assert _json(RobotConfig(listen=("tcp/0.0.0.0:7447",), insecure=True))["listen/endpoints"] == [
        "tcp/0.0.0.0:7447"
    ]


def test_the_robot_command_refuses_a_plain_listener_beyond_loopback_before_loading_the_model(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert birs(["robot", "no-such-model.ifc", "--listen", "tcp/0.0.0.0:7447"]) == 2
    err = capsys.readouterr().err
    assert "refusing to listen on tcp/0.0.0.0:7447" in err and "--insecure" in err and err.count("\n") == 1


@pytest.mark.parametrize(
    "kwargs",
    [
        {"speed": 0.0},
        {"speed": float("inf")},
        {"pose_rate": -1.0},
        {"scan_points": 0},
        {"listen": ("localhost",)},
    ],
)
def test_invalid_settings_are_refused(kwargs: dict[str, object]) -> None:
    with pytest.raises(RobotConfigError):
        RobotConfig(**kwargs)  # type: ignore[arg-type]


def test_a_robot_id_that_is_not_a_key_chunk_is_refused() -> None:
    with pytest.raises(InvalidKeyError):
        RobotConfig(robot_id="a/b")


def test_command_line_builds_the_config() -> None:
    args = build_parser().parse_args(
        [
            "robot",
            "m.ifc",
            "--robot-id",
            "r2",
            "--listen",
            "tcp/127.0.0.1:1",
            "--listen",
            "tcp/127.0.0.1:2",
            "--speed",
            "3",
        ]
    )
    config = config_from_args(args)
    assert config.model == Path("m.ifc")
    assert config.robot_id == "r2"
    assert config.listen == ("tcp/127.0.0.1:1", "tcp/127.0.0.1:2")
    assert config.connect is None
    assert config.speed == 3.0
    assert config.insecure is False
    assert config_from_args(build_parser().parse_args(["robot", "--insecure"])).insecure is True


def test_command_line_refuses_a_bad_speed(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        build_parser().parse_args(["robot", "--speed", "0"])
    assert "speed factor" in capsys.readouterr().err
