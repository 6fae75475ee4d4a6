"""``birs demo``: the whole main job on one building, a robot process and the dashboard beside it.

It starts ``birs robot MODEL`` (listening on 127.0.0.1 only) and ``birs dashboard``'s Voila
server connected to it, says where the site file is, prints the URL once the robot listens and
the page is drawn (Voila renders the notebook in a pre-heated kernel: the URL waits until that
render holds the robot's map, at most :data:`PAGE_WAIT_S`, so the first page opened shows the
building at once), and stops both cleanly on Ctrl-C: the dashboard first, then the robot (which
writes its site-status file when the status changes, not because it stops). A second demo
beside the first takes free ports for both (the Zenoh endpoint and the HTTP port) instead of
failing on them.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from birs_core.bim.sample_path import default_sample_path
from birs_core.bim.site_file import default_site_path
from birs_core.cli.common import add_model_argument
from birs_core.cli.dashboard import (
    DEFAULT_CONNECT,
    DashboardError,
    add_port_argument,
    choose_port,
    dashboard_environment,
    dashboard_server,
    http_answers,
    supervise,
    tcp_answers,
)
from birs_core.errors import BirsError
from birs_core.protocol.keys import check_robot_id
from birs_core.protocol.session import session_config
from birs_core.robot.config import DEFAULT_LISTEN, RobotConfig

__all__ = ["PAGE_WAIT_S", "page_drawn", "register", "robot_command", "run"]

PAGE_WAIT_S = 90.0  # the longest the URL waits for the pre-heated page to hold the map [s]


def robot_id(text: str) -> str:
    """A robot id, for argparse."""
    try:
        return check_robot_id(text)
    except BirsError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def robot_command(
    model: str | None, robot: str, endpoint: str | None, speed: float | None = None
) -> list[str]:
    """``birs robot`` with this model, id and listen endpoint (None: its own), run by this interpreter.

    >>> robot_command(None, "jackal", "tcp/127.0.0.1:7447")[-4:]
    ['--robot-id', 'jackal', '--listen', 'tcp/127.0.0.1:7447']
    """
    argv = [sys.executable, "-m", "birs_core", "robot"]
    if model is not None:
        argv.append(model)
    if speed is not None:
        argv += ["--speed", f"{speed:g}"]
    return [*argv, "--robot-id", robot, *(["--listen", endpoint] if endpoint is not None else [])]


def add_zenoh_config_arguments(parser: argparse.ArgumentParser) -> None:
    """``--zenoh-config`` for the robot and ``--dashboard-zenoh-config``, as ``birs secure init`` writes them."""
    parser.add_argument(
        "--zenoh-config",
        type=Path,
        metavar="FILE",
        help="the robot's Zenoh JSON5 configuration (e.g. DIR/robot.json5 of birs secure init); "
        "its endpoints hold unless --endpoint is given",
    )
    parser.add_argument(
        "--dashboard-zenoh-config",
        type=Path,
        metavar="FILE",
        help="the dashboard's Zenoh JSON5 configuration (e.g. DIR/supervisor.json5)",
    )


def zenoh_config_options(args: argparse.Namespace) -> tuple[str | None, list[str], Path | None]:
    """The robot's listen endpoint (None: its file's), its extra arguments and the dashboard's file.

    Both files are checked here, so that a broken or unsafe one is one line before anything starts.
    """
    endpoint = args.endpoint if args.endpoint is not None or args.zenoh_config else DEFAULT_CONNECT
    robot_args: list[str] = []
    if args.zenoh_config is not None:
        listen = None if endpoint is None else [endpoint]
        session_config(args.zenoh_config, default_listen=DEFAULT_LISTEN, listen=listen, insecure_flag=None)
        robot_args = ["--zenoh-config", str(args.zenoh_config.resolve())]
    if args.dashboard_zenoh_config is not None:
        session_config(
            args.dashboard_zenoh_config, default_connect=(endpoint or DEFAULT_CONNECT,), insecure_flag=None
        )
    return endpoint, robot_args, args.dashboard_zenoh_config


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
        metavar="ENDPOINT",
        help=f"Zenoh endpoint the robot listens on and the dashboard joins; taken, it is an error "
        f"(default: {DEFAULT_CONNECT}, a free port when that is taken, or the --zenoh-config file's)",
    )
    add_zenoh_config_arguments(parser)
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
    listening: tuple[str, int] | None = None  # where the robot's readiness is checked
    if args.zenoh_config is None:  # the robot's endpoint is ours to choose (a free one)
        args.endpoint, host, port = robot_endpoint(args.endpoint)
        listening = (host, port)
    endpoint, robot_args, dashboard_config = zenoh_config_options(args)
    # the files are checked first: a refusal is the only line
    print(
        site_file_note(Path(model) if model is not None else default_sample_path()),
        file=sys.stderr,
        flush=True,
    )
    env = dashboard_environment(
        os.environ, connect=endpoint or DEFAULT_CONNECT, zenoh_config=dashboard_config, robot_id=args.robot_id
    )
    served, voila, env = dashboard_server(args, env)
    commands = [
        ("robot", robot_command(model, args.robot_id, endpoint, args.speed) + robot_args),
        ("dashboard", voila),
    ]
    with tempfile.TemporaryDirectory(prefix="birs-demo-") as folder:
        drawn = Path(folder) / "page-ready"
        env["BIRS_PAGE_READY_FILE"] = str(drawn)

        def up() -> bool:
            robot_up = listening is None or tcp_answers(*listening)
            return robot_up and http_answers(served.probe)

        return supervise(commands, env, served.url, page_drawn(up, drawn))


def page_drawn(
    up: Callable[[], bool], drawn: Path, wait: float = PAGE_WAIT_S, clock: Callable[[], float] = time.monotonic
) -> Callable[[], bool]:
    """``supervise``'s readiness: ``up()``, then the page's map drawn (``drawn`` exists), said while waited for.

    After ``wait`` [s] of waiting for the page it is ready anyway (a robot that serves no map
    still gets its URL), with a line saying so.
    """
    since: list[float] = []

    def ready() -> bool:
        if not up():
            return False
        if drawn.exists():
            return True
        if not since:
            since.append(clock())
            say = "birs: robot and web server up; drawing the page with the robot's map..."
            print(say, file=sys.stderr, flush=True)
            return False
        if clock() - since[0] < wait:
            return False
        say = f"birs: the page has no map after {wait:g} s; it may still be drawing"
        print(say, file=sys.stderr, flush=True)
        return True

    return ready


def robot_endpoint(requested: str | None) -> tuple[str, str, int]:
    """The robot's Zenoh endpoint and its host and port: the default, or a free port when it is
    taken (said on stderr); an endpoint asked for and taken is a one-line error."""
    text = requested or DEFAULT_CONNECT
    protocol, _, address = text.partition("/")
    host, _, port_text = address.rpartition(":")
    if protocol != "tcp" or not host or not port_text.isdigit() or not 0 < int(port_text) < 65536:
        raise DashboardError(f"--endpoint {text!r}: expected tcp/HOST:PORT, e.g. {DEFAULT_CONNECT}")
    host = host.strip("[]")
    port, note = choose_port(
        None if requested is None else int(port_text),
        host,
        int(port_text),
        "robot's Zenoh endpoint",
        "--endpoint",
        reuse_address=False,  # Zenoh's listener does not set SO_REUSEADDR: TIME-WAIT holds it
    )
    if note:
        print(note, file=sys.stderr, flush=True)
    return f"tcp/{host}:{port}" if ":" not in host else f"tcp/[{host}]:{port}", host, port


def site_file_note(model: Path) -> str:
    """Where the robot keeps the site status of ``model``, and why when it is not beside it."""
    site = default_site_path(model)
    if site.parent == model.resolve().parent:
        return f"birs: site status of {model.name}: {site}"
    if site.parent.name == ".birs":
        why = "the sample building is shared by every checkout, so its site status stays in this one"
    else:
        why = f"{model.parent} is not writable, so site status is kept in your data folder"
    return f"birs: site status of {model.name}: {site} ({why})"
