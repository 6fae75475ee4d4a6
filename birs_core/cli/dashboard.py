"""``birs dashboard``: the Voila supervisor dashboard alone, to join robots that run elsewhere.

Voila serves ``notebooks/dashboard.ipynb`` bound to 127.0.0.1; the notebook's kernel reads the
robot's endpoint from the environment (``BIRS_ZENOH_CONNECT``, ``BIRS_ZENOH_CONFIG``,
``BIRS_ROBOT_ID``: ``birs_gui.config``). The helpers here also serve ``birs demo``, which
starts a robot beside it. Children run in their own process groups and are stopped in order,
SIGTERM first, on Ctrl-C or SIGTERM, so that no Voila kernel or robot outlives the command.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from types import FrameType

from birs_core.errors import BirsError
from birs_core.protocol.keys import DEFAULT_ENDPOINT
from birs_core.protocol.session import session_config

__all__ = [
    "DEFAULT_CONNECT",
    "DEFAULT_PORT",
    "dashboard_environment",
    "dashboard_notebook",
    "register",
    "run",
    "supervise",
    "voila_command",
]

DEFAULT_PORT = 8866  # Voila's own default HTTP port
DEFAULT_CONNECT = DEFAULT_ENDPOINT  # where `birs robot` listens by default
_STOP_GRACE_S = 10.0  # how long a child may take to stop after SIGTERM before SIGKILL [s]

_NOTEBOOK_SOURCE = "from birs_gui.app import App\n\napp = App.from_env()\napp.widget"


class DashboardError(BirsError):
    """The dashboard (or the robot beside it) could not be started."""


def dashboard_notebook() -> Path:
    """``notebooks/dashboard.ipynb`` of the checkout, else a copy written to a temporary folder."""
    here = Path(__file__).resolve().parents[2] / "notebooks" / "dashboard.ipynb"
    if here.is_file():
        return here
    folder = Path(tempfile.mkdtemp(prefix="birs-dashboard-"))
    notebook = {
        "cells": [
            {
                "cell_type": "code",
                "execution_count": None,
                "id": "birs-app",
                "metadata": {},
                "outputs": [],
                "source": _NOTEBOOK_SOURCE,
            }
        ],
        "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}},
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    path = folder / "dashboard.ipynb"
    path.write_text(json.dumps(notebook), encoding="utf-8")
    return path


def voila_command(notebook: Path, port: int) -> list[str]:
    """Voila serving ``notebook`` on 127.0.0.1:``port``, no browser, tracebacks shown.

    One kernel is kept pre-heated (the notebook already run, the Zenoh session already open), so
    a page opens without waiting for a kernel to start: the map is drawn seconds sooner.
    """
    return [
        sys.executable, "-m", "voila", str(notebook),
        f"--port={port}", "--no-browser", "--Voila.ip=127.0.0.1", "--show_tracebacks=True",
        "--preheat_kernel=True", "--pool_size=1",
    ]  # fmt: skip


def dashboard_environment(
    base: Mapping[str, str], *, connect: str | None, zenoh_config: Path | None, robot_id: str | None
) -> dict[str, str]:
    """``base`` plus the variables ``birs_gui.config.DashboardConfig.from_env`` reads.

    >>> dashboard_environment({}, connect="tcp/127.0.0.1:7450", zenoh_config=None, robot_id="r2")
    {'BIRS_ZENOH_CONNECT': 'tcp/127.0.0.1:7450', 'BIRS_ROBOT_ID': 'r2'}
    """
    env = dict(base)
    for name, value in (
        ("BIRS_ZENOH_CONNECT", connect),
        ("BIRS_ZENOH_CONFIG", None if zenoh_config is None else str(zenoh_config.resolve())),
        ("BIRS_ROBOT_ID", robot_id),
    ):
        if value is not None:
            env[name] = value
        else:
            env.pop(name, None)
    return env


def port_number(text: str) -> int:
    """A TCP port 1..65535, for argparse."""
    try:
        port = int(text)
    except ValueError:
        port = 0
    if not 0 < port < 65536:
        raise argparse.ArgumentTypeError(f"{text!r} is not a TCP port (1-65535)")
    return port


@contextlib.contextmanager
def _interruptible() -> Iterator[None]:
    """Ctrl-C and SIGTERM both raise KeyboardInterrupt while children run (even where a parent
    shell started us with SIGINT ignored), so both stop them the same way."""

    def on_signal(signum: int, frame: FrameType | None) -> None:
        raise KeyboardInterrupt

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def _stop(process: subprocess.Popen[bytes]) -> None:
    """SIGTERM to the child's process group (Voila would ask to confirm a SIGINT), then SIGKILL."""
    if process.poll() is not None:
        return
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(_STOP_GRACE_S)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def supervise(commands: Sequence[tuple[str, list[str]]], env: Mapping[str, str], url: str) -> int:
    """Start each ``(name, argv)`` in its own process group, print ``url``, wait for Ctrl-C.

    If a child exits by itself the others are stopped too and its exit code returned; Ctrl-C
    (or SIGTERM) stops them all, the last started first, and returns 0.
    """
    processes: list[tuple[str, subprocess.Popen[bytes]]] = []
    with _interruptible():
        try:
            for name, argv in commands:
                try:
                    processes.append(
                        (
                            name,
                            subprocess.Popen(
                                argv, env=dict(env), stdin=subprocess.DEVNULL, start_new_session=True
                            ),
                        )
                    )
                except OSError as exc:
                    raise DashboardError(f"cannot start the {name}: {exc}") from exc
            print(
                f"BIRS dashboard: {url}  (Ctrl-C stops {' and '.join(n for n, _ in processes)})", flush=True
            )
            while True:
                for name, process in processes:
                    code = process.poll()
                    if code is not None:
                        print(f"birs: the {name} exited with code {code}", file=sys.stderr, flush=True)
                        return code or 1
                time.sleep(0.2)
        except KeyboardInterrupt:
            print("birs: stopping", file=sys.stderr, flush=True)
            return 0
        finally:
            for _, process in reversed(processes):
                _stop(process)


def add_port_argument(parser: argparse.ArgumentParser) -> None:
    """``--port N``: the dashboard's HTTP port on 127.0.0.1."""
    parser.add_argument(
        "--port",
        type=port_number,
        default=DEFAULT_PORT,
        metavar="N",
        help="HTTP port of the dashboard (default: %(default)s)",
    )


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs dashboard``."""
    parser = subparsers.add_parser(
        "dashboard",
        help="serve the supervisor dashboard (Voila) for robots that run elsewhere",
        description=(
            "Serve the Voila supervisor dashboard on http://127.0.0.1:PORT/. It joins the robots "
            f"reachable at --connect (default {DEFAULT_CONNECT}) or through a Zenoh configuration "
            "file, and follows them as they come and go. Ctrl-C stops it."
        ),
    )
    add_port_argument(parser)
    parser.add_argument(
        "--zenoh-config",
        type=Path,
        metavar="FILE",
        help="Zenoh JSON5 configuration file (a router, TLS: e.g. DIR/supervisor.json5 of birs secure "
        "init); its endpoints replace --connect, BIRS's safe defaults hold for what it does not set",
    )
    parser.add_argument(
        "--connect",
        default=DEFAULT_CONNECT,
        metavar="ENDPOINT",
        help="Zenoh endpoint of the robot (default: %(default)s)",
    )
    parser.add_argument("--robot-id", metavar="ID", help="the robot to follow when several are up")
    parser.set_defaults(func=run)


def check_zenoh_config(path: Path | None, connect: str) -> None:
    """Refuse a missing, broken or unsafe Zenoh configuration in one line, before Voila starts."""
    if path is not None:
        session_config(path, default_connect=(connect,), insecure_flag=None)


def run(args: argparse.Namespace) -> int:
    """Serve the dashboard until Ctrl-C."""
    check_zenoh_config(args.zenoh_config, args.connect)
    env = dashboard_environment(
        os.environ, connect=args.connect, zenoh_config=args.zenoh_config, robot_id=args.robot_id
    )
    command = voila_command(dashboard_notebook(), args.port)
    return supervise([("dashboard", command)], env, f"http://127.0.0.1:{args.port}/")
