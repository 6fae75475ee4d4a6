"""``birs demo``: the whole main job on one building, a robot process and the dashboard beside it.

It starts ``birs robot MODEL`` (listening on 127.0.0.1 only) and ``birs dashboard``'s Voila
server connected to it, prints the URL, and stops both cleanly on Ctrl-C: the dashboard first,
then the robot, which writes its site-status file as it stops.
"""

from __future__ import annotations

import argparse
import os
import sys

from birs_core.cli.common import add_model_argument
from birs_core.cli.dashboard import (
    DEFAULT_CONNECT,
    add_port_argument,
    dashboard_environment,
    dashboard_notebook,
    supervise,
    voila_command,
)
from birs_core.errors import BirsError
from birs_core.protocol.keys import check_robot_id
from birs_core.robot.config import RobotConfig

__all__ = ["register", "robot_command", "run"]


def robot_id(text: str) -> str:
    """A robot id, for argparse."""
    try:
        return check_robot_id(text)
    except BirsError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def robot_command(model: str | None, robot: str, endpoint: str, speed: float | None = None) -> list[str]:
    """``birs robot`` with this model, id and listen endpoint, run by this interpreter.

    >>> robot_command(None, "jackal", "tcp/127.0.0.1:7447")[-4:]
    ['--robot-id', 'jackal', '--listen', 'tcp/127.0.0.1:7447']
    """
    argv = [sys.executable, "-m", "birs_core", "robot"]
    if model is not None:
        argv.append(model)
    if speed is not None:
        argv += ["--speed", f"{speed:g}"]
    return [*argv, "--robot-id", robot, "--listen", endpoint]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs demo``."""
    parser = subparsers.add_parser(
        "demo",
        help="run a robot on MODEL and the dashboard beside it",
        description=(
            "Start the simulated robot on MODEL (default: the sample building) and the Voila "
            "supervisor dashboard connected to it, both on 127.0.0.1, print the dashboard's URL "
            "and stop both cleanly on Ctrl-C."
        ),
    )
    add_model_argument(parser)
    add_port_argument(parser)
    parser.add_argument(
        "--robot-id",
        type=robot_id,
        default=RobotConfig().robot_id,
        metavar="ID",
        help="the robot's id (default: %(default)s)",
    )
    parser.add_argument(
        "--endpoint",
        default=DEFAULT_CONNECT,
        metavar="ENDPOINT",
        help="Zenoh endpoint the robot listens on and the dashboard joins (default: %(default)s)",
    )
    parser.add_argument(
        "--speed",
        type=float,
        metavar="FACTOR",
        help="simulated time over wall time (default: the robot's, real time)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run robot and dashboard until Ctrl-C."""
    model = None if args.model is None else str(args.model.resolve())
    env = dashboard_environment(os.environ, connect=args.endpoint, zenoh_config=None, robot_id=args.robot_id)
    commands = [
        ("robot", robot_command(model, args.robot_id, args.endpoint, args.speed)),
        ("dashboard", voila_command(dashboard_notebook(), args.port)),
    ]
    return supervise(commands, env, f"http://127.0.0.1:{args.port}/")
