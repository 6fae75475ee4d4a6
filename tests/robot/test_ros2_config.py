"""The ROS 2 options of ``birs robot`` and ``birs ros2-sim``: names are checked, bad values refused in one line."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from birs_core.cli import main
from birs_core.robot.config import RobotConfig, Ros2Config
from birs_core.robot.errors import RobotConfigError


def test_topics_go_under_the_namespace() -> None:
    cfg = Ros2Config(namespace="/robot1/")
    assert [cfg.topic(t) for t in (cfg.scan_topic, "odom", "/birs/path")] == [
        "/robot1/scan",
        "/robot1/odom",
        "/robot1/birs/path",
    ]
    assert Ros2Config().topic("scan") == "/scan"


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"scan_topic": "scan topic"}, "--scan-topic: 'scan topic' is not a ROS 2 name"),
        ({"odom_topic": "/2odom"}, "--odom-topic"),
        ({"namespace": "robot-1"}, "--ros-namespace"),
        ({"localisation": "gps"}, "--localisation: amcl or external"),
        ({"laser_mount": (0.0, math.nan, 0.0)}, "--laser-mount"),
        ({"silence_timeout": 0.0}, "silence_timeout"),
        ({"control_rate": math.inf}, "control_rate"),
        ({"cmd_vel_others": "ignore"}, "--cmd-vel-others: stop or warn"),
        ({"progress_timeout": -1.0}, "--progress-timeout"),
        ({"progress_timeout": math.nan}, "--progress-timeout"),
    ],
)
def test_a_bad_ros2_setting_is_refused_naming_it(kwargs: dict[str, object], fragment: str) -> None:
    with pytest.raises(RobotConfigError, match=fragment.replace("(", r"\(")):
        Ros2Config(**kwargs)  # type: ignore[arg-type]


def test_the_default_drive_is_the_simulated_jackal() -> None:
    assert RobotConfig().drive == "sim"


@pytest.mark.parametrize(
    "argv",
    [
        ["robot", "--drive", "ros2", "--scan-topic", "bad topic"],
        ["ros2-sim", "--odom-topic", "9odom"],
    ],
)
def test_a_bad_topic_on_the_command_line_is_one_line_and_exit_code_2(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("birs: error: ") and "is not a ROS 2 name" in err[0]


@pytest.mark.parametrize("argv", [["robot", "--laser-mount", "0", "x", "0"], ["robot", "--drive", "ros3"]])
def test_a_bad_drive_option_is_refused_by_the_parser(argv: list[str]) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "birs_core", *argv], check=False, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 2 and "Traceback" not in result.stderr


def test_a_lift_delay_with_the_ros2_drive_is_refused_in_one_line_since_people_carry_a_real_robot(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["robot", "--drive", "ros2", "--lift-delay", "2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--lift-delay" in err[0] and "cmd/lift_done" in err[0]
    assert RobotConfig(lift_delay=2.0).lift_delay == 2.0  # the simulated drive's own lift


def test_ros2_sim_refuses_a_negative_lift_delay_in_its_parser() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "birs_core", "ros2-sim", "--lift-delay", "-1"],
        check=False, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "--lift-delay: '-1' is not a number of seconds >= 0" in result.stderr


def test_ros_args_go_to_rclpy_and_a_bad_one_is_refused_in_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("rclpy", reason="the ros2 extra is not installed")
    assert main(["ros2-sim", "--ros-args", "-p", "no_value_here"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("birs: error: ROS 2: cannot start node 'birs_sim'")
    assert "Traceback" not in "\n".join(err)


def test_ros_args_take_the_rest_of_the_command_line() -> None:
    from birs_core.cli import build_parser
    from birs_core.cli.robot import ros2_config_from_args

    args = build_parser("robot").parse_args(
        ["robot", "--drive", "ros2", "--ros-args", "-p", "use_sim_time:=true", "-r", "/scan:=/front/scan"]
    )
    assert ros2_config_from_args(args).ros_args == ("-p", "use_sim_time:=true", "-r", "/scan:=/front/scan")
    assert args.drive == "ros2"
