"""Every number the command line checks is refused in one argparse line (exit code 2), the value quoted."""

from __future__ import annotations

import pytest

from birs_core import cli
from tests.fuzzing import run_cli

ROUTE = ["--from", "CORRIDOR OUEST", "--to", "BUREAU 101"]


@pytest.mark.parametrize(
    ("argv", "error"),
    [
        (["plan", *ROUTE, "--alternatives", "0"], "argument --alternatives: '0' is not a whole number >= 1"),
        (["missions", "--last", "x"], "argument --last: 'x' is not a whole number >= 1"),
        (["simulate", *ROUTE, "--speed", "0"], "argument --speed: '0' is neither 'max' nor a factor > 0"),
        (["simulate", *ROUTE, "--speed", "nan"], "argument --speed: 'nan' is neither 'max' nor a factor > 0"),
        (["simulate", *ROUTE, "--lift-delay", "-1"], "argument --lift-delay: '-1' is not a number of seconds >= 0"),
        (["simulate", *ROUTE, "--random-obstacles", "1.5"], "argument --random-obstacles: '1.5' is not a whole number >= 0"),
        (["robot", "--speed", "inf"], "argument --speed: 'inf' is not a speed factor > 0"),
        (["robot", "--lift-delay", "inf"], "argument --lift-delay: 'inf' is not a number of seconds >= 0"),
        (["robot", "--laser-mount", "0", "nan", "0"], "argument --laser-mount: 'nan' is not a finite number"),
        (["dashboard", "--port", "65536"], "argument --port: '65536' is not a TCP port (1-65535)"),
        (["secure", "init", "site", "--port", "0"], "argument --port: '0' is not a TCP port (1-65535)"),
    ],
)
def test_a_bad_number_is_refused_in_one_line_with_exit_code_2(
    capsys: pytest.CaptureFixture[str], argv: list[str], error: str
) -> None:
    with pytest.raises(SystemExit) as exited:
        cli.main(argv)
    assert exited.value.code == 2
    assert capsys.readouterr().err.splitlines()[-1].endswith(f"error: {error}")


@pytest.mark.parametrize(
    ("argv", "seen"),
    [
        (["simulate", *ROUTE], {"seed": 0, "speed": None, "lift_delay": 5.0}),
        (["simulate", *ROUTE, "--speed", "max", "--lift-delay", "0"], {"speed": None, "lift_delay": 0.0}),
        (["robot"], {"seed": 0, "speed": 1.0, "lift_delay": None}),
        (["robot", "--speed", "4", "--seed", "7", "--lift-delay", "2.5"], {"seed": 7, "speed": 4.0, "lift_delay": 2.5}),
    ],
)
def test_the_simulation_options_default_per_command(argv: list[str], seen: dict[str, object]) -> None:
    args = cli.build_parser(argv[0]).parse_args(argv)
    assert {key: getattr(args, key) for key in seen} == seen


@pytest.mark.parametrize(
    ("argv", "error"),
    [
        (["plan", "--bogus"], "birs: error: the following arguments are required: --from, --to"),
        (["plan", *ROUTE, "--bogus"], "birs: error: unrecognized arguments: --bogus"),
        (["robot", "--speed", "abc"], "birs: error: argument --speed: 'abc' is not a speed factor > 0"),
        (["robot", "--drive", "car"], "birs: error: argument --drive: invalid choice: 'car' (choose from 'sim', 'ros2', 'nav2')"),
        (
            ["robot", "--drive", "nav2", "--nav2-action", "spin"],
            "birs: error: argument --nav2-action: invalid choice: 'spin' (choose from 'navigate_through_poses', "
            "'follow_waypoints')",
        ),
        (["site", "set"], "birs: error: the following arguments are required: ROOM"),
        (["bogus"], "birs: error: argument COMMAND: invalid choice: 'bogus' (choose from 'extract', "),
        ([], "birs: error: the following arguments are required: COMMAND"),
    ],
)
def test_every_argparse_error_is_one_line_without_the_usage_block(argv: list[str], error: str) -> None:
    outcome = run_cli(argv)
    outcome.assert_clean()  # exit code 2, one line "birs: error: ..."
    assert outcome.stderr.startswith(error)
    assert outcome.stdout == ""


@pytest.mark.parametrize("argv", [["--help"], ["robot", "--help"], ["site", "set", "--help"]])
def test_help_still_prints_the_whole_usage(argv: list[str]) -> None:
    outcome = run_cli(argv)
    assert outcome.code == 0 and outcome.stderr == ""
    assert outcome.stdout.startswith("usage: birs") and len(outcome.stdout.splitlines()) > 5
